//! The FMU's model: a derived model's tape and description, read from an
//! FMU's `resources/` (the tape checked as it is read, `Tape::from_text`),
//! evaluated by the runtime's tape evaluator ([`eom_runtime::TapeModel`]:
//! `M der(w) = f` solved by Cholesky, as in `eom simulate`, unit-norm
//! groups evaluated normalized), with the variables' value references and
//! start values. The tape is compiled to native code when the FMU is
//! instantiated (`eom-jit`), and the code freed with the instance; with the
//! environment variable `EOM_ENGINE=interpreter`, or on a machine without
//! the JIT, it is interpreted (the same results bit for bit).

use crate::description::{DESCRIPTION_FILE, Description, Role, TAPE_FILE};
use eom_runtime::{TapeLayout, TapeModel};
use eom_tape::Tape;
use std::collections::HashMap;
use std::path::Path;

/// The environment variable that chooses the engine: `interpreter`, or
/// anything else (or nothing) for the JIT.
pub const ENGINE_VARIABLE: &str = "EOM_ENGINE";

/// `tape` compiled by the JIT, unless [`ENGINE_VARIABLE`] asks for the
/// interpreter or the JIT cannot compile it here (then interpreted).
fn compiled(tape: TapeModel) -> TapeModel {
    if std::env::var(ENGINE_VARIABLE).is_ok_and(|v| v == "interpreter") {
        return tape;
    }
    tape.compiled_with(eom_jit::JitProgram::evaluator).0
}

/// A loaded model: the tape evaluator of its description's layout.
#[derive(Debug)]
pub struct FmuModel {
    /// Its description.
    pub desc: Description,
    /// Its tape with the layout of `desc`.
    pub tape: TapeModel,
    by_vr: HashMap<u32, usize>,
}

impl std::ops::Deref for FmuModel {
    type Target = TapeModel;
    /// The tape evaluator (sizes, state loading, evaluation).
    fn deref(&self) -> &TapeModel {
        &self.tape
    }
}

impl FmuModel {
    /// Reads `resources/` (the description and the tape).
    pub fn load(resources: &Path) -> Result<FmuModel, String> {
        let read = |name: &str| {
            std::fs::read_to_string(resources.join(name))
                .map_err(|e| format!("cannot read `{}`: {e}", resources.join(name).display()))
        };
        let desc = Description::parse(&read(DESCRIPTION_FILE)?)?;
        let tape = Tape::from_text(&read(TAPE_FILE)?, desc.symbols).map_err(|e| format!("{TAPE_FILE}: {e}"))?;
        FmuModel::new(desc, tape)
    }

    /// A model from its parts (checks that the description's layout fits
    /// the tape and that no value reference is used twice).
    pub fn new(desc: Description, tape: Tape) -> Result<FmuModel, String> {
        let mut by_vr = HashMap::new();
        for (i, v) in desc.variables.iter().enumerate() {
            if by_vr.insert(v.vr, i).is_some() {
                return Err(format!("{DESCRIPTION_FILE}: value reference {} is used twice", v.vr));
            }
        }
        let mut state_names = vec![String::new(); desc.states.len()];
        for v in &desc.variables {
            if let Role::State(i) = v.role
                && let Some(n) = state_names.get_mut(i)
            {
                n.clone_from(&v.name);
            }
        }
        let layout = TapeLayout {
            symbols: desc.symbols,
            time: desc.time,
            states: desc.states.clone(),
            nq: desc.nq,
            state_names,
            norm_groups: desc.norm_groups.clone(),
            taylor: desc.taylor.clone(),
        };
        let tape = TapeModel::new(layout, tape).map_err(|e| format!("{TAPE_FILE}: {e}"))?;
        Ok(FmuModel { desc, tape: compiled(tape), by_vr })
    }

    /// The variable of a value reference.
    pub fn variable(&self, vr: u32) -> Option<usize> {
        self.by_vr.get(&vr).copied()
    }

    /// The start vector of symbols: every parameter and input at its start.
    pub fn start_symbols(&self) -> Vec<f64> {
        let mut s = vec![0.0; self.desc.symbols];
        for v in &self.desc.variables {
            if let (Role::Parameter(y) | Role::Input(y), Some(x)) = (v.role, v.start) {
                s[y as usize] = x;
            }
        }
        s
    }

    /// The start state.
    pub fn start_state(&self) -> Vec<f64> {
        let mut x = vec![0.0; self.desc.nx()];
        for v in &self.desc.variables {
            if let (Role::State(i), Some(s)) = (v.role, v.start) {
                x[i] = s;
            }
        }
        x
    }
}
