//! The same bits for any split into parts and any interruption by a signal.

mod merge;
mod signals;
