//! The figures of merit of one dispersed flight, gathered without keeping
//! the history: the slosh loads (the first four metrics) at the start and
//! every accepted step's end of the integrator, from its own derivative
//! there ([`eom_flight::sim::Flight::loads_at`]: no evaluation of the
//! launcher's equations), their peaks refined by the parabola through the
//! three samples around each local maximum ([`parabola_peak`]); the rest
//! at every output (the scenario's `flight.output_step`).
//!
//! Moments are about the system's centre of mass in body axes (pitch =
//! M_y, yaw = M_z), as in [`eom_flight::slosh`]; angles in degrees.

use crate::fly::summary::settling_after;
use eom_flight::history::flight_path_angle;
use eom_flight::model::Shape;
use eom_flight::sim::Diagnostics;
use eom_flight::slosh::SloshLoads;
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

/// How many of [`METRICS`]' peaks are of the slosh loads (sampled at the
/// integrator's steps).
const LOAD_PEAKS: usize = 4;

/// The largest value of the parabola through three samples `(t, v)`, in
/// time order, whose middle one is the largest: its vertex. With
/// `h₁ = t_b − t_a`, `h₂ = t_c − t_b`, the divided differences
/// `d₁ = (v_b − v_a)/h₁`, `d₂ = (v_c − v_b)/h₂` and
/// `A = (d₂ − d₁)/(h₁ + h₂)` (≤ 0), the parabola is
/// `v_b + s (t − t_b) + A (t − t_b)²` with `s = d₁ + A h₁`, and its vertex
/// `v_b − s²/(4A)`, within `[t_b − h₁/2, t_b + h₂/2]`; `v_b` where the three
/// are on a line.
pub fn parabola_peak(a: (f64, f64), b: (f64, f64), c: (f64, f64)) -> f64 {
    let (h1, h2) = (b.0 - a.0, c.0 - b.0);
    let (d1, d2) = ((b.1 - a.1) / h1, (c.1 - b.1) / h2);
    let curvature = (d2 - d1) / (h1 + h2);
    if curvature < 0.0 {
        let slope = d1 + curvature * h1;
        b.1 - slope * slope / (4.0 * curvature)
    } else {
        b.1
    }
}

/// The running peak of one quantity sampled at uneven times, each local
/// maximum refined by [`parabola_peak`].
#[derive(Clone, Copy, Debug, Default)]
struct Peak {
    peak: f64,
    /// The last two samples `(t, v)`, the later second.
    last: [(f64, f64); 2],
    samples: usize,
}

impl Peak {
    fn sample(&mut self, t: f64, v: f64) {
        self.peak = self.peak.max(v);
        let [a, b] = self.last;
        if self.samples >= 2 && b.1 >= a.1 && b.1 >= v && t > b.0 && b.0 > a.0 {
            self.peak = self.peak.max(parabola_peak(a, b, (t, v)));
        }
        self.last = [b, (t, v)];
        self.samples += 1;
    }
}

/// The running peaks of one flight.
#[derive(Clone, Debug, Default)]
pub struct Gather {
    loads: [Peak; LOAD_PEAKS],
    peaks: [f64; 10 - LOAD_PEAKS],
    last: [f64; 3],
    t: Vec<f64>,
    attitude_error: Vec<f64>,
    top_reached: Option<f64>,
    top: Option<f64>,
    /// Flight-state indices of the gimbal angles and the quaternion.
    delta_p: usize,
    e0: usize,
}

impl Gather {
    /// For a flight of the model `shape` through a wind whose top is `top`
    /// m (`None`: calm).
    pub fn new(top: Option<f64>, shape: &Shape) -> Gather {
        Gather {
            top,
            top_reached: if top.is_none() { Some(0.0) } else { None },
            delta_p: shape.delta_p(),
            e0: shape.e0,
            ..Default::default()
        }
    }

