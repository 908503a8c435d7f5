//! Bending mode shapes along the vehicle, the same in both planes: a
//! free–free uniform beam's (the default), or a structural model's table
//! of shapes and slopes at stations ([`Mode::table`]).
//!
//! `φ_i(X) = cosh βx + cos βx − σ_i (sinh βx + sin βx)`, `x = X/ℓ`, `β = (βℓ)_i`,
//! `σ_i = (cosh β − cos β)/(sinh β − sin β)`, with `cos β cosh β = 1`
//! (βℓ = 4.730041, 7.853205, 10.995608, ...). So normalized, `∫₀^ℓ φ² dX = ℓ`,
//! `|φ| = 2` at both free ends, and for a uniform beam of mass M the modal
//! mass is `∫ φ² dm = M`. `X` is measured from the aft end, m; `φ` is the
//! lateral displacement per unit modal coordinate (η in metres at the ends'
//! scale), dimensionless, and `φ′ = dφ/dX`, 1/m.

/// `βℓ` of the first free–free modes (roots of `cos β cosh β = 1`).
pub const BETA_L: [f64; 3] = [4.730_040_744_862_704, 7.853_204_624_095_838, 10.995_607_838_001_67];

/// `βℓ` of free–free mode `i` (from 0): [`BETA_L`], and past it the root
/// of `cos β cosh β = 1` near `(2i + 3) π/2` by Newton's method (the
/// roots approach those values as `2 (−1)ⁱ e^{−β}`).
pub fn beta_l(i: usize) -> f64 {
    if let Some(b) = BETA_L.get(i) {
        return *b;
    }
    let mut b = (2 * i + 3) as f64 * std::f64::consts::FRAC_PI_2;
    for _ in 0..8 {
        // f = cos β − 1/cosh β, a form without overflow: f′ = −sin β + tanh β / cosh β
        let f = b.cos() - 1.0 / b.cosh();
        let df = -b.sin() + b.tanh() / b.cosh();
        b -= f / df;
    }
    b
}

/// One bending mode along the vehicle.
#[derive(Clone, Debug, PartialEq)]
pub enum Mode {
    /// A free–free uniform beam of length `length`, m.
    FreeFree {
        /// `βℓ`.
        beta: f64,
        /// `σ = (cosh β − cos β)/(sinh β − sin β)`.
        sigma: f64,
        /// Length, m.
        length: f64,
    },
    /// A table of shapes and slopes at stations, interpolated by cubic
    /// Hermite polynomials between them ([`Mode::table`]).
    Table {
        /// Stations `X`, m from the aft end, increasing.
        stations: Vec<f64>,
        /// `φ` at the stations.
        shape: Vec<f64>,
        /// `φ′` at the stations, 1/m.
        slope: Vec<f64>,
    },
}

impl Mode {
    /// Mode `i` (from 0) of a free–free beam of length `length`, m.
    pub fn free_free(i: usize, length: f64) -> Mode {
        let b = beta_l(i);
        Mode::FreeFree { beta: b, sigma: (b.cosh() - b.cos()) / (b.sinh() - b.sin()), length }
    }

    /// A mode from a structural model's table: `shape` (φ) and `slope`
    /// (φ′, 1/m) at `stations` (m from the aft end, increasing, at least
    /// two). Between stations `X_k`, `X_{k+1}` (`h` apart, `t = (X − X_k)/h`)
    /// the cubic Hermite polynomial of the values and slopes at both ends,
    /// `φ = h₀₀ φ_k + h h₁₀ φ′_k + h₀₁ φ_{k+1} + h h₁₁ φ′_{k+1}` with
    /// `h₀₀ = 2t³ − 3t² + 1`, `h₁₀ = t³ − 2t² + t`, `h₀₁ = −2t³ + 3t²`,
    /// `h₁₁ = t³ − t²`: continuous in value and slope, its curvature
    /// piecewise linear, exact for a cubic; beyond the end stations the end
    /// value and slope continue linearly. The caller checks the table.
    pub fn table(stations: Vec<f64>, shape: Vec<f64>, slope: Vec<f64>) -> Mode {
        Mode::Table { stations, shape, slope }
    }

