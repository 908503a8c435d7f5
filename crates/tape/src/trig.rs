//! Sine and cosine for the equations of motion: a polynomial kernel on
//! `|x| ≤ π/4`, the platform's `sin`/`cos` beyond.
//!
//! The coordinates that enter trigonometric functions in eom's models are
//! mostly small angles (slosh pendulums, link angles near equilibrium,
//! bending slopes), and the platform's functions spend most of their time
//! classifying the argument and reducing it, which a small argument does
//! not need. On `|x| ≤ π/4` no reduction is needed, and the minimax
//! polynomials below (the coefficients of fdlibm's `__kernel_sin` and
//! `__kernel_cos`, Sun Microsystems 1993, as in FreeBSD's `k_sin.c` and
//! `k_cos.c`; fdlibm documents their error as below one ulp) are a dozen
//! multiply-adds. The tests compare them with the platform's functions:
//! within one ulp on the kernel's interval and for small angles, the
//! platform's own values beyond it. Measured (`cargo bench --bench rhs`,
//! docs/notes/speed-history.md): the 4-link cart's evaluation 78 → 54 ns, the 8-link
//! cart's 194 → 145 ns. No crate offers such a scalar `f64` kernel on
//! stable Rust (`libm` is fdlibm with its argument reduction; SLEEF's Rust
//! port needs nightly SIMD), hence this file.
//!
//! Generated code and the tape interpreter ([`crate::Func::apply`]) both
//! call these, so compiled and interpreted equations stay the same
//! arithmetic.

/// The kernel's bound: the double nearest π/4.
const PI_4: f64 = std::f64::consts::FRAC_PI_4;

/// 2⁻²⁷: below it `x³/6` is under half an ulp of `x`.
const TINY: f64 = 7.450580596923828e-9;

/// `sin x ≈ x + x³ (S1 + x² (S2 + … + x² S6))` on `|x| ≤ π/4`.
const S: [f64; 6] = [
    -0.16666666666666632,
    0.00833333333332249,
    -0.0001984126982985795,
    2.7557313707070068e-06,
    -2.5050760253406863e-08,
    1.58969099521155e-10,
];

/// `cos x ≈ 1 − x²/2 + x⁴ (C1 + x² (C2 + … + x² C6))` on `|x| ≤ π/4`.
const C: [f64; 6] = [
    0.0416666666666666,
    -0.001388888888887411,
    2.480158728947673e-05,
    -2.7557314351390663e-07,
    2.087572321298175e-09,
    -1.1359647557788195e-11,
];

/// Sine of `x` (radians): the kernel on `|x| ≤ π/4`, `f64::sin` beyond
/// (and for NaN and infinities, which it maps to NaN).
#[inline]
pub fn sin(x: f64) -> f64 {
    if x.abs() <= PI_4 { sin_kernel(x) } else { platform_sin(x) }
}

/// [`sin`] on the kernel's interval `|x| ≤ π/4`.
#[inline(always)]
fn sin_kernel(x: f64) -> f64 {
    let z = x * x;
    let r = S[1] + z * (S[2] + z * (S[3] + z * (S[4] + z * S[5])));
    let p = x + z * x * (S[0] + z * r);
    // below 2⁻²⁷, sin x = x to rounding, and the sign of zero kept
    if x.abs() < TINY { x } else { p }
}

/// `f64::sin`, out of line: a call on the rare path keeps the inlined
/// kernel's callers free of the spills a call site costs.
#[cold]
#[inline(never)]
fn platform_sin(x: f64) -> f64 {
    x.sin()
}

/// `f64::cos`, out of line (see [`platform_sin`]).
#[cold]
#[inline(never)]
fn platform_cos(x: f64) -> f64 {
    x.cos()
}

/// Cosine of `x` (radians): the kernel on `|x| ≤ π/4`, `f64::cos` beyond.
///
/// The kernel forms `1 − x²/2` as `w = 1 − x²/2` plus the rounding error
/// of that subtraction, `(1 − w) − x²/2`, so that the result keeps its last
/// bit where `x²/2` is not small (fdlibm's `k_cos.c`).
#[inline]
pub fn cos(x: f64) -> f64 {
    if x.abs() <= PI_4 { cos_kernel(x) } else { platform_cos(x) }
}

/// [`cos`] on the kernel's interval `|x| ≤ π/4`.
#[inline(always)]
fn cos_kernel(x: f64) -> f64 {
    let z = x * x;
    let r = z * (C[0] + z * (C[1] + z * (C[2] + z * (C[3] + z * (C[4] + z * C[5])))));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + z * r)
}

/// `(sin x, cos x)`, the values of [`sin`] and [`cos`], in one call that
/// is not inlined: what large generated functions call (one call an angle
/// where two inlined kernels would cost them spills).
#[inline(never)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    (sin(x), cos(x))
}

