//! Bending mode shapes of a free–free uniform beam, used for the launcher's
//! lateral bending in both planes.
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

/// One mode of a beam of length `length`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mode {
    beta: f64,
    sigma: f64,
    length: f64,
}

impl Mode {
    /// Mode `i` (from 0) of a free–free beam of length `length`, m.
    pub fn free_free(i: usize, length: f64) -> Mode {
        let b = BETA_L[i.min(BETA_L.len() - 1)];
        Mode { beta: b, sigma: (b.cosh() - b.cos()) / (b.sinh() - b.sin()), length }
    }

    /// `φ(X)`.
    pub fn shape(&self, x: f64) -> f64 {
        let (sh, ch, sn, cs) = self.functions(x);
        ch + cs - self.sigma * (sh + sn)
    }

    /// `φ′(X)`, 1/m.
    pub fn slope(&self, x: f64) -> f64 {
        let (sh, ch, sn, cs) = self.functions(x);
        self.beta / self.length * (sh - sn - self.sigma * (ch + cs))
    }

    /// `φ″(X)`, 1/m².
    pub fn curvature(&self, x: f64) -> f64 {
        let (sh, ch, sn, cs) = self.functions(x);
        (self.beta / self.length).powi(2) * (ch - cs - self.sigma * (sh - sn))
    }

    /// `sinh s, cosh s, sin s, cos s` at `s = βX/ℓ`, from one exponential
    /// and one `sin_cos` (the flight evaluates the shapes at every hinge
    /// in every evaluation). `0 ≤ s ≤ βℓ < 11` on the beam, where
    /// `(eˢ − e⁻ˢ)/2` loses nothing that matters beside `cos s ≈ 1`.
    fn functions(&self, x: f64) -> (f64, f64, f64, f64) {
        let s = self.beta * x / self.length;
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
}
