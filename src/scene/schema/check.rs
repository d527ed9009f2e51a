//! The range checks of the schema: one message shape, `key = value: what is allowed`, and a
//! table form, so that each section lists its keys as rows instead of repeating the check.

use std::fmt::Display;

/// `Ok` when `ok`, else `key = value: allowed` (the value as [`crate::names::shown`] writes it).
pub fn check(ok: bool, key: &str, value: impl Display, allowed: &str) -> Result<(), String> {
    if ok {
        Ok(())
    } else {
        Err(format!("{key} = {}: {allowed}", crate::names::shown(value)))
    }
}

/// Where a number may lie.
#[derive(Clone, Copy, Debug)]
pub enum Range {
    /// `[lo, hi]`
    Closed(f64, f64),
    /// `[lo, hi)`
    ClosedOpen(f64, f64),
    /// `(lo, hi)`
    Open(f64, f64),
    /// `(lo, hi]`
    OpenClosed(f64, f64),
    /// Any finite number.
    Finite,
}

impl Range {
    /// Whether `x` lies in the range (never for NaN).
    pub fn contains(self, x: f64) -> bool {
        match self {
            Range::Closed(lo, hi) => (lo..=hi).contains(&x),
            Range::ClosedOpen(lo, hi) => (lo..hi).contains(&x),
            Range::Open(lo, hi) => x > lo && x < hi,
            Range::OpenClosed(lo, hi) => x > lo && x <= hi,
            Range::Finite => x.is_finite(),
        }
    }
}

/// One row of a range table: the key, its value (`None`: not given, nothing to check), where
/// it must lie and the message's `allowed` part.
pub type Row<'a> = (&'a str, Option<f64>, Range, &'a str);

/// Checks the rows in order; the first value outside its range is the error.
pub fn check_rows(rows: &[Row<'_>]) -> Result<(), String> {
    for &(key, value, range, allowed) in rows {
        if let Some(x) = value {
            check(range.contains(x), key, x, allowed)?;
        }
    }
    Ok(())
}
