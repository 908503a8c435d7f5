//! The binary inside an eom FMU: a generic evaluator of derived equations
//! of motion behind the FMI 3.0 and FMI 2.0 C interfaces.
//!
//! `eom fmu` derives a model, writes its tape and variable table into the
//! FMU's `resources/` ([`description`]) and copies this library, built once,
//! into `binaries/`: exporting needs no compiler. At instantiation the
//! library reads them back ([`model`]), runs the FMI state machine
//! ([`instance`]) and answers the importer through [`fmi3`] and [`fmi2`]
//! (both in one library: the `fmi3*` and `fmi2*` symbols do not clash, and
//! the FMU's `modelDescription.xml` says which standard it follows).
//!
//! Model Exchange gives the state derivatives `der(q) = B(q) w`,
//! `der(w) = M⁻¹ f`; Co-Simulation integrates them with eom's
//! Dormand–Prince 5(4). Misuse (a call in the wrong mode, an unknown value
//! reference, a non-finite value) and numerical failure return the error
//! status with a message through the importer's logger; no call panics
//! across the C boundary or exits the process.

pub mod description;
mod ffi;
pub mod fmi2;
pub mod fmi3;
pub mod instance;
pub mod model;
