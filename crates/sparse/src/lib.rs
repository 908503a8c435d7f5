//! The symbolic (structural) factorization of a symmetric matrix.
//!
//! Given the structural non-zeros of a symmetric positive definite matrix
//! `M` (`n × n`), [`Pattern::new`] chooses an elimination order by greedy
//! minimum degree on the graph of the non-zeros (ties to the lower index,
//! so the order is deterministic) and records the pattern of the factor of
//! `P M Pᵀ = L D Lᵀ = (L D^½)(L D^½)ᵀ`, fill included. Two users share it:
//! the runtime's pattern-following Cholesky (`eom_runtime::Elimination`),
//! which loops over the pattern, and the code generator (`eom-symbolic`'s
//! `factor` module), which writes the factorization out as straight-line
//! code over it. Eliminating the launcher's pendulum velocities first (each
//! couples only to the rigid-and-elastic core) creates no fill.
//!
//! No numbers here: only indices. Step `k` eliminates velocity `order[k]`;
//! "row i" below is a step index (a row of the permuted matrix).

/// The order and factor pattern of one sparsity pattern.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Pattern {
    n: usize,
    order: Vec<usize>,
    below: Vec<Vec<usize>>,
    original: Vec<Vec<bool>>,
}

impl Pattern {
    /// The pattern of an `n × n` symmetric matrix whose structural non-zeros
    /// are `pairs` (`(i, j)` in either order; the diagonal is always
    /// included; pairs outside `0..n` are ignored).
    pub fn new(n: usize, pairs: &[(usize, usize)]) -> Pattern {
        let mut adj = vec![vec![false; n]; n];
        for &(i, j) in pairs {
            if i < n && j < n && i != j {
                adj[i][j] = true;
                adj[j][i] = true;
            }
        }
        let original = adj.clone();
        let mut done = vec![false; n];
        let mut order = Vec::with_capacity(n);
        let mut position = vec![0usize; n];
        for step in 0..n {
            let degree = |v: usize| (0..n).filter(|&u| !done[u] && adj[v][u]).count();
            let next = (0..n).filter(|&v| !done[v]).min_by_key(|&v| (degree(v), v)).unwrap_or(step);
            let neighbours: Vec<usize> = (0..n).filter(|&u| !done[u] && u != next && adj[next][u]).collect();
            for &a in &neighbours {
                for &b in &neighbours {
                    if a != b {
                        adj[a][b] = true;
                    }
                }
            }
            done[next] = true;
            position[next] = step;
            order.push(next);
        }
        // After elimination, adj holds the filled graph: L[i][k] ≠ 0 for
        // the neighbours of order[k] eliminated after it.
        let below = order
            .iter()
            .enumerate()
            .map(|(k, &v)| {
                let mut rows: Vec<usize> =
                    (0..n).filter(|&u| adj[v][u] && position[u] > k).map(|u| position[u]).collect();
                rows.sort_unstable();
                rows
            })
            .collect();
        Pattern { n, order, below, original }
    }

    /// The size `n`.
    pub fn n(&self) -> usize {
        self.n
    }

    /// The elimination order: `order()[k]` is the velocity eliminated at
    /// step k (row and column k of the permuted matrix).
    pub fn order(&self) -> &[usize] {
        &self.order
    }

    /// The steps `i > k` with `L[i][k]` structurally non-zero (fill
    /// included), ascending.
    pub fn below(&self, k: usize) -> &[usize] {
        &self.below[k]
    }

    /// True if `M`'s entry at permuted position `(i, k)` is a structural
    /// non-zero of `M` itself (not fill); the diagonal always is.
    pub fn in_matrix(&self, i: usize, k: usize) -> bool {
        i == k || self.original[self.order[i]][self.order[k]]
    }

    /// Entries of the factor's strict lower triangle that are not in the
    /// pattern of `M` (fill-in).
    pub fn fill(&self) -> usize {
        (0..self.n).map(|k| self.below[k].iter().filter(|&&i| !self.in_matrix(i, k)).count()).sum()
    }

    /// Multiply–adds of one factorization.
    pub fn factor_flops(&self) -> usize {
        self.below.iter().map(|b| b.len() * (b.len() + 1) / 2 + b.len()).sum()
    }

    /// Multiply–adds of a dense factorization of the same size (the same
    /// count as [`Pattern::factor_flops`] for a pattern with every entry).
    pub fn dense_flops(&self) -> usize {
        let n = self.n;
        (0..n).map(|k| (n - 1 - k) * (n - k) / 2 + (n - 1 - k)).sum()
    }

