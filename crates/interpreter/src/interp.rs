//! The interpreter: a model file derived at run time and evaluated from
//! its tape by the runtime's tape evaluator ([`eom_runtime::TapeModel`]),
//! without compiling Rust. `eom eval` and `eom simulate` use it; it goes
//! through the same derivation as the macro, so both agree.

use crate::engine::Engine;
use crate::state::{Point, nest};
use eom_runtime::{Energy, EvalError, TapeLayout, TapeModel, TapeSystem, kinematic_check, solve_spd};
use eom_symbolic::error::Errors;
use eom_symbolic::lower::tape::Program;
use eom_symbolic::mechanics::equations::Equations;
use nalgebra::{DMatrix, DVector};
use serde_json::{Value, json};

/// Derived equations with their tape, laid out for evaluation.
pub struct Interpreter {
    /// The derivation.
    pub eq: Equations,
    model: TapeModel,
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
    /// Derives a model file's text, its tape evaluated by the JIT
    /// ([`Engine::Jit`]).
    pub fn from_text(src: &str) -> Result<Interpreter, Errors> {
        Ok(Interpreter::new(eom_symbolic::mechanics::derive_text(src)?))
    }

    /// Wraps derived equations, evaluated by the JIT ([`Interpreter::with_engine`]).
    pub fn new(eq: Equations) -> Interpreter {
        Self::with_engine(eq, Engine::Jit).0
    }

    /// Wraps derived equations: their tape with the layout of their model
    /// (time, the state's symbols, unit-norm groups, the time-varying
    /// parameters with their rates), evaluated by `engine`. A JIT that
    /// fails (a defect) leaves the interpreter, and its error beside it.
    pub fn with_engine(eq: Equations, engine: Engine) -> (Interpreter, Option<String>) {
        let m = &eq.model;
        let p = eq.pool();
        let states: Vec<u32> =
            m.coords.elements.iter().map(|c| c.sym.0).chain(m.velocities.iter().map(|v| v.sym.0)).collect();
        let layout = TapeLayout {
            symbols: p.symbols().len(),
            time: m.time.0,
            state_names: states.iter().map(|&s| p.symbol(eom_symbolic::algebra::expr::SymId(s)).name.clone()).collect(),
            nq: m.coords.elements.len(),
            states,
            norm_groups: eq.norm_groups.clone(),
            taylor: m
                .params
                .elements
                .iter()
                .enumerate()
                .filter(|(k, _)| !m.param_rates[*k].is_empty())
                .map(|(k, e)| std::iter::once(e.sym.0).chain(m.param_rates[k].iter().map(|r| r.0)).collect())
                .collect(),
        };
        // a derivation's own tape always fits its own layout
        let model = TapeModel::new(layout, eq.tape()).unwrap_or_else(|e| unreachable!("a derivation's tape: {e}"));
        Interpreter { eq, model }.into_engine(engine)
    }

    /// The same equations evaluated by `engine` (see
    /// [`crate::engine::with_engine`]; a JIT that fails leaves the
    /// interpreter, and its error beside it).
    pub fn into_engine(self, engine: Engine) -> (Interpreter, Option<String>) {
        let Interpreter { eq, model } = self;
        let (model, error) = crate::engine::with_engine(model, engine);
        (Interpreter { eq, model }, error)
    }

    /// The engine evaluating the tape.
    pub fn engine(&self) -> &'static str {
        self.model.engine()
    }

    /// The tape evaluator of the equations.
    pub fn tape_model(&self) -> &TapeModel {
        &self.model
    }

    /// The tape evaluator, without the derivation (which, holding the
    /// model file's source positions, stays on its thread; the evaluator
    /// can be shared between threads).
    pub fn into_tape_model(self) -> TapeModel {
        self.model
    }

    /// Evaluates at a point given by symbol values.
    pub fn evaluate(&self, values: &[f64]) -> Evaluation {
        let nv = self.eq.nv();
        self.model.with_values(values, |v| Evaluation {
            mass: DMatrix::from_row_slice(nv, nv, v.mass),
            forces: DVector::from_column_slice(v.forces),
            rates: DVector::from_column_slice(v.rates),
            energy: Energy { kinetic: v.kinetic, potential: v.potential, dissipation: v.dissipation },
            margin: v.margin,
        })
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
        let names: Vec<String> = self
            .eq
            .model
            .velocity_table()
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
    pub fn system(&self, point: &Point) -> TapeSystem<'_> {
        TapeSystem::new(&self.model, point.values.clone(), point.t)
    }
}

