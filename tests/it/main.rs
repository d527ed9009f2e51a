//! The integration tests: one crate (one link step), with modules by the property they keep.
//!
//! - `cli`: the binary's commands end to end (render and probe, bad input, study, twilight);
//! - `validation`: estimators and ephemerides against published values and references;
//! - `determinism`: the same bits for any split into parts, any thread count, any interruption;
//! - `robustness`: hostile input, the fuzzers' findings and random valid scenes;
//! - `architecture`: the library's module structure, checked from its source;
//! - `book`: the book's CLI and scene-format pages name every flag and key.

#[path = "../common/mod.rs"]
mod common;

mod architecture;
mod book;
mod cli;
mod determinism;
mod robustness;
mod validation;