    /// The steps `j < k` whose column has non-zeros in both rows `i` and
    /// `k` (`i ≥ k`): the terms `L[i][j] L[k][j] D[j]` of the update of the
    /// factor's entry `(i, k)`, ascending.
    pub fn updates(&self, i: usize, k: usize) -> Vec<usize> {
        (0..k).filter(|&j| self.below[j].binary_search(&k).is_ok() && self.below[j].binary_search(&i).is_ok()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An arrow: velocities 0..c couple with everything, each pair of
    /// leaves (c + 2l, c + 2l + 1) with each other and the core only.
    fn arrow(core: usize, leaves: usize) -> (usize, Vec<(usize, usize)>) {
        let n = core + 2 * leaves;
        let mut p = Vec::new();
        for i in 0..n {
            for j in 0..=i {
                let leaf_pair = i >= core && j >= core && (i - core) / 2 == (j - core) / 2;
                if j < core || leaf_pair {
                    p.push((i, j));
                }
            }
        }
        (n, p)
    }

    #[test]
    fn an_arrow_is_eliminated_without_fill_leaves_first() {
        let (n, p) = arrow(10, 6);
        let s = Pattern::new(n, &p);
        // The core is a clique, so whatever the ties of minimum degree
        // (here the last leaf pair ties with the core), nothing fills.
        assert_eq!(s.fill(), 0, "{:?}", s.order());
        // the first leaf pair (degree 11) goes before any core velocity (degree 21)
        assert_eq!(&s.order()[..2], &[10, 11]);
    }

    #[test]
    fn cost_grows_linearly_with_the_leaves() {
        let flops: Vec<usize> =
            [4, 8, 16, 32].iter().map(|&l| Pattern::new(arrow(10, l).0, &arrow(10, l).1).factor_flops()).collect();
        let d: Vec<usize> = flops.windows(2).map(|w| w[1] - w[0]).collect();
        assert_eq!(d[1], 2 * d[0]);
        assert_eq!(d[2], 2 * d[1]);
        let big = Pattern::new(arrow(10, 32).0, &arrow(10, 32).1);
        assert!(big.factor_flops() * 5 < big.dense_flops(), "{flops:?}");
    }

    #[test]
    fn a_path_fills_nothing_and_a_star_centre_goes_last() {
        // path 0-1-2-3-4: minimum degree takes an end each time
        let path: Vec<(usize, usize)> = (1..5).map(|i| (i, i - 1)).collect();
        let s = Pattern::new(5, &path);
        assert_eq!(s.fill(), 0);
        assert_eq!(s.factor_flops(), 4 * 2);
        // star around 0: the leaves go first (degree 1 against 5); with
        // one leaf left, it and the centre tie at degree 1 and the lower
        // index, the centre, goes
        let star: Vec<(usize, usize)> = (1..6).map(|i| (i, 0)).collect();
        let s = Pattern::new(6, &star);
        assert_eq!(s.order(), &[1, 2, 3, 4, 0, 5]);
        assert_eq!(s.fill(), 0);
        // the centre first would fill the whole 5 × 5 block of leaves; here
        // each leaf's column has the one non-zero of the centre's row
        assert!((0..4).all(|k| s.below(k) == [4]));
        assert_eq!(s.below(4), &[5]);
    }

    #[test]
    fn a_cycle_fills_and_its_updates_are_the_shared_columns() {
        // 4-cycle 0-1-2-3-0: eliminating 0 (degree 2) joins 1 and 3
        let cycle = [(1, 0), (2, 1), (3, 2), (3, 0)];
        let s = Pattern::new(4, &cycle);
        assert_eq!(s.order(), &[0, 1, 2, 3]);
        assert_eq!(s.fill(), 1);
        assert!(!s.in_matrix(3, 1) && s.in_matrix(1, 0));
        assert_eq!(s.below(0), &[1, 3]);
        // entry (3, 1) is updated by column 0, which has rows 1 and 3
        assert_eq!(s.updates(3, 1), vec![0]);
        assert_eq!(s.updates(2, 1), Vec::<usize>::new());
        // dense 4 × 4, b = 3, 2, 1, 0 entries below the pivots, b(b+1)/2 + b
        // each: 9 + 5 + 2 + 0
        assert_eq!(s.dense_flops(), 16);
    }
}
