//! One bending mode along the flight: its shape, frequency and generalized
//! mass at fills (flight times at which a structural model was solved),
//! linear in time between them and held beyond.
//!
//! With fills `t_a < t_b` and `s = (t − t_a)/(t_b − t_a)`:
//! `φ(X, t) = (1 − s) φ_a(X) + s φ_b(X)`, so `∂φ/∂t = (φ_b − φ_a)/(t_b − t_a)`
//! (and `∂²φ/∂t² = 0`), and likewise the slope and curvature; the
//! frequency `ω(t)` and the generalized mass `M(t)` are interpolated the
//! same way. A mode with one fill does not change. Its shapes at two
//! fills must be normalized alike (the same sign and scale at a station)
//! for the blend to be a mode: a structural model's eigenvectors are
//! normalized each on its own, so a table's rows are scaled to the same
//! end value (`scenarios/examples/tools/bending_modes.py` does so).
//!
//! The launcher model takes the mode's mass, frequency and shapes at the
//! hinges as constants frozen at each time (the paper's Eqs. 13–15 with
//! constant `M`, `ω`, `Φ`): the terms in `Ṁ η̇`, `Φ̇ η` and the fill's
//! `∂φ/∂t η` in the structure's kinetic energy are left out, small
//! against `M ω² η` while a fill changes over tens of seconds. The time
//! rates serve the schedule's interpolation of the hinges' shapes
//! ([`crate::sim`]).

use super::beam::Mode;
use crate::table::locate;

/// The mode at one fill.
#[derive(Clone, Debug, PartialEq)]
pub struct Fill {
    /// Flight time, s.
    pub time: f64,
    /// Its shape along the vehicle.
    pub mode: Mode,
    /// Natural frequency, rad/s.
    pub frequency: f64,
    /// Generalized mass `∫ φ² dm`, kg (`None`: the vehicle's mass, the
    /// uniform beam's; given at every fill or at none).
    pub mass: Option<f64>,
}

/// The shape of a mode at `(t, X)` and its time rates.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Local {
    /// `φ`.
    pub shape: f64,
    /// `φ′ = ∂φ/∂X`, 1/m.
    pub slope: f64,
    /// `φ″`, 1/m².
    pub curvature: f64,
    /// `∂φ/∂t`, 1/s.
    pub shape_rate: f64,
    /// `∂φ′/∂t`, 1/(m s).
    pub slope_rate: f64,
}

/// A bending mode along the flight (see the module documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct BendingMode {
    fills: Vec<Fill>,
}

impl BendingMode {
    /// A mode at fills of increasing time (at least one).
    pub fn new(fills: Vec<Fill>) -> BendingMode {
        assert!(!fills.is_empty(), "a bending mode has at least one fill");
        BendingMode { fills }
    }

    /// A mode that does not change along the flight.
    pub fn fixed(mode: Mode, frequency: f64, mass: Option<f64>) -> BendingMode {
        BendingMode::new(vec![Fill { time: 0.0, mode, frequency, mass }])
    }

    /// Whether it is the same at every time (one fill).
    pub fn is_fixed(&self) -> bool {
        self.fills.len() == 1
    }

    /// The fills `a`, `b` about `t`, the weight `s` of `b` and `ds/dt`.
    fn span(&self, t: f64) -> (&Fill, &Fill, f64, f64) {
        let f = &self.fills;
        let (i, s) = locate(f.len(), |k| f[k].time, t);
        match f.get(i + 1) {
            Some(b) if s > 0.0 || (t >= f[i].time && t < b.time) => (&f[i], b, s, 1.0 / (b.time - f[i].time)),
            _ => (&f[i], &f[i], 0.0, 0.0),
        }
    }

    /// `φ`, its slope and curvature at `X` (m from the aft end) and time
    /// `t` (s), with their time rates.
    pub fn at(&self, t: f64, x: f64) -> Local {
        let (a, b, s, ds) = self.span(t);
        let (pa, pb) = (a.mode.all(x), b.mode.all(x));
        let mix = |u: f64, v: f64| u + s * (v - u); // exactly u where v = u
        Local {
            shape: mix(pa.0, pb.0),
            slope: mix(pa.1, pb.1),
            curvature: mix(pa.2, pb.2),
            shape_rate: (pb.0 - pa.0) * ds,
            slope_rate: (pb.1 - pa.1) * ds,
        }
    }

    /// `φ(X)` at time `t`.
    pub fn shape(&self, t: f64, x: f64) -> f64 {
        self.at(t, x).shape
    }

    /// The natural frequency at `t`, rad/s.
    pub fn frequency(&self, t: f64) -> f64 {
        let (a, b, s, _) = self.span(t);
        a.frequency + s * (b.frequency - a.frequency)
    }

    /// The generalized mass at `t`, kg, or `total` (the vehicle's mass,
    /// kg) where the fills give none.
    pub fn mass(&self, t: f64, total: f64) -> f64 {
        let (a, b, s, _) = self.span(t);
        match (a.mass, b.mass) {
            (Some(x), Some(y)) => x + s * (y - x),
            _ => total,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two_fills() -> BendingMode {
        let st = vec![0.0, 10.0, 20.0];
        let a = Mode::table(st.clone(), vec![2.0, -1.0, 2.0], vec![-0.4, 0.0, 0.4]);
        let b = Mode::table(st, vec![2.0, -0.5, 1.0], vec![-0.3, 0.1, 0.2]);
        BendingMode::new(vec![
            Fill { time: 10.0, mode: a, frequency: 20.0, mass: Some(3.0e4) },
            Fill { time: 50.0, mode: b, frequency: 30.0, mass: Some(1.0e4) },
        ])
    }

    /// Linear in time between the fills, held beyond; the time rates are
    /// the central differences of the values (exact for a linear blend).
    #[test]
    fn fills_blend_linearly_with_their_rates() {
        let m = two_fills();
        assert_eq!(m.frequency(0.0), 20.0);
        assert_eq!(m.frequency(30.0), 25.0);
        assert_eq!(m.frequency(60.0), 30.0);
        assert_eq!(m.mass(20.0, 0.0), 2.5e4);
        // at X = 10 m the shape goes from −1 to −0.5 over 40 s
        assert!((m.shape(30.0, 10.0) + 0.75).abs() < 1e-15);
        for (t, x) in [(12.0, 3.0), (30.0, 10.0), (49.0, 17.5)] {
            let h = 1e-3;
            let (p, q, l) = (m.at(t + h, x), m.at(t - h, x), m.at(t, x));
            assert!((l.shape_rate - (p.shape - q.shape) / (2.0 * h)).abs() < 1e-12, "{t} {x}");
            assert!((l.slope_rate - (p.slope - q.slope) / (2.0 * h)).abs() < 1e-12, "{t} {x}");
        }
        assert_eq!(m.at(5.0, 10.0).shape_rate, 0.0);
        assert_eq!(m.at(55.0, 10.0).shape_rate, 0.0);
        let fixed = BendingMode::fixed(Mode::free_free(0, 22.0), 19.0, None);
        assert!(fixed.is_fixed() && fixed.at(7.0, 3.0).shape_rate == 0.0 && fixed.mass(7.0, 123.0) == 123.0);
        assert_eq!(fixed.shape(7.0, 3.0), Mode::free_free(0, 22.0).shape(3.0));
    }
}
