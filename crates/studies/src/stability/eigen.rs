//! The eigen-decomposition of a real square matrix: its eigenvalues, right
//! eigenvectors and left eigenvectors, from the complex Schur form.
//!
//! `A = Q T Q*` with `Q` unitary and `T` upper triangular: nalgebra's real
//! Schur decomposition (Hessenberg reduction, then Francis double-shift QR;
//! `T` quasi-triangular, a 2×2 diagonal block for each complex pair), then
//! each 2×2 block triangularized by a complex rotation whose first column
//! is the block's eigenvector (the real-to-complex Schur conversion, as
//! MATLAB's `rsf2csf`), four times less arithmetic than the QR iteration
//! in complex numbers. The eigenvalues are `T`'s diagonal. The right
//! eigenvector of `T` for `λ_k = T_kk` is `x` with `x_k = 1`, `x_j = 0` for
//! `j > k` and, from `i = k − 1` down to 0 (back substitution, as LAPACK's
//! `ztrevc`),
//!
//! `x_i = −(Σ_{j=i+1..k} T_ij x_j) / (T_ii − λ_k)`,
//!
//! the divisor raised to `ε ‖T‖` in magnitude where it is smaller (equal
//! eigenvalues, so that the vector stays finite); `A`'s is `u_k = Q x`,
//! scaled to unit length. The left eigenvectors are the rows of `W = U⁻¹`,
//! so that `W A U = Λ` and `W U = I`.

use nalgebra::{Complex, DMatrix, linalg::Schur};

/// Eigenvalues `λ`, right eigenvectors `U` (columns) and left ones `W = U⁻¹`
/// (rows), `λ_k` belonging to column `k` of `U` and row `k` of `W`.
pub type Decomposition = (Vec<Complex<f64>>, DMatrix<Complex<f64>>, DMatrix<Complex<f64>>);

/// QR sweeps allowed per eigenvalue before the decomposition is refused
/// (LAPACK allows 30 per eigenvalue; nalgebra's iteration has no
/// exceptional shifts, so it is given more).
const SWEEPS_PER_EIGENVALUE: usize = 100;

/// The eigen-decomposition of `a` (see the module documentation).
///
/// Errors: a non-finite entry, a QR iteration that does not converge, or
/// eigenvectors that are not independent (a defective matrix: `W` does not
/// exist).
pub fn decompose(a: &DMatrix<f64>) -> Result<Decomposition, String> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(format!("the matrix is {}×{}, not square", n, a.ncols()));
    }
    if a.iter().any(|v| !v.is_finite()) {
        return Err("the linearization has non-finite entries".into());
    }
    let sweeps = SWEEPS_PER_EIGENVALUE * n.max(1);
    let schur = Schur::try_new(a.clone(), f64::EPSILON, sweeps)
        .ok_or_else(|| format!("the eigen-decomposition did not converge in {sweeps} QR sweeps"))?;
    let (q, t) = complex_schur(schur.unpack());
    let lambda: Vec<Complex<f64>> = (0..n).map(|k| t[(k, k)]).collect();
    let x = triangular_eigenvectors(&t);
    let mut u = q * x;
    for mut col in u.column_iter_mut() {
        let norm = col.norm();
        if norm > 0.0 && norm.is_finite() {
            col /= Complex::new(norm, 0.0);
        }
    }
    if u.iter().any(|c| !(c.re.is_finite() && c.im.is_finite())) {
        return Err("the eigenvectors are not finite".into());
    }
    let w = u.clone().try_inverse().ok_or("the eigenvectors are not independent (a defective matrix)")?;
    Ok((lambda, u, w))
}

/// The complex Schur form `(Q, T)` from the real one `(Q_r, T_r)`
/// (module documentation): for the 2×2 block `B = [a b; c d]` at rows and
/// columns `m, m + 1` (`T_r[m+1, m] ≠ 0`), with `λ` its eigenvalue of
/// non-negative imaginary part and `g = (g₁, g₂)` its unit eigenvector
/// (`(b, λ − a)` or `(λ − d, c)`, the longer), the unitary
/// `G = [g₁ −ḡ₂; g₂ ḡ₁]` makes `G* B G` upper triangular (its (2, 1) entry
/// is `λ ⟨G e₂, g⟩ = 0`); `T ← G* T G` and `Q ← Q G` on those two rows and
/// columns keep `Q T Q* = A`.
fn complex_schur((q, t): (DMatrix<f64>, DMatrix<f64>)) -> (DMatrix<Complex<f64>>, DMatrix<Complex<f64>>) {
    let n = t.nrows();
    let mut q = q.map(|v| Complex::new(v, 0.0));
    let mut t = t.map(|v| Complex::new(v, 0.0));
    let mut m = 0;
    while m + 1 < n {
        if t[(m + 1, m)].re == 0.0 {
            m += 1;
            continue;
        }
        let (a, b, c, d) = (t[(m, m)].re, t[(m, m + 1)].re, t[(m + 1, m)].re, t[(m + 1, m + 1)].re);
        let half = 0.5 * (a - d);
        let disc = half * half + b * c;
        let lambda = if disc < 0.0 {
            Complex::new(0.5 * (a + d), (-disc).sqrt())
        } else {
            // real roots left in a block: the one farther from d
            Complex::new(0.5 * (a + d) + disc.sqrt().copysign(half), 0.0)
        };
        let first = (Complex::new(b, 0.0), lambda - a);
        let second = (lambda - d, Complex::new(c, 0.0));
        let length = |v: &(Complex<f64>, Complex<f64>)| (v.0.norm_sqr() + v.1.norm_sqr()).sqrt();
        let (x, y) = if length(&first) >= length(&second) { first } else { second };
        let r = length(&(x, y));
        let (g1, g2) = (x / r, y / r);
        for j in m..n {
            let (u, v) = (t[(m, j)], t[(m + 1, j)]);
            t[(m, j)] = g1.conj() * u + g2.conj() * v;
            t[(m + 1, j)] = -g2 * u + g1 * v;
        }
        rotate_columns(&mut t, m + 2, m, g1, g2);
        rotate_columns(&mut q, n, m, g1, g2);
        t[(m + 1, m)] = Complex::new(0.0, 0.0);
        m += 2;
    }
    (q, t)
}

