//! The interpreter: the derived equations evaluated from their tape,
//! without compiling Rust. `eom eval` and `eom simulate` use it; it goes
//! through the same derivation as the macro, so both agree.

use crate::state::{Point, nest, velocity_table};
use eom_runtime::{Energy, EvalError, System, groups_drifted, kinematic_check, normalize_groups, solve_spd, taylor};
use eom_symbolic::equations::{Equations, split_outputs};
use eom_symbolic::error::Errors;
use eom_symbolic::expr::SymId;
use eom_symbolic::tape::Program;
use nalgebra::{DMatrix, DVector};
use serde_json::{Value, json};
use std::cell::RefCell;

/// Derived equations with their tape, laid out for evaluation.
pub struct Interpreter {
    /// The derivation.
    pub eq: Equations,
    program: Program,
    work: RefCell<Vec<f64>>,
}

/// The equations evaluated at one point.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// Mass matrix `M`.
    pub mass: DMatrix<f64>,
    /// Forces `f`.
    pub forces: DVector<f64>,
    /// `der(q)`.
    pub rates: DVector<f64>,
    /// Energies.
    pub energy: Energy,
    /// Smallest kinematic singularity measure (`+∞` without any).
    pub margin: f64,
}

impl Interpreter {
    /// Derives a model file's text.
    pub fn from_text(src: &str) -> Result<Interpreter, Errors> {
        Ok(Interpreter::new(eom_symbolic::equations::derive_text(src)?))
    }

    /// Wraps derived equations.
    pub fn new(eq: Equations) -> Interpreter {
        let program = eq.tape().program();
        Interpreter { eq, program, work: RefCell::new(Vec::new()) }
    }

    /// Evaluates at a point given by symbol values.
    pub fn evaluate(&self, values: &[f64]) -> Evaluation {
        let (nq, nv) = (self.eq.nq(), self.eq.nv());
        let out = self.program.eval(values, &mut self.work.borrow_mut());
        let v = split_outputs(&out, nq, nv);
        Evaluation {
            mass: DMatrix::from_row_slice(nv, nv, v.mass),
            forces: DVector::from_column_slice(v.forces),
            rates: DVector::from_column_slice(v.rates),
            energy: Energy { kinetic: v.kinetic, potential: v.potential, dissipation: v.dissipation },
            margin: v.margin,
        }
    }

    /// The `eom eval` output for a point (see the model-language spec).
    pub fn eval_json(&self, point: &Point) -> Result<Value, EvalError> {
        let ev = self.evaluate(&point.values);
        kinematic_check(ev.margin)?;
        let acc = solve_spd(ev.mass.clone(), &ev.forces)?;
        let m = &self.eq.model;
        let mut rates = serde_json::Map::new();
        for f in &m.coords.families {
            let flat: Vec<f64> = (f.start..f.start + f.len()).map(|k| ev.rates[k]).collect();
            rates.insert(f.name.clone(), nest(&flat, &f.dims));
        }
        let names: Vec<String> = velocity_table(&self.eq)
            .families
            .iter()
            .flat_map(|f| (0..f.len()).map(move |k| f.element_name(k)))
            .collect();
        let rows: Vec<Vec<f64>> = (0..ev.mass.nrows()).map(|i| ev.mass.row(i).iter().copied().collect()).collect();
        Ok(json!({
            "velocities": names,
            "mass_matrix": rows,
            "forces": ev.forces.as_slice(),
            "accelerations": acc.as_slice(),
            "coordinate_rates": rates,
            "energy": { "kinetic": ev.energy.kinetic, "potential": ev.energy.potential, "dissipation": ev.energy.dissipation },
        }))
    }

    /// A first-order system with parameters and inputs held at the values of
    /// `point`. Time-varying parameters follow the Taylor polynomial of
    /// their given value and rates about the point's time.
    pub fn system(&self, point: &Point) -> InterpSystem<'_> {
        let m = &self.eq.model;
        let coords: Vec<SymId> = m.coords.elements.iter().map(|c| c.sym).collect();
        let vels: Vec<SymId> = m.velocities.iter().map(|v| v.sym).collect();
        let taylor: Vec<(SymId, Vec<SymId>)> = m
            .params
            .elements
            .iter()
            .enumerate()
            .filter(|(k, _)| !m.param_rates[*k].is_empty())
            .map(|(k, e)| (e.sym, m.param_rates[k].clone()))
            .collect();
        InterpSystem { interp: self, base: point.values.clone(), t0: point.t, coords, vels, taylor, time: m.time }
    }
}

/// The Jacobians of an interpreted model (see
/// [`eom_symbolic::linearize`]).
pub struct Linearizer {
    eq: Equations,
    jac: eom_symbolic::linearize::Jacobians,
    tape: Program,
    dynamics: Program,
}

impl Linearizer {
    /// Derives the Jacobians of a model's equations.
    pub fn new(eq: &Equations) -> Linearizer {
        let mut eq = eq.clone();
        let jac = eom_symbolic::linearize::jacobians(&mut eq);
        let tape = eom_symbolic::tape::compile(&eq.model.pool, &jac.outputs()).program();
        let mut d = eq.mass.clone();
        d.extend(&eq.forces);
        let dynamics = eom_symbolic::tape::compile(&eq.model.pool, &d).program();
        Linearizer { eq, jac, tape, dynamics }
    }

