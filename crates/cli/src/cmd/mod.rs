//! The `eom` subcommands, one module each, and what they share: the
//! failure type with its exit status, and reading model and state files.

pub mod derive;
pub mod disperse;
pub mod eval;
pub mod fly;
pub mod fmu;
pub mod simulate;
pub mod stability;
pub mod state;
pub mod tank;

use eom::engine::Engine;
use eom::interp::Interpreter;
use std::path::{Path, PathBuf};

/// A failure and its exit status: 2 for bad input, 1 for a numerical failure.
pub struct Fail(pub u8, pub String);

/// Writes to stdout, ignoring a closed stdout (output piped into a pager
/// or `head` that quit early is not an error of the command).
pub fn emit(text: impl std::fmt::Display) {
    use std::io::Write;
    let _ = write!(std::io::stdout(), "{text}");
}

/// Reads and derives a model file (exit 2 naming `file:line:column`),
/// its tape evaluated by the JIT.
pub fn load(model: &Path) -> Result<Interpreter, Fail> {
    load_with(model, Engine::Jit).map(|(it, _)| it)
}

/// [`load`] with the tape evaluated by `engine`; also the time the engine
/// took to prepare the tape (the JIT's compilation), ms. A JIT that fails
/// (a defect) is reported on stderr and the interpreter evaluates.
pub fn load_with(model: &Path, engine: Engine) -> Result<(Interpreter, f64), Fail> {
    let (it, _) = Interpreter::with_engine(derive(model)?, Engine::Interpreter);
    let start = std::time::Instant::now();
    let (it, error) = it.into_engine(engine);
    if let Some(e) = error {
        eprintln!("warning: {e}; the interpreter evaluates the model");
    }
    Ok((it, start.elapsed().as_secs_f64() * 1e3))
}

/// Reads and derives a model file, without laying out its tape for an
/// engine (for what needs the equations' names alone); exit 2 naming
/// `file:line:column`.
pub fn derive(model: &Path) -> Result<eom::symbolic::mechanics::equations::Equations, Fail> {
    let src = std::fs::read_to_string(model)
        .map_err(|e| Fail(2, format!("cannot read model file `{}`: {e}", model.display())))?;
    eom::symbolic::mechanics::derive_text(&src).map_err(|e| Fail(2, e.with_file(&model.display().to_string())))
}

/// `--engine` of the commands that evaluate a model file's tape.
#[derive(clap::Args, Clone, Copy, Debug, Default)]
pub struct EngineArg {
    /// What evaluates the tape: `jit` (native code compiled when the model
    /// is loaded) or `interpreter`; both give the same results bit for bit
    #[arg(long, value_name = "ENGINE", default_value = "jit")]
    pub engine: Engine,
}

/// Refuses an `--out` that exists and is not a regular file (a device, a
/// FIFO, a directory): exit 2.
pub fn regular_out(path: &Path) -> Result<(), Fail> {
    match std::fs::metadata(path) {
        Ok(meta) if !meta.is_file() => {
            Err(Fail(2, format!("--out `{}` exists and is not a regular file", path.display())))
        }
        _ => Ok(()),
    }
}

/// Reads a text file (exit 2 naming it).
pub fn read(path: &Path) -> Result<String, Fail> {
    std::fs::read_to_string(path).map_err(|e| Fail(2, format!("cannot read `{}`: {e}", path.display())))
}

/// `--model FILE.eom` of the commands that fly (`fly`, `stability`,
/// `disperse`, `state`).
#[derive(clap::Args, Clone, Debug, Default)]
pub struct ModelArg {
    /// Launcher model file to fly, derived when the command starts and
    /// evaluated from its tape, without a rebuild (default: the compiled
    /// model whose sizes the scenario's fit)
    #[arg(long, value_name = "FILE.eom")]
    pub model: Option<PathBuf>,
    /// What evaluates a `--model` file's tape: `jit` (native code
    /// compiled when the model is loaded) or `interpreter`; both give the
    /// same results bit for bit
    #[arg(long, value_name = "ENGINE", default_value = "jit", requires = "model")]
    pub engine: Engine,
}

impl ModelArg {
    /// The launcher model of `--model`, derived and checked against the
    /// launcher contract (exit 2 naming the file's line and column, or
    /// every missing or misshapen name); `None` without the flag.
    pub fn load(&self) -> Result<Option<eom::flight::model::LauncherModel>, Fail> {
        let Some(path) = &self.model else { return Ok(None) };
        let src = read(path)?;
        let name = path.display().to_string();
        eom::flight::model::LauncherModel::derive_with(&src, &name, self.engine).map(Some).map_err(|e| Fail(2, e))
    }
}

/// Reads and checks a scenario file, or the built-in paper scenario, with
/// its `[dispersions]` table if it has one (exit 2 naming every bad key),
/// to be flown with the launcher model of `model`.
pub fn scenario(path: Option<&Path>, model: &ModelArg) -> Result<eom::flight::scenario::Scenario, Fail> {
    let text = match path {
        Some(p) => read(p)?,
        None => eom::flight::PAPER_SCENARIO.to_string(),
    };
    let launcher = model.load()?;
    let name = path.map(|p| p.display().to_string()).unwrap_or_else(|| "paper-launcher.toml (built in)".into());
    eom::studies::dispersion::spec::read_scenario(&text, launcher.as_ref()).map(|(sc, _)| sc).map_err(|errs| {
        Fail(
            2,
            format!("{name}: bad scenario:\n{}", errs.iter().map(|e| format!("  {e}")).collect::<Vec<_>>().join("\n")),
        )
    })
}