/// Columns `m, m + 1` of the first `rows` rows of `x` times
/// `G = [g₁ −ḡ₂; g₂ ḡ₁]` (see [`complex_schur`]).
fn rotate_columns(x: &mut DMatrix<Complex<f64>>, rows: usize, m: usize, g1: Complex<f64>, g2: Complex<f64>) {
    for i in 0..rows {
        let (u, v) = (x[(i, m)], x[(i, m + 1)]);
        x[(i, m)] = u * g1 + v * g2;
        x[(i, m + 1)] = -u * g2.conj() + v * g1.conj();
    }
}

/// The right eigenvectors of the upper-triangular `t`, column `k` for the
/// eigenvalue `t[(k, k)]`, by back substitution (module documentation);
/// column `k` has 1 at row `k` and zeros below.
fn triangular_eigenvectors(t: &DMatrix<Complex<f64>>) -> DMatrix<Complex<f64>> {
    let n = t.nrows();
    let scale = t.iter().map(|c| c.norm()).fold(0.0, f64::max);
    let smallest = (f64::EPSILON * scale).max(f64::MIN_POSITIVE);
    let mut x = DMatrix::<Complex<f64>>::zeros(n, n);
    for k in 0..n {
        let lambda = t[(k, k)];
        x[(k, k)] = Complex::new(1.0, 0.0);
        for i in (0..k).rev() {
            let sum: Complex<f64> = (i + 1..=k).map(|j| t[(i, j)] * x[(j, k)]).sum();
            let mut d = t[(i, i)] - lambda;
            if d.norm() < smallest {
                d = Complex::new(smallest, 0.0);
            }
            x[(i, k)] = -sum / d;
        }
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `max_k ‖A u_k − λ_k u_k‖ / ‖A‖` (the eigenvectors have unit length).
    fn residual(a: &DMatrix<f64>, (lambda, u, _): &Decomposition) -> f64 {
        let ac = a.map(|v| Complex::new(v, 0.0));
        let norm = a.norm();
        (0..lambda.len()).map(|k| (&ac * u.column(k) - u.column(k) * lambda[k]).norm() / norm).fold(0.0, f64::max)
    }

    /// A deterministic pseudo-random matrix (a linear congruential
    /// sequence) with entries in (−1, 1).
    fn scrambled(n: usize, seed: u64) -> DMatrix<f64> {
        let mut s = seed;
        DMatrix::from_fn(n, n, |_, _| {
            s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        })
    }

    /// A damped oscillator `ẍ + 2ζω ẋ + ω² x = 0` as a first-order system
    /// beside a real root: the eigenvalues are `−ζω ± iω√(1−ζ²)` and `−3`,
    /// the right eigenvector of `λ` in the oscillator's states is `(1, λ)`.
    #[test]
    fn an_oscillator_and_a_real_root_have_their_closed_form_eigenvalues_and_vectors() {
        let (zeta, omega) = (0.02, 2.0 * std::f64::consts::PI * 1.3);
        let a =
            DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, -omega * omega, -2.0 * zeta * omega, 0.0, 0.5, 0.25, -3.0]);
        let d = decompose(&a).unwrap_or_else(|e| panic!("{e}"));
        let wd = omega * (1.0 - zeta * zeta).sqrt();
        let expected = [Complex::new(-zeta * omega, wd), Complex::new(-zeta * omega, -wd), Complex::new(-3.0, 0.0)];
        for e in expected {
            let k = (0..3).min_by(|&i, &j| (d.0[i] - e).norm().total_cmp(&(d.0[j] - e).norm())).unwrap_or(0);
            assert!((d.0[k] - e).norm() < 1e-12 * omega, "{e} against {}", d.0[k]);
            if e.im != 0.0 {
                // (u_0, u_1) ∝ (1, λ)
                let ratio = d.1[(1, k)] / d.1[(0, k)];
                assert!((ratio - e).norm() < 1e-12 * omega, "{ratio} against {e}");
            }
        }
        assert!(residual(&a, &d) < 1e-14, "{}", residual(&a, &d));
    }

    /// Random matrices: the complex Schur form is upper triangular with
    /// `Q T Q* = A` and `Q* Q = I`, every pair satisfies `A u = λ u`,
    /// `W U = I`, the eigenvalues' sum is the trace, and complex eigenvalues
    /// come in conjugate pairs (the matrix is real).
    #[test]
    fn random_matrices_decompose_with_small_residuals() {
        for (n, seed) in [(5, 1), (12, 2), (30, 3), (41, 4)] {
            let a = scrambled(n, seed);
            // Householder QR's backward error, O(n) ε ‖A‖ (Golub & Van Loan §7.5.6)
            let bound = 10.0 * n as f64 * f64::EPSILON;
            let schur = Schur::try_new(a.clone(), f64::EPSILON, 100 * n).unwrap_or_else(|| panic!("no Schur form"));
            let (qr, tr) = schur.unpack();
            let real = (&qr * &tr * qr.transpose() - &a).norm() / a.norm();
            let (q, t) = complex_schur((qr, tr));
            let lower = (0..n).flat_map(|j| (j + 1..n).map(move |i| (i, j))).map(|ij| t[ij].norm()).fold(0.0, f64::max);
            assert_eq!(lower, 0.0, "n = {n}: T is not upper triangular");
            let ac = a.map(|v| Complex::new(v, 0.0));
            let back = (&q * &t * q.adjoint() - &ac).norm() / a.norm();
            assert!(back < bound, "n = {n}: ‖Q T Q* − A‖/‖A‖ = {back} (the real form's {real})");
            let unitary = (q.adjoint() * &q - DMatrix::<Complex<f64>>::identity(n, n)).norm();
            // the same in the 2-norm; Frobenius, as here, up to √n more
            assert!(unitary < bound * (n as f64).sqrt(), "n = {n}: ‖Q* Q − I‖ = {unitary}");
            let d = decompose(&a).unwrap_or_else(|e| panic!("{e}"));
            assert!(residual(&a, &d) < 1e-12, "n = {n}: residual {}", residual(&a, &d));
            let wu = &d.2 * &d.1;
            let off = (&wu - DMatrix::<Complex<f64>>::identity(n, n)).norm();
            assert!(off < 1e-10, "n = {n}: ‖WU − I‖ = {off}");
            let trace: Complex<f64> = d.0.iter().sum();
            assert!((trace.re - a.trace()).abs() < 1e-11 * n as f64 && trace.im.abs() < 1e-11 * n as f64);
            for l in d.0.iter().filter(|l| l.im.abs() > 1e-9) {
                let conj = d.0.iter().map(|m| (m - l.conj()).norm()).fold(f64::INFINITY, f64::min);
                assert!(conj < 1e-10, "n = {n}: {l} has no conjugate");
            }
        }
    }

    /// A diagonalizable matrix with an eigenvalue of multiplicity two
    /// (`V diag(1, 1, −2, i, −i) V⁻¹`, `V` scrambled): both vectors of the
    /// double eigenvalue are found and independent.
    #[test]
    fn a_double_eigenvalue_of_a_diagonalizable_matrix_keeps_two_independent_vectors() {
        let v = scrambled(5, 9) + DMatrix::<f64>::identity(5, 5) * 2.0;
        let mut lam = DMatrix::<f64>::zeros(5, 5);
        lam[(0, 0)] = 1.0;
        lam[(1, 1)] = 1.0;
        lam[(2, 2)] = -2.0;
        lam[(3, 4)] = 1.0;
        lam[(4, 3)] = -1.0;
        let vinv = v.clone().try_inverse().unwrap_or_else(|| panic!("singular V"));
        let a = &v * lam * vinv;
        let d = decompose(&a).unwrap_or_else(|e| panic!("{e}"));
        assert!(residual(&a, &d) < 1e-12, "{}", residual(&a, &d));
        let ones = d.0.iter().filter(|l| (*l - Complex::new(1.0, 0.0)).norm() < 1e-8).count();
        assert_eq!(ones, 2, "{:?}", d.0);
        let off = (&d.2 * &d.1 - DMatrix::<Complex<f64>>::identity(5, 5)).norm();
        assert!(off < 1e-6, "‖WU − I‖ = {off}");
    }

    #[test]
    fn non_finite_entries_and_non_square_matrices_are_refused() {
        let mut a = DMatrix::<f64>::identity(3, 3);
        a[(1, 2)] = f64::NAN;
        assert!(decompose(&a).is_err());
        assert!(decompose(&DMatrix::<f64>::zeros(2, 3)).is_err());
    }
}
