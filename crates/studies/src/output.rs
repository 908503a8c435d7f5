//! Result directories that appear only when complete.
//!
//! A command writes into a staging directory beside the one asked for
//! (`.NAME.partial-PID`); [`Staging::commit`] puts it in place with
//! renames, and a staging directory that is dropped uncommitted (a failed
//! run) is removed, so a failed command leaves `--out` as it was. An
//! existing `--out` is replaced only if an eom command wrote it (it holds
//! the marker file [`MARKER`]): old and new results never mix, and a
//! directory of other files is never overwritten. `--out` naming anything
//! but a directory (a file, a device, a FIFO) is refused.

use eom_flight::error::{FlyError, io};
use eom_runtime::temporaries::{register, release};
use std::path::{Path, PathBuf};

/// The file that marks a directory as written by an eom command.
pub const MARKER: &str = ".eom-results";

/// Checks that `out` can take results: absent, empty, or a directory an
/// eom command wrote, but not one that holds a dispersion campaign's flown
/// runs (its `chunks/`: `eom disperse` resumes there; bad input otherwise).
pub fn check(out: &Path) -> Result<(), FlyError> {
    let bad = |message: String| FlyError::Output { path: out.to_path_buf(), message };
    if let Ok(meta) = std::fs::symlink_metadata(out) {
        if !meta.is_dir() {
            return Err(bad("exists and is not a directory (the results are a directory of files)".into()));
        }
        if out.join("chunks").is_dir() {
            return Err(bad(
                "holds a dispersion campaign's flown runs (chunks/): results written here would replace them; \
                 give another directory"
                    .into(),
            ));
        }
        let empty = std::fs::read_dir(out).map(|mut d| d.next().is_none()).unwrap_or(false);
        if !empty && !out.join(MARKER).exists() {
            return Err(bad(format!(
                "exists and was not written by eom (no {MARKER} in it): give a new or an eom results directory"
            )));
        }
    }
    Ok(())
}

/// A staging directory for the results that go to `out`.
#[derive(Debug)]
pub struct Staging {
    out: PathBuf,
    tmp: PathBuf,
    committed: bool,
}

impl Staging {
    /// Checks `out` (absent, or a directory written by eom) and creates the
    /// staging directory beside it.
    pub fn new(out: &Path) -> Result<Staging, FlyError> {
        check(out)?;
        let name = out.file_name().and_then(|n| n.to_str()).unwrap_or("out");
        let parent = match out.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        // a folder that cannot be made there is the path's problem (bad
        // input), as for every command's --out
        let unusable = |e: std::io::Error| FlyError::Output {
            path: out.to_path_buf(),
            message: format!("cannot be written ({e}): give a folder where results can be made"),
        };
        std::fs::create_dir_all(&parent).map_err(unusable)?;
        let tmp = parent.join(format!(".{name}.partial-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&tmp);
        register(&tmp);
        if let Err(e) = std::fs::create_dir(&tmp) {
            release(&tmp);
            return Err(unusable(e));
        }
        Ok(Staging { out: out.to_path_buf(), tmp, committed: false })
    }

    /// Where to write.
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// Puts the results in place of `out` (an earlier eom results directory
    /// there is removed).
    pub fn commit(mut self) -> Result<(), FlyError> {
        std::fs::write(self.tmp.join(MARKER), b"results of an eom command\n").map_err(io(&self.tmp))?;
        if self.out.exists() {
            let old = self.tmp.with_extension("old");
            register(&old);
            std::fs::rename(&self.out, &old).map_err(io(&self.out))?;
            std::fs::rename(&self.tmp, &self.out).map_err(io(&self.out))?;
            let _ = std::fs::remove_dir_all(&old);
            release(&old);
        } else {
            std::fs::rename(&self.tmp, &self.out).map_err(io(&self.out))?;
        }
        self.committed = true;
        release(&self.tmp);
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.tmp);
            release(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_appear_only_when_committed_and_replace_only_eom_directories() {
        let base = std::env::temp_dir().join(format!("eom-staging-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&base);
        std::fs::create_dir_all(&base).unwrap_or_default();
        let out = base.join("res");
        // a dropped (failed) run leaves nothing
        {
            let s = Staging::new(&out).unwrap_or_else(|e| panic!("{e}"));
            std::fs::write(s.path().join("a.csv"), "1").unwrap_or_default();
        }
        assert!(!out.exists());
        assert_eq!(std::fs::read_dir(&base).map(|d| d.count()).unwrap_or(9), 0, "no stray staging directory");
        // a committed run appears whole, and a second one replaces it
        let s = Staging::new(&out).unwrap_or_else(|e| panic!("{e}"));
        std::fs::write(s.path().join("a.csv"), "1").unwrap_or_default();
        s.commit().unwrap_or_else(|e| panic!("{e}"));
        assert!(out.join("a.csv").exists() && out.join(MARKER).exists());
        let s = Staging::new(&out).unwrap_or_else(|e| panic!("{e}"));
        std::fs::write(s.path().join("b.csv"), "2").unwrap_or_default();
        s.commit().unwrap_or_else(|e| panic!("{e}"));
        assert!(out.join("b.csv").exists() && !out.join("a.csv").exists(), "old results do not mix with new");
        // a campaign's flown runs are never replaced by other results
        let campaign = base.join("campaign");
        std::fs::create_dir_all(campaign.join("chunks")).unwrap_or_default();
        std::fs::write(campaign.join(MARKER), "").unwrap_or_default();
        let e = Staging::new(&campaign).err().map(|e| e.to_string()).unwrap_or_default();
        assert!(e.contains("flown runs (chunks/)"), "{e}");
        assert!(campaign.join("chunks").is_dir());
        // a directory of other files, and a plain file, are refused
        let other = base.join("mine");
        std::fs::create_dir_all(&other).unwrap_or_default();
        std::fs::write(other.join("notes.txt"), "x").unwrap_or_default();
        assert!(matches!(Staging::new(&other), Err(FlyError::Output { .. })));
        let file = base.join("afile");
        std::fs::write(&file, "x").unwrap_or_default();
        assert!(matches!(Staging::new(&file), Err(FlyError::Output { .. })));
        let _ = std::fs::remove_dir_all(&base);
    }
}

/// Pretty JSON of `value` with every number rounded to 12 significant
/// digits (the summaries' values carry no more; this drops the binary
/// noise of sums such as `86.35000000000001` or `11903.519999999999`).
pub fn json(value: &impl serde::Serialize) -> String {
    fn tidy(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Number(n) if n.is_f64() => {
                if let Some(x) = n.as_f64() {
                    let r: f64 = format!("{x:.11e}").parse().unwrap_or(x);
                    if let Some(m) = serde_json::Number::from_f64(r) {
                        *n = m;
                    }
                }
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(tidy),
            serde_json::Value::Object(o) => o.values_mut().for_each(tidy),
            _ => {}
        }
    }
    let mut v = serde_json::to_value(value).unwrap_or_default();
    tidy(&mut v);
    serde_json::to_string_pretty(&v).unwrap_or_default()
}

#[cfg(test)]
mod json_tests {
    #[test]
    fn numbers_lose_their_binary_noise_only() {
        let v = serde_json::json!({"t": 74.35000000000001, "m": 11903.519999999999, "small": 1.5e-7, "long": 0.1234567890123456, "n": 3});
        let s = super::json(&v);
        assert!(s.contains("\"t\": 74.35,") && s.contains("\"m\": 11903.52,"), "{s}");
        assert!(s.contains("1.5e-7") && s.contains("0.123456789012") && s.contains("\"n\": 3"), "{s}");
    }
}
