//! Wind: a profile against altitude with embedded discrete gusts.
//!
//! The wind is the air's velocity relative to the Earth, m/s, in the launch
//! site's NED frame (the direction the air moves *toward*: a wind of +5 m/s
//! east blows from the west); it has no vertical component. Both parts are
//! functions of altitude only, as design winds are (NASA-HDBK-1001 §2.3:
//! a synthetic profile with a discrete gust embedded in it; the vehicle
//! meets each altitude once, so the profile's shears and the gust become
//! time histories along the trajectory):
//!
//! * the profile interpolates its table linearly in altitude, constant
//!   beyond its ends;
//! * a gust adds the "1 − cosine" shape of MIL-F-8785C in altitude,
//!   `v(h) = (v_m/2)(1 − cos(2π (h − h_0)/λ))` for `h_0 ≤ h ≤ h_0 + λ`
//!   (zero outside), toward its direction.

use crate::table::locate;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// One point of the profile.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProfilePoint {
    /// Altitude above the ellipsoid, m.
    pub altitude: f64,
    /// Northward component, m/s.
    pub north: f64,
    /// Eastward component, m/s.
    pub east: f64,
}

/// A discrete gust, embedded in the profile at an altitude.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gust {
    /// Altitude where the gust starts, m.
    pub altitude: f64,
    /// Its whole thickness λ, m (the peak is at λ/2).
    pub length: f64,
    /// Peak speed v_m, m/s.
    pub speed: f64,
    /// Direction the air moves toward, degrees from north toward east.
    pub toward_deg: f64,
}

/// The wind field.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wind {
    /// Profile, by increasing altitude.
    pub profile: Vec<ProfilePoint>,
    /// Gusts.
    #[serde(default)]
    pub gusts: Vec<Gust>,
}

impl Gust {
    /// The gust's fraction of its peak at altitude `h`, m.
    pub fn shape(&self, h: f64) -> f64 {
        let x = (h - self.altitude) / self.length;
        if (0.0..=1.0).contains(&x) { 0.5 * (1.0 - (2.0 * std::f64::consts::PI * x).cos()) } else { 0.0 }
    }
}

impl Wind {
    /// Wind velocity (north, east, down), m/s, at altitude `altitude` (m).
    pub fn at(&self, altitude: f64) -> Vector3<f64> {
        let pts = &self.profile;
        let mut w = if pts.is_empty() {
            Vector3::zeros()
        } else {
            let (i, s) = locate(pts.len(), |k| pts[k].altitude, altitude);
            let (a, b) = (pts[i], pts[(i + 1).min(pts.len() - 1)]);
            Vector3::new(a.north + s * (b.north - a.north), a.east + s * (b.east - a.east), 0.0)
        };
        for g in &self.gusts {
            let v = g.speed * g.shape(altitude);
            let dir = g.toward_deg.to_radians();
            w += Vector3::new(v * dir.cos(), v * dir.sin(), 0.0);
        }
        w
    }

    /// The highest altitude at which the wind still changes, m: above it the
    /// profile holds its last value and no gust remains (the end of the
    /// excitation along an ascent). `None` for no wind at all.
    pub fn top(&self) -> Option<f64> {
        let profile = self.profile.last().map(|p| p.altitude);
        let gust = self.gusts.iter().map(|g| g.altitude + g.length).reduce(f64::max);
        match (profile, gust) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profile_interpolates_and_holds_its_ends() {
        let w = Wind {
            profile: vec![
                ProfilePoint { altitude: 0.0, north: 0.0, east: 2.0 },
                ProfilePoint { altitude: 1000.0, north: 10.0, east: 4.0 },
            ],
            gusts: vec![],
        };
        assert_eq!(w.at(500.0), Vector3::new(5.0, 3.0, 0.0));
        assert_eq!(w.at(-10.0), Vector3::new(0.0, 2.0, 0.0));
        assert_eq!(w.at(5000.0), Vector3::new(10.0, 4.0, 0.0));
        assert_eq!(w.top(), Some(1000.0));
    }

    #[test]
    fn gust_is_one_minus_cosine_in_altitude() {
        let w = Wind {
            profile: vec![],
            gusts: vec![Gust { altitude: 1000.0, length: 200.0, speed: 9.0, toward_deg: 90.0 }],
        };
        let east = |h: f64| w.at(h)[1];
        assert_eq!(east(999.0), 0.0);
        assert!((east(1050.0) - 4.5).abs() < 1e-12); // a quarter: half way up
        assert!((east(1100.0) - 9.0).abs() < 1e-12); // the peak at λ/2
        assert!((east(1150.0) - 4.5).abs() < 1e-12);
        assert!(east(1200.0).abs() < 1e-12 && east(1201.0) == 0.0);
        assert!(w.at(1100.0)[0].abs() < 1e-12);
        assert_eq!(w.top(), Some(1200.0));
        assert_eq!(Wind::default().top(), None);
    }
}
