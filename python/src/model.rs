//! `eom._eom.Model`: a model file derived at run time, its tape evaluated
//! by the JIT (or the interpreter), as `eom eval`, `eom simulate` and the
//! Jacobians of the interpreter see it.
//!
//! States come as the text of a state file (the `eom eval` JSON contract);
//! the Python side writes a dict as that text, so a state has one reader
//! and one set of errors, each naming its key.

use crate::{detached, errors};
use eom::engine::Engine;
use eom::interp::{Interpreter, Linearizer, first_null};
use eom::simulate::{MethodName, Settings, columns, simulate};
use eom::state::{Point, parse_state};
use eom::symbolic::elaborate::Table;
use numpy::{IntoPyArray, PyArray2};
use pyo3::prelude::*;
use std::cell::{OnceCell, RefCell};

/// A model file derived at run time. Used from the thread that made it:
/// the derivation keeps the file's source positions, which stay on it.
#[pyclass(module = "eom._eom", name = "Model", unsendable)]
pub struct Model {
    it: Interpreter,
    /// Where the text came from, for messages.
    file: String,
    /// The Jacobians, derived on the first `linearize`.
    linearizer: OnceCell<Linearizer>,
    /// The last state text read and its point: a loop over calls at one
    /// state reads it once.
    last: RefCell<Option<(String, Point)>>,
}

/// The element names of a table's families, in order (`psi[0]`).
fn names(t: &Table) -> Vec<String> {
    t.families.iter().flat_map(|f| (0..f.len()).map(move |k| f.element_name(k))).collect()
}

fn engine(py: Python<'_>, name: &str) -> PyResult<Engine> {
    name.parse::<Engine>().map_err(|e| errors::input(py, &format!("engine: {e}"), &[("engine".into(), e)]))
}

impl Model {
    /// Reads a state file's text against the model (`InputError` naming
    /// every bad key).
    fn point(&self, py: Python<'_>, state: &str) -> PyResult<Point> {
        if let Some((text, point)) = &*self.last.borrow()
            && text == state
        {
            return Ok(point.clone());
        }
        let point = parse_state(&self.it.eq, state).map_err(|e| {
            let problems: Vec<(String, String)> = e.0.iter().map(|p| (p.key.clone(), p.msg.clone())).collect();
            errors::input(py, &e.to_string(), &problems)
        })?;
        *self.last.borrow_mut() = Some((state.to_string(), point.clone()));
        Ok(point)
    }

    /// The state `(name, value)` of a point.
    fn named_state(&self, point: &Point) -> Vec<(String, f64)> {
        let names = &self.it.tape_model().layout.state_names;
        names.iter().cloned().zip(point.state(&self.it.eq)).collect()
    }
}

#[pymethods]
impl Model {
    /// Derives the model file text `text` (`file`: where it came from, for
    /// messages), its tape evaluated by `engine` (`"jit"` or
    /// `"interpreter"`; both give the same results bit for bit).
    #[new]
    #[pyo3(signature = (text, file = None, engine = "jit"))]
    fn new(py: Python<'_>, text: &str, file: Option<&str>, engine: &str) -> PyResult<Model> {
        let engine = self::engine(py, engine)?;
        let file = file.unwrap_or("<model text>").to_string();
        let eq = eom::symbolic::mechanics::derive_text(text).map_err(|e| errors::model(py, &e, &file))?;
        let (it, error) = Interpreter::with_engine(eq, engine);
        if let Some(e) = error {
            let warning = py.get_type::<pyo3::exceptions::PyRuntimeWarning>();
            PyErr::warn(
                py,
                &warning,
                &std::ffi::CString::new(format!("{e}; the interpreter evaluates the model")).unwrap_or_default(),
                1,
            )?;
        }
        Ok(Model { it, file, linearizer: OnceCell::new(), last: RefCell::new(None) })
    }

    /// The model's name (its `model` declaration).
    #[getter]
    fn name(&self) -> String {
        self.it.eq.model.name.clone()
    }

    /// Where the model text came from.
    #[getter]
    fn file(&self) -> String {
        self.file.clone()
    }

