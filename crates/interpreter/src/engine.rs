//! Which engine evaluates a tape: the JIT (`eom-jit`, the default) or the
//! interpreter (the runtime's [`eom_runtime::TapeModel`] program), both
//! giving the same results bit for bit.

use eom_jit::{JitError, JitProgram};
use eom_runtime::TapeModel;

/// The engine that evaluates a model's tape.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Engine {
    /// Native code compiled from the tape when the model is loaded
    /// (Cranelift); the interpreter where this machine has no JIT.
    #[default]
    Jit,
    /// The tape's program, interpreted.
    Interpreter,
}

impl std::str::FromStr for Engine {
    type Err = String;
    fn from_str(s: &str) -> Result<Engine, String> {
        match s {
            "jit" => Ok(Engine::Jit),
            "interpreter" => Ok(Engine::Interpreter),
            _ => Err(format!("unknown engine `{s}`: expected `jit` or `interpreter`")),
        }
    }
}

impl std::fmt::Display for Engine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Engine::Jit => "jit",
            Engine::Interpreter => "interpreter",
        })
    }
}

/// `model` evaluated by `engine`: with [`Engine::Jit`] its program compiled
/// (on a machine without a Cranelift back end, or for a program past the
/// JIT's size limit, the interpreter stays). Where the JIT fails (a defect:
/// Cranelift refused the code it was given) the interpreter stays too, and
/// the error is returned beside it.
pub fn with_engine(model: TapeModel, engine: Engine) -> (TapeModel, Option<String>) {
    if engine == Engine::Interpreter {
        return (model, None);
    }
    match model.compiled_with(JitProgram::evaluator) {
        (m, None | Some(JitError::Unsupported(_) | JitError::TooLarge(_))) => (m, None),
        (m, Some(e)) => (m, Some(e.to_string())),
    }
}
