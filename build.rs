//! Gives the crate a build identity, `DUSK_BUILD`: a 64-bit FNV-1a hash (hex) of the sources
//! that decide what dusk computes (`src/`, `data/`, `Cargo.toml`, `Cargo.lock`), so partial
//! renders of different builds are told apart even when the version number is the same.

use std::path::{Path, PathBuf};

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            files(&p, out);
        } else {
            out.push(p);
        }
    }
}

fn main() {
    let mut all = Vec::new();
    for dir in ["src", "data"] {
        files(Path::new(dir), &mut all);
        println!("cargo:rerun-if-changed={dir}");
    }
    for f in ["Cargo.toml", "Cargo.lock"] {
        if Path::new(f).is_file() {
            all.push(PathBuf::from(f));
        }
        println!("cargo:rerun-if-changed={f}");
    }
    all.sort();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for b in bytes {
            h ^= *b as u64;
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    for f in &all {
        eat(f.to_string_lossy().as_bytes());
        eat(&[0]);
        eat(&std::fs::read(f).unwrap_or_default());
        eat(&[0]);
    }
    println!("cargo:rustc-env=DUSK_BUILD={h:016x}");
}
