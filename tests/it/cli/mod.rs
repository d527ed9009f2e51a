//! The `dusk` binary's commands end to end.

mod bad_input;
mod render;
mod study;
mod twilight;
