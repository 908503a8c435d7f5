//! Values of one operation over the members of an index family, side by
//! side: what a large generated evaluation computes where its tape repeats
//! one operation for every bob, mode or link (`eom_symbolic::lower::lanes` finds
//! those operations).
//!
//! [`Lanes`] is four doubles with the arithmetic applied lane by lane: each
//! lane's result is the scalar operation's on that lane's operands, bit for
//! bit (IEEE-754 addition, subtraction, multiplication and division are
//! correctly rounded lane by lane; nothing is fused or reassociated), and a
//! scalar operand stands for the same value in every lane. The lanes are
//! a `wide` vector (one `ymm` register on x86-64-v3, two SSE2 registers
//! otherwise): plain arrays of doubles, which the optimizer
//! splits into scalars in a function of thousands of temporaries, came out
//! of it scalar again, and an array kept in memory spent the vector
//! instructions' gain on its loads and stores (docs/notes/speed-history.md, "Lanes").

use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};
use wide::f64x4;

/// Four values of one operation side by side, four members of a family
/// (see the module's documentation); a family of `n` members takes
/// `⌈n/4⌉` of them, lane `b` in lane `b % 4` of vector `b / 4`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lanes(pub f64x4);

impl Default for Lanes {
    fn default() -> Self {
        Lanes(f64x4::ZERO)
    }
}

impl Lanes {
    /// `x` in every lane.
    #[inline(always)]
    pub fn splat(x: f64) -> Self {
        Lanes(f64x4::splat(x))
    }

    /// The four lanes `x`.
    #[inline(always)]
    pub fn gather(x: [f64; 4]) -> Self {
        Lanes(f64x4::from_array(x))
    }

    /// Lane `b` (0 to 3).
    #[inline(always)]
    pub fn lane(&self, b: usize) -> f64 {
        self.0.as_array()[b]
    }

    /// `f` of each lane.
    #[inline(always)]
    pub fn map(self, f: impl Fn(f64) -> f64) -> Self {
        Lanes(f64x4::from_array(self.0.to_array().map(f)))
    }

    /// `f` of each lane of `self` and `other`.
    #[inline(always)]
    pub fn zip_map(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let (a, b) = (self.0.to_array(), other.0.to_array());
        Lanes(f64x4::from_array([f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2]), f(a[3], b[3])]))
    }
}

/// The sines and cosines of the lanes: [`crate::trig::sin_cos_array`]'s,
/// those of [`crate::trig::sin`] and [`crate::trig::cos`] bit for bit.
#[inline(always)]
pub fn sin_cos_lanes(x: Lanes) -> (Lanes, Lanes) {
    let (s, c) = crate::trig::sin_cos_array(x.0.to_array());
    (Lanes::gather(s), Lanes::gather(c))
}

// The binary operators between lanes, and between lanes and a scalar
// (either side, standing for every lane): `wide`'s vector operations, no
// loop for the optimizer to unroll (a generic array of vectors, looped
// over, made the launcher's model crate take 100 s to build instead of 8).
macro_rules! binary {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for Lanes {
            type Output = Lanes;
            #[inline(always)]
            fn $f(self, o: Lanes) -> Lanes {
                Lanes(self.0 $op o.0)
            }
        }
        impl $tr<f64> for Lanes {
            type Output = Lanes;
            #[inline(always)]
            fn $f(self, o: f64) -> Lanes {
                Lanes(self.0 $op f64x4::splat(o))
            }
        }
        impl $tr<Lanes> for f64 {
            type Output = Lanes;
            #[inline(always)]
            fn $f(self, o: Lanes) -> Lanes {
                Lanes(f64x4::splat(self) $op o.0)
            }
        }
    };
}

binary!(Add, add, +);
binary!(Sub, sub, -);
binary!(Mul, mul, *);
binary!(Div, div, /);

/// `−x` as `(−1) · x`: exact, the sign of zero flipped too (`0 − x` would
/// give `+0` for `x = +0`).
impl Neg for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn neg(self) -> Lanes {
        -1.0 * self
    }
}

impl<T> AddAssign<T> for Lanes
where
    Lanes: Add<T, Output = Lanes>,
{
    #[inline(always)]
    fn add_assign(&mut self, o: T) {
        *self = *self + o;
    }
}

impl<T> SubAssign<T> for Lanes
where
    Lanes: Sub<T, Output = Lanes>,
{
    #[inline(always)]
    fn sub_assign(&mut self, o: T) {
        *self = *self - o;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn bits(l: Lanes) -> [u64; 4] {
        std::array::from_fn(|b| l.lane(b).to_bits())
    }

    proptest! {
        /// Every operator is the scalar operation lane by lane, bit for
        /// bit, with a scalar on either side standing for every lane.
        #[test]
        fn lanes_are_the_scalar_operations(a in prop::array::uniform4(-1e3f64..1e3), b in prop::array::uniform4(-1e3f64..1e3), s in -1e3f64..1e3) {
            let (x, y) = (Lanes::gather(a), Lanes::gather(b));
            let lane = |f: &dyn Fn(f64, f64) -> f64| -> [u64; 4] { std::array::from_fn(|i| f(a[i], b[i]).to_bits()) };
            prop_assert_eq!(bits(x + y), lane(&|p, q| p + q));
            prop_assert_eq!(bits(x - y), lane(&|p, q| p - q));
            prop_assert_eq!(bits(x * y), lane(&|p, q| p * q));
            prop_assert_eq!(bits(x / y), lane(&|p, q| p / q));
            prop_assert_eq!(bits(-x), lane(&|p, _| -p));
            prop_assert_eq!(bits(s - x), lane(&|p, _| s - p));
            prop_assert_eq!(bits(x / s), lane(&|p, _| p / s));
            prop_assert_eq!(bits(2.5 * x + y * s), lane(&|p, q| 2.5 * p + q * s));
            prop_assert_eq!(bits(x.map(f64::sqrt)), lane(&|p, _| p.sqrt()));
            prop_assert_eq!(bits(x.zip_map(y, f64::atan2)), lane(&|p, q| p.atan2(q)));
            let mut acc = Lanes::splat(s);
            acc += x;
            acc -= 3.0 * y;
            prop_assert_eq!(bits(acc), lane(&|p, q| s + p - 3.0 * q));
            let (sn, cs) = sin_cos_lanes(x * 1e-3);
            prop_assert_eq!(bits(sn), std::array::from_fn(|i| crate::trig::sin(a[i] * 1e-3).to_bits()));
            prop_assert_eq!(bits(cs), std::array::from_fn(|i| crate::trig::cos(a[i] * 1e-3).to_bits()));
        }
    }

    /// Negation flips the sign of zero, as the scalar `-x` does.
    #[test]
    fn negation_keeps_the_sign_of_zero() {
        let n = -Lanes::gather([0.0, -0.0, 1.5, f64::INFINITY]);
        for (b, want) in [-0.0f64, 0.0, -1.5, f64::NEG_INFINITY].iter().enumerate() {
            assert_eq!(n.lane(b).to_bits(), want.to_bits());
        }
    }
}
