//! CSV output that is never left half-written.
//!
//! Rows go to a temporary file beside the target (`.NAME.tmp`); only
//! [`CsvRecorder::finish`] renames it into place. A recorder dropped
//! without `finish` (an error, a panic) removes the temporary file, so a
//! result file either is complete or does not exist.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// Writes one CSV file: a header, then rows of numbers.
pub struct CsvRecorder {
    target: PathBuf,
    tmp: PathBuf,
    writer: Option<csv::Writer<BufWriter<File>>>,
    rows: usize,
}

impl CsvRecorder {
    /// Starts a file with the given column names.
    pub fn create(path: &Path, header: &[String]) -> std::io::Result<CsvRecorder> {
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out.csv");
        let tmp = path.with_file_name(format!(".{name}.tmp"));
        crate::temporaries::register(&tmp);
        let file = File::create(&tmp).inspect_err(|_| crate::temporaries::release(&tmp))?;
        let mut w = csv::Writer::from_writer(BufWriter::new(file));
        w.write_record(header).map_err(std::io::Error::other)?;
        Ok(CsvRecorder { target: path.to_path_buf(), tmp, writer: Some(w), rows: 0 })
    }

    /// Appends one row. Numbers are written in Rust's shortest round-trip
    /// form, so the file reproduces the values bit for bit.
    pub fn row(&mut self, values: &[f64]) -> std::io::Result<()> {
        let w = self.writer.as_mut().ok_or_else(|| std::io::Error::other("recorder already finished"))?;
        w.write_record(values.iter().map(|v| format!("{v:?}"))).map_err(std::io::Error::other)?;
        self.rows += 1;
        Ok(())
    }

    /// Rows written so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Flushes and renames the file into place.
    pub fn finish(mut self) -> std::io::Result<PathBuf> {
        if let Some(w) = self.writer.take() {
            let inner = w.into_inner().map_err(|e| std::io::Error::other(e.to_string()))?;
            let file = inner.into_inner().map_err(|e| std::io::Error::other(e.to_string()))?;
            file.sync_all()?;
        }
        let r = std::fs::rename(&self.tmp, &self.target);
        if r.is_err() {
            let _ = std::fs::remove_file(&self.tmp);
        }
        crate::temporaries::release(&self.tmp);
        r?;
        Ok(self.target.clone())
    }
}

impl Drop for CsvRecorder {
    fn drop(&mut self) {
        if self.writer.is_some() {
            self.writer = None;
            let _ = std::fs::remove_file(&self.tmp);
            crate::temporaries::release(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_finished_files_appear() {
        let dir = std::env::temp_dir().join(format!("eom-rec-{}", std::process::id()));
        std::fs::create_dir_all(&dir).ok();
        let p = dir.join("a.csv");
        {
            let mut r = CsvRecorder::create(&p, &["t".into(), "x".into()]).ok().unwrap_or_else(|| unreachable!());
            r.row(&[0.0, 0.1]).ok();
            assert!(!p.exists(), "not visible before finish");
        }
        assert!(!p.exists(), "dropped recorder leaves nothing");
        assert_eq!(std::fs::read_dir(&dir).map(|d| d.count()).unwrap_or(99), 0);
        let mut r = CsvRecorder::create(&p, &["t".into(), "x".into()]).ok().unwrap_or_else(|| unreachable!());
        r.row(&[0.0, 0.1]).ok();
        r.finish().ok();
        assert_eq!(std::fs::read_to_string(&p).unwrap_or_default(), "t,x\n0.0,0.1\n");
        std::fs::remove_dir_all(&dir).ok();
    }
}
