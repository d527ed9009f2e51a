//! Hostile input, the fuzzers' findings replayed, and random valid scenes.

mod fuzz_replay;
mod fuzz_smoke;
mod hardening;
mod hostile_input;
mod random_scenes;
