//! The attitude loop broken at the actuator command: frequency response,
//! margins, and the slosh and bending peaks.
//!
//! `L(s) = −c (sI − A_b)⁻¹ b` ([`super::linearize`]), evaluated in
//! pole–residue form `L(s) = −Σ_k (c u_k)(w_k b) / (s − λ_k)` from one
//! eigen-decomposition of `A_b` (the direct solve is the test). Gain in dB
//! (`20 log₁₀ |L|`), phase in degrees, unwrapped along frequency from the
//! branch in (−360°, 0°] at the lowest frequency.
//!
//! * Rigid-body margins: the gain crossover is the lowest frequency where
//!   `|L|` falls through 1; the phase margin is `180° + ∠L` there (wrapped
//!   to (−180°, 180°]). Phase crossovers are where `∠L ≡ −180° (mod
//!   360°)`. The low-frequency (aerodynamic) gain margin is `20 log |L|` at
//!   the highest phase crossover below the gain crossover (the gain
//!   reduction the loop tolerates: the vehicle is aerodynamically
//!   unstable); the high-frequency one is `−20 log |L|` at the lowest phase
//!   crossover above it and below the lowest slosh or bending band (above,
//!   crossings belong to the modes' peaks).
//!   The rigid loop here (PD law on a first-order actuator) approaches
//!   −180° from above at high frequency without crossing it: with no such
//!   crossing the high-frequency margin is reported as none.
//! * Each slosh and bending mode of the open loop (eigenvalue `λ`, damped
//!   frequency `f_d = Im λ/2π`, damping `ζ`) has a resonance band `f_d (1 ±
//!   w)`, `w = 2ζ` (twice the half-power half-width) kept within 1 % and
//!   10 %; modes closer than that share their peak. Its peak is
//!   the largest `|L|` in the band. A peak below 0 dB is gain-stabilized
//!   (margin: the attenuation, dB); one above is phase-stabilized (margin:
//!   the phase's distance from −180° at the peak, deg), as in launcher
//!   control design.

use super::eigen::decompose;
use super::plane::PlaneSystem;
use nalgebra::{Complex, DMatrix};
use serde::Serialize;

/// The loop transfer function of a plane system in pole–residue form.
#[derive(Clone, Debug)]
pub struct LoopTransfer {
    poles: Vec<Complex<f64>>,
    residues: Vec<Complex<f64>>,
}

impl LoopTransfer {
    /// From the plane system's broken loop.
    pub fn new(sys: &PlaneSystem) -> Result<LoopTransfer, String> {
        let (poles, u, w) = decompose(&sys.broken)?;
        let n = poles.len();
        let residues = (0..n)
            .map(|k| {
                let cu: Complex<f64> = (0..n).map(|i| u[(i, k)] * sys.output[i]).sum();
                let wb: Complex<f64> = (0..n).map(|i| w[(k, i)] * sys.input[i]).sum();
                cu * wb
            })
            .collect();
        Ok(LoopTransfer { poles, residues })
    }

    /// `L(j 2π f)`.
    pub fn at(&self, f_hz: f64) -> Complex<f64> {
        let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f_hz);
        -self.poles.iter().zip(&self.residues).map(|(p, r)| r / (s - p)).sum::<Complex<f64>>()
    }
}

/// `L(j 2π f)` by a direct solve of `(sI − A_b) x = b` (for the tests).
pub fn direct(sys: &PlaneSystem, f_hz: f64) -> Complex<f64> {
    let n = sys.broken.nrows();
    let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f_hz);
    let m = DMatrix::<Complex<f64>>::from_fn(n, n, |i, j| {
        let d = if i == j { s } else { Complex::new(0.0, 0.0) };
        d - Complex::new(sys.broken[(i, j)], 0.0)
    });
    let b = nalgebra::DVector::<Complex<f64>>::from_fn(n, |i, _| Complex::new(sys.input[i], 0.0));
    let x = m.lu().solve(&b).unwrap_or_else(|| nalgebra::DVector::from_element(n, Complex::new(f64::NAN, 0.0)));
    -(0..n).map(|i| x[i] * sys.output[i]).sum::<Complex<f64>>()
}

