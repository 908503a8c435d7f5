//! A launcher model file derived at run time (`eom fly --model FILE`)
//! behind [`Equations`]: the interpreter's tape evaluator
//! ([`eom_interpreter::interp::Interpreter`]) with the flight's flat
//! [`Values`] placed at the symbol slots of its elements, and its
//! Jacobian terms ([`eom_interpreter::interp::Linearizer`], derived on
//! first use: only the stability analysis needs them).

use super::contract::{ContractError, Shape};
use super::equations::{Equations, Terms, Values};
use eom_interpreter::interp::{Interpreter, Linearizer};
use eom_runtime::layout::{Family, Layout};
use eom_runtime::{EvalError, TapeModel, lock};
use nalgebra::DMatrix;
use std::sync::OnceLock;

/// A derived launcher model.
pub struct Derived {
    shape: Shape,
    tape: TapeModel,
    /// The model file's text: the Jacobians are derived from it on first
    /// use (the derivation itself holds source positions, which stay on
    /// the thread that made them).
    source: String,
    linearizer: OnceLock<Result<Linearizer, String>>,
    symbols: usize,
    time: usize,
    /// Symbol slots of `q`, `w`, the flat parameters, rates and inputs.
    slots: [Vec<usize>; 5],
}

/// One kind's families of an elaborated model as a layout's, for the
/// lifetime of the process: a model read at run time is read once, and its
/// layout then lives as a compiled model's does (a few hundred bytes).
fn leak(families: &[eom_symbolic::elaborate::Family]) -> &'static [Family] {
    let v: Vec<Family> = families
        .iter()
        .map(|f| Family {
            name: Box::leak(f.name.clone().into_boxed_str()),
            offset: f.start,
            dims: Box::leak(f.dims.clone().into_boxed_slice()),
            lows: Box::leak(f.lows.clone().into_boxed_slice()),
            rates: f.varying.unwrap_or(0) as usize,
        })
        .collect();
    Box::leak(v.into_boxed_slice())
}

/// The layout of a derivation's model: what the macro generates as
/// `LAYOUT` for it (a test holds the two equal for the built-in model).
pub fn layout_of(m: &eom_symbolic::elaborate::Model) -> Layout {
    Layout {
        coordinates: leak(&m.coords.families),
        velocities: leak(&m.velocity_table().families),
        parameters: leak(&m.params.families),
        inputs: leak(&m.inputs.families),
    }
}

impl Derived {
    /// The launcher model of the model file text `src` read from `origin`
    /// (for messages), already derived as `eq`, its tape evaluated by
    /// `engine`: the contract's problems, or a JIT that failed, as
    /// `origin: message`.
    pub fn from_equations(
        eq: eom_symbolic::mechanics::equations::Equations,
        src: &str,
        origin: &str,
        engine: eom_interpreter::engine::Engine,
    ) -> Result<Derived, String> {
        let (interpreter, error) = Interpreter::with_engine(eq, engine);
        if let Some(e) = error {
            return Err(format!("{origin}: the JIT failed ({e}); try --engine interpreter"));
        }
        Self::new(interpreter, src).map_err(|e| format!("{origin}: {e}"))
    }

    /// The launcher model of a derivation of the model file text `source`,
    /// checked against the contract.
    pub fn new(interpreter: Interpreter, source: &str) -> Result<Derived, ContractError> {
        let eq = &interpreter.eq;
        let m = &eq.model;
        let groups: Vec<&[usize]> = eq.norm_groups.iter().map(Vec::as_slice).collect();
        let shape = Shape::new(&m.name, &layout_of(m), &groups)?;
        let at = |s: eom_symbolic::algebra::expr::SymId| s.0 as usize;
        let slots = [
            m.coords.elements.iter().map(|e| at(e.sym)).collect(),
            m.velocities.iter().map(|v| at(v.sym)).collect(),
            m.params.elements.iter().map(|e| at(e.sym)).collect(),
            m.param_rates.iter().flatten().map(|&s| at(s)).collect(),
            m.inputs.elements.iter().map(|e| at(e.sym)).collect(),
        ];
        Ok(Derived {
            shape,
            symbols: eq.pool().symbols().len(),
            time: at(m.time),
            slots,
            tape: interpreter.into_tape_model(),
            source: source.to_string(),
            linearizer: OnceLock::new(),
        })
    }

    /// The symbol values of `(t, q, w)` with `v`.
    fn symbols(&self, t: f64, q: &[f64], w: &[f64], v: &Values) -> Vec<f64> {
        let mut s = vec![0.0; self.symbols];
        s[self.time] = t;
        for (slots, values) in self.slots.iter().zip([q, w, &v.p, &v.r, &v.u]) {
            for (&i, &x) in slots.iter().zip(values) {
                s[i] = x;
            }
        }
        s
    }
}

impl Equations for Derived {
    fn shape(&self) -> &Shape {
        &self.shape
    }

    fn accelerations(
        &self,
        t: f64,
        q: &[f64],
        w: &[f64],
        v: &Values,
        locked: &[bool],
        dx: &mut [f64],
    ) -> Result<(), EvalError> {
        let n = self.shape.nq + self.shape.nv;
        self.tape.evaluate_locked(&self.symbols(t, q, w, v), locked, &mut dx[..n]).map(|_| ())
    }

    fn mass(&self, t: f64, q: &[f64], w: &[f64], v: &Values, locked: &[bool]) -> DMatrix<f64> {
        let nv = self.shape.nv;
        let mut m = self.tape.with_values(&self.symbols(t, q, w, v), |ev| DMatrix::from_row_slice(nv, nv, ev.mass));
        lock(m.as_mut_slice(), &mut vec![0.0; nv], locked);
        m
    }

    fn jacobian_terms(&self, t: f64, q: &[f64], w: &[f64], v: &Values, acc: &[f64]) -> Result<Terms, EvalError> {
        let lin = self.linearizer.get_or_init(|| {
            // the equations alone: the Jacobians have their own tape
            eom_symbolic::mechanics::derive_text(&self.source).map(|eq| Linearizer::new(&eq)).map_err(|e| e.to_string())
        });
        let lin = lin.as_ref().map_err(|e| EvalError::Callback(e.clone()))?;
        let [rates_x, rates_u, accel_x, accel_u] = lin.terms(&self.symbols(t, q, w, v), acc);
        Ok(Terms { rates_x, rates_u, accel_x, accel_u })
    }
}
