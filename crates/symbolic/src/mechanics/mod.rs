//! The mechanics: the equations of motion of an elaborated model,
//! `M(q, p, t) der(w) = f(q, w, p, u, t)` and `der(q) = B(q) w`.
//!
//! * [`equations`]: the derived equations and what they are made of
//!   (momenta, the mass matrix, the momentum rates);
//! * [`lagrange`]: Lagrange's equations in ordinary coordinates;
//! * [`hamel`]: the Boltzmann–Hamel equations in quasi-velocities;
//! * [`linearize`]: the Jacobians of the first-order system;
//! * [`truncate`]: the equations truncated in small quantities.

pub mod equations;
pub mod hamel;
pub mod lagrange;
pub mod linearize;
pub mod truncate;

use crate::elaborate::Model;
use crate::error::Errors;
use equations::Equations;

/// Derives the equations of motion of an elaborated model: Boltzmann–Hamel
/// when it declares quasi-velocities, else Lagrange.
pub fn derive(model: Model) -> Result<Equations, Errors> {
    if model.kinematics_loc.iter().any(Option::is_some) || !model.quasi.is_empty() {
        crate::mechanics::hamel::derive(model)
    } else {
        crate::mechanics::lagrange::derive(model)
    }
}

/// Parses, elaborates and derives a model file's text.
pub fn derive_text(src: &str) -> Result<Equations, Errors> {
    derive(crate::elaborate::from_text(src)?)
}
