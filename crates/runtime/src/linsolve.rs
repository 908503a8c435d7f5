//! The solve of `M a = f` for a symmetric positive definite mass matrix.

use crate::error::EvalError;
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, allocator::Allocator};

/// The Cholesky factor `L` of a symmetric positive definite matrix
/// (`M = L Lᵀ`, stored in the lower triangle), for solving several right
/// sides with one factorization.
#[derive(Clone, Debug)]
pub struct Cholesky<D: Dim>
where
    DefaultAllocator: Allocator<D, D>,
{
    l: OMatrix<f64, D, D>,
}

impl<D: Dim> Cholesky<D>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    /// Factors `M` (only its lower triangle is read). A pivot below
    /// `n ε M_jj` (relative to its own row, so that velocities of very
    /// different scales — a 1e12 kg body beside a 1 kg bob — are no
    /// difficulty) is [`EvalError::SingularMassMatrix`], a NaN or infinite
    /// entry [`EvalError::NonFinite`].
    ///
    /// Written out rather than calling nalgebra's `Cholesky`: in place, with
    /// plain loops, it is faster for the small static matrices of generated
    /// models (benches/rhs.rs, 16-link chain, evaluation and solve: 1.31 µs
    /// with nalgebra's decomposition, 1.12 µs with this one; the evaluation
    /// alone is 0.12 µs).
    pub fn new(mut m: OMatrix<f64, D, D>) -> Result<Self, EvalError> {
        let n = m.nrows();
        if m.iter().any(|v| !v.is_finite()) {
            return Err(EvalError::NonFinite { what: "mass matrix".into() });
        }
        for j in 0..n {
            let tiny = m[(j, j)].abs() * f64::EPSILON * n as f64;
            let mut d = m[(j, j)];
            for k in 0..j {
                d -= m[(j, k)] * m[(j, k)];
            }
            if d.is_nan() || d <= tiny {
                return Err(EvalError::SingularMassMatrix);
            }
            let d = d.sqrt();
            m[(j, j)] = d;
            let inv = 1.0 / d;
            for i in j + 1..n {
                let mut s = m[(i, j)];
                for k in 0..j {
                    s -= m[(i, k)] * m[(j, k)];
                }
                m[(i, j)] = s * inv;
            }
        }
        Ok(Cholesky { l: m })
    }

    /// Solves `M x = b`.
    pub fn solve(&self, b: &OVector<f64, D>) -> OVector<f64, D> {
        let m = &self.l;
        let n = m.nrows();
        let mut a = b.clone();
        for i in 0..n {
            let mut s = a[i];
            for k in 0..i {
                s -= m[(i, k)] * a[k];
            }
            a[i] = s / m[(i, i)];
        }
        for i in (0..n).rev() {
            let mut s = a[i];
            for k in i + 1..n {
                s -= m[(k, i)] * a[k];
            }
            a[i] = s / m[(i, i)];
        }
        a
    }
}

/// Holds the velocities in `locked` in `M a = f`, in place: their rows and
/// columns of `M` (`n × n`, either storage order: the pattern is
/// symmetric) zeroed, a unit pivot, no force, so their accelerations are
/// zero and the others solve `M_ff a_f = f_f` (the constrained motion).
/// An empty `locked` holds none.
pub fn lock(m: &mut [f64], f: &mut [f64], locked: &[bool]) {
    let n = f.len();
    for (i, &l) in locked.iter().enumerate() {
        if l {
            for j in 0..n {
                m[i * n + j] = 0.0;
                m[j * n + i] = 0.0;
            }
            m[i * n + i] = 1.0;
            f[i] = 0.0;
        }
    }
}

/// Solves `M a = f` for a symmetric positive definite mass matrix by
/// Cholesky factorization (see [`Cholesky`]); a singular or indefinite `M`
/// or a non-finite entry is an error, never a silent NaN. Works for static
/// (`SMatrix`) and dynamic (`DMatrix`) sizes.
pub fn solve_spd<D: Dim>(m: OMatrix<f64, D, D>, f: &OVector<f64, D>) -> Result<OVector<f64, D>, EvalError>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    if f.iter().any(|v| !v.is_finite()) {
        return Err(EvalError::NonFinite { what: "force vector".into() });
    }
    Ok(Cholesky::new(m)?.solve(f))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector, Matrix2, Vector2};

    #[test]
    fn solves_static_and_dynamic() {
        let m = Matrix2::new(4.0, 1.0, 1.0, 3.0);
        let f = Vector2::new(1.0, 2.0);
        let a = solve_spd(m, &f).unwrap_or_default();
        assert!((m * a - f).norm() < 1e-14);
        let md = DMatrix::from_row_slice(2, 2, &[4.0, 1.0, 1.0, 3.0]);
        let fd = DVector::from_row_slice(&[1.0, 2.0]);
        let ad = solve_spd(md.clone(), &fd).unwrap_or_else(|_| DVector::zeros(2));
        assert!((md * ad - fd).norm() < 1e-14);
    }

    #[test]
    fn agrees_with_nalgebra_on_a_random_spd_matrix() {
        let b = nalgebra::SMatrix::<f64, 7, 7>::from_fn(|i, j| ((i * 7 + j) as f64 * 0.37).sin());
        let m = b * b.transpose() + nalgebra::SMatrix::<f64, 7, 7>::identity() * 0.1;
        let f = nalgebra::SVector::<f64, 7>::from_fn(|i, _| i as f64 - 3.0);
        let ours = solve_spd(m, &f).unwrap_or_default();
        let theirs = m.cholesky().map(|c| c.solve(&f)).unwrap_or_default();
        assert!((ours - theirs).norm() < 1e-10 * theirs.norm());
        assert!((m * ours - f).norm() < 1e-10 * f.norm());
    }

    #[test]
    fn singular_is_an_error() {
        let m = Matrix2::new(1.0, 1.0, 1.0, 1.0);
        assert_eq!(solve_spd(m, &Vector2::new(1.0, 0.0)), Err(EvalError::SingularMassMatrix));
        let indefinite = Matrix2::new(1.0, 2.0, 2.0, 1.0);
        assert_eq!(solve_spd(indefinite, &Vector2::new(1.0, 0.0)), Err(EvalError::SingularMassMatrix));
        let m = Matrix2::new(f64::NAN, 0.0, 0.0, 1.0);
        assert!(matches!(solve_spd(m, &Vector2::new(1.0, 0.0)), Err(EvalError::NonFinite { .. })));
    }
}
