//! Guidance: the commanded pitch attitude and its rate.
//!
//! Angles are the 3-2-1 Euler angles of the site's NED frame (the launch
//! attitude is φ = 0, θ = 90°, ψ = azimuth: body x up, body z toward the
//! azimuth). Guidance commands the pitch θ_c(t) and its rate q_c (the body
//! pitch rate that follows it, used as a rate feed-forward); roll and yaw
//! are held at 0 and the azimuth. Negative rates pitch the nose over
//! toward the azimuth. Three laws:
//!
//! * [`Programme`]: the paper's pitch-rate programme, `q_c(t)` piecewise
//!   linear, `θ_c = 90° + ∫₀ᵗ q_c`;
//! * [`GravityTurn`]: vertical rise, then a smooth kick (the pitch rate
//!   `q_c = −(Δθ/T)(1 − cos(2π τ/T))` over `0 ≤ τ ≤ T`, which turns the
//!   attitude by Δθ with no step in rate or attitude), then, blended in over
//!   a time `T_b` with the smooth step `w = 10x³ − 15x⁴ + 6x⁵` (rate and
//!   its slope continuous at both ends), the pitch of the
//!   air-relative velocity `γ = atan2(−v_D, v_h)` (`v_h` its horizontal
//!   component along the azimuth), so that the angle of attack goes to zero:
//!   `θ_c = (1 − w) θ_kick + w γ` with the gravity-turn rate
//!   `γ̇ = −g cos γ / |v|` as feed-forward. This law feeds the state back,
//!   so it flies the *design* flight only (calm air, liquid and structure
//!   rigid);
//! * [`Table`]: the design flight's command, sampled on a uniform grid and
//!   flown open loop by every case, as a launcher flies its pre-computed
//!   pitch programme: in a wind the vehicle does not turn into the air flow,
//!   and the wind makes angle of attack (the paper's situation).

use crate::scenario::{GravityTurnSpec, ProgrammeSpec};
use crate::table::interp;
use nalgebra::Vector3;
use std::f64::consts::{FRAC_PI_2, PI};

/// A pitch command.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PitchCommand {
    /// Commanded pitch θ_c, rad.
    pub theta: f64,
    /// Commanded body pitch rate q_c, rad/s.
    pub rate: f64,
}

/// The paper's pitch-rate programme.
#[derive(Clone, Debug, PartialEq)]
pub struct Programme {
    times: Vec<f64>,
    rates: Vec<f64>,
    /// `∫ q_c` from 0 to each break point.
    integral: Vec<f64>,
}

impl Programme {
    /// From the scenario's break points (checked increasing, same lengths).
    pub fn new(g: &ProgrammeSpec) -> Programme {
        let (times, rates) = (g.times.clone(), g.pitch_rate.clone());
        let mut integral = vec![0.0; times.len()];
        // from t = 0 to the first break point the first rate holds
        let mut acc = rates[0] * times[0];
        integral[0] = acc;
        for i in 1..times.len() {
            acc += 0.5 * (rates[i] + rates[i - 1]) * (times[i] - times[i - 1]);
            integral[i] = acc;
        }
        Programme { times, rates, integral }
    }

    /// Commanded pitch rate, rad/s.
    pub fn rate(&self, t: f64) -> f64 {
        interp(&self.times, &self.rates, t)
    }

    /// `∫₀ᵗ q_c`, rad.
    pub fn pitched(&self, t: f64) -> f64 {
        let i = self.times.partition_point(|&x| x <= t);
        if i == 0 {
            self.rates[0] * t
        } else {
            let (t0, q0) = (self.times[i - 1], self.rates[i - 1]);
            0.5 * (q0 + self.rate(t)) * (t - t0) + self.integral[i - 1]
        }
    }
}

/// The gravity-turn law (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GravityTurn {
    /// Kick start, s.
    pub start: f64,
    /// Kick duration T, s.
    pub duration: f64,
    /// Kick angle Δθ, rad.
    pub angle: f64,
    /// Blend time T_b, s.
    pub blend: f64,
}

impl GravityTurn {
    /// From the scenario.
    pub fn new(g: &GravityTurnSpec) -> GravityTurn {
        GravityTurn {
            start: g.kick_start,
            duration: g.kick_duration,
            angle: g.kick_angle_deg.to_radians(),
            blend: g.blend,
        }
    }

