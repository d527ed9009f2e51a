//! The binary's [`Progress`]: an indicatif bar when stderr is a terminal; otherwise (a pipe, a
//! Slurm log) a plain line every few seconds, e.g. `render: 37 % (480/1280 rows), 12 s elapsed`.
//! `DUSK_PROGRESS_SECONDS` sets the seconds between plain lines (default 5; 0 prints every
//! advance).

use dusk::progress::Progress;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// Progress shown on stderr.
pub enum Shown {
    Bar(ProgressBar),
    Plain(Plain),
}

impl Shown {
    /// A bar on a terminal, plain lines elsewhere.
    pub fn on_stderr() -> Shown {
        if std::io::stderr().is_terminal() {
            Shown::Bar(ProgressBar::new(0))
        } else {
            let every = std::env::var("DUSK_PROGRESS_SECONDS")
                .ok()
                .and_then(|s| s.trim().parse::<f64>().ok())
                .filter(|s| s.is_finite() && *s >= 0.0)
                .unwrap_or(5.0);
            Shown::Plain(Plain::new(Duration::from_secs_f64(every)))
        }
    }
}

impl Progress for Shown {
    fn start(&self, what: &str, len: u64, unit: &str) {
        match self {
            Shown::Bar(b) => {
                b.reset();
                b.set_style(
                    ProgressStyle::with_template(&format!(
                        "{what} {{bar:40}} {{pos}}/{{len}} {unit}, {{elapsed}} elapsed, {{eta}} left {{msg}}"
                    ))
                    .expect("valid template"),
                );
                b.set_length(len);
            }
            Shown::Plain(p) => p.start(what, len, unit),
        }
    }
    fn advance(&self, n: u64) {
        match self {
            Shown::Bar(b) => b.inc(n),
            Shown::Plain(p) => p.advance(n),
        }
    }
    fn message(&self, text: &str) {
        match self {
            Shown::Bar(b) => b.set_message(text.to_string()),
            Shown::Plain(p) => p.lock().message = text.to_string(),
        }
    }
    fn finish(&self) {
        match self {
            Shown::Bar(b) => b.finish_and_clear(),
            Shown::Plain(p) => p.finish(),
        }
    }
}

/// Plain progress lines, at most one per interval (and a last one at the end of a stage that
/// printed any).
pub struct Plain {
    every: Duration,
    done: AtomicU64,
    state: Mutex<PlainState>,
}

struct PlainState {
    what: String,
    unit: String,
    len: u64,
    started: Instant,
    last_line: Instant,
    /// The count of the last line printed, if any was.
    printed: Option<u64>,
    message: String,
}

impl Plain {
    fn new(every: Duration) -> Plain {
        let now = Instant::now();
        Plain {
            every,
            done: AtomicU64::new(0),
            state: Mutex::new(PlainState {
                what: String::new(),
                unit: String::new(),
                len: 0,
                started: now,
                last_line: now,
                printed: None,
                message: String::new(),
            }),
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, PlainState> {
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn start(&self, what: &str, len: u64, unit: &str) {
        let now = Instant::now();
        self.done.store(0, Ordering::Relaxed);
        *self.lock() = PlainState {
            what: what.to_string(),
            unit: unit.to_string(),
            len,
            started: now,
            last_line: now,
            printed: None,
            message: String::new(),
        };
    }

    fn advance(&self, n: u64) {
        let done = self.done.fetch_add(n, Ordering::Relaxed) + n;
        let mut s = self.lock();
        if s.last_line.elapsed() >= self.every {
            s.print(done);
        }
    }

    fn finish(&self) {
        let done = self.done.load(Ordering::Relaxed);
        let mut s = self.lock();
        if s.printed.is_some_and(|p| p != done) {
            s.print(done);
        }
    }
}

impl PlainState {
    fn print(&mut self, done: u64) {
        let percent = if self.len > 0 {
            100.0 * done as f64 / self.len as f64
        } else {
            100.0
        };
        let note = if self.message.is_empty() {
            String::new()
        } else {
            format!(", {}", self.message)
        };
        eprintln!(
            "{}: {percent:.0} % ({done}/{} {}){note}, {:.0} s elapsed",
            self.what,
            self.len,
            self.unit,
            self.started.elapsed().as_secs_f64()
        );
        self.last_line = Instant::now();
        self.printed = Some(done);
    }
}
