//! The generic evaluator: a derived model's tape and description, read from
//! an FMU's `resources/`, evaluated at a symbol vector.
//!
//! `M(q, p, t) der(w) = f(q, w, p, u, t)` and `der(q) = B(q) w` come out of
//! one tape evaluation ([`eom_symbolic::equations::split_outputs`]); the
//! accelerations are the Cholesky solve of `M`, as in `eom simulate`.
//! States in a unit-norm group (quaternions) are evaluated normalized,
//! so a drift of the importer's integrator never reaches the equations.

use crate::description::{DESCRIPTION_FILE, Description, TAPE_FILE};
use eom_runtime::{EvalError, System, kinematic_check, normalize_groups, solve_spd};
use eom_symbolic::equations::{Values, split_outputs};
use eom_symbolic::tape::{Program, Tape};
use nalgebra::{DMatrix, DVector};
use std::cell::RefCell;
use std::collections::HashMap;
use std::path::Path;

/// A loaded model.
#[derive(Debug)]
pub struct TapeModel {
    /// Its description.
    pub desc: Description,
    /// Its tape, laid out for evaluation.
    program: Program,
    by_vr: HashMap<u32, usize>,
    work: RefCell<Vec<f64>>,
}

impl TapeModel {
    /// Reads `resources/` (the description and the tape).
    pub fn load(resources: &Path) -> Result<TapeModel, String> {
        let read = |name: &str| {
            std::fs::read_to_string(resources.join(name))
                .map_err(|e| format!("cannot read `{}`: {e}", resources.join(name).display()))
        };
        let desc = Description::parse(&read(DESCRIPTION_FILE)?)?;
        let tape = Tape::from_text(&read(TAPE_FILE)?, desc.symbols).map_err(|e| format!("{TAPE_FILE}: {e}"))?;
        TapeModel::new(desc, tape)
    }

    /// A model from its parts (checks that the tape has the outputs the
    /// description's sizes ask for).
    pub fn new(desc: Description, tape: Tape) -> Result<TapeModel, String> {
        let (nq, nv) = (desc.nq, desc.nx() - desc.nq);
        if tape.outputs.len() < nv * nv + nv + nq + 3 {
            return Err(format!("{TAPE_FILE}: {} outputs, fewer than a model of this size has", tape.outputs.len()));
        }
        let mut by_vr = HashMap::new();
        for (i, v) in desc.variables.iter().enumerate() {
            if by_vr.insert(v.vr, i).is_some() {
                return Err(format!("{DESCRIPTION_FILE}: value reference {} is used twice", v.vr));
            }
        }
        Ok(TapeModel { desc, program: tape.program(), by_vr, work: RefCell::new(Vec::new()) })
    }

    /// Number of coordinates.
    pub fn nq(&self) -> usize {
        self.desc.nq
    }

    /// Number of velocities.
    pub fn nv(&self) -> usize {
        self.desc.nx() - self.desc.nq
    }

    /// The variable of a value reference.
    pub fn variable(&self, vr: u32) -> Option<usize> {
        self.by_vr.get(&vr).copied()
    }

    /// The start vector of symbols: every parameter and input at its start.
    pub fn start_symbols(&self) -> Vec<f64> {
        let mut s = vec![0.0; self.desc.symbols];
        for v in &self.desc.variables {
            if let (crate::description::Role::Parameter(y) | crate::description::Role::Input(y), Some(x)) =
                (v.role, v.start)
            {
                s[y as usize] = x;
            }
        }
        s
    }

    /// The start state.
    pub fn start_state(&self) -> Vec<f64> {
        let mut x = vec![0.0; self.desc.nx()];
        for v in &self.desc.variables {
            if let (crate::description::Role::State(i), Some(s)) = (v.role, v.start) {
                x[i] = s;
            }
        }
        x
    }

    /// Writes time and state (unit-norm groups normalized) into `syms`.
    pub fn load_state(&self, syms: &mut [f64], t: f64, x: &[f64]) {
        let mut xn = x.to_vec();
        let groups: Vec<&[usize]> = self.desc.norm_groups.iter().map(Vec::as_slice).collect();
        normalize_groups(&mut xn, &groups);
        syms[self.desc.time as usize] = t;
        for (k, &s) in self.desc.states.iter().enumerate() {
            syms[s as usize] = xn[k];
        }
    }

    /// Moves the time-varying parameters of `syms` (values and rates) `dt`
    /// seconds along the Taylor polynomial of their current values and
    /// rates.
    pub fn advance(&self, syms: &mut [f64], dt: f64) {
        for g in 0..self.desc.taylor.len() {
            self.advance_group(syms, g, dt);
        }
    }

