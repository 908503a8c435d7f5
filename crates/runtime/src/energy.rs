//! The energies of a mechanical system at one state.

use serde::Serialize;

/// Kinetic energy T (J), potential energy U (J) and Rayleigh dissipation
/// function D (W; the dissipated power is 2D for viscous damping).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct Energy {
    /// Kinetic energy T, J.
    pub kinetic: f64,
    /// Potential energy U, J.
    pub potential: f64,
    /// Rayleigh dissipation function D, W.
    pub dissipation: f64,
}
