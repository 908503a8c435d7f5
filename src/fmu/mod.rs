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
pub use eom_fmu::description::Integrator;
use eom_fmu::description::{DESCRIPTION_FILE, TAPE_FILE};
use eom_symbolic::mechanics::equations::Equations;
use std::io::Write;
use std::path::{Path, PathBuf};
pub use variables::{Exported, exported, model_identifier, name_clash};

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
    integrator: Integrator,
    library: &Path,
    out: &Path,
) -> Result<Exported, String> {
    let ex = exported(eq, point, tolerance, integrator)?;
    if let Some(clash) = name_clash(&ex) {
        return Err(clash);
    }
    write_exported(ex, version, library, out)
}

/// [`write`] of a model already [`exported`] (and its names checked,
/// [`name_clash`]).
pub fn write_exported(ex: Exported, version: Version, library: &Path, out: &Path) -> Result<Exported, String> {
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
    let _registered = eom_runtime::temporaries::Guard::new(&tmp);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interp::Interpreter;
    use crate::state::parse_state;
    use eom_fmu::instance::{Instance, Kind};
    use eom_fmu::model::FmuModel;
    use eom_symbolic::lower::tape::Tape;

    fn instance(model: &str, state: &str, kind: Kind) -> Instance {
        instance_with(model, state, kind, Integrator::Dopri5)
    }

    fn instance_with(model: &str, state: &str, kind: Kind, integrator: Integrator) -> Instance {
        let it = Interpreter::from_text(model).unwrap_or_else(|e| panic!("{e:?}"));
        let point = parse_state(&it.eq, state).unwrap_or_else(|e| panic!("{e}"));
        let ex = exported(&it.eq, &point, 1e-11, integrator).unwrap_or_else(|e| panic!("{e}"));
        let tape = Tape::from_text(&ex.tape_text, ex.desc.symbols).unwrap_or_else(|e| panic!("{e}"));
        Instance::with_model("test", kind, FmuModel::new(ex.desc, tape).unwrap_or_else(|e| panic!("{e}")))
    }

    fn vr(i: &Instance, name: &str) -> u32 {
        i.model.desc.variables.iter().find(|v| v.name == name).map(|v| v.vr).unwrap_or_else(|| panic!("no {name}"))
    }

    #[test]
    fn co_simulation_steps_follow_the_harmonic_oscillator() {
        // m x'' + k x = 0 from x0 = 0.1, v0 = 0: x = x0 cos(ωt), ω = √(k/m),
        // with either integrator
        for (integrator, eps) in [(Integrator::Dopri5, 1e-9), (Integrator::Implicit, 1e-8)] {
            let mut i = instance_with(
                "model Osc { parameters { m, k } coordinates { x } kinetic = 1/2*m*der(x)^2; potential = 1/2*k*x^2; }",
                r#"{ "parameters": {"m": 2.0, "k": 8.0}, "coordinates": {"x": 0.1}, "velocities": {"x": 0.0} }"#,
                Kind::CoSimulation,
                integrator,
            );
            i.setup("setup", None, 0.0).unwrap_or_else(|e| panic!("{e:?}"));
            i.enter_initialization("enter").unwrap_or_else(|e| panic!("{e:?}"));
            i.exit_initialization("exit").unwrap_or_else(|e| panic!("{e:?}"));
            for n in 0..150 {
                i.do_step("step", n as f64 * 0.01, 0.01).unwrap_or_else(|e| panic!("{e:?}"));
            }
            let mut out = [0.0; 3];
            i.get_real("get", &[vr(&i, "x"), vr(&i, "der(x)"), vr(&i, "kinetic_energy")], &mut out)
                .unwrap_or_else(|e| panic!("{e:?}"));
            let (w, t) = (2.0f64, 1.5);
            approx::assert_abs_diff_eq!(out[0], 0.1 * (w * t).cos(), epsilon = eps);
            approx::assert_abs_diff_eq!(out[1], -0.1 * w * (w * t).sin(), epsilon = eps);
            approx::assert_abs_diff_eq!(out[2], 0.5 * 2.0 * out[1] * out[1], epsilon = 1e-12);
        }
    }

    #[test]
    fn a_time_varying_mass_follows_its_rate_over_steps() {
        // d/dt(m x') = F with m = m0 + ṁ t: the momentum m x' = m0 v0 + F t,
        // so x'(t) = (m0 v0 + F t) / (m0 + ṁ t) (the FMU is given m and ṁ
        // once, at the start, and F as an input held)
        let mut i = instance(
            "model Drain { parameters { m(t) } inputs { F } coordinates { x } kinetic = 1/2*m*der(x)^2; forces { x: F } }",
            r#"{ "parameters": {"m": 100.0}, "parameter_rates": {"m": -20.0}, "inputs": {"F": 50.0},
                 "coordinates": {"x": 0.0}, "velocities": {"x": 3.0} }"#,
            Kind::CoSimulation,
        );
        i.setup("setup", None, 0.0).unwrap_or_else(|e| panic!("{e:?}"));
        i.enter_initialization("enter").unwrap_or_else(|e| panic!("{e:?}"));
        i.exit_initialization("exit").unwrap_or_else(|e| panic!("{e:?}"));
        for n in 0..4 {
            i.do_step("step", n as f64 * 0.5, 0.5).unwrap_or_else(|e| panic!("{e:?}"));
        }
        let mut out = [0.0; 3];
        i.get_real("get", &[vr(&i, "der(x)"), vr(&i, "m"), vr(&i, "der(m)")], &mut out)
            .unwrap_or_else(|e| panic!("{e:?}"));
        let t = 2.0;
        approx::assert_abs_diff_eq!(out[0], (100.0 * 3.0 + 50.0 * t) / (100.0 - 20.0 * t), epsilon = 1e-8);
        approx::assert_abs_diff_eq!(out[1], 100.0 - 20.0 * t, epsilon = 1e-12);
        approx::assert_abs_diff_eq!(out[2], -20.0, epsilon = 1e-12);
    }

    #[test]
    fn model_exchange_derivatives_are_the_equations() {
        // the oscillator's acceleration −k x / m at a state set by the importer
        let mut i = instance(
            "model Osc { parameters { m, k } coordinates { x } kinetic = 1/2*m*der(x)^2; potential = 1/2*k*x^2; }",
            r#"{ "parameters": {"m": 2.0, "k": 8.0}, "coordinates": {"x": 0.1}, "velocities": {"x": 0.0} }"#,
            Kind::ModelExchange,
        );
        assert!(i.set_states("set", &[0.3, -1.0]).is_err(), "states are set in continuous-time mode only");
        i.enter_initialization("enter").unwrap_or_else(|e| panic!("{e:?}"));
        i.exit_initialization("exit").unwrap_or_else(|e| panic!("{e:?}"));
        assert!(i.do_step("step", 0.0, 0.1).is_err(), "a Model Exchange instance does not step");
        i.enter_continuous("cont").unwrap_or_else(|e| panic!("{e:?}"));
        i.set_states("set", &[0.3, -1.0]).unwrap_or_else(|e| panic!("{e:?}"));
        let dx = i.derivatives("der").unwrap_or_else(|e| panic!("{e:?}"));
        assert_eq!(dx[0], -1.0);
        approx::assert_relative_eq!(dx[1], -8.0 * 0.3 / 2.0, max_relative = 1e-15);
        assert!(i.set_states("set", &[f64::NAN, 0.0]).is_err());
    }
}
