//! EXR files: bytes → every EXR reader of dusk (`tonemap`, `--reference`, metadata, `merge`'s
//! partial files, and a merge of one part); none may panic or allocate absurdly.
#![no_main]

#[path = "../../tests/common/fuzz.rs"]
mod logic;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    logic::exr_input(data);
});
