//! The first-order system integrators work on.

use crate::energy::Energy;
use crate::error::EvalError;

/// `der(x) = F(t, x)` with `x = (q, w)`: coordinates first, then velocities.
pub trait System {
    /// Number of coordinates `q`.
    fn nq(&self) -> usize;
    /// Number of velocities `w`.
    fn nv(&self) -> usize;
    /// Names of the state components, `q` then `w` (velocities as `der(x)`
    /// for ordinary ones, by name for quasi-velocities).
    fn state_names(&self) -> Vec<String>;
    /// Writes `der(x)` into `dx` (length `nq + nv`).
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), EvalError>;
    /// Kinetic, potential and dissipation energy at `(t, x)`.
    fn energy(&self, t: f64, x: &[f64]) -> Result<Energy, EvalError>;
    /// Projects a state back onto its constraint manifold after a step
    /// (unit quaternions); returns true if it changed `x`.
    fn project(&self, _x: &mut [f64]) -> bool {
        false
    }
    /// Prepares a state for output: the state the equations see (unit
    /// quaternions exactly normalized, where [`System::project`] may let
    /// them drift a little between projections). Default: `project`.
    fn output_state(&self, x: &mut [f64]) {
        self.project(x);
    }
    /// The kinematic singularity measure at `(t, x)` (signed; `+∞` when the
    /// kinematics have no singular states). Integrators stop when its
    /// magnitude falls below [`crate::SINGULARITY_MARGIN`] or its sign
    /// changes between steps (the motion crossed a singular attitude).
    fn margin(&self, _t: f64, _x: &[f64]) -> Result<f64, EvalError> {
        Ok(f64::INFINITY)
    }
}