    /// The slosh loads `s` at time `t` (s): the start or an accepted
    /// step's end.
    pub fn sample_loads(&mut self, t: f64, s: &SloshLoads) {
        let values = [
            s.sloshing_moment.y.abs(),
            s.sloshing_moment.z.abs(),
            s.hinge_moment.y.abs(),
            s.hinge_force.y.hypot(s.hinge_force.z),
        ];
        for (p, v) in self.loads.iter_mut().zip(values) {
            p.sample(t, v);
        }
    }

    /// One output at time `t` (s), state `x`, diagnostics `d` (their slosh
    /// loads are not read).
    pub fn sample(&mut self, t: f64, x: &[f64], d: &Diagnostics) {
        let (qbar, alpha, beta) = (d.air_data.qbar, d.air_data.alpha.to_degrees(), d.air_data.beta.to_degrees());
        let values = [
            (qbar * alpha / 1000.0).abs(),
            (qbar * beta / 1000.0).abs(),
            if qbar > 1000.0 { alpha.abs() } else { 0.0 },
            qbar,
            x[self.delta_p].abs().max(x[self.delta_p + 1].abs()).to_degrees(),
            d.delta_rate[0].abs().max(d.delta_rate[1].abs()).to_degrees(),
        ];
        for (p, v) in self.peaks.iter_mut().zip(values) {
            *p = p.max(v);
        }
        let e0 = self.e0;
        let (_, theta, _) = euler_321([x[e0], x[e0 + 1], x[e0 + 2], x[e0 + 3]]);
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
        let mut m: Vec<Option<f64>> = self.loads.iter().map(|p| Some(p.peak)).collect();
        m.extend(self.peaks.iter().map(|v| Some(*v)));
        m.push(settling);
        m.extend(self.last.iter().map(|v| Some(*v)));
        debug_assert_eq!(m.len(), METRICS.len());
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_parabolas_peak_is_its_vertex_from_any_three_samples() {
        // v = 5 − 3 (t − 0.31)², sampled unevenly around its vertex: the
        // vertex exactly (to rounding), whichever three samples.
        let v = |t: f64| 5.0 - 3.0 * (t - 0.31) * (t - 0.31);
        for (a, b, c) in [(0.0, 0.2, 0.5), (0.25, 0.3, 0.42), (0.1, 0.33, 0.35)] {
            let p = parabola_peak((a, v(a)), (b, v(b)), (c, v(c)));
            assert!((p - 5.0).abs() < 1e-13, "{a} {b} {c}: {p}");
        }
        // three on a line (a flat top): the middle sample
        assert_eq!(parabola_peak((0.0, 2.0), (1.0, 2.0), (3.0, 2.0)), 2.0);
    }

    #[test]
    fn a_sampled_cosines_peak_is_refined_within_the_parabolas_error() {
        // cos ω t at 1 Hz around its maximum at t = 0, sampled every 0.09 s
        // with a jitter (an adaptive step's samples), from phases across a
        // step: the raw samples miss
        // the peak of 1 by up to 1 − cos(ω h / 2) = 3.9 %; the refined
        // peak never below the largest sample, and within the parabola's
        // error, which for the vertex of cos near its maximum is below
        // (ω h)⁴ / 24 = 0.5 % (the Taylor term of fourth order over the
        // three samples' span, ω h = 0.57).
        let w = 2.0 * std::f64::consts::PI;
        let bound = (w * 0.094f64).powi(4) / 24.0;
        let mut worst_raw = 0.0f64;
        for k in 0..50 {
            let phase = k as f64 * 0.0018;
            let mut p = Peak::default();
            let mut raw = 0.0f64;
            for i in 0..5 {
                let t = -0.2 + phase + 0.09 * i as f64 + 0.004 * ((i * 7) % 5) as f64;
                let v = (w * t).cos();
                raw = raw.max(v);
                p.sample(t, v);
            }
            worst_raw = worst_raw.max(1.0 - raw);
            assert!(p.peak >= raw && p.peak <= 1.0 + bound && 1.0 - p.peak <= bound, "{phase}: {} {raw}", p.peak);
        }
        // the raw samples alone would fail the bound several times over
        assert!(worst_raw > 5.0 * bound, "{worst_raw} {bound}");
    }
}
