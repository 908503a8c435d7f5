//! The temporary files and directories of this process (a `.NAME.tmp`
//! being written, a `.NAME.partial-PID` staging directory): each is
//! registered while it exists, so that a command stopped by a signal
//! (SIGINT, SIGTERM, SIGHUP: the `eom` command's handler calls
//! [`remove_temporaries`]) leaves none behind.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The temporary files and staging directories of this process that exist
/// now: what [`remove_temporaries`] removes when a signal stops the command.
static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Records a temporary file or directory (until [`release`]).
pub fn register(path: &Path) {
    if let Ok(mut t) = TEMPORARIES.lock() {
        t.push(path.to_path_buf());
    }
}

/// Forgets a temporary: it was renamed into place or removed.
pub fn release(path: &Path) {
    if let Ok(mut t) = TEMPORARIES.lock()
        && let Some(i) = t.iter().rposition(|p| p == path)
    {
        t.remove(i);
    }
}

/// A temporary registered while this guard lives: [`register`]ed when
/// made, [`release`]d when dropped (by then renamed into place or removed).
#[derive(Debug)]
pub struct Guard(PathBuf);

impl Guard {
    /// Registers `path`.
    pub fn new(path: &Path) -> Guard {
        register(path);
        Guard(path.to_path_buf())
    }
}

impl Drop for Guard {
    fn drop(&mut self) {
        release(&self.0);
    }
}

/// Removal passes of [`remove_temporaries`] and the pause between them.
const PASSES: usize = 20;
const PAUSE: std::time::Duration = std::time::Duration::from_millis(10);

/// Removes every registered temporary (files and directories): called when
/// SIGINT, SIGTERM or SIGHUP stops a command, so that it leaves no
/// `.NAME.tmp` or `.NAME.partial-PID` behind; the process must exit next.
///
/// Other threads keep working meanwhile: one may be renaming a file into a
/// staging directory as it is removed (the removal then fails, the
/// directory not being empty), or creating a temporary it has just
/// registered. So the registry stays locked from here on (no temporary is
/// registered or released after this call), and the removal is repeated
/// until a pass after the first finds nothing left (at most [`PASSES`]
/// passes, [`PAUSE`] apart).
pub fn remove_temporaries() {
    // a thread that panicked while holding the registry left it as it was
    let mut registry = TEMPORARIES.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    let paths = std::mem::take(&mut *registry);
    for pass in 0..PASSES {
        let mut found = false;
        for p in &paths {
            if p.is_dir() {
                found = true;
                let _ = std::fs::remove_dir_all(p);
            } else if p.exists() {
                found = true;
                let _ = std::fs::remove_file(p);
            }
        }
        if !found && pass > 0 {
            break;
        }
        std::thread::sleep(PAUSE);
    }
    // held until the process exits
    std::mem::forget(registry);
}
