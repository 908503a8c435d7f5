//! eom's failures as the package's exceptions (`eom/errors.py`):
//! `ModelError` (a model file's errors with their lines and columns),
//! `InputError` (a bad state, scenario, option or output path, naming the
//! key), `NumericalError` (a failure of the numbers, with the time and the
//! state), and `OSError` for files that cannot be written.

use eom::flight::error::FlyError;
use eom::symbolic::error::{Errors, Loc};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// An exception of `eom.errors`, `name`, with its message and keyword
/// attributes.
fn raise(py: Python<'_>, name: &str, message: &str, attrs: &Bound<'_, PyDict>) -> PyErr {
    let made = py.import("eom.errors").and_then(|m| m.getattr(name)).and_then(|cls| cls.call((message,), Some(attrs)));
    match made {
        Ok(e) => PyErr::from_value(e),
        Err(e) => e,
    }
}

/// `ModelError`: every error of the model file `file`, each `(line,
/// column, message)` (line and column 1-based, `None` for the model as a
/// whole); `line` and `column` are the first one's.
pub fn model(py: Python<'_>, errors: &Errors, file: &str) -> PyErr {
    let build = || -> PyResult<PyErr> {
        let kw = PyDict::new(py);
        let list = PyList::empty(py);
        for e in &errors.0 {
            let (l, c) = match e.loc {
                Loc::Text { line, col } => (Some(line), Some(col)),
                _ => (None, None),
            };
            list.append((l, c, e.msg.as_str()))?;
        }
        if let Some(Loc::Text { line, col }) = errors.0.first().map(|e| &e.loc) {
            kw.set_item("line", line)?;
            kw.set_item("column", col)?;
        }
        kw.set_item("file", file)?;
        kw.set_item("errors", list)?;
        Ok(raise(py, "ModelError", &errors.with_file(file), &kw))
    };
    build().unwrap_or_else(|e| e)
}

/// `InputError` for `problems`, each `(key, message)` (an empty key: none
/// applies); `key` is the first one's.
pub fn input(py: Python<'_>, message: &str, problems: &[(String, String)]) -> PyErr {
    let build = || -> PyResult<PyErr> {
        let kw = PyDict::new(py);
        if let Some((k, _)) = problems.first().filter(|(k, _)| !k.is_empty()) {
            kw.set_item("key", k)?;
        }
        kw.set_item("errors", problems.to_vec())?;
        Ok(raise(py, "InputError", message, &kw))
    };
    build().unwrap_or_else(|e| e)
}

/// `NumericalError` at time `time` (s) and the state `(name, value)`
/// there (empty where no state is known).
pub fn numerical(py: Python<'_>, message: &str, time: Option<f64>, state: &[(String, f64)]) -> PyErr {
    let build = || -> PyResult<PyErr> {
        let kw = PyDict::new(py);
        kw.set_item("time", time)?;
        let st = PyDict::new(py);
        for (n, v) in state {
            st.set_item(n, v)?;
        }
        kw.set_item("state", st)?;
        Ok(raise(py, "NumericalError", message, &kw))
    };
    build().unwrap_or_else(|e| e)
}

/// The `NumericalError` of an integration's failure.
pub fn simulation(py: Python<'_>, e: &eom::runtime::SimError) -> PyErr {
    simulation_with(py, &e.to_string(), e)
}

/// [`simulation`] with another message (a flight's, naming its case).
fn simulation_with(py: Python<'_>, message: &str, e: &eom::runtime::SimError) -> PyErr {
    let state: Vec<(String, f64)> = e.names.iter().cloned().zip(e.state.iter().copied()).collect();
    numerical(py, message, e.t.is_finite().then_some(e.t), &state)
}

/// A flight's or a study's failure: the scenario's and the output path's
/// problems are `InputError`s (the scenario's keys, `out`), the flight's
/// `NumericalError`s, files that cannot be written `OSError`s.
pub fn fly(py: Python<'_>, e: FlyError) -> PyErr {
    let text = e.to_string();
    match e {
        FlyError::Scenario(list) => {
            let problems: Vec<(String, String)> = list
                .iter()
                .map(|p| match p {
                    eom::flight::scenario::ScenarioError::Value { key, .. } => (key.clone(), p.to_string()),
                    other => (String::new(), other.to_string()),
                })
                .collect();
            input(py, &text, &problems)
        }
        FlyError::Setup { case, message } => input(py, &text, &[(format!("cases.{case}"), message)]),
        FlyError::Output { message, .. } => input(py, &text, &[("out".into(), message)]),
        FlyError::Input { path, message } => input(py, &text, &[(path.display().to_string(), message)]),
        FlyError::Simulation { error, .. } => simulation_with(py, &text, &error),
        FlyError::Guard { time, .. } => numerical(py, &text, Some(time), &[]),
        FlyError::Interrupted => pyo3::exceptions::PyKeyboardInterrupt::new_err(text),
        FlyError::Io { .. } => pyo3::exceptions::PyOSError::new_err(text),
    }
}