/// A frequency response on a grid.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Response {
    /// Frequencies, Hz (logarithmic grid).
    pub frequency_hz: Vec<f64>,
    /// Gain, dB.
    pub gain_db: Vec<f64>,
    /// Phase, deg, unwrapped.
    pub phase_deg: Vec<f64>,
}

/// How a slosh or bending peak is stabilized.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stabilization {
    /// Peak below 0 dB.
    Gain,
    /// Peak above 0 dB, phase away from −180°.
    Phase,
}

/// A slosh or bending peak of the loop.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Peak {
    /// The open-loop mode's label.
    pub label: String,
    /// Frequency of the largest gain in the band, Hz.
    pub frequency_hz: f64,
    /// Gain there, dB.
    pub gain_db: f64,
    /// Phase there, deg (wrapped to (−360°, 0°]).
    pub phase_deg: f64,
    /// Gain- or phase-stabilized.
    pub stabilization: Stabilization,
    /// Attenuation below 0 dB (gain-stabilized, dB) or the phase's distance
    /// from −180° (phase-stabilized, deg).
    pub margin: f64,
}

/// The margins of one loop.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Margins {
    /// Rigid gain crossover, Hz (None: |L| never falls through 1).
    pub crossover_hz: Option<f64>,
    /// Phase margin there, deg.
    pub phase_margin_deg: Option<f64>,
    /// Low-frequency gain margin, dB (gain reduction), and its frequency.
    pub low_gain_margin_db: Option<f64>,
    /// See `low_gain_margin_db`.
    pub low_gain_margin_hz: Option<f64>,
    /// High-frequency rigid gain margin, dB, and its frequency.
    pub high_gain_margin_db: Option<f64>,
    /// See `high_gain_margin_db`.
    pub high_gain_margin_hz: Option<f64>,
    /// The slosh and bending peaks.
    pub peaks: Vec<Peak>,
}

fn db(l: Complex<f64>) -> f64 {
    20.0 * l.norm().log10()
}

/// Phase in degrees wrapped to (−360°, 0°].
fn wrapped(l: Complex<f64>) -> f64 {
    let p = l.arg().to_degrees();
    if p > 0.0 { p - 360.0 } else { p }
}

/// Distance of a phase from the nearest −180° + k 360°, deg.
fn from_critical(p: f64) -> f64 {
    ((p + 180.0).rem_euclid(360.0) + 180.0).rem_euclid(360.0) - 180.0
}

/// The logarithmic grid from `f0` to `f1` with `n` points.
pub fn grid(f0: f64, f1: f64, n: usize) -> Vec<f64> {
    (0..n).map(|i| f0 * (f1 / f0).powf(i as f64 / (n - 1) as f64)).collect()
}

/// The response of `l` on `freqs`, the phase unwrapped.
pub fn response(l: &LoopTransfer, freqs: &[f64]) -> Response {
    let mut r = Response { frequency_hz: freqs.to_vec(), ..Default::default() };
    let mut prev: Option<f64> = None;
    for &f in freqs {
        let v = l.at(f);
        r.gain_db.push(db(v));
        let mut p = wrapped(v);
        if let Some(q) = prev {
            p += 360.0 * ((q - p) / 360.0).round();
        }
        prev = Some(p);
        r.phase_deg.push(p);
    }
    r
}

/// Bisection of `g` (a sign change between `a` and `b`) in log frequency.
fn refine(g: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let ga = g(a);
    for _ in 0..50 {
        let m = (a * b).sqrt();
        if (g(m) > 0.0) == (ga > 0.0) { a = m } else { b = m }
    }
    (a * b).sqrt()
}