    /// The kick alone: pitch and rate at `t`.
    pub fn kick(&self, t: f64) -> PitchCommand {
        let tau = ((t - self.start) / self.duration).clamp(0.0, 1.0);
        let x = 2.0 * PI * tau;
        let rate = if tau > 0.0 && tau < 1.0 { -self.angle / self.duration * (1.0 - x.cos()) } else { 0.0 };
        PitchCommand { theta: FRAC_PI_2 - self.angle * (tau - x.sin() / (2.0 * PI)), rate }
    }

    /// The command at `t` for the air-relative velocity `v_air` (NED, m/s)
    /// and gravity `g` (m/s²), in the plane of azimuth `azimuth` (rad).
    pub fn command(&self, t: f64, v_air: &Vector3<f64>, g: f64, azimuth: f64) -> PitchCommand {
        let kick = self.kick(t);
        let x = ((t - self.start - self.duration) / self.blend).clamp(0.0, 1.0);
        if x == 0.0 {
            return kick;
        }
        let (w, dw) = (x * x * x * (10.0 - 15.0 * x + 6.0 * x * x), 30.0 * x * x * (1.0 - x) * (1.0 - x) / self.blend);
        let horizontal = v_air.x * azimuth.cos() + v_air.y * azimuth.sin();
        let gamma = (-v_air.z).atan2(horizontal);
        let speed = v_air.norm().max(1.0);
        let gamma_rate = -g * gamma.cos() / speed;
        PitchCommand { theta: (1.0 - w) * kick.theta + w * gamma, rate: w * gamma_rate + dw * (gamma - kick.theta) }
    }
}

/// A pitch command sampled every `step` seconds from 0, interpolated
/// linearly (constant beyond the last sample), with the attitude loop's
/// gains designed along the same flight when asked for
/// ([`crate::control::design`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    step: f64,
    samples: Vec<PitchCommand>,
    gains: Vec<crate::control::Gains>,
}

impl Table {
    /// From samples at `0, step, 2 step, …` (at least one).
    pub fn new(step: f64, samples: Vec<PitchCommand>) -> Table {
        Table { step, samples, gains: Vec::new() }
    }

    /// With the gains `gains` at the same times (as many as the samples).
    pub fn with_gains(mut self, gains: Vec<crate::control::Gains>) -> Table {
        self.gains = gains;
        self
    }

    /// The designed gains at `t`, interpolated as the command; `None`
    /// without a design.
    pub fn gains(&self, t: f64) -> Option<crate::control::Gains> {
        if self.gains.is_empty() {
            return None;
        }
        let (k, k1, f) = self.bracket(t, self.gains.len());
        let (a, b) = (self.gains[k], self.gains[k1]);
        let mix = |x: f64, y: f64| x + f * (y - x);
        Some(crate::control::Gains {
            attitude: mix(a.attitude, b.attitude),
            rate: mix(a.rate, b.rate),
            integral: mix(a.integral, b.integral),
        })
    }

    /// Where `t` falls among `n` samples at `0, step, 2 step, …`: the
    /// samples `k`, `k + 1` on either side (the last twice past the end)
    /// and the fraction `f` of the way from the first to the second.
    fn bracket(&self, t: f64, n: usize) -> (usize, usize, f64) {
        let s = (t / self.step).max(0.0);
        let k = (s.floor() as usize).min(n.saturating_sub(1));
        (k, (k + 1).min(n - 1), (s - k as f64).min(1.0))
    }

    /// The command at `t`.
    pub fn at(&self, t: f64) -> PitchCommand {
        let (k, k1, f) = self.bracket(t, self.samples.len());
        let (a, b) = (self.samples[k], self.samples[k1]);
        PitchCommand { theta: a.theta + f * (b.theta - a.theta), rate: a.rate + f * (b.rate - a.rate) }
    }
}

/// The guidance of one flight.
#[derive(Clone, Debug, PartialEq)]
pub enum Steering {
    /// The paper's pitch-rate programme.
    Programme(Programme),
    /// The closed-loop gravity turn (the design flight).
    GravityTurn(GravityTurn),
    /// A tabulated command (the design flight's, flown open loop).
    Table(Table),
}

impl Steering {
    /// The command at `t` (the air-relative velocity `v_air` in NED, gravity
    /// `g` and the azimuth are used by the gravity turn only).
    pub fn command(&self, t: f64, v_air: &Vector3<f64>, g: f64, azimuth: f64) -> PitchCommand {
        match self {
            Steering::Programme(p) => PitchCommand { theta: FRAC_PI_2 + p.pitched(t), rate: p.rate(t) },
            Steering::GravityTurn(gt) => gt.command(t, v_air, g, azimuth),
            Steering::Table(tab) => tab.at(t),
        }
    }

