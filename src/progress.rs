//! Progress of long work, reported through a trait so that each front end shows it its own way
//! (the binary: a bar on a terminal, a plain line every few seconds in a log). The library
//! calls it; it never draws anything itself.

/// A receiver of progress. A stage is started with its length in units (rows of a render,
/// steps of a sweep), advanced from any thread, and finished by whoever started it.
pub trait Progress: Send + Sync {
    /// Starts a stage named `what` of `len` units called `unit` (e.g. "render", 1280, "rows").
    fn start(&self, what: &str, len: u64, unit: &str);
    /// `n` more units are done (called from worker threads).
    fn advance(&self, n: u64);
    /// A note on what is being done now (e.g. the star's elevation of a sweep's step).
    fn message(&self, _text: &str) {}
    /// The stage is over (complete or abandoned).
    fn finish(&self);
}

/// Progress that nobody watches.
pub struct Silent;

impl Progress for Silent {
    fn start(&self, _what: &str, _len: u64, _unit: &str) {}
    fn advance(&self, _n: u64) {}
    fn finish(&self) {}
}
