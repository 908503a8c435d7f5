//! The equivalent model of one tank at one fill, by the method that
//! applies: `eom tank`, and `eom.tank` of the Python package.

use super::{Damping, PendulumModel, Resolution, Shape, Tank, TankError, sloshing};

/// Which method finds the modes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Choice {
    /// The flat cylinder's closed form where it applies, finite elements
    /// otherwise.
    #[default]
    Auto,
    /// Finite elements for every shape (a flat cylinder too).
    Numerical,
}

/// The equivalent model of the liquid `fill_height` m deep (above the
/// tank's lowest point) in `shape`, of `density` kg/m³, with `modes`
/// pendulums, their frequencies at the axial acceleration `acceleration`
/// m/s² and their damping from `damping`; the finite-element solution at
/// `resolution` where `choice` asks for it or no closed form exists.
/// Positions are from the liquid's centre of mass ([`PendulumModel`]).
#[allow(clippy::too_many_arguments)]
pub fn pendulum_model(
    shape: &Shape,
    fill_height: f64,
    density: f64,
    modes: usize,
    acceleration: f64,
    damping: &Damping,
    choice: Choice,
    resolution: Resolution,
) -> Result<PendulumModel, TankError> {
    shape.check()?;
    match (shape.cylinder_diameter(), choice) {
        (Some(diameter), Choice::Auto) => {
            if fill_height > shape.height() {
                return Err(TankError::NoFreeSurface { fill: fill_height, height: shape.height() });
            }
            Tank { diameter, fill_height, density }.pendulum_model(modes, acceleration, damping.clone())
        }
        _ => sloshing::solve(shape, fill_height, resolution)?.pendulum_model(density, modes, acceleration, damping),
    }
}
