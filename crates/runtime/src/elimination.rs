//! Cholesky factorization that follows the sparsity pattern of the mass
//! matrix.
//!
//! The launcher's mass matrix is mostly structural zeros: each pendulum
//! couples to the rigid body and the bending modes, not to the other
//! pendulums. Eliminating those "leaf" velocities first creates no fill, so
//! the cost of `M a = f` grows with the number of pendulums times the size
//! of the rigid-and-elastic core, not with the cube of the whole.
//!
//! [`Elimination::new`] takes the minimum-degree order and the factor's
//! pattern `P M Pᵀ = L Lᵀ`, fill included, from [`eom_sparse::Pattern`] (the
//! structure the generated factorization follows too);
//! [`Elimination::solve`] then factors and solves touching only those
//! entries, in loops over index lists: what interpreted models and the
//! generated code's error path use. Pivots are tested as in
//! [`crate::linsolve::Cholesky`]: below `n ε M_jj` is a singular mass matrix.

use crate::error::EvalError;
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, allocator::Allocator};

/// The plan of a pattern-following Cholesky: the structure
/// ([`eom_sparse::Pattern`]) and the entries of `M` it reads.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Elimination {
    /// The order and the factor's pattern.
    pattern: eom_sparse::Pattern,
    /// `(permuted row, permuted column, row, column)` of every entry of the
    /// factor's lower triangle that `M` fills before elimination.
    gather: Vec<(usize, usize, usize, usize)>,
}

impl Elimination {
    /// The plan for an `n × n` symmetric matrix whose structural non-zeros
    /// are `pattern` (pairs `(i, j)` in either order; the diagonal is always
    /// included). Entries outside the pattern are taken as zero.
    pub fn new(n: usize, pattern: &[(usize, usize)]) -> Elimination {
        let s = eom_sparse::Pattern::new(n, pattern);
        let order = s.order();
        let mut gather = Vec::new();
        for (k, &v) in order.iter().enumerate() {
            gather.push((k, k, v, v));
            for &i in s.below(k) {
                if s.in_matrix(i, k) {
                    gather.push((i, k, order[i], v));
                }
            }
        }
        Elimination { pattern: s, gather }
    }

    /// The elimination order.
    pub fn order(&self) -> &[usize] {
        self.pattern.order()
    }

    /// Entries of the factor's strict lower triangle that are not in the
    /// pattern (fill-in).
    pub fn fill(&self) -> usize {
        self.pattern.fill()
    }

    /// Multiply–adds of one factorization.
    pub fn factor_flops(&self) -> usize {
        self.pattern.factor_flops()
    }

    /// Multiply–adds of a dense Cholesky of the same size (the same count
    /// for a pattern with every entry).
    pub fn dense_flops(&self) -> usize {
        self.pattern.dense_flops()
    }

    /// True if following the pattern saves at least a third of a dense
    /// factorization; below that the dense loops' simpler indexing wins
    /// (benches/rhs.rs: the 16-link chain, whose M is full, takes 1.41 µs
    /// through the pattern and 1.26 µs dense; the rigid body 92 ns and
    /// 205 ns; the 2×3×2 launcher 3.2 µs and 4.1 µs).
    pub fn saves_work(&self) -> bool {
        3 * self.factor_flops() <= 2 * self.dense_flops()
    }