/// The sines and the cosines of `K` angles, the values of [`sin`] and
/// [`cos`] bit for bit: when every angle is on the kernel's interval the
/// lanes' polynomials are evaluated side by side, which the compiler packs
/// two lanes an instruction (each lane's operations are the scalar
/// kernel's, in the same order; no fused multiply-add, no reassociation);
/// otherwise angle by angle. What a generated function calls, inlined, for
/// the angles that are coordinates, a few at a time (`K` calls of
/// [`sin_cos`] before, each with the spills of a call; out of line, the
/// arrays went through memory and the 8-link cart's accelerations took
/// 210 to 260 ns from one build to another, docs/notes/speed-history.md).
#[inline(always)]
pub fn sin_cos_array<const K: usize>(x: [f64; K]) -> ([f64; K], [f64; K]) {
    let (mut s, mut c) = ([0.0; K], [0.0; K]);
    if x.iter().all(|v| v.abs() <= PI_4) {
        for (s, &x) in s.iter_mut().zip(&x) {
            *s = sin_kernel(x);
        }
        for (c, &x) in c.iter_mut().zip(&x) {
            *c = cos_kernel(x);
        }
    } else {
        for ((s, c), &x) in s.iter_mut().zip(c.iter_mut()).zip(&x) {
            (*s, *c) = (sin(x), cos(x));
        }
    }
    (s, c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Distance in units in the last place between `a` and the reference
    /// `b` (the spacing of doubles at `b`).
    fn ulps(a: f64, b: f64) -> f64 {
        let spacing = f64::from_bits(b.abs().to_bits() + 1) - b.abs();
        (a - b).abs() / spacing
    }

    #[test]
    fn exact_points_and_the_kernel_bounds() {
        assert_eq!(sin(0.0).to_bits(), 0.0f64.to_bits());
        assert_eq!(sin(-0.0).to_bits(), (-0.0f64).to_bits());
        assert_eq!(cos(0.0), 1.0);
        // sin x = x and cos x = 1 to rounding for |x| < 2⁻²⁷
        for x in [1e-300, 1e-20, 7.0e-9, -3.0e-9] {
            assert_eq!(sin(x), x);
            assert_eq!(cos(x), 1.0);
        }
        // both sides of π/4, where the kernel hands over to the platform
        let edge = PI_4;
        for x in [edge, f64::from_bits(edge.to_bits() - 1), f64::from_bits(edge.to_bits() + 1), -edge] {
            assert!(ulps(sin(x), x.sin()) <= 1.0, "sin {x}");
            assert!(ulps(cos(x), x.cos()) <= 1.0, "cos {x}");
        }
        // sin²+cos² = 1 and the half-angle value at π/4: √2/2
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!((sin(edge) - h).abs() <= 2.0 * f64::EPSILON);
        assert!((cos(edge) - h).abs() <= 2.0 * f64::EPSILON);
    }

    #[test]
    fn not_finite_arguments_give_nan() {
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(sin(x).is_nan() && cos(x).is_nan(), "{x}");
            let (s, c) = sin_cos_array([0.1, x, -0.2]);
            assert!(s[1].is_nan() && c[1].is_nan(), "{x}");
            assert_eq!((s[0], c[2]), (sin(0.1), cos(-0.2)));
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(20_000))]

        /// Within one ulp of the platform's (correctly rounded to within
        /// half an ulp in glibc) on the kernel's interval.
        #[test]
        fn within_one_ulp_on_the_kernel(x in -PI_4..=PI_4) {
            prop_assert!(ulps(sin(x), x.sin()) <= 1.0, "sin {} = {} vs {}", x, sin(x), x.sin());
            prop_assert!(ulps(cos(x), x.cos()) <= 1.0, "cos {} = {} vs {}", x, cos(x), x.cos());
        }

        /// Small angles, where relative accuracy matters most (slosh and
        /// bending coordinates are 10⁻⁶ to 10⁻¹ rad).
        #[test]
        fn within_one_ulp_for_small_angles(e in -20.0f64..0.0, s in prop::bool::ANY) {
            let x = if s { 10f64.powf(e) } else { -(10f64.powf(e)) };
            prop_assert!(ulps(sin(x), x.sin()) <= 1.0, "sin {}", x);
            prop_assert!(ulps(cos(x), x.cos()) <= 1.0, "cos {}", x);
        }

        /// `sin_cos` is the pair of `sin` and `cos`, bit for bit.
        #[test]
        fn sin_cos_is_the_pair(x in -10.0f64..10.0) {
            let (s, c) = sin_cos(x);
            prop_assert_eq!((s.to_bits(), c.to_bits()), (sin(x).to_bits(), cos(x).to_bits()));
        }

        /// `sin_cos_array` is `sin` and `cos` lane by lane, bit for bit:
        /// every lane on the kernel's interval (small angles, zeros of
        /// both signs, angles near π/4), and lanes beyond it mixed in.
        #[test]
        fn sin_cos_array_is_the_lanes(
            x in prop::array::uniform5(prop_oneof![
                -PI_4..=PI_4,
                (-20.0f64..0.0).prop_map(|e| 10f64.powf(e)),
                Just(0.0),
                Just(-0.0),
                Just(PI_4),
                -10.0f64..10.0,
            ])
        ) {
            let bits = |v: [f64; 5]| v.map(f64::to_bits);
            let (s, c) = sin_cos_array(x);
            prop_assert_eq!(bits(s), bits(x.map(sin)));
            prop_assert_eq!(bits(c), bits(x.map(cos)));
            let (s2, c2) = sin_cos_array([x[0], x[1]]);
            prop_assert_eq!((s2[1].to_bits(), c2[1].to_bits()), (sin(x[1]).to_bits(), cos(x[1]).to_bits()));
            prop_assert_eq!((s2[0].to_bits(), c2[0].to_bits()), (sin(x[0]).to_bits(), cos(x[0]).to_bits()));
        }

        /// Beyond the kernel the platform's values, bit for bit.
        #[test]
        fn the_platform_beyond(x in -1e6f64..1e6) {
            prop_assume!(x.abs() > PI_4);
            prop_assert_eq!(sin(x).to_bits(), x.sin().to_bits());
            prop_assert_eq!(cos(x).to_bits(), x.cos().to_bits());
        }
    }
}
