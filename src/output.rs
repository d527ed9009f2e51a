//! Output files as one set: every file a command writes goes to a temporary name beside its
//! final one, and only when all of them are complete are they renamed into place, together.
//!
//! - [`write_atomically`] writes one file through a temporary name. Inside a [`Batch`] the
//!   rename waits for [`Batch::commit`]; outside one it happens at once.
//! - A batch dropped without a commit (an error on the way) removes its temporaries: the
//!   previous outputs stay as they were and nothing half-written is left.
//! - [`Batch::commit`] first checks that no final name is a directory (a rename that would
//!   fail half-way through the set), then renames every file while holding an exclusive
//!   `flock` on each output directory, so two processes committing to the same names end with
//!   one process's whole set, never a mix of both.
//! - Every temporary is registered here, so a signal handler can remove them all
//!   ([`abandon_all`]): it takes the same lock as a commit, so a set is renamed completely or
//!   not at all.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

/// Every temporary file of this process that exists now.
#[derive(Default)]
struct Registry {
    temporaries: BTreeSet<PathBuf>,
}

static REGISTRY: Mutex<Registry> = Mutex::new(Registry {
    temporaries: BTreeSet::new(),
});

/// A `(temporary, final)` pair of the open batch.
type Staged = Vec<(PathBuf, PathBuf)>;

thread_local! {
    /// The open batch of this thread (a command writes its outputs from one thread), in the
    /// order written; `None` without a batch.
    static BATCH: std::cell::RefCell<Option<Staged>> = const { std::cell::RefCell::new(None) };
}

fn registry() -> MutexGuard<'static, Registry> {
    // A panic elsewhere while holding it leaves the data consistent (plain inserts/removes).
    REGISTRY.lock().unwrap_or_else(|e| e.into_inner())
}

/// `dir/.name.<pid>.tmp`: a temporary name beside the final one, so the rename stays on one
/// file system.
pub fn temporary_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Writes `path` through a temporary file that `write` fills. Outside a batch the file is
/// renamed into place at once; inside one, at [`Batch::commit`]. On any failure the temporary
/// is removed and the error names `path`.
pub fn write_atomically(path: &Path, write: impl FnOnce(&Path) -> Result<(), String>) -> Result<(), String> {
    let tmp = temporary_path(path);
    registry().temporaries.insert(tmp.clone());
    let fail = |e: String| {
        let _ = std::fs::remove_file(&tmp);
        registry().temporaries.remove(&tmp);
        format!("cannot write {}: {e}", path.display())
    };
    if let Err(e) = write(&tmp) {
        return Err(fail(e));
    }
    let staged = BATCH.with_borrow_mut(|b| match b.as_mut() {
        Some(batch) => {
            // A second write of the same name in one batch replaces the first.
            batch.retain(|(_, f)| f != path);
            batch.push((tmp.clone(), path.to_path_buf()));
            true
        }
        None => false,
    });
    if staged {
        return Ok(());
    }
    commit_all(&[(tmp.clone(), path.to_path_buf())]).map_err(fail)
}

/// Checks before any work that `path` can be written: it is not a directory and its directory
/// takes new files (a temporary is created and removed).
pub fn check_writable(path: &Path) -> Result<(), String> {
    if path.file_name().is_none() || path.as_os_str().to_string_lossy().ends_with('/') {
        return Err(format!(
            "cannot write the output {}: it names a directory, not a file",
            path.display()
        ));
    }
    if path.is_dir() {
        return Err(format!(
            "cannot write the output {}: a directory of that name exists",
            path.display()
        ));
    }
    let tmp = temporary_path(path);
    match std::fs::File::create(&tmp) {
        Ok(_) => {
            let _ = std::fs::remove_file(&tmp);
            Ok(())
        }
        Err(e) => Err(format!("cannot write the output {}: {e}", path.display())),
    }
}

/// The files of one command, renamed into place together at [`Batch::commit`]; dropped
/// without a commit, it removes them. One batch at a time per thread.
#[must_use = "a batch that is not committed discards its files"]
pub struct Batch {
    _private: (),
}

impl Batch {
    /// Starts collecting the writes of [`write_atomically`].
    pub fn begin() -> Batch {
        BATCH.with_borrow_mut(|b| {
            assert!(b.is_none(), "one output batch at a time");
            *b = Some(Vec::new());
        });
        Batch { _private: () }
    }

