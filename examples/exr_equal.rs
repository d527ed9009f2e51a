//! `exr_equal A.exr B.exr`: exits 0 when the two images have the same size, the same channels
//! and bit-identical pixels in every channel (metadata aside); otherwise prints the first
//! difference and exits 1 (2 when a file cannot be read). Used by `tests/slurm.sh`.

use dusk::film::exr_io::read_exr_all_channels;
use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [a, b] = args.as_slice() else {
        eprintln!("usage: exr_equal A.exr B.exr");
        return ExitCode::from(2);
    };
    let read = |p: &str| read_exr_all_channels(Path::new(p));
    let (ca, cb) = match (read(a), read(b)) {
        (Ok(x), Ok(y)) => (x, y),
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("exr_equal: {e}");
            return ExitCode::from(2);
        }
    };
    let names = |c: &[(String, Vec<f32>)]| c.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
    if names(&ca) != names(&cb) {
        println!("channels differ: {:?} vs {:?}", names(&ca), names(&cb));
        return ExitCode::from(1);
    }
    let mut values = 0;
    for ((name, va), (_, vb)) in ca.iter().zip(&cb) {
        if va.len() != vb.len() {
            println!("{name}: {} vs {} pixels", va.len(), vb.len());
            return ExitCode::from(1);
        }
        if let Some(i) = (0..va.len()).find(|&i| va[i].to_bits() != vb[i].to_bits()) {
            println!("{name}: pixel {i} differs: {:e} vs {:e}", va[i], vb[i]);
            return ExitCode::from(1);
        }
        values += va.len();
    }
    println!("identical: {} channels, {values} values", ca.len());
    ExitCode::SUCCESS
}