/// The Jacobians of an interpreted model (see
/// [`eom_symbolic::mechanics::linearize`]).
pub struct Linearizer {
    nq: usize,
    nv: usize,
    /// Symbols of the derivation with the Jacobians' (the accelerations).
    symbols: usize,
    jac: eom_symbolic::mechanics::linearize::Jacobians,
    tape: Program,
    dynamics: Program,
}

impl Linearizer {
    /// Derives the Jacobians of a model's equations.
    pub fn new(eq: &Equations) -> Linearizer {
        let mut eq = eq.clone();
        let jac = eom_symbolic::mechanics::linearize::jacobians(&mut eq);
        let tape = eom_symbolic::lower::tape::compile(&eq.model.pool, &jac.outputs()).program();
        let mut d = eq.mass.clone();
        d.extend(&eq.forces);
        let dynamics = eom_symbolic::lower::tape::compile(&eq.model.pool, &d).program();
        Linearizer { nq: eq.nq(), nv: eq.nv(), symbols: eq.pool().symbols().len(), jac, tape, dynamics }
    }

    /// The un-solved Jacobian terms at a point (symbol values of the model
    /// the linearizer was made from) and accelerations `a` there:
    /// `∂(B w)/∂x` (`nq × n`), `∂(B w)/∂u` (`nq × nu`), `∂f/∂x − (∂M/∂x) a`
    /// (`nv × n`) and `∂f/∂u − (∂M/∂u) a` (`nv × nu`), as the compiled
    /// models' `jacobian_terms` (`eom_runtime::JacobianTerms`).
    pub fn terms(&self, values: &[f64], a: &[f64]) -> [DMatrix<f64>; 4] {
        let mut vals = values.to_vec();
        vals.resize(self.symbols, 0.0);
        for (j, s) in self.jac.accelerations.iter().enumerate() {
            vals[s.0 as usize] = a[j];
        }
        let out = self.tape.eval(&vals, &mut Vec::new());
        self.jac.blocks().map(|b| DMatrix::from_fn(b.rows, b.cols, |i, k| out[b.at(i, k)]))
    }

    /// `A = ∂F/∂x` and `B = ∂F/∂u` of `der(x) = F(x, u, t)` at a point
    /// (symbol values of the model the linearizer was made from): the
    /// [`Linearizer::terms`] at the point's accelerations `a = M⁻¹ f`, their
    /// acceleration rows solved with `M`.
    pub fn linearize(&self, values: &[f64]) -> Result<(DMatrix<f64>, DMatrix<f64>), EvalError> {
        let (nq, nv, n, nu) = (self.nq, self.nv, self.jac.n, self.jac.nu);
        let mut vals = values.to_vec();
        vals.resize(self.symbols, 0.0);
        let mf = self.dynamics.eval(&vals, &mut Vec::new());
        let chol = eom_runtime::Cholesky::new(DMatrix::from_row_slice(nv, nv, &mf[..nv * nv]))?;
        let a = chol.solve(&DVector::from_column_slice(&mf[nv * nv..]));
        let [rates_x, rates_u, accel_x, accel_u] = self.terms(values, a.as_slice());
        let mut ja = DMatrix::zeros(n, n);
        let mut jb = DMatrix::zeros(n, nu);
        ja.rows_mut(0, nq).copy_from(&rates_x);
        jb.rows_mut(0, nq).copy_from(&rates_u);
        for k in 0..n {
            ja.view_mut((nq, k), (nv, 1)).copy_from(&chol.solve(&accel_x.column(k).into_owned()));
        }
        for j in 0..nu {
            jb.view_mut((nq, j), (nv, 1)).copy_from(&chol.solve(&accel_u.column(j).into_owned()));
        }
        Ok((ja, jb))
    }
}

/// The path of the first null in an [`Interpreter::eval_json`] output
/// (`forces[2]`, `energy.kinetic`): a number that was not finite (JSON has
/// none), so the evaluation is not a result.
pub fn first_null(v: &Value) -> Option<String> {
    null_at(v, "")
}

fn null_at(v: &Value, at: &str) -> Option<String> {
    match v {
        Value::Null => Some(at.to_string()),
        Value::Array(a) => a.iter().enumerate().find_map(|(i, e)| null_at(e, &format!("{at}[{i}]"))),
        Value::Object(o) => {
            o.iter().find_map(|(k, e)| null_at(e, &if at.is_empty() { k.clone() } else { format!("{at}.{k}") }))
        }
        _ => None,
    }
}
