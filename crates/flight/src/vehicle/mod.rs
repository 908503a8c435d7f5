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
        .chain(sc.vehicle.items.iter().map(|m| {
            // a disc 1 mm long: its own pitch inertia m (3 r² + ℓ²)/12 is
            // the thin disc's m r²/4 to 1e-7 kg m² for ℓ = 1 mm
            const LENGTH: f64 = 1e-3;
            Cylinder {
                mass: m.mass,
                start: m.station - LENGTH / 2.0,
                length: LENGTH,
                outer_radius: m.radius.max(1e-6),
                inner_radius: 0.0,
            }
        }))
        .collect();
    let tanks = sc
        .vehicle
        .tanks
        .iter()
        .enumerate()
        .map(|(j, t)| DrainingTank {
            diameter: t.diameter,
            bottom: t.bottom,
            height: t.height,
            density: t.density,
            liquid_mass: t.liquid_mass,
            flow: sc.tank_flow(j),
        })
        .collect();
    Vehicle::new(structure, tanks, sc.model.shape().modes)
}