    /// [`TapeModel::advance`] for time-varying parameter `g` alone.
    pub fn advance_group(&self, syms: &mut [f64], g: usize, dt: f64) {
        if dt == 0.0 {
            return;
        }
        let group = &self.desc.taylor[g];
        let c: Vec<f64> = group.iter().map(|&y| syms[y as usize]).collect();
        let mut out = vec![0.0; c.len()];
        eom_runtime::taylor(&c, dt, &mut out);
        for (&y, v) in group.iter().zip(&out) {
            syms[y as usize] = *v;
        }
    }

    /// The time-varying parameter whose value or rate symbol `s` is.
    pub fn group_of(&self, s: u32) -> Option<usize> {
        self.desc.taylor.iter().position(|g| g.contains(&s))
    }

    /// Evaluates the tape at `syms` and hands the split values to `f`.
    pub fn with_values<R>(&self, syms: &[f64], f: impl FnOnce(Values<'_>) -> R) -> R {
        let out = self.program.eval(syms, &mut self.work.borrow_mut());
        f(split_outputs(&out, self.nq(), self.nv()))
    }

    /// `der(x)` at `syms` (time and state already loaded): the rates, then
    /// the accelerations of `M der(w) = f`. Fails on a kinematic
    /// singularity (gimbal lock), a mass matrix that is not positive
    /// definite, or a non-finite result.
    pub fn derivatives(&self, syms: &[f64], dx: &mut [f64]) -> Result<(), EvalError> {
        self.evaluate(syms, dx).map(|_| ())
    }

    /// [`TapeModel::derivatives`], and from the same evaluation the kinetic
    /// and potential energy, the dissipation function and the singularity
    /// measure, in that order.
    pub fn evaluate(&self, syms: &[f64], dx: &mut [f64]) -> Result<[f64; 4], EvalError> {
        let (nq, nv) = (self.nq(), self.nv());
        self.with_values(syms, |v| {
            kinematic_check(v.margin)?;
            let a = solve_spd(DMatrix::from_row_slice(nv, nv, v.mass), &DVector::from_column_slice(v.forces))?;
            dx[..nq].copy_from_slice(v.rates);
            dx[nq..].copy_from_slice(a.as_slice());
            if let Some(i) = dx.iter().position(|d| !d.is_finite()) {
                return Err(EvalError::NonFinite { what: format!("der(x)[{i}]") });
            }
            Ok([v.kinetic, v.potential, v.dissipation, v.margin])
        })
    }
}

/// The model over one co-simulation step, as a [`System`]: inputs held at
/// their values at the step's start `t0`, time-varying parameters along the
/// Taylor polynomial of their value and rates at `t0`.
pub struct Held<'a> {
    /// The model.
    pub model: &'a TapeModel,
    /// Symbol values (parameters, inputs, the time-varying parameters and
    /// rates at `t0`).
    pub base: Vec<f64>,
    /// Start of the step, s.
    pub t0: f64,
    syms: RefCell<Vec<f64>>,
}

impl<'a> Held<'a> {
    /// The step from `t0` with symbol values `base`.
    pub fn new(model: &'a TapeModel, base: Vec<f64>, t0: f64) -> Held<'a> {
        Held { model, syms: RefCell::new(base.clone()), base, t0 }
    }

    /// The symbol values at `(t, x)`.
    fn load(&self, t: f64, x: &[f64]) -> std::cell::RefMut<'_, Vec<f64>> {
        let mut s = self.syms.borrow_mut();
        s.copy_from_slice(&self.base);
        self.model.advance(&mut s, t - self.t0);
        self.model.load_state(&mut s, t, x);
        s
    }
}

impl System for Held<'_> {
    fn nq(&self) -> usize {
        self.model.nq()
    }
    fn nv(&self) -> usize {
        self.model.nv()
    }
    fn state_names(&self) -> Vec<String> {
        let m = &self.model.desc;
        let mut names = vec![String::new(); m.nx()];
        for v in &m.variables {
            if let crate::description::Role::State(i) = v.role {
                names[i] = v.name.clone();
            }
        }
        names
    }
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), EvalError> {
        let s = self.load(t, x);
        self.model.derivatives(&s, dx)
    }
    fn energy(&self, t: f64, x: &[f64]) -> Result<eom_runtime::Energy, EvalError> {
        let s = self.load(t, x);
        Ok(self.model.with_values(&s, |v| eom_runtime::Energy {
            kinetic: v.kinetic,
            potential: v.potential,
            dissipation: v.dissipation,
        }))
    }
    fn margin(&self, t: f64, x: &[f64]) -> Result<f64, EvalError> {
        let s = self.load(t, x);
        Ok(self.model.with_values(&s, |v| v.margin))
    }
    fn project(&self, x: &mut [f64]) -> bool {
        let groups: Vec<&[usize]> = self.model.desc.norm_groups.iter().map(Vec::as_slice).collect();
        normalize_groups(x, &groups)
    }
}
