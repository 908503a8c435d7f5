//! A derived model evaluated from its tape, without compiled code: the one
//! evaluator behind `eom eval` and `eom simulate` (the interpreter), the
//! binary inside every FMU, and every other path that runs a model the
//! macro did not compile.
//!
//! One tape evaluation gives `M(q, p, t)`, `f(q, w, p, u, t)`,
//! `der(q) = B(q) w`, the energies and the kinematic singularity measure
//! ([`eom_tape::layout`]); the accelerations are the Cholesky solve of
//! `M der(w) = f` over the mass matrix's structural non-zeros, itself a
//! program ([`crate::Elimination::tape`]) evaluated by the same engine. The tape reads a vector of symbol values: time, the
//! state `x = (q, w)`, parameters, their rates and inputs, at the slots the
//! [`TapeLayout`] names. States in a unit-norm group (quaternions) are
//! evaluated normalized, as compiled models evaluate them, so that drift of
//! an integrator's state never reaches the equations.

use crate::model::{Energy, groups_drifted, kinematic_check, normalize_groups, taylor};
use crate::{Elimination, EvalError, System};
use eom_tape::layout::{Values, fixed_outputs, split_outputs};
use eom_tape::{Evaluate, Op, Program, Tape};
use std::cell::RefCell;

/// Where a tape reads time and state, and how its parameters move.
#[derive(Clone, Debug, PartialEq)]
pub struct TapeLayout {
    /// Length of the symbol vector the tape reads.
    pub symbols: usize,
    /// Slot of time, s.
    pub time: u32,
    /// Slots of the state `x = (q, w)`: coordinates, then velocities.
    pub states: Vec<u32>,
    /// Number of coordinates `q` (the first entries of `states`).
    pub nq: usize,
    /// Names of the state components, in the order of `states`.
    pub state_names: Vec<String>,
    /// Unit-norm groups: indices into the state (unit quaternions).
    pub norm_groups: Vec<Vec<usize>>,
    /// Time-varying parameters: each one's slots, the value then its rates.
    /// Each follows the Taylor polynomial of its value and rates at a
    /// given time ([`TapeModel::advance`]).
    pub taylor: Vec<Vec<u32>>,
}

impl TapeLayout {
    /// Number of velocities `w`.
    pub fn nv(&self) -> usize {
        self.states.len() - self.nq
    }

    /// Checks that every slot lies inside the symbol vector, the groups
    /// inside the state, and the names match the state.
    pub fn check(&self) -> Result<(), String> {
        let n = self.symbols;
        let bad = |what: &str, s: u32| format!("{what} slot {s} is outside the {n} symbols");
        if self.time as usize >= n {
            return Err(bad("the time's", self.time));
        }
        if self.nq > self.states.len() {
            return Err(format!("{} coordinates in a state of {}", self.nq, self.states.len()));
        }
        if let Some(&s) = self.states.iter().find(|&&s| s as usize >= n) {
            return Err(bad("a state's", s));
        }
        if let Some(&s) = self.taylor.iter().flatten().find(|&&s| s as usize >= n) {
            return Err(bad("a time-varying parameter's", s));
        }
        if let Some(&i) = self.norm_groups.iter().flatten().find(|&&i| i >= self.states.len()) {
            return Err(format!("a unit-norm group's index {i} is outside the state of {}", self.states.len()));
        }
        if self.state_names.len() != self.states.len() {
            return Err(format!("{} state names for {} states", self.state_names.len(), self.states.len()));
        }
        Ok(())
    }

    fn groups(&self) -> Vec<&[usize]> {
        self.norm_groups.iter().map(Vec::as_slice).collect()
    }
}

/// A model's tape laid out for evaluation, with its [`TapeLayout`]: by
/// the interpreter ([`Program`]), or by another [`Evaluate`] of the same
/// program (the JIT, `eom-jit`) set with [`TapeModel::with_evaluator`].
#[derive(Debug)]
pub struct TapeModel {
    /// Where the tape reads time and state.
    pub layout: TapeLayout,
    program: Program,
    compiled: Option<Box<dyn Evaluate>>,
    /// The Cholesky factorization of the mass matrix over its structural
    /// non-zeros (the entries the tape does not write as the constant 0,
    /// in a minimum-degree order): its plan, and its solve as a program
    /// ([`Elimination::tape`]), evaluated by the same engine as the
    /// equations.
    elimination: Elimination,
    solve: Program,
    compiled_solve: Option<Box<dyn Evaluate>>,
}

thread_local! {
    /// The evaluators' scratch slots, one vector a thread (taken for the
    /// evaluation and put back, so that nested evaluations each get one).
    static WORK: std::cell::Cell<Vec<f64>> = const { std::cell::Cell::new(Vec::new()) };
}