    /// `(φ, φ′, φ″)` at `X`.
    pub(crate) fn all(&self, x: f64) -> (f64, f64, f64) {
        match self {
            Mode::FreeFree { beta, sigma, length } => {
                let (sh, ch, sn, cs) = Self::functions(*beta, *length, x);
                let k = beta / length;
                (ch + cs - sigma * (sh + sn), k * (sh - sn - sigma * (ch + cs)), k * k * (ch - cs - sigma * (sh - sn)))
            }
            Mode::Table { stations, shape, slope } => {
                let n = stations.len();
                if x <= stations[0] {
                    return (shape[0] + slope[0] * (x - stations[0]), slope[0], 0.0);
                }
                if x >= stations[n - 1] {
                    return (shape[n - 1] + slope[n - 1] * (x - stations[n - 1]), slope[n - 1], 0.0);
                }
                let k = stations.partition_point(|&s| s <= x).clamp(1, n - 1) - 1;
                let h = stations[k + 1] - stations[k];
                let t = (x - stations[k]) / h;
                let (y0, y1, m0, m1) = (shape[k], shape[k + 1], slope[k], slope[k + 1]);
                let (t2, t3) = (t * t, t * t * t);
                let value = (2.0 * t3 - 3.0 * t2 + 1.0) * y0
                    + h * (t3 - 2.0 * t2 + t) * m0
                    + (-2.0 * t3 + 3.0 * t2) * y1
                    + h * (t3 - t2) * m1;
                let d1 =
                    (6.0 * t2 - 6.0 * t) * (y0 - y1) / h + (3.0 * t2 - 4.0 * t + 1.0) * m0 + (3.0 * t2 - 2.0 * t) * m1;
                let d2 = (12.0 * t - 6.0) * (y0 - y1) / (h * h) + ((6.0 * t - 4.0) * m0 + (6.0 * t - 2.0) * m1) / h;
                (value, d1, d2)
            }
        }
    }

    /// `φ(X)`.
    pub fn shape(&self, x: f64) -> f64 {
        self.all(x).0
    }

    /// `φ′(X)`, 1/m.
    pub fn slope(&self, x: f64) -> f64 {
        self.all(x).1
    }

    /// `φ″(X)`, 1/m².
    pub fn curvature(&self, x: f64) -> f64 {
        self.all(x).2
    }

