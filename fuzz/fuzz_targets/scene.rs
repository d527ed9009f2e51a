//! Scene files: bytes → UTF-8 TOML → dusk's parse, overrides and validation → (if valid, shrunk
//! to a 2×2 image and one sample) a one-sample probe and render that must be finite and ≥ 0.
#![no_main]

#[path = "../../tests/common/fuzz.rs"]
mod logic;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    logic::scene_input(data);
});
