//! Numeric exponents: how a power `x^k` is computed, decided once from
//! `k` (the same arithmetic in the tape's evaluation and in generated
//! code).

use crate::num::Num;

/// How a factor's exponent is applied, decided once from the exponent
/// (also [`pow_num`]'s arithmetic, and the JIT's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Power {
    /// `x`.
    One,
    /// `x·x`.
    Square,
    /// `1/x`.
    Inverse,
    /// `x.powi(n)`.
    Int(i32),
    /// `√x`.
    Sqrt,
    /// `1/√x`.
    InverseSqrt,
    /// `(√x)^n`, the exponent `n/2`.
    HalfInt(i32),
    /// `x.powf(k)`.
    Real(f64),
}

impl Power {
    /// The class of exponent `k`.
    pub fn of(k: Num) -> Power {
        if let Some(n) = k.as_int() {
            return match n {
                1 => Power::One,
                2 => Power::Square,
                -1 => Power::Inverse,
                _ => Power::Int(n as i32),
            };
        }
        if k == Num::rat(1, 2) {
            return Power::Sqrt;
        }
        if k == Num::rat(-1, 2) {
            return Power::InverseSqrt;
        }
        if let Num::Rat(n, 2) = k {
            return Power::HalfInt(n as i32);
        }
        Power::Real(k.to_f64())
    }

    /// `x^k`.
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Power::One => x,
            Power::Square => x * x,
            Power::Inverse => 1.0 / x,
            Power::Int(n) => x.powi(n),
            Power::Sqrt => x.sqrt(),
            Power::InverseSqrt => 1.0 / x.sqrt(),
            Power::HalfInt(n) => x.sqrt().powi(n),
            Power::Real(k) => x.powf(k),
        }
    }
}

/// `x^k` for a numeric exponent, the way generated code computes it:
/// integer powers by `powi` (`x`, `x·x` and `1/x` for 1, 2 and −1), halves
/// by `sqrt`, the rest by `powf` (the classification of
/// [`crate::program`]'s factors, here for one value).
pub fn pow_num(x: f64, k: Num) -> f64 {
    Power::of(k).apply(x)
}