    /// Renames every file of the batch into place (all, or — when a final name is a directory
    /// or the rename fails — none that were not already renamed; the error names the file).
    pub fn commit(self) -> Result<(), String> {
        let staged = BATCH.with_borrow_mut(Option::take).unwrap_or_default();
        let result = commit_all(&staged);
        if result.is_err() {
            discard(&staged);
        }
        result
    }
}

impl Drop for Batch {
    fn drop(&mut self) {
        let staged = BATCH.with_borrow_mut(Option::take);
        if let Some(staged) = staged {
            discard(&staged);
        }
    }
}

fn discard(staged: &[(PathBuf, PathBuf)]) {
    let mut reg = registry();
    for (tmp, _) in staged {
        let _ = std::fs::remove_file(tmp);
        reg.temporaries.remove(tmp);
    }
}

/// Renames `(temporary, final)` pairs under the registry lock and an exclusive lock on each
/// final name's directory.
fn commit_all(staged: &[(PathBuf, PathBuf)]) -> Result<(), String> {
    let mut reg = registry();
    if let Some((_, f)) = staged.iter().find(|(_, f)| f.is_dir()) {
        return Err(format!("cannot write {}: a directory of that name exists", f.display()));
    }
    let dirs: BTreeSet<PathBuf> = staged
        .iter()
        .map(|(_, f)| match f.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        })
        .collect();
    // Held until the end of the function; a directory that cannot be locked (some network
    // file systems) is renamed into without the lock.
    let _locks: Vec<std::fs::File> = dirs
        .iter()
        .filter_map(|d| std::fs::File::open(d).ok())
        .filter(|f| f.lock().is_ok())
        .collect();
    for (tmp, f) in staged {
        std::fs::rename(tmp, f).map_err(|e| format!("cannot write {}: {e}", f.display()))?;
        reg.temporaries.remove(tmp);
    }
    Ok(())
}

/// Removes every temporary file of this process and keeps the lock until the process exits:
/// for a signal handler that is about to exit. A commit in progress finishes first.
pub fn abandon_all() {
    let mut reg = registry();
    for tmp in std::mem::take(&mut reg.temporaries) {
        let _ = std::fs::remove_file(tmp);
    }
    // Keep the lock: nothing may rename after this.
    std::mem::forget(reg);
}

#[cfg(test)]
mod tests {
    use super::*;

    // A batch is one at a time per thread: these steps run in one test.
    #[test]
    fn a_batch_replaces_all_or_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.txt");
        let b = dir.path().join("b.txt");
        std::fs::write(&a, "old a").unwrap();
        std::fs::write(&b, "old b").unwrap();
        let put = |p: &Path, s: &'static str| write_atomically(p, |t| std::fs::write(t, s).map_err(|e| e.to_string()));

        // Dropped after the first file: nothing replaced, no temporaries.
        {
            let _batch = Batch::begin();
            put(&a, "new a").unwrap();
            assert_eq!(
                std::fs::read_to_string(&a).unwrap(),
                "old a",
                "renamed before the commit"
            );
        }
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "old a");
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            2,
            "a temporary was left"
        );

        // A failing second write: the first is discarded with it.
        {
            let _batch = Batch::begin();
            put(&a, "new a").unwrap();
            let e = write_atomically(&b, |_| Err("disk full".into())).unwrap_err();
            assert!(e.contains("b.txt") && e.contains("disk full"), "{e}");
        }
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "old a");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);

        // A final name that is a directory: the commit renames nothing.
        let c = dir.path().join("c.txt");
        std::fs::create_dir(&c).unwrap();
        let batch = Batch::begin();
        put(&a, "new a").unwrap();
        put(&c, "new c").unwrap();
        let e = batch.commit().unwrap_err();
        assert!(e.contains("c.txt") && e.contains("directory"), "{e}");
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "old a");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 3);
        std::fs::remove_dir(&c).unwrap();

        // A committed batch replaces both.
        let batch = Batch::begin();
        put(&a, "new a").unwrap();
        put(&b, "new b").unwrap();
        batch.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "new a");
        assert_eq!(std::fs::read_to_string(&b).unwrap(), "new b");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
        assert!(!registry().temporaries.iter().any(|t| t.starts_with(dir.path())));

        // Outside a batch, a write lands at once.
        put(&a, "newer a").unwrap();
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "newer a");
    }
}
