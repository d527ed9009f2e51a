//! Inputs the fuzzers found, kept in `tests/data/fuzz/{scene,exr}` and replayed through the
//! targets' logic; and the EXR reader bug they pointed at, checked on its own.

use crate::common::fuzz;

use dusk::film::exr_io::{read_exr_all_channels, read_exr_channels, read_exr_rgb};
use dusk::film::partial::read_partial_exr;
use dusk::study::reference_image::read_reference_exr;
use std::path::Path;

#[test]
fn every_found_input_replays_without_a_panic() {
    for p in inputs_or_none("tests/data/fuzz/scene") {
        fuzz::scene_input(&std::fs::read(&p).unwrap());
    }
    let exr = inputs_or_none("tests/data/fuzz/exr");
    assert!(!exr.is_empty());
    for p in exr {
        fuzz::exr_input(&std::fs::read(&p).unwrap());
    }
}

fn inputs_or_none(dir: &str) -> Vec<std::path::PathBuf> {
    if Path::new(dir).is_dir() {
        fuzz::inputs(Path::new(dir))
    } else {
        Vec::new()
    }
}

/// The fuzzer's out-of-memory input: a 2.5 kB copy of a dusk render whose data window was
/// changed to claim 2³⁰ pixels. The `exr` crate allocates each channel's buffer from the header
/// (4 GiB here) before it reads a pixel; every reader now refuses it from the header alone, with
/// a one-line message.
#[test]
fn a_header_claiming_more_pixels_than_the_file_can_hold_is_refused() {
    let p = Path::new("tests/data/fuzz/exr/oom-huge-data-window.exr");
    let meta = exr::meta::MetaData::read_from_file(p, false).unwrap();
    let (w, h) = (meta.headers[0].layer_size.0, meta.headers[0].layer_size.1);
    assert!(
        w as u64 * h as u64 >= 1 << 28,
        "{w}x{h}: the input no longer claims a huge image"
    );
    let errors = [
        read_exr_rgb(p).map(|_| ()).unwrap_err(),
        read_exr_channels(p, &["R"]).map(|_| ()).unwrap_err(),
        read_exr_all_channels(p).map(|_| ()).unwrap_err(),
        read_reference_exr(p, 2, 2).map(|_| ()).unwrap_err(),
        read_partial_exr(p).map(|_| ()).unwrap_err(),
    ];
    for e in errors {
        assert!(e.contains("declare") && !e.contains('\n'), "{e}");
    }
}