    /// The attitude loop's designed gains at `t` (a table with a design),
    /// else `None`: the scenario's constant gains.
    pub fn gains(&self, t: f64) -> Option<crate::control::Gains> {
        match self {
            Steering::Table(tab) => tab.gains(t),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn programme_rate_and_integral() {
        let p = Programme::new(&ProgrammeSpec {
            times: vec![10.0, 12.0, 83.0, 118.0],
            pitch_rate: vec![0.0, -0.014, -0.004, 0.0],
        });
        assert_eq!(p.rate(5.0), 0.0);
        assert!((p.rate(11.0) + 0.007).abs() < 1e-15);
        assert_eq!(p.rate(200.0), 0.0);
        // by hand: ramp 10–12 s: −0.014; 12–83: −0.018/2·71 = −0.639; 83–118: −0.07
        assert!((p.pitched(12.0) + 0.014).abs() < 1e-15);
        assert!((p.pitched(83.0) + 0.653).abs() < 1e-12);
        assert!((p.pitched(120.0) + 0.723).abs() < 1e-12);
        // the integral's derivative is the rate
        for t in [3.0, 11.0, 50.0, 100.0] {
            let fd = (p.pitched(t + 1e-6) - p.pitched(t - 1e-6)) / 2e-6;
            assert!((fd - p.rate(t)).abs() < 1e-9);
        }
    }

    #[test]
    fn the_kick_turns_by_its_angle_smoothly() {
        let g = GravityTurn { start: 5.0, duration: 8.0, angle: 0.05, blend: 10.0 };
        // before and after: vertical, and 90° − Δθ with zero rate
        assert_eq!(g.kick(4.0), PitchCommand { theta: FRAC_PI_2, rate: 0.0 });
        let end = g.kick(13.0);
        assert!((end.theta - (FRAC_PI_2 - 0.05)).abs() < 1e-15 && end.rate == 0.0);
        // the rate is the derivative of the angle, and it peaks at 2Δθ/T mid-kick
        for t in [5.5, 7.0, 9.0, 12.9] {
            let fd = (g.kick(t + 1e-6).theta - g.kick(t - 1e-6).theta) / 2e-6;
            assert!((fd - g.kick(t).rate).abs() < 1e-9, "{t}");
        }
        assert!((g.kick(9.0).rate + 2.0 * 0.05 / 8.0).abs() < 1e-15);
        // rate continuous at both ends (no step)
        assert!(g.kick(5.0 + 1e-6).rate.abs() < 1e-12 && g.kick(13.0 - 1e-6).rate.abs() < 1e-12);
    }

    #[test]
    fn after_the_blend_the_command_is_the_velocity_pitch() {
        let g = GravityTurn { start: 5.0, duration: 8.0, angle: 0.05, blend: 10.0 };
        // 300 m/s climbing at 60° toward the east (azimuth 90°)
        let gamma = 60f64.to_radians();
        let v = Vector3::new(0.0, 300.0 * gamma.cos(), -300.0 * gamma.sin());
        let c = g.command(30.0, &v, 9.8, FRAC_PI_2);
        assert!((c.theta - gamma).abs() < 1e-14);
        assert!((c.rate + 9.8 * gamma.cos() / 300.0).abs() < 1e-14);
        // continuous where the blend starts
        let a = g.command(13.0, &v, 9.8, FRAC_PI_2);
        let b = g.command(13.0 + 1e-7, &v, 9.8, FRAC_PI_2);
        assert!((a.theta - b.theta).abs() < 1e-8 && (a.rate - b.rate).abs() < 1e-6);
    }

    #[test]
    fn table_interpolates_its_samples() {
        let s = |theta, rate| PitchCommand { theta, rate };
        let t = Table::new(0.5, vec![s(1.0, 0.0), s(2.0, -1.0), s(4.0, -2.0)]);
        assert_eq!(t.at(0.25), s(1.5, -0.5));
        assert_eq!(t.at(0.75), s(3.0, -1.5));
        assert_eq!(t.at(9.0), s(4.0, -2.0));
        assert_eq!(t.at(-1.0), s(1.0, 0.0));
    }
}