/// A slosh or bending mode's resonance band (see the module documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct Band {
    /// The open-loop mode's label.
    pub label: String,
    /// Damped frequency `Im λ / 2π`, Hz.
    pub frequency_hz: f64,
    /// Damping ratio.
    pub damping: f64,
}

impl Band {
    /// The band's ends, Hz.
    pub fn ends(&self) -> (f64, f64) {
        let w = (2.0 * self.damping.abs()).clamp(0.01, 0.1);
        (self.frequency_hz * (1.0 - w), self.frequency_hz * (1.0 + w))
    }
}

/// The margins of `l` on the grid `r`, with `bands` the slosh and bending
/// modes of the open loop.
pub fn margins(l: &LoopTransfer, r: &Response, bands: &[Band]) -> Margins {
    let f = &r.frequency_hz;
    let n = f.len();
    let mut m = Margins::default();
    let in_band = |x: f64| {
        bands.iter().any(|b| {
            let (lo, hi) = b.ends();
            x > lo && x < hi
        })
    };
    // gain crossovers (|L| falling through 1)
    let gain = |x: f64| db(l.at(x));
    let cross = (1..n).find(|&i| r.gain_db[i - 1] > 0.0 && r.gain_db[i] <= 0.0);
    if let Some(i) = cross {
        let fc = refine(&gain, f[i - 1], f[i]);
        m.crossover_hz = Some(fc);
        m.phase_margin_deg = Some(from_critical(wrapped(l.at(fc))));
    }
    // phase crossovers, on the unwrapped phase
    let crit = from_critical; // zero at −180° + k 360°
    let mut phase_cross = Vec::new();
    for i in 1..n {
        let (a, b) = (crit(r.phase_deg[i - 1]), crit(r.phase_deg[i]));
        // a sign change without a jump across the branch (|a − b| small)
        if (a > 0.0) != (b > 0.0) && (a - b).abs() < 180.0 {
            let g = |x: f64| crit(wrapped(l.at(x)));
            let fx = refine(&g, f[i - 1], f[i]);
            phase_cross.push(fx);
        }
    }
    if let Some(fc) = m.crossover_hz {
        if let Some(&fl) = phase_cross.iter().rev().find(|&&x| x < fc) {
            m.low_gain_margin_db = Some(gain(fl));
            m.low_gain_margin_hz = Some(fl);
        }
        // the rigid loop's: below the lowest slosh or bending band
        let first_band = bands.iter().map(|b| b.ends().0).fold(f64::INFINITY, f64::min);
        if let Some(&fh) = phase_cross.iter().find(|&&x| x > fc && x < first_band && !in_band(x)) {
            m.high_gain_margin_db = Some(-gain(fh));
            m.high_gain_margin_hz = Some(fh);
        }
    }
    for b in bands {
        let (lo, hi) = b.ends();
        let fs = grid(lo, hi, 101);
        let Some(i) = (0..fs.len()).max_by(|&x, &y| gain(fs[x]).total_cmp(&gain(fs[y]))) else {
            continue;
        };
        // golden-section refinement between the neighbours
        let (mut a, mut c) = (fs[i.saturating_sub(1)], fs[(i + 1).min(fs.len() - 1)]);
        let phi = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..60 {
            let (x1, x2) = (c - phi * (c - a), a + phi * (c - a));
            if gain(x1) > gain(x2) { c = x2 } else { a = x1 }
        }
        let fp = 0.5 * (a + c);
        let v = l.at(fp);
        let (g, p) = (db(v), wrapped(v));
        let (stabilization, margin) =
            if g < 0.0 { (Stabilization::Gain, -g) } else { (Stabilization::Phase, from_critical(p).abs()) };
        m.peaks.push(Peak {
            label: b.label.clone(),
            frequency_hz: fp,
            gain_db: g,
            phase_deg: p,
            stabilization,
            margin,
        });
    }
    m
}
