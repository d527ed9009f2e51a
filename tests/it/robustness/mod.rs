//! Hostile input, the fuzzers' findings replayed, and random valid scenes.

mod fuzz_replay;
mod fuzz_smoke;
mod hardening;
mod random_scenes;
mod hostile_input;
