//! What the commands write for people to read: plots (SVG and PNG).

pub mod plot;