    /// Solves `M x = f` for the symmetric positive definite `M` (entries
    /// outside the pattern are not read): a non-finite entry of `M` or `f`
    /// is [`EvalError::NonFinite`], a pivot below `n ε M_jj`
    /// [`EvalError::SingularMassMatrix`].
    pub fn solve<D: Dim>(&self, m: &OMatrix<f64, D, D>, f: &OVector<f64, D>) -> Result<OVector<f64, D>, EvalError>
    where
        DefaultAllocator: Allocator<D, D> + Allocator<D>,
    {
        let (n, order) = (self.pattern.n(), self.pattern.order());
        if f.iter().any(|v| !v.is_finite()) {
            return Err(EvalError::NonFinite { what: "force vector".into() });
        }
        // The factor in nalgebra's column-major storage (on the stack for
        // static sizes), used as a flat slice: L[i][k] at k n + i.
        let (rows, cols) = m.shape_generic();
        let mut lm = OMatrix::<f64, D, D>::zeros_generic(rows, cols);
        let l = lm.as_mut_slice();
        for &(pi, pj, i, j) in &self.gather {
            let v = m[(i, j)];
            if !v.is_finite() {
                return Err(EvalError::NonFinite { what: "mass matrix".into() });
            }
            l[pj * n + pi] = v;
        }
        for k in 0..n {
            let orig = m[(order[k], order[k])];
            let d = l[k * n + k];
            if d.is_nan() || d <= orig.abs() * f64::EPSILON * n as f64 {
                return Err(EvalError::SingularMassMatrix);
            }
            let d = d.sqrt();
            l[k * n + k] = d;
            let inv = 1.0 / d;
            let below = self.pattern.below(k);
            let (done, rest) = l.split_at_mut((k + 1) * n);
            let col = &mut done[k * n..];
            for &i in below {
                col[i] *= inv;
            }
            let col = &done[k * n..];
            for (a, &i) in below.iter().enumerate() {
                let lik = col[i];
                for &j in &below[..=a] {
                    // column j > k lives in `rest`
                    rest[(j - k - 1) * n + i] -= lik * col[j];
                }
            }
        }
        let mut yv = f.clone();
        let y = yv.as_mut_slice();
        for (k, &o) in order.iter().enumerate() {
            y[k] = f[o];
        }
        for k in 0..n {
            let yk = y[k] / l[k * n + k];
            y[k] = yk;
            let col = &l[k * n..(k + 1) * n];
            for &i in self.pattern.below(k) {
                y[i] -= col[i] * yk;
            }
        }
        for k in (0..n).rev() {
            let col = &l[k * n..(k + 1) * n];
            let mut s = y[k];
            for &i in self.pattern.below(k) {
                s -= col[i] * y[i];
            }
            y[k] = s / col[k];
        }
        let mut x = f.clone();
        for k in 0..n {
            x[order[k]] = y[k];
        }
        Ok(x)
    }
}

impl Elimination {
    /// [`Elimination::solve`] as a tape, for an engine to compile: it reads
    /// the symbols `M` (row-major, `n²`, entries outside the pattern not
    /// read) then `f` (`n`), and writes `x` (`n`, the solution of
    /// `M x = f`) then the pivots before their square roots (`n`, in
    /// elimination order: [`Elimination::check_pivots`] tests them). The
    /// same operations in the same order as [`Elimination::solve`], except
    /// that a division `a/b` is `a · (1/b)` (the tape has no division), so
    /// the two agree to rounding.
    pub fn tape(&self) -> eom_tape::Tape {
        use eom_tape::{Num, Op, SymId};
        let (n, order) = (self.pattern.n(), self.pattern.order());
        let mut ops: Vec<Op> = vec![Op::Const(0.0)];
        let zero = 0;
        let push = |ops: &mut Vec<Op>, op: Op| {
            ops.push(op);
            ops.len() - 1
        };
        let one = Num::int(1);
        // the factor's entries (column-major, permuted) as slots
        let mut l = vec![zero; n * n];
        for &(pi, pj, i, j) in &self.gather {
            l[pj * n + pi] = push(&mut ops, Op::Sym(SymId((i * n + j) as u32)));
        }
        let mut pivots = Vec::with_capacity(n);
        for k in 0..n {
            pivots.push(l[k * n + k]);
            let d = push(&mut ops, Op::Mul(1.0, vec![(l[k * n + k], Num::rat(1, 2))]));
            l[k * n + k] = d;
            let inv = push(&mut ops, Op::Mul(1.0, vec![(d, Num::int(-1))]));
            let below = self.pattern.below(k);
            for &i in below {
                l[k * n + i] = push(&mut ops, Op::Mul(1.0, vec![(l[k * n + i], one), (inv, one)]));
            }
            for (a, &i) in below.iter().enumerate() {
                let lik = l[k * n + i];
                for &j in &below[..=a] {
                    let p = push(&mut ops, Op::Mul(1.0, vec![(lik, one), (l[k * n + j], one)]));
                    let at = j * n + i;
                    l[at] = push(&mut ops, Op::Add(0.0, vec![(1.0, l[at]), (-1.0, p)]));
                }
            }
        }
        let mut y: Vec<usize> = order.iter().map(|&o| push(&mut ops, Op::Sym(SymId((n * n + o) as u32)))).collect();
        for k in 0..n {
            let inv = push(&mut ops, Op::Mul(1.0, vec![(l[k * n + k], Num::int(-1))]));
            let yk = push(&mut ops, Op::Mul(1.0, vec![(y[k], one), (inv, one)]));
            y[k] = yk;
            for &i in self.pattern.below(k) {
                let p = push(&mut ops, Op::Mul(1.0, vec![(l[k * n + i], one), (yk, one)]));
                y[i] = push(&mut ops, Op::Add(0.0, vec![(1.0, y[i]), (-1.0, p)]));
            }
        }
        for k in (0..n).rev() {
            let mut acc = y[k];
            for &i in self.pattern.below(k) {
                let p = push(&mut ops, Op::Mul(1.0, vec![(l[k * n + i], one), (y[i], one)]));
                acc = push(&mut ops, Op::Add(0.0, vec![(1.0, acc), (-1.0, p)]));
            }
            let inv = push(&mut ops, Op::Mul(1.0, vec![(l[k * n + k], Num::int(-1))]));
            y[k] = push(&mut ops, Op::Mul(1.0, vec![(acc, one), (inv, one)]));
        }
        let mut outputs = vec![zero; n];
        for k in 0..n {
            outputs[order[k]] = y[k];
        }
        outputs.extend(pivots);
        eom_tape::Tape { ops, outputs }
    }

