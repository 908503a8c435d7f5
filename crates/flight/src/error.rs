//! What can go wrong in `eom fly`.

use crate::scenario::ScenarioError;
use eom_runtime::SimError;
use std::path::{Path, PathBuf};

/// A failure of a flight or of writing its results.
#[derive(Debug, thiserror::Error)]
pub enum FlyError {
    /// The scenario is bad (every problem found).
    #[error("bad scenario:\n{}", .0.iter().map(|e| format!("  {e}")).collect::<Vec<_>>().join("\n"))]
    Scenario(Vec<ScenarioError>),
    /// The vehicle cannot be set up.
    #[error("case `{case}`: {message}")]
    Setup {
        /// Case name.
        case: String,
        /// What is wrong.
        message: String,
    },
    /// The integration failed (with the time and state).
    #[error("case `{case}`: {error}")]
    Simulation {
        /// Case name.
        case: String,
        /// The failure.
        error: Box<SimError>,
    },
    /// A flight guard stopped the flight ([`crate::guard`]).
    #[error("case `{case}`: stopped at t = {time:.3} s (altitude {altitude:.1} m, air speed {speed:.1} m/s): {reason}")]
    Guard {
        /// Case name.
        case: String,
        /// Time, s.
        time: f64,
        /// Which guard and the values that tripped it.
        reason: String,
        /// Altitude, m.
        altitude: f64,
        /// Air speed, m/s.
        speed: f64,
    },
    /// The output path cannot take the results (bad input).
    #[error("--out {path}: {message}")]
    Output {
        /// The path.
        path: PathBuf,
        /// Why not.
        message: String,
    },
    /// An input folder (a shard given to `merge`) cannot be read as what it
    /// should be (bad input).
    #[error("{path}: {message}")]
    Input {
        /// The folder.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A stop was requested from outside ([`eom_runtime::interrupt`]): the
    /// flights stopped where they were, nothing was written.
    #[error("interrupted")]
    Interrupted,
    /// A file could not be written.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        error: std::io::Error,
    },
}

/// The [`FlyError::Io`] of `path`.
pub fn io(path: &Path) -> impl FnOnce(std::io::Error) -> FlyError + '_ {
    move |error| FlyError::Io { path: path.to_path_buf(), error }
}

/// Writes `bytes` to `path` through a temporary file and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FlyError> {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    let tmp = path.with_file_name(format!(".{name}.tmp"));
    let _registered = eom_runtime::temporaries::Guard::new(&tmp);
    let r = std::fs::write(&tmp, bytes).and_then(|()| std::fs::rename(&tmp, path));
    if r.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    r.map_err(io(path))
}