impl TapeModel {
    /// A model from its tape and layout: checks the layout
    /// ([`TapeLayout::check`]) and that the tape writes the outputs its
    /// sizes ask for. (A tape read from text has its symbol indices checked
    /// by [`Tape::from_text`] against the layout's `symbols`.)
    pub fn new(layout: TapeLayout, tape: Tape) -> Result<TapeModel, String> {
        layout.check()?;
        let need = fixed_outputs(layout.nq, layout.nv());
        if tape.outputs.len() < need {
            return Err(format!(
                "{} outputs, fewer than the {need} of a model of {} coordinates and {} velocities",
                tape.outputs.len(),
                layout.nq,
                layout.nv()
            ));
        }
        let nv = layout.nv();
        let zero = |slot: usize| matches!(tape.ops.get(slot), Some(Op::Const(c)) if *c == 0.0);
        let pattern: Vec<(usize, usize)> =
            (0..nv * nv).filter(|&k| !zero(tape.outputs[k])).map(|k| (k / nv, k % nv)).collect();
        let elimination = Elimination::new(nv, &pattern);
        let solve = elimination.tape().program();
        Ok(TapeModel { layout, program: tape.program(), compiled: None, elimination, solve, compiled_solve: None })
    }

    /// The program the interpreter evaluates (what another engine
    /// compiles).
    pub fn program(&self) -> &Program {
        &self.program
    }

    /// The solve of `M der(w) = f` as a program (what another engine
    /// compiles beside [`TapeModel::program`]).
    pub fn solve_program(&self) -> &Program {
        &self.solve
    }

    /// The model evaluated by another engine: `compile` turns the
    /// equations' program and the solve's into evaluators of the same
    /// outputs (the JIT). If it fails, the model is returned unchanged
    /// (interpreted) with the error beside it.
    pub fn compiled_with<E>(
        mut self,
        compile: impl Fn(&Program) -> Result<Box<dyn Evaluate>, E>,
    ) -> (TapeModel, Option<E>) {
        let both = compile(&self.program).and_then(|m| compile(&self.solve).map(|s| (m, s)));
        match both {
            Ok((m, s)) => {
                assert!(
                    m.outputs() == self.program.output_slots().len() && s.outputs() == self.solve.output_slots().len(),
                    "an engine's evaluator writes the outputs of the program it compiled"
                );
                self.compiled = Some(m);
                self.compiled_solve = Some(s);
                (self, None)
            }
            Err(e) => (self, Some(e)),
        }
    }

