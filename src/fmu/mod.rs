//! `eom fmu`: a model file as a Functional Mock-up Unit (FMI 3.0 or 2.0,
//! Model Exchange and Co-Simulation in one archive).
//!
//! The archive holds
//! * `modelDescription.xml` ([`xml`]): the variables under the model's own
//!   names (see [`variables`]), the model structure with the dependencies
//!   read off the derived expressions;
//! * `resources/eom-model.tape` and `resources/eom-model.json`: the
//!   derived equations as a straight-line program and the variable table
//!   ([`eom_fmu::description`]);
//! * `binaries/x86_64-linux/NAME.so` (FMI 3.0) or `binaries/linux64/NAME.so`
//!   (FMI 2.0): the generic evaluator `libeom_fmu.so`, the same file for
//!   every model, built with eom (no compiler is needed to export).

pub mod variables;
pub mod xml;

use crate::state::Point;
use eom_fmu::description::{DESCRIPTION_FILE, TAPE_FILE};
use eom_symbolic::equations::Equations;
use std::io::Write;
use std::path::{Path, PathBuf};
pub use variables::{Exported, exported};

/// The FMI version of an export.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Version {
    /// FMI 3.0.
    Fmi3,
    /// FMI 2.0.
    Fmi2,
}

impl Version {
    /// The folder of the Linux x86-64 binary under `binaries/`.
    pub fn platform(self) -> &'static str {
        match self {
            Version::Fmi3 => "x86_64-linux",
            Version::Fmi2 => "linux64",
        }
    }
}

/// File name of the generic evaluator library.
pub const LIBRARY: &str = "libeom_fmu.so";
/// Environment variable that names the library explicitly.
pub const LIBRARY_VAR: &str = "EOM_FMU_LIBRARY";

/// Finds the generic evaluator: `$EOM_FMU_LIBRARY`, else in the `deps/`
/// folder beside the `eom` executable (where cargo builds it with `eom`,
/// always in step with it), else beside the executable (an installation).
pub fn find_library() -> Result<PathBuf, String> {
    if let Some(p) = std::env::var_os(LIBRARY_VAR) {
        let p = PathBuf::from(p);
        return if p.is_file() { Ok(p) } else { Err(format!("{LIBRARY_VAR}={} is not a file", p.display())) };
    }
    let exe = std::env::current_exe().map_err(|e| format!("cannot locate the eom executable: {e}"))?;
    let dir = exe.parent().unwrap_or(Path::new("."));
    let candidates = [dir.join("deps").join(LIBRARY), dir.join(LIBRARY)];
    candidates.iter().find(|p| p.is_file()).cloned().ok_or_else(|| {
        format!(
            "the FMU binary {LIBRARY} is neither in the deps/ folder beside {} nor beside it; build it with `cargo build --release -p eom-fmu` and copy it there, or set {LIBRARY_VAR}",
            exe.display()
        )
    })
}

/// Writes the FMU of `eq` with start values from `point` to `out`
/// (through a temporary file renamed at the end: no half-written FMU).
pub fn write(
    eq: &Equations,
    point: &Point,
    version: Version,
    tolerance: f64,
    library: &Path,
    out: &Path,
) -> Result<Exported, String> {
    let ex = exported(eq, point, tolerance)?;
    let lib = std::fs::read(library).map_err(|e| format!("cannot read `{}`: {e}", library.display()))?;
    let xml = xml::model_description(&ex, version);
    let json = serde_json::to_string_pretty(&ex.desc).map_err(|e| e.to_string())?;
    let name = &ex.desc.model;
    let files: Vec<(String, &[u8])> = vec![
        ("modelDescription.xml".into(), xml.as_bytes()),
        (format!("resources/{TAPE_FILE}"), ex.tape_text.as_bytes()),
        (format!("resources/{DESCRIPTION_FILE}"), json.as_bytes()),
        (format!("binaries/{}/{name}.so", version.platform()), &lib),
    ];
    let tmp = out.with_file_name(format!(".{}.tmp", out.file_name().and_then(|s| s.to_str()).unwrap_or("fmu")));
    let result = (|| -> Result<(), String> {
        let file = std::fs::File::create(&tmp).map_err(|e| format!("cannot write `{}`: {e}", tmp.display()))?;
        let mut zip = zip::ZipWriter::new(file);
        let opts = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
        for (path, data) in files {
            zip.start_file(path.as_str(), opts).map_err(|e| e.to_string())?;
            zip.write_all(data).map_err(|e| e.to_string())?;
        }
        zip.finish().map_err(|e| e.to_string())?.sync_all().map_err(|e| e.to_string())?;
        std::fs::rename(&tmp, out).map_err(|e| format!("cannot write `{}`: {e}", out.display()))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map(|()| ex)
}