    /// Tests the pivots of [`Elimination::tape`] (elimination order)
    /// against the mass matrix `m` (row-major) as [`Elimination::solve`]
    /// does: a pivot below `n ε M_jj`, or NaN, is a singular mass matrix.
    pub fn check_pivots(&self, m: &[f64], pivots: &[f64]) -> Result<(), EvalError> {
        let (n, order) = (self.pattern.n(), self.pattern.order());
        for (k, &d) in pivots.iter().enumerate() {
            let orig = m[order[k] * n + order[k]];
            if d.is_nan() || d <= orig.abs() * f64::EPSILON * n as f64 {
                return Err(EvalError::SingularMassMatrix);
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linsolve::solve_spd;
    use nalgebra::{DMatrix, DVector, SMatrix, SVector};

    fn random_spd(n: usize, pattern: &[(usize, usize)], seed: u64) -> DMatrix<f64> {
        let mut s = seed;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s % 2000) as f64 / 1000.0 - 1.0
        };
        let mut m = DMatrix::zeros(n, n);
        for &(i, j) in pattern {
            if i != j {
                let v = next();
                m[(i, j)] = v;
                m[(j, i)] = v;
            }
        }
        // diagonally dominant: positive definite
        for i in 0..n {
            let row: f64 = (0..n).filter(|&j| j != i).map(|j| m[(i, j)].abs()).sum();
            m[(i, i)] = row + 1.0 + next().abs();
        }
        m
    }

    #[test]
    fn a_star_is_solved_without_fill_at_a_fraction_of_the_dense_work() {
        // twelve leaves around velocity 0, as the launcher's pendulums
        // around its rigid core (the block version: eom_sparse's tests)
        let star: Vec<(usize, usize)> = (1..13).map(|i| (i, 0)).collect();
        let e = Elimination::new(13, &star);
        assert_eq!(e.fill(), 0, "{:?}", e.order());
        assert!(e.saves_work());
        let m = random_spd(13, &star, 7);
        let f = DVector::from_fn(13, |i, _| i as f64 - 5.0);
        let x = e.solve(&m, &f).unwrap_or_else(|_| DVector::zeros(13));
        assert!((&m * &x - &f).norm() < 1e-12 * f.norm());
    }

    /// The solve as a tape gives the loops' solution to rounding, on a
    /// star, a chain with fill and a dense matrix; its pivots flag a
    /// singular matrix.
    #[test]
    fn the_solve_tape_is_the_solve() {
        let star: Vec<(usize, usize)> = (1..13).map(|i| (i, 0)).collect();
        let chain: Vec<(usize, usize)> = (1..9).map(|i| (i, i - 1)).chain([(8, 0), (5, 2)]).collect();
        let dense: Vec<(usize, usize)> = (0..6).flat_map(|i| (0..=i).map(move |j| (i, j))).collect();
        for (n, pattern) in [(13, star), (9, chain), (6, dense)] {
            let e = Elimination::new(n, &pattern);
            let m = random_spd(n, &pattern, 11);
            let f = DVector::from_fn(n, |i, _| 0.5 * i as f64 - 1.0);
            let x = e.solve(&m, &f).unwrap_or_else(|_| DVector::zeros(n));
            let tape = e.tape();
            let mut syms: Vec<f64> = (0..n * n).map(|k| m[(k / n, k % n)]).collect();
            syms.extend(f.iter());
            let out = tape.eval(&syms, &mut Vec::new());
            let (xt, pivots) = out.split_at(n);
            let err = x.iter().zip(xt).fold(0.0f64, |a, (p, q)| a.max((p - q).abs()));
            assert!(err < 1e-12 * x.norm(), "n = {n}: {err:e}");
            assert!(e.check_pivots(&syms[..n * n], pivots).is_ok());
            // a zero diagonal entry (a massless velocity) is singular
            let mut z = m.clone();
            for j in 0..n {
                z[(0, j)] = 0.0;
                z[(j, 0)] = 0.0;
            }
            let mut zs: Vec<f64> = (0..n * n).map(|k| z[(k / n, k % n)]).collect();
            zs.extend(f.iter());
            let out = tape.eval(&zs, &mut Vec::new());
            assert_eq!(e.check_pivots(&zs[..n * n], &out[n..]), Err(EvalError::SingularMassMatrix), "n = {n}");
        }
    }

    #[test]
    fn a_dense_pattern_agrees_with_the_dense_cholesky() {
        let b = SMatrix::<f64, 7, 7>::from_fn(|i, j| ((i * 7 + j) as f64 * 0.37).sin());
        let m = b * b.transpose() + SMatrix::<f64, 7, 7>::identity() * 0.1;
        let f = SVector::<f64, 7>::from_fn(|i, _| i as f64 - 3.0);
        let all: Vec<(usize, usize)> = (0..7).flat_map(|i| (0..=i).map(move |j| (i, j))).collect();
        let e = Elimination::new(7, &all);
        assert_eq!(e.factor_flops(), e.dense_flops());
        assert!(!e.saves_work());
        let ours = e.solve(&m, &f).unwrap_or_default();
        let dense = solve_spd(m, &f).unwrap_or_default();
        assert!((ours - dense).norm() < 1e-10 * dense.norm());
    }

    #[test]
    fn a_sparse_pattern_solves_exactly() {
        // a chain (tridiagonal, reversed numbering) and a random pattern
        let chain: Vec<(usize, usize)> = (1..9).map(|i| (i, i - 1)).collect();
        let random: Vec<(usize, usize)> =
            (0..12).flat_map(|i| (0..i).map(move |j| (i, j))).filter(|(i, j)| (i * 7 + j * 3) % 5 == 0).collect();
        for (n, p) in [(9, chain), (12, random)] {
            let m = random_spd(n, &p, 11);
            let f = DVector::from_fn(n, |i, _| (i as f64).cos());
            let x = Elimination::new(n, &p).solve(&m, &f).unwrap_or_else(|_| DVector::zeros(n));
            assert!((&m * &x - &f).norm() < 1e-12 * f.norm());
        }
    }

    #[test]
    fn singular_and_non_finite_are_errors() {
        let p = [(0, 0), (1, 0), (1, 1)];
        let e = Elimination::new(2, &p);
        let m = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0]);
        let f = DVector::from_row_slice(&[1.0, 0.0]);
        assert_eq!(e.solve(&m, &f), Err(EvalError::SingularMassMatrix));
        let m = DMatrix::from_row_slice(2, 2, &[f64::NAN, 0.0, 0.0, 1.0]);
        assert!(matches!(e.solve(&m, &f), Err(EvalError::NonFinite { .. })));
        let m = DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 0.0, 1.0]);
        let f = DVector::from_row_slice(&[f64::INFINITY, 0.0]);
        assert!(matches!(e.solve(&m, &f), Err(EvalError::NonFinite { .. })));
    }
}
