//! The figures of merit of one dispersed flight, gathered at every output
//! (the scenario's `flight.output_step`) without keeping the history.
//!
//! Moments are about the system's centre of mass in body axes (pitch =
//! M_y, yaw = M_z), as in [`crate::slosh`]; angles in degrees.

use crate::history::flight_path_angle;
use crate::sim::{DELTA_P, Diagnostics};
use crate::summary::settling_after;
use eom_runtime::attitude::euler_321;

/// Metric columns: name (unit in the name) and meaning.
pub const METRICS: &[(&str, &str)] = &[
    ("peak_sloshing_moment_nm", "max |M_s,y|, the sloshing part of the pitch moment (the paper's slosh terms)"),
    ("peak_sloshing_moment_yaw_nm", "max |M_s,z|, the same in yaw"),
    ("peak_hinge_moment_nm", "max |M_h,y|, the liquid's pitch moment through the hinges"),
    ("peak_hinge_force_n", "max |(F_h,y, F_h,z)|, the lateral hinge force on the tanks"),
    ("peak_qbar_alpha_kpa_deg", "max q̄|α|, the aerodynamic load indicator"),
    ("peak_qbar_beta_kpa_deg", "max q̄|β|, the same out of the pitch plane"),
    ("peak_alpha_deg", "max |α| where q̄ > 1 kPa"),
    ("peak_qbar_pa", "max dynamic pressure"),
    ("peak_gimbal_deg", "max |δ| of the pitch and yaw gimbal angles"),
    ("peak_gimbal_rate_degps", "max |δ̇| of the pitch and yaw gimbal rates"),
    (
        "settling_s",
        "time after the wind's excitation ends (altitude above the wind's top; t = 0 without wind) until the pitch attitude error |e_θ| stays within 5 % of its peak over the flight; null: not by burnout",
    ),
    ("burnout_altitude_m", "geodetic altitude at the end of the flight"),
    ("burnout_speed_mps", "ground-relative speed at the end"),
    ("burnout_flight_path_deg", "flight-path angle above the local horizontal at the end"),
];

/// Whether `name` is a metric's or another fixed column's (a dispersion
/// cannot take it).
pub fn reserved(name: &str) -> bool {
    METRICS.iter().any(|(m, _)| *m == name) || ["run", "status", "failure_time_s", "failure"].contains(&name)
}

/// Index of the metric `name` in [`METRICS`].
pub fn index(name: &str) -> Option<usize> {
    METRICS.iter().position(|(m, _)| *m == name)
}

/// The running peaks of one flight.
#[derive(Clone, Debug, Default)]
pub struct Gather {
    peaks: [f64; 10],
    last: [f64; 3],
    t: Vec<f64>,
    attitude_error: Vec<f64>,
    top_reached: Option<f64>,
    top: Option<f64>,
}

impl Gather {
    /// For a flight through a wind whose top is `top` m (`None`: calm).
    pub fn new(top: Option<f64>) -> Gather {
        Gather { top, top_reached: if top.is_none() { Some(0.0) } else { None }, ..Default::default() }
    }

    /// One output at time `t` (s), state `x`, diagnostics `d` (with loads).
    pub fn sample(&mut self, t: f64, x: &[f64], d: &Diagnostics) {
        let s = &d.slosh;
        let (qbar, alpha, beta) = (d.air_data.qbar, d.air_data.alpha.to_degrees(), d.air_data.beta.to_degrees());
        let values = [
            s.sloshing_moment.y.abs(),
            s.sloshing_moment.z.abs(),
            s.hinge_moment.y.abs(),
            s.hinge_force.y.hypot(s.hinge_force.z),
            (qbar * alpha / 1000.0).abs(),
            (qbar * beta / 1000.0).abs(),
            if qbar > 1000.0 { alpha.abs() } else { 0.0 },
            qbar,
            x[DELTA_P].abs().max(x[DELTA_P + 1].abs()).to_degrees(),
            d.delta_rate[0].abs().max(d.delta_rate[1].abs()).to_degrees(),
        ];
        for (p, v) in self.peaks.iter_mut().zip(values) {
            *p = p.max(v);
        }
        let (_, theta, _) = euler_321([x[3], x[4], x[5], x[6]]);
        let v = d.velocity_ned;
        self.last = [d.altitude, v.norm(), flight_path_angle(&v, theta).to_degrees()];
        self.t.push(t);
        self.attitude_error.push(d.attitude_error.y);
        if self.top_reached.is_none() && self.top.is_some_and(|top| d.altitude > top) {
            self.top_reached = Some(t);
        }
    }

    /// The metrics, in the order of [`METRICS`] (`None`: not defined, e.g.
    /// not settled by burnout).
    pub fn finish(&self) -> Vec<Option<f64>> {
        let settling = self.top_reached.and_then(|start| settling_after(&self.t, &self.attitude_error, start, 0.05));
        let mut m: Vec<Option<f64>> = self.peaks.iter().map(|v| Some(*v)).collect();
        m.push(settling);
        m.extend(self.last.iter().map(|v| Some(*v)));
        debug_assert_eq!(m.len(), METRICS.len());
        m
    }
}