    /// `sinh s, cosh s, sin s, cos s` at `s = βX/ℓ`, from one exponential
    /// and one `sin_cos` (the flight evaluates the shapes at every hinge
    /// in every evaluation). `0 ≤ s ≤ βℓ < 11` on the beam, where
    /// `(eˢ − e⁻ˢ)/2` loses nothing that matters beside `cos s ≈ 1`.
    fn functions(beta: f64, length: f64, x: f64) -> (f64, f64, f64, f64) {
        let s = beta * x / length;
        let e = s.exp();
        let r = 1.0 / e;
        let (sn, cs) = s.sin_cos();
        (0.5 * (e - r), 0.5 * (e + r), sn, cs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Simpson's rule for `∫₀ˡ f` with 2000 panels.
    fn simpson(l: f64, f: impl Fn(f64) -> f64) -> f64 {
        let n = 2000;
        let h = l / n as f64;
        let w = |k: usize| {
            if k == 0 || k == n {
                1.0
            } else if k % 2 == 1 {
                4.0
            } else {
                2.0
            }
        };
        (0..=n).map(|k| w(k) * f(k as f64 * h)).sum::<f64>() * h / 3.0
    }

    #[test]
    fn roots_ends_and_normalization() {
        for (i, &b) in BETA_L.iter().enumerate() {
            assert!((b.cos() * b.cosh() - 1.0).abs() < 1e-9 * b.cosh(), "root {i}");
            let m = Mode::free_free(i, 22.0);
            assert!((m.shape(0.0) - 2.0).abs() < 1e-9);
            assert!((m.shape(22.0).abs() - 2.0).abs() < 1e-6, "{}", m.shape(22.0));
            // ∫ φ² dX = ℓ
            let s = simpson(22.0, |x| m.shape(x).powi(2));
            assert!((s - 22.0).abs() < 1e-6, "{s}");
            // free ends: zero bending moment, φ″ = 0 (central difference)
            let d2 = |x: f64| (m.shape(x + 1e-3) - 2.0 * m.shape(x) + m.shape(x - 1e-3)) / 1e-6;
            assert!(d2(1e-3).abs() < 1e-2 * (b / 22.0).powi(2) * 2.0);
            // slope against the shape's central difference
            let x = 7.3;
            let fd = (m.shape(x + 1e-5) - m.shape(x - 1e-5)) / 2e-5;
            assert!((m.slope(x) - fd).abs() < 1e-7, "{} vs {fd}", m.slope(x));
        }
    }

    #[test]
    fn slope_and_curvature_are_the_derivatives_of_the_shape() {
        // Central differences, h = 1e-4 m. Their error: truncation
        // h²/6 |f‴| with |φ⁽ⁿ⁾| ≤ 2 (β/ℓ)ⁿ, and rounding 2 ε C / h, where
        // C = cosh β (times β/ℓ for the slope) is the size of the terms
        // that cancel in φ at the far end.
        let h = 1e-4;
        for (i, beta) in BETA_L.iter().enumerate() {
            let m = Mode::free_free(i, 18.0);
            let k = beta / 18.0;
            let c = beta.cosh();
            let bound = |n: i32| h * h / 3.0 * k.powi(n + 2) + 2.0 * f64::EPSILON * c * k.powi(n - 1) / h;
            for x in [0.0, 2.5, 7.1, 12.0, 18.0] {
                let ds = (m.shape(x + h) - m.shape(x - h)) / (2.0 * h);
                let dd = (m.slope(x + h) - m.slope(x - h)) / (2.0 * h);
                assert!((m.slope(x) - ds).abs() < bound(1), "mode {i} slope at {x}: {} vs {ds}", m.slope(x));
                assert!(
                    (m.curvature(x) - dd).abs() < bound(2),
                    "mode {i} curvature at {x}: {} vs {dd}",
                    m.curvature(x)
                );
            }
        }
    }

    #[test]
    fn modes_are_orthogonal() {
        let (a, b) = (Mode::free_free(0, 10.0), Mode::free_free(1, 10.0));
        let s = simpson(10.0, |x| a.shape(x) * b.shape(x));
        assert!(s.abs() < 1e-8, "{s}");
    }

    /// Modes past the tabulated roots: each a root of `cos β cosh β = 1`,
    /// distinct, and orthogonal to the first.
    #[test]
    fn higher_modes_have_their_own_roots() {
        let mut last = 0.0;
        for i in 0..8 {
            let b = beta_l(i);
            assert!((b.cos() * b.cosh() - 1.0).abs() < 1e-8 * b.cosh(), "root {i}: {b}");
            assert!(b > last + 3.0, "root {i} {b} after {last}");
            last = b;
        }
        let (a, m) = (Mode::free_free(0, 10.0), Mode::free_free(5, 10.0));
        assert!(simpson(10.0, |x| a.shape(x) * m.shape(x)).abs() < 1e-6);
    }

    /// A table sampled from a smooth mode: exact at the stations, within
    /// the cubic Hermite error `h⁴ max|φ⁗| / 384` between them (slope
    /// `h³ max|φ⁗| / 72`, curvature `h² max|φ⁗| / 12`, bounds of the
    /// interpolant's derivatives written with a margin), and a cubic
    /// exactly.
    #[test]
    fn a_table_interpolates_its_mode() {
        let beam = Mode::free_free(1, 22.0);
        let stations: Vec<f64> = (0..=44).map(|k| k as f64 * 0.5).collect();
        let t = Mode::table(
            stations.clone(),
            stations.iter().map(|&x| beam.shape(x)).collect(),
            stations.iter().map(|&x| beam.slope(x)).collect(),
        );
        let h = 0.5f64;
        let k4 = 2.0 * (BETA_L[1] / 22.0).powi(4); // |φ⁗| ≤ 2 (β/ℓ)⁴
        for i in 0..=440 {
            let x = i as f64 * 0.05;
            assert!((t.shape(x) - beam.shape(x)).abs() <= h.powi(4) * k4 / 384.0 * 1.01 + 1e-15, "shape at {x}");
            assert!((t.slope(x) - beam.slope(x)).abs() <= h.powi(3) * k4 / 72.0 * 1.5, "slope at {x}");
            assert!((t.curvature(x) - beam.curvature(x)).abs() <= h * h * k4 / 12.0 * 2.0, "curvature at {x}");
        }
        let cubic = |x: f64| 0.1 * x * x * x - x * x + 2.0;
        let d = |x: f64| 0.3 * x * x - 2.0 * x;
        let c =
            Mode::table(vec![0.0, 1.5, 4.0], vec![cubic(0.0), cubic(1.5), cubic(4.0)], vec![d(0.0), d(1.5), d(4.0)]);
        for x in [0.3, 1.5, 2.2, 3.9] {
            assert!((c.shape(x) - cubic(x)).abs() < 1e-12 && (c.slope(x) - d(x)).abs() < 1e-12, "{x}");
            assert!((c.curvature(x) - (0.6 * x - 2.0)).abs() < 1e-11, "{x}");
        }
    }
}
