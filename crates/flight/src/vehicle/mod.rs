//! The vehicle: its mass model from the scenario ([`mass_model`]), the mass
//! properties tabulated along the flight ([`schedule`]) and the bending mode
//! shapes ([`beam`]).

pub mod beam;
pub mod schedule;

use crate::scenario::Scenario;
use eom_models::vehicle::{Cylinder, DrainingTank, Vehicle, VehicleError};

/// The vehicle's mass model (cylinders and draining tanks, with
/// its launcher model's slosh modes per tank) from a scenario.
pub fn mass_model(sc: &Scenario) -> Result<Vehicle, VehicleError> {
    let structure = sc
        .vehicle
        .structure
        .iter()
        .map(|c| Cylinder {
            mass: c.mass,
            start: c.start,
            length: c.length,
            outer_radius: c.outer_radius,
            inner_radius: c.inner_radius,
        })
        .collect();
    let tanks = sc
        .vehicle
        .tanks
        .iter()
        .map(|t| DrainingTank {
            diameter: t.diameter,
            bottom: t.bottom,
            height: t.height,
            density: t.density,
            liquid_mass: t.liquid_mass,
            flow: t.flow,
        })
        .collect();
    Vehicle::new(structure, tanks, sc.model.shape().modes)
}