    /// The engine evaluating the tape: `"jit"` or `"interpreter"`.
    #[getter]
    fn engine(&self) -> &'static str {
        self.it.engine()
    }

    /// The coordinates `q`, element by element (`"psi[0]"`), in the state's order.
    #[getter]
    fn coordinates(&self) -> Vec<String> {
        names(&self.it.eq.model.coords)
    }

    /// The velocities `w`, element by element, in the state's order.
    #[getter]
    fn velocities(&self) -> Vec<String> {
        names(&self.it.eq.model.velocity_table())
    }

    /// The state `x = (q, w)`, element by element (`simulate`'s columns
    /// between `t` and the energies).
    #[getter]
    fn states(&self) -> Vec<String> {
        self.it.tape_model().layout.state_names.clone()
    }

    /// The parameters, element by element.
    #[getter]
    fn parameters(&self) -> Vec<String> {
        names(&self.it.eq.model.params)
    }

    /// The inputs, element by element.
    #[getter]
    fn inputs(&self) -> Vec<String> {
        names(&self.it.eq.model.inputs)
    }

    /// `eom eval`'s JSON at the state of the state-file text `state`.
    fn eval_json(&self, py: Python<'_>, state: &str) -> PyResult<String> {
        let point = self.point(py, state)?;
        let out = self.it.eval_json(&point).map_err(|e| {
            errors::numerical(py, &format!("{e} at t = {} s", point.t), Some(point.t), &self.named_state(&point))
        })?;
        if let Some(path) = first_null(&out) {
            return Err(errors::numerical(
                py,
                &format!("the evaluation is not finite: `{path}` at t = {} s (values overflow f64)", point.t),
                Some(point.t),
                &self.named_state(&point),
            ));
        }
        Ok(serde_json::to_string(&out).unwrap_or_default())
    }

    /// `eom simulate`'s table from the state of `state`: its column names
    /// and its rows (`t`, the state, `T`, `U`, `D`), with the interpreter
    /// released; Ctrl-C stops it.
    #[pyo3(signature = (state, until, tol = 1e-9, method = "dopri5", dt = 0.01, max_steps = None))]
    #[allow(clippy::too_many_arguments)]
    fn simulate_rows<'py>(
        &self,
        py: Python<'py>,
        state: &str,
        until: f64,
        tol: f64,
        method: &str,
        dt: f64,
        max_steps: Option<usize>,
    ) -> PyResult<(Vec<String>, Bound<'py, PyArray2<f64>>)> {
        let point = self.point(py, state)?;
        let method: MethodName =
            method.parse().map_err(|e: String| errors::input(py, &format!("method: {e}"), &[("method".into(), e)]))?;
        let settings = Settings { until, method, dt, tol, max_steps };
        settings
            .check(point.t)
            .map_err(|e| errors::input(py, &format!("{}: {}", e.key, e.msg), &[(e.key.into(), e.msg.clone())]))?;
        let model = self.it.tape_model();
        let header = columns(model);
        let x0 = point.state(&self.it.eq);
        let width = header.len();
        let flown = detached::run(py, || {
            let mut data: Vec<f64> = Vec::new();
            simulate(model, &point, &x0, &settings, &mut |r| {
                data.extend_from_slice(r);
                Ok(())
            })
            .map(|_| data)
        })?;
        let data = flown.map_err(|e| errors::simulation(py, &e))?;
        let rows = data.len() / width;
        let m = nalgebra::DMatrix::from_row_slice(rows, width, &data);
        Ok((header, matrix(py, &m)))
    }

    /// `A = ∂F/∂x` and `B = ∂F/∂u` of `der(x) = F(x, u, t)` at the state of
    /// `state` (the Jacobians derived on the first call), with the state's
    /// and the inputs' names.
    #[allow(clippy::type_complexity)]
    fn linearize_arrays<'py>(
        &self,
        py: Python<'py>,
        state: &str,
    ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>, Vec<String>, Vec<String>)> {
        let point = self.point(py, state)?;
        let lin = self.linearizer.get_or_init(|| Linearizer::new(&self.it.eq));
        let (a, b) = lin.linearize(&point.values).map_err(|e| {
            errors::numerical(py, &format!("{e} at t = {} s", point.t), Some(point.t), &self.named_state(&point))
        })?;
        if a.iter().chain(b.iter()).any(|v| !v.is_finite()) {
            return Err(errors::numerical(
                py,
                &format!("the Jacobians are not finite at t = {} s", point.t),
                Some(point.t),
                &self.named_state(&point),
            ));
        }
        let states = self.it.tape_model().layout.state_names.clone();
        Ok((matrix(py, &a), matrix(py, &b), states, self.inputs()))
    }

    /// `der(x)` at the state of `state` and at each row of `states`
    /// (`k × (nq + nv)`, the state `(q, w)` in the model's order; `None`:
    /// the state's own), with the state's time, parameters and inputs:
    /// the tape and the solve of `M der(w) = f`, as an integrator's
    /// right-hand side.
    #[pyo3(signature = (state, states = None))]
    fn derivatives<'py>(
        &self,
        py: Python<'py>,
        state: &str,
        states: Option<numpy::PyReadonlyArray2<'py, f64>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        use eom::runtime::System;
        let point = self.point(py, state)?;
        let model = self.it.tape_model();
        let n = model.layout.states.len();
        let sys = eom::runtime::TapeSystem::new(model, point.values.clone(), point.t);
        let x0 = point.state(&self.it.eq);
        let rows: Vec<Vec<f64>> = match &states {
            None => vec![x0],
            Some(a) => {
                let a = a.as_array();
                if a.ncols() != n {
                    let msg = format!("states: expected {n} columns (the state (q, w)), got {}", a.ncols());
                    return Err(errors::input(py, &msg, &[("states".into(), msg.clone())]));
                }
                if let Some(((i, k), v)) = a.indexed_iter().find(|(_, v)| !v.is_finite()) {
                    let msg = format!("states[{i}, {k}]: expected a finite number, got {v}");
                    return Err(errors::input(py, &msg, &[(format!("states[{i}, {k}]"), msg.clone())]));
                }
                a.rows().into_iter().map(|r| r.to_vec()).collect()
            }
        };
        let mut out = nalgebra::DMatrix::zeros(rows.len(), n);
        let mut dx = vec![0.0; n];
        for (i, x) in rows.iter().enumerate() {
            sys.rhs(point.t, x, &mut dx).map_err(|e| {
                let state: Vec<(String, f64)> =
                    model.layout.state_names.iter().cloned().zip(x.iter().copied()).collect();
                errors::numerical(py, &format!("{e} at t = {} s (row {i})", point.t), Some(point.t), &state)
            })?;
            out.row_mut(i).copy_from_slice(&dx);
        }
        Ok(matrix(py, &out))
    }

    fn __repr__(&self) -> String {
        format!(
            "Model(name={:?}, file={:?}, coordinates={}, velocities={}, engine={:?})",
            self.name(),
            self.file,
            self.it.eq.nq(),
            self.it.eq.nv(),
            self.engine()
        )
    }
}

/// A matrix as a new numpy array (`rows × cols`, C order).
fn matrix<'py>(py: Python<'py>, m: &nalgebra::DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    numpy::ndarray::Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, k)| m[(i, k)]).into_pyarray(py)
}
