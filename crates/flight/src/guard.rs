//! Flight guards: a flight that leaves the domain its equations and its
//! scenario are meant for stops with the case, the time and the reason,
//! instead of flying on (or grinding through ever smaller steps).
//!
//! Checked at every output time (and the step budget at every step):
//!
//! * **lift-off**: at t = 0 the thrust must exceed the weight (axial
//!   specific force above local gravity);
//! * **ground impact**: altitude below [`GROUND`] (m, relative to the pad);
//! * **tumbling**: angle of attack or sideslip beyond [`MAX_ANGLE_DEG`] once
//!   the air speed exceeds [`ANGLE_SPEED`] (below it the angles are
//!   ill-defined), or an attitude error beyond [`MAX_ATTITUDE_ERROR_DEG`] at
//!   any speed;
//! * **loss of control authority**: a gimbal angle held at its limit for
//!   longer than [`SATURATION_S`];
//! * **work**: more than [`MAX_STEPS`] integrator steps (about 60 times a
//!   nominal elastic flight's), or a step below [`MIN_STEP`] s (step-size
//!   collapse), reported by the integrator with its time and state.

use crate::scenario::Scenario;
use crate::sim::Diagnostics;

/// Lowest altitude, m above the pad's ellipsoid height.
pub const GROUND: f64 = -1.0;
/// Largest angle of attack or sideslip, degrees.
pub const MAX_ANGLE_DEG: f64 = 30.0;
/// Air speed above which the angle limit applies, m/s.
pub const ANGLE_SPEED: f64 = 50.0;
/// Largest attitude error, degrees.
pub const MAX_ATTITUDE_ERROR_DEG: f64 = 45.0;
/// Longest time a gimbal may stay at its angle limit, s.
pub const SATURATION_S: f64 = 5.0;
/// Integrator step budget of one flight.
pub const MAX_STEPS: usize = 300_000;
/// Smallest integrator step, s.
pub const MIN_STEP: f64 = 1e-7;

/// The state of the guards along one flight.
#[derive(Clone, Debug, Default)]
pub struct Guard {
    saturated_since: [Option<f64>; 2],
}

impl Guard {
    /// Checks the output at time `t` (state `x`, diagnostics `d`); the
    /// reason when a guard trips.
    pub fn check(&mut self, sc: &Scenario, t: f64, x: &[f64], d: &Diagnostics) -> Result<(), String> {
        if t == 0.0 {
            // standing vertical on the pad: the axis carries the whole of g
            let g = d.gravity_ned.norm();
            if d.axial_acceleration <= g {
                return Err(format!(
                    "cannot lift off: the axial specific force {:.3} m/s² does not exceed gravity {g:.3} m/s² (thrust-to-weight {:.3})",
                    d.axial_acceleration,
                    d.axial_acceleration / g
                ));
            }
        }
        if d.altitude < GROUND {
            // after a turn-over (fast, off the vertical) the likely cause is
            // the pitch programme, not the vehicle
            let v = d.velocity_ned;
            let hint = if t > 0.0 && v.norm() > 100.0 && v.z > 0.0 {
                match &sc.guidance.gravity_turn {
                    Some(gt) if sc.guidance.law == crate::scenario::Law::GravityTurn && gt.target_flight_path_deg.is_none() => format!(
                        "; the vehicle fell back after turning over: a kick of {}° (guidance.gravity_turn.kick_angle_deg) is too much for its thrust-to-weight; guidance.gravity_turn.target_flight_path_deg has the design flight solve for the kick",
                        gt.kick_angle_deg
                    ),
                    _ => "; the vehicle fell back after turning over: the pitch programme turns it over too far for its thrust-to-weight".into(),
                }
            } else {
                String::new()
            };
            return Err(format!("ground impact: altitude {:.1} m (below {GROUND} m){hint}", d.altitude));
        }
        let (alpha, beta) = (d.air_data.alpha.to_degrees(), d.air_data.beta.to_degrees());
        if d.air_data.speed > ANGLE_SPEED && (alpha.abs() > MAX_ANGLE_DEG || beta.abs() > MAX_ANGLE_DEG) {
            return Err(format!(
                "tumbling: angle of attack {alpha:.1}°, sideslip {beta:.1}° (limit {MAX_ANGLE_DEG}° above {ANGLE_SPEED} m/s air speed)"
            ));
        }
        let err = d.attitude_error.norm().to_degrees();
        if err > MAX_ATTITUDE_ERROR_DEG {
            return Err(format!("tumbling: attitude error {err:.1}° (limit {MAX_ATTITUDE_ERROR_DEG}°)"));
        }
        let max = sc.propulsion.control.max_angle_deg.to_radians();
        for k in 0..2 {
            let at_limit = x[sc.model.shape().delta_p() + k].abs() >= max * (1.0 - 1e-6);
            match (at_limit, self.saturated_since[k]) {
                (true, None) => self.saturated_since[k] = Some(t),
                (true, Some(t0)) if t - t0 > SATURATION_S => {
                    return Err(format!(
                        "loss of control authority: the {} gimbal angle at its {:.1}° limit since t = {t0:.2} s (limit {SATURATION_S} s)",
                        ["pitch", "yaw"][k],
                        sc.propulsion.control.max_angle_deg
                    ));
                }
                (false, _) => self.saturated_since[k] = None,
                _ => {}
            }
        }
        Ok(())
    }
}
