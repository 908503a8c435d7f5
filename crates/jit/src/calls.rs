//! The functions generated code calls: the elementary functions of the
//! model language and the powers, each the interpreter's own
//! ([`Func::apply`], `f64::powi`, `f64::powf`, `f64::atan2`), so that the
//! compiled and the interpreted evaluation give the same bits.

use eom_tape::Func;

macro_rules! unary {
    ($($name:ident => $func:expr),* $(,)?) => {
        $(
            /// The model language's function of the same name, by [`Func::apply`].
            pub extern "C" fn $name(x: f64) -> f64 {
                $func.apply(x)
            }
        )*
        /// Every unary function: its symbol name, the [`Func`] and its address.
        pub fn unary() -> Vec<(&'static str, Func, *const u8)> {
            vec![$((stringify!($name), $func, $name as extern "C" fn(f64) -> f64 as *const u8)),*]
        }
    };
}

unary! {
    eom_sin => Func::Sin,
    eom_cos => Func::Cos,
    eom_tan => Func::Tan,
    eom_asin => Func::Asin,
    eom_acos => Func::Acos,
    eom_atan => Func::Atan,
    eom_sinh => Func::Sinh,
    eom_cosh => Func::Cosh,
    eom_tanh => Func::Tanh,
    eom_exp => Func::Exp,
    eom_ln => Func::Ln,
}

/// `x.powi(n)`.
pub extern "C" fn eom_powi(x: f64, n: i32) -> f64 {
    x.powi(n)
}

/// `x.powf(y)`.
pub extern "C" fn eom_powf(x: f64, y: f64) -> f64 {
    x.powf(y)
}

/// `y.atan2(x)`.
pub extern "C" fn eom_atan2(y: f64, x: f64) -> f64 {
    y.atan2(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_function_is_listed_once_with_its_own() {
        let all = unary();
        assert_eq!(all.len(), 11);
        for (name, f, _) in &all {
            assert_eq!(*name, format!("eom_{}", f.name()));
        }
        assert_eq!(eom_sin(0.5), Func::Sin.apply(0.5));
        assert_eq!(eom_powi(1.5, -3), 1.5f64.powi(-3));
        assert_eq!(eom_atan2(1.0, -1.0), 1.0f64.atan2(-1.0));
    }
}