    /// `A = ∂F/∂x` and `B = ∂F/∂u` of `der(x) = F(x, u, t)` at a point
    /// (symbol values of the model the linearizer was made from).
    pub fn linearize(&self, values: &[f64]) -> Result<(DMatrix<f64>, DMatrix<f64>), EvalError> {
        let (nq, nv, n, nu) = (self.eq.nq(), self.eq.nv(), self.jac.n, self.jac.nu);
        let mut vals = values.to_vec();
        vals.resize(self.eq.pool().symbols().len(), 0.0);
        let mf = self.dynamics.eval(&vals, &mut Vec::new());
        let chol = eom_runtime::Cholesky::new(DMatrix::from_row_slice(nv, nv, &mf[..nv * nv]))?;
        let a = chol.solve(&DVector::from_column_slice(&mf[nv * nv..]));
        for (j, s) in self.jac.accelerations.iter().enumerate() {
            vals[s.0 as usize] = a[j];
        }
        let out = self.tape.eval(&vals, &mut Vec::new());
        let [rates_x, rates_u, accel_x, accel_u] = self.jac.blocks();
        let mut ja = DMatrix::zeros(n, n);
        let mut jb = DMatrix::zeros(n, nu);
        for i in 0..nq {
            for k in 0..n {
                ja[(i, k)] = out[rates_x.at(i, k)];
            }
            for j in 0..nu {
                jb[(i, j)] = out[rates_u.at(i, j)];
            }
        }
        for k in 0..n {
            let s = chol.solve(&DVector::from_fn(nv, |i, _| out[accel_x.at(i, k)]));
            for i in 0..nv {
                ja[(nq + i, k)] = s[i];
            }
        }
        for j in 0..nu {
            let s = chol.solve(&DVector::from_fn(nv, |i, _| out[accel_u.at(i, j)]));
            for i in 0..nv {
                jb[(nq + i, j)] = s[i];
            }
        }
        Ok((ja, jb))
    }
}

/// An interpreted model as a [`System`].
pub struct InterpSystem<'a> {
    interp: &'a Interpreter,
    base: Vec<f64>,
    t0: f64,
    coords: Vec<SymId>,
    vels: Vec<SymId>,
    taylor: Vec<(SymId, Vec<SymId>)>,
    time: SymId,
}

impl InterpSystem<'_> {
    fn groups(&self) -> Vec<&[usize]> {
        self.interp.eq.norm_groups.iter().map(Vec::as_slice).collect()
    }

    fn values(&self, t: f64, x: &[f64]) -> Vec<f64> {
        let mut v = self.base.clone();
        v[self.time.0 as usize] = t;
        let nq = self.coords.len();
        // unit-norm groups evaluated normalized (as compiled models are)
        let mut q = x[..nq].to_vec();
        normalize_groups(&mut q, &self.groups());
        for (i, s) in self.coords.iter().enumerate() {
            v[s.0 as usize] = q[i];
        }
        for (i, s) in self.vels.iter().enumerate() {
            v[s.0 as usize] = x[nq + i];
        }
        let dt = t - self.t0;
        for (p, rates) in &self.taylor {
            // value and rates of the polynomial with the given derivatives at t0
            let series: Vec<f64> =
                std::iter::once(self.base[p.0 as usize]).chain(rates.iter().map(|r| self.base[r.0 as usize])).collect();
            let mut vals = vec![0.0; series.len()];
            taylor(&series, dt, &mut vals);
            v[p.0 as usize] = vals[0];
            for (k, r) in rates.iter().enumerate() {
                v[r.0 as usize] = vals[k + 1];
            }
        }
        v
    }
}

impl System for InterpSystem<'_> {
    fn nq(&self) -> usize {
        self.coords.len()
    }
    fn nv(&self) -> usize {
        self.vels.len()
    }
    fn state_names(&self) -> Vec<String> {
        let p = self.interp.eq.pool();
        self.coords.iter().chain(self.vels.iter()).map(|s| p.symbol(*s).name.clone()).collect()
    }
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), EvalError> {
        let ev = self.interp.evaluate(&self.values(t, x));
        kinematic_check(ev.margin)?;
        let a = solve_spd(ev.mass, &ev.forces)?;
        let nq = self.coords.len();
        dx[..nq].copy_from_slice(ev.rates.as_slice());
        dx[nq..].copy_from_slice(a.as_slice());
        Ok(())
    }
    fn energy(&self, t: f64, x: &[f64]) -> Result<Energy, EvalError> {
        Ok(self.interp.evaluate(&self.values(t, x)).energy)
    }
    fn margin(&self, t: f64, x: &[f64]) -> Result<f64, EvalError> {
        Ok(self.interp.evaluate(&self.values(t, x)).margin)
    }
    /// Past [`eom_runtime::DRIFT`] only, as for compiled models.
    fn project(&self, x: &mut [f64]) -> bool {
        let groups = self.groups();
        groups_drifted(x, &groups) && normalize_groups(x, &groups)
    }
    fn output_state(&self, x: &mut [f64]) {
        normalize_groups(x, &self.groups());
    }
}
