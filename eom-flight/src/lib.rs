//! Flying the paper's launcher: first-stage 6-DoF flight with slosh, wind,
//! guidance and control (`eom fly`), around the launcher model
//! `models/launcher.eom` compiled by the `eom` macro.
//!
//! * [`scenario`]: the TOML scenario and its checks;
//! * [`environment`]: US Standard Atmosphere 1976, WGS-84 gravity with J2
//!   and rotation, wind profile and gusts;
//! * [`vehicle`]: mass properties along the flight, bending mode shapes;
//! * [`propulsion`], [`aerodynamics`]: engine and aerodynamic forces;
//! * [`guidance`], [`control`]: the commanded attitude and the gimbal law;
//! * [`sim`]: one flight as a first-order system around the compiled
//!   launcher model ([`launcher`], the `eom-launcher` crate); [`slosh`]: the liquid's loads on the
//!   structure (hinge load, frozen-liquid reaction, sloshing part);
//! * [`run`]: the design flight, all cases and the damping sweep;
//!   [`history`]: the CSV time histories; [`summary`]: figures of merit and
//!   the paper's two claims; [`plots`]: the figures; [`error`]: failures;
//! * [`stability`]: frozen-time stability along the trajectory;
//!   [`dispersion`]: dispersion (Monte Carlo) campaigns;
//! * [`table`]: piecewise-linear tables.

pub mod aerodynamics;
pub mod closed_loop;
pub mod control;
pub mod dispersion;
pub mod environment;
pub mod error;
pub mod guard;
pub mod guidance;
pub mod history;
pub mod launcher;
pub mod output;
pub mod plots;
pub mod propulsion;
pub mod run;
pub mod scenario;
pub mod sim;
pub mod slosh;
pub mod stability;
pub mod summary;
pub mod table;
pub mod vehicle;

/// The paper's launcher scenario, built into the binary
/// (`scenarios/paper-launcher.toml`).
pub const PAPER_SCENARIO: &str = include_str!("../../scenarios/paper-launcher.toml");
