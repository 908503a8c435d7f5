//! The launcher model the flight drives: the contract it follows (the
//! names it declares, [`contract`]), its sizes and offsets ([`Shape`]) and
//! its equations ([`Equations`]), compiled by the macro ([`compiled`]: the
//! built-in model and the compiled layouts of `eom-launcher`) or derived
//! from a model file at run time ([`derived`]).

pub mod compiled;
pub mod contract;
pub mod derived;
pub mod equations;

pub use contract::{ContractError, MAX_BENDING, Shape};
pub use equations::{Equations, Terms, Values};

use eom_interpreter::engine::Engine;
use std::sync::{Arc, OnceLock};

/// A launcher model: a cheap handle (shared) to its equations.
#[derive(Clone)]
pub struct LauncherModel {
    equations: Arc<dyn Equations>,
    /// Where it came from: `built-in T × K × B`, `compiled T × K × B`, or
    /// the file it was read from.
    pub origin: String,
    /// The model file's text, for a model derived at run time.
    source: Option<Arc<str>>,
}

impl std::fmt::Debug for LauncherModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "LauncherModel({}, {}, {})", self.shape().name, self.shape().size_text(), self.origin)
    }
}

impl PartialEq for LauncherModel {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.equations, &other.equations)
    }
}

impl Default for LauncherModel {
    fn default() -> Self {
        LauncherModel::builtin()
    }
}

/// The compiled launcher models: the built-in `models/launcher.eom`
/// (`eom-launcher`) and the layouts compiled besides it
/// (`eom-launcher-layouts`), by `(T, K, B)`.
fn compiled_models() -> &'static [(usize, usize, usize, LauncherModel)] {
    static MODELS: OnceLock<Vec<(usize, usize, usize, LauncherModel)>> = OnceLock::new();
    MODELS.get_or_init(|| {
        let mut out = Vec::new();
        let mut add = |r: Result<Arc<dyn Equations>, ContractError>, origin: &str| match r {
            Ok(eq) => {
                let s = eq.shape();
                let (t, k, b) = (s.tanks, s.modes, s.bending);
                let origin = format!("{origin} {}", s.size_text());
                out.push((t, k, b, LauncherModel { equations: eq, origin, source: None }));
            }
            // the built-in model follows the contract (a test); a broken
            // edit of models/launcher.eom is reported where it is used
            Err(e) => eprintln!("{e}"),
        };
        macro_rules! register {
            ($m:ty, $origin:expr, $add:ident) => {
                $add(compiled::compiled!($m).map(|c| Arc::new(c) as Arc<dyn Equations>), $origin)
            };
        }
        register!(eom_launcher::Launcher, "built-in", add);
        eom_launcher_layouts::for_each_layout!(register!(add));
        out
    })
}

impl LauncherModel {
    /// The built-in launcher model (`models/launcher.eom`, compiled).
    /// Panics if the built-in model does not follow the contract (an edit
    /// of `models/launcher.eom` that breaks it; [`LauncherModel::try_builtin`]
    /// reports it).
    pub fn builtin() -> LauncherModel {
        Self::try_builtin().unwrap_or_else(|e| panic!("{e}"))
    }

    /// The built-in launcher model, or the contract's problems with it.
    pub fn try_builtin() -> Result<LauncherModel, ContractError> {
        match compiled_models().first() {
            Some((_, _, _, m)) => Ok(m.clone()),
            None => {
                let l = &crate::launcher::Launcher::LAYOUT;
                use eom_runtime::Model;
                Shape::new(crate::launcher::Launcher::NAME, l, crate::launcher::Launcher::NORM_GROUPS)
                    .map(|_| unreachable!("a built-in model that follows the contract is compiled"))
            }
        }
    }

    /// The compiled model of `T × K × B` tanks, slosh modes and bending
    /// modes, if one is compiled.
    pub fn compiled(tanks: usize, modes: usize, bending: usize) -> Option<LauncherModel> {
        compiled_models().iter().find(|(t, k, b, _)| (*t, *k, *b) == (tanks, modes, bending)).map(|m| m.3.clone())
    }

    /// The sizes of every compiled model, `(T, K, B)`.
    pub fn compiled_sizes() -> Vec<(usize, usize, usize)> {
        compiled_models().iter().map(|(t, k, b, _)| (*t, *k, *b)).collect()
    }

    /// A launcher model derived from the model file text `src` read from
    /// `origin` (a path, for messages), evaluated from its tape.
    pub fn derive(src: &str, origin: &str) -> Result<LauncherModel, String> {
        Self::derive_with(src, origin, Engine::Jit)
    }

    /// [`LauncherModel::derive`] with the tape evaluated by `engine`.
    pub fn derive_with(src: &str, origin: &str, engine: Engine) -> Result<LauncherModel, String> {
        let eq = eom_symbolic::mechanics::derive_text(src).map_err(|e| e.with_file(origin))?;
        Self::from_equations(eq, src, origin, engine)
    }

    /// [`LauncherModel::derive_with`] of the model file text `src`, already
    /// derived as `eq` (a caller that reports the derivation's errors with
    /// their places itself); `Err` for a problem with the launcher contract
    /// or the engine.
    pub fn from_equations(
        eq: eom_symbolic::mechanics::equations::Equations,
        src: &str,
        origin: &str,
        engine: Engine,
    ) -> Result<LauncherModel, String> {
        let d = derived::Derived::from_equations(eq, src, origin, engine)?;
        Ok(LauncherModel { equations: Arc::new(d), origin: origin.to_string(), source: Some(src.into()) })
    }

    /// [`LauncherModel::derive`] of the file at `path`.
    pub fn from_file(path: &std::path::Path) -> Result<LauncherModel, String> {
        let src = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        Self::derive(&src, &path.display().to_string())
    }

    /// The model file's text, for a model derived at run time (`None` for
    /// a compiled one).
    pub fn source(&self) -> Option<&str> {
        self.source.as_deref()
    }

    /// True for the built-in compiled model.
    pub fn is_builtin(&self) -> bool {
        compiled_models().first().is_some_and(|m| m.3 == *self)
    }

    /// Its sizes and offsets.
    pub fn shape(&self) -> &Shape {
        self.equations.shape()
    }

    /// Its equations.
    pub fn equations(&self) -> &dyn Equations {
        &*self.equations
    }
}
