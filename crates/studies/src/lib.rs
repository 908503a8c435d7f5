//! The studies of the launcher's flight (`eom-flight`), each a command of
//! `eom`:
//!
//! * [`fly`]: every case of a scenario flown, the damping sweep, the
//!   figures of merit and the paper's two claims ([`fly::summary`]), CSV
//!   histories and figures (`eom fly`);
//! * [`stability`]: frozen-time stability along the nominal trajectory
//!   (`eom stability`);
//! * [`dispersion`]: dispersion (Monte Carlo) campaigns, their shards and
//!   merges (`eom disperse`, `eom merge`); the scenario's `[dispersions]`
//!   table is read here ([`dispersion::spec`]), not by the flight;
//! * [`plots`]: the figures' common drawing; [`output`]: result folders
//!   written in a staging folder and put in place when complete.

pub mod dispersion;
pub mod fly;
pub mod output;
pub mod plots;
pub mod stability;