    /// The engine that evaluates the tape: `"interpreter"` or `"jit"`.
    pub fn engine(&self) -> &'static str {
        self.evaluator().engine()
    }

    fn evaluator(&self) -> &dyn Evaluate {
        self.compiled.as_deref().unwrap_or(&self.program)
    }

    fn solver(&self) -> &dyn Evaluate {
        self.compiled_solve.as_deref().unwrap_or(&self.solve)
    }

    /// Number of coordinates.
    pub fn nq(&self) -> usize {
        self.layout.nq
    }

    /// Number of velocities.
    pub fn nv(&self) -> usize {
        self.layout.nv()
    }

    /// Writes time and state (unit-norm groups normalized) into `syms`.
    pub fn load_state(&self, syms: &mut [f64], t: f64, x: &[f64]) {
        let mut xn = x.to_vec();
        normalize_groups(&mut xn, &self.layout.groups());
        syms[self.layout.time as usize] = t;
        for (k, &s) in self.layout.states.iter().enumerate() {
            syms[s as usize] = xn[k];
        }
    }

    /// Moves the time-varying parameters of `syms` (values and rates) `dt`
    /// seconds along the Taylor polynomial of their current values and
    /// rates.
    pub fn advance(&self, syms: &mut [f64], dt: f64) {
        for g in 0..self.layout.taylor.len() {
            self.advance_group(syms, g, dt);
        }
    }

    /// [`TapeModel::advance`] for time-varying parameter `g` alone.
    pub fn advance_group(&self, syms: &mut [f64], g: usize, dt: f64) {
        if dt == 0.0 {
            return;
        }
        let group = &self.layout.taylor[g];
        let c: Vec<f64> = group.iter().map(|&y| syms[y as usize]).collect();
        let mut out = vec![0.0; c.len()];
        taylor(&c, dt, &mut out);
        for (&y, v) in group.iter().zip(&out) {
            syms[y as usize] = *v;
        }
    }

    /// The time-varying parameter whose value or rate slot `s` is.
    pub fn group_of(&self, s: u32) -> Option<usize> {
        self.layout.taylor.iter().position(|g| g.contains(&s))
    }

    /// Evaluates the tape at `syms` and hands the split values to `f`.
    pub fn with_values<R>(&self, syms: &[f64], f: impl FnOnce(Values<'_>) -> R) -> R {
        // scratch of the thread's (not one kept in the model, which would
        // make it unusable from several threads at once)
        let e = self.evaluator();
        let mut out = vec![0.0; e.outputs()];
        let mut work = WORK.with(std::cell::Cell::take);
        e.eval_into(syms, &mut work, &mut out);
        WORK.with(|w| w.set(work));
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
        self.evaluate_locked(syms, &[], dx)
    }

    /// [`TapeModel::evaluate`] with the velocities in `locked` held at zero
    /// acceleration ([`crate::lock`]: the others solve `M_ff a_f = f_f`).
    pub fn evaluate_locked(&self, syms: &[f64], locked: &[bool], dx: &mut [f64]) -> Result<[f64; 4], EvalError> {
        let (nq, nv) = (self.nq(), self.nv());
        self.with_values(syms, |v| {
            kinematic_check(v.margin)?;
            // the solve's symbols: M (row-major) then f, the locked
            // velocities' rows and columns made the identity's
            let mut mf = Vec::with_capacity(nv * nv + nv);
            mf.extend_from_slice(v.mass);
            mf.extend_from_slice(v.forces);
            let (m, f) = mf.split_at_mut(nv * nv);
            crate::lock(m, f, locked);
            if f.iter().any(|x| !x.is_finite()) {
                return Err(EvalError::NonFinite { what: "force vector".into() });
            }
            if m.iter().any(|x| !x.is_finite()) {
                return Err(EvalError::NonFinite { what: "mass matrix".into() });
            }
            let mut out = vec![0.0; 2 * nv];
            let mut work = WORK.with(std::cell::Cell::take);
            self.solver().eval_into(&mf, &mut work, &mut out);
            WORK.with(|w| w.set(work));
            self.elimination.check_pivots(&mf[..nv * nv], &out[nv..])?;
            dx[..nq].copy_from_slice(v.rates);
            dx[nq..].copy_from_slice(&out[..nv]);
            if let Some(i) = dx.iter().position(|d| !d.is_finite()) {
                return Err(EvalError::NonFinite { what: format!("der(x)[{i}]") });
            }
            Ok([v.kinetic, v.potential, v.dissipation, v.margin])
        })
    }
}

/// A [`TapeModel`] over a span of time, as a first-order [`System`]: the
/// symbol values of `base` (parameters and inputs) held, the time-varying
/// parameters along the Taylor polynomial of their value and rates at
/// `t0`. Unit-norm groups are projected back once they drift past
/// [`crate::DRIFT`], as for compiled models.
pub struct TapeSystem<'a> {
    /// The model.
    pub model: &'a TapeModel,
    /// Symbol values at `t0` (parameters, inputs, the time-varying
    /// parameters and their rates).
    pub base: Vec<f64>,
    /// Start of the span, s.
    pub t0: f64,
    syms: RefCell<Vec<f64>>,
}

