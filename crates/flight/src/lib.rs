//! The launcher's 6-DoF flight around a launcher model: the built-in
//! `models/launcher.eom` and its compiled layouts (`eom-launcher`), or any
//! launcher model file derived at run time: the simulator that the studies
//! (`eom-studies`: the `fly` report, stability, dispersion campaigns) fly.
//!
//! * [`model`]: the launcher contract, the model's sizes and offsets
//!   ([`model::Shape`]) and its equations, compiled or derived;
//! * [`scenario`]: the TOML scenario and its checks;
//! * [`environment`]: US Standard Atmosphere 1976, WGS-84 gravity with J2
//!   and rotation, wind profile and gusts;
//! * [`vehicle`]: mass properties along the flight, bending mode shapes;
//! * [`propulsion`], [`aerodynamics`]: engine and aerodynamic forces;
//! * [`guidance`], [`control`]: the commanded attitude and the gimbal law;
//!   [`closed_loop`]: the loop outside the model, generic in the scalar;
//! * [`sim`]: one flight as a first-order system around its launcher
//!   model ([`launcher`]: the compiled ones, the `eom-launcher` crate); [`slosh`]: the
//!   liquid's loads on the structure (hinge load, frozen-liquid reaction,
//!   sloshing part); [`guard`]: the limits a flight stops at;
//! * [`run`]: the design flight and one case flown; [`history`]: a flight's
//!   time history and its CSV form; [`error`]: failures;
//! * [`table`]: piecewise-linear tables.

pub mod aerodynamics;
pub mod closed_loop;
pub mod control;
pub mod environment;
pub mod error;
pub mod guard;
pub mod guidance;
pub mod history;
pub mod launcher;
pub mod model;
pub mod propulsion;
pub mod run;
pub mod scenario;
pub mod sim;
pub mod slosh;
pub mod table;
pub mod vehicle;

/// The paper's launcher scenario, built into the binary
/// (`scenarios/paper-launcher.toml`).
pub const PAPER_SCENARIO: &str = include_str!("../../../scenarios/paper-launcher.toml");
