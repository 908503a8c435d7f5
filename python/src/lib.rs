//! `eom._eom`, the native module of the Python package `eom` (the
//! package's Python modules build numpy arrays and pandas frames from what
//! this returns): a model file derived at run time and evaluated by the
//! JIT ([`model`]), the launcher's studies ([`studies`]), one tank
//! ([`tank`]). Errors become the package's exceptions ([`errors`]); long
//! calls run with the interpreter released and stop on Ctrl-C
//! ([`detached`]).
//!
//! Every function calls what the `eom` command calls, with the same
//! arguments, so that its numbers are the command's bit for bit.

mod detached;
mod errors;
mod model;
mod studies;
mod tank;

use pyo3::prelude::*;

/// The native module.
#[pymodule]
fn _eom(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // before anything that could execute an instruction this processor lacks
    eom::runtime::cpu::check().map_err(pyo3::exceptions::PyImportError::new_err)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("PAPER_SCENARIO", eom::flight::PAPER_SCENARIO)?;
    m.add_class::<model::Model>()?;
    m.add_function(wrap_pyfunction!(studies::fly, m)?)?;
    m.add_function(wrap_pyfunction!(studies::stability, m)?)?;
    m.add_function(wrap_pyfunction!(studies::disperse, m)?)?;
    m.add_function(wrap_pyfunction!(studies::read_runs, m)?)?;
    m.add_function(wrap_pyfunction!(tank::tank, m)?)?;
    Ok(())
}