impl<'a> TapeSystem<'a> {
    /// The span from `t0` with symbol values `base` (of the layout's length).
    pub fn new(model: &'a TapeModel, base: Vec<f64>, t0: f64) -> TapeSystem<'a> {
        TapeSystem { model, syms: RefCell::new(base.clone()), base, t0 }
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

impl System for TapeSystem<'_> {
    fn nq(&self) -> usize {
        self.model.nq()
    }
    fn nv(&self) -> usize {
        self.model.nv()
    }
    fn state_names(&self) -> Vec<String> {
        self.model.layout.state_names.clone()
    }
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), EvalError> {
        let s = self.load(t, x);
        self.model.derivatives(&s, dx)
    }
    fn energy(&self, t: f64, x: &[f64]) -> Result<Energy, EvalError> {
        let s = self.load(t, x);
        Ok(self.model.with_values(&s, |v| Energy {
            kinetic: v.kinetic,
            potential: v.potential,
            dissipation: v.dissipation,
        }))
    }
    fn margin(&self, t: f64, x: &[f64]) -> Result<f64, EvalError> {
        let s = self.load(t, x);
        Ok(self.model.with_values(&s, |v| v.margin))
    }
    /// Past [`crate::DRIFT`] only, as for compiled models.
    fn project(&self, x: &mut [f64]) -> bool {
        let groups = self.model.layout.groups();
        groups_drifted(x, &groups) && normalize_groups(x, &groups)
    }
    fn output_state(&self, x: &mut [f64]) {
        normalize_groups(x, &self.model.layout.groups());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::{Method, Options, integrate};
    use eom_tape::{Num, Op, SymId};

    /// A mass on a spring, written as a tape by hand: `M = [m]`, `f = −k x`,
    /// `der(x) = v`, `T = m v²/2`, `U = k x²/2`, `D = 0`, no singularity
    /// measure. Symbols: 0 t, 1 x, 2 v, 3 m, 4 k.
    fn spring() -> TapeModel {
        let two = Num::int(2);
        let tape = Tape {
            ops: vec![
                Op::Sym(SymId(3)),                                       // 0: m
                Op::Sym(SymId(4)),                                       // 1: k
                Op::Sym(SymId(1)),                                       // 2: x
                Op::Sym(SymId(2)),                                       // 3: v
                Op::Mul(-1.0, vec![(1, Num::int(1)), (2, Num::int(1))]), // 4: −k x
                Op::Mul(0.5, vec![(0, Num::int(1)), (3, two)]),          // 5: m v²/2
                Op::Mul(0.5, vec![(1, Num::int(1)), (2, two)]),          // 6: k x²/2
                Op::Const(0.0),                                          // 7: D
            ],
            outputs: vec![0, 4, 3, 5, 6, 7],
        };
        let layout = TapeLayout {
            symbols: 5,
            time: 0,
            states: vec![1, 2],
            nq: 1,
            state_names: vec!["x".into(), "v".into()],
            norm_groups: vec![],
            taylor: vec![],
        };
        TapeModel::new(layout, tape).unwrap_or_else(|e| panic!("{e}"))
    }

    /// One evaluation: `der(v) = −k x / m` and the energies, by hand.
    #[test]
    fn a_spring_evaluates_as_written() {
        let model = spring();
        let mut syms = vec![0.0, 0.0, 0.0, 2.0, 8.0];
        model.load_state(&mut syms, 0.5, &[0.25, -3.0]);
        let mut dx = [0.0; 2];
        let [t, u, d, margin] = model.evaluate(&syms, &mut dx).unwrap_or_else(|e| panic!("{e}"));
        // der(v) = −k x / m = −1 through the Cholesky solve of [m]: √m
        // rounds, so a few ulps
        assert_eq!(dx[0], -3.0);
        assert!((dx[1] + 8.0 * 0.25 / 2.0).abs() < 4.0 * f64::EPSILON, "{dx:?}");
        assert_eq!([t, u, d], [0.5 * 2.0 * 9.0, 0.5 * 8.0 * 0.0625, 0.0]);
        assert_eq!(margin, f64::INFINITY);
    }

    /// Integrated over a period `2π √(m/k)` the spring returns to its start
    /// (the closed form `x = x₀ cos ωt`), and its energy is conserved.
    #[test]
    fn a_spring_integrates_over_a_period() {
        let model = spring();
        let sys = TapeSystem::new(&model, vec![0.0, 0.0, 0.0, 2.0, 8.0], 0.0);
        let period = 2.0 * std::f64::consts::PI * (2.0f64 / 8.0).sqrt();
        let opts = Options { method: Method::dopri5(1e-11), output_step: None, ..Options::default() };
        let mut last = vec![0.0; 2];
        integrate(&sys, 0.0, &[0.1, 0.0], period, &opts, &mut |_, x| {
            last.copy_from_slice(x);
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{e}"));
        assert!((last[0] - 0.1).abs() < 1e-9 && last[1].abs() < 1e-8, "{last:?}");
        let e = sys.energy(period, &last).unwrap_or_else(|e| panic!("{e}"));
        assert!((e.kinetic + e.potential - 0.5 * 8.0 * 0.01).abs() < 1e-10, "{e:?}");
    }

    /// A layout whose slots leave the symbol vector, or a tape with too few
    /// outputs, is refused with what is wrong.
    #[test]
    fn bad_layouts_are_refused() {
        let tape = || Tape { ops: vec![Op::Const(1.0)], outputs: vec![0; 6] };
        let layout = TapeLayout {
            symbols: 5,
            time: 0,
            states: vec![1, 7],
            nq: 1,
            state_names: vec!["x".into(), "v".into()],
            norm_groups: vec![],
            taylor: vec![],
        };
        let e = TapeModel::new(layout.clone(), tape()).err().unwrap_or_default();
        assert!(e.contains("slot 7 is outside the 5 symbols"), "{e}");
        let ok = TapeLayout { states: vec![1, 2], ..layout };
        let short = Tape { ops: vec![Op::Const(1.0)], outputs: vec![0; 5] };
        let e = TapeModel::new(ok.clone(), short).err().unwrap_or_default();
        assert!(e.contains("5 outputs, fewer than the 6"), "{e}");
        let groups = TapeLayout { norm_groups: vec![vec![0, 2]], ..ok };
        let e = TapeModel::new(groups, tape()).err().unwrap_or_default();
        assert!(e.contains("index 2 is outside the state of 2"), "{e}");
    }
}
