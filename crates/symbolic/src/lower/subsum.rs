//! Shared partial sums and products: a sum of the tape that contains every
//! term of another sum, with the coefficients in one common ratio `r`, is
//! rewritten to add `r` times that sum instead of its terms; a product that
//! contains every factor of another, with the same exponents, to multiply
//! by that product:
//!
//! ```text
//! A = a + b + c,  B = a + b + c + d   →   B = A + d
//! P = x y,        Q = 3 x y z         →   Q = 3 P z
//! ```
//!
//! The expression pool keeps sums and products flat (a sum of sums is one
//! sum), so the common-subexpression elimination of [`crate::lower::tape::build`]
//! shares only whole ones. Chains write the same partial sums again and
//! again: the n-link pendulum's bob `i` moves with the cart and the links
//! `0..=i`, so its velocity, and every force and mass entry built from it,
//! carries the first `i` links' terms once more, O(n²) additions where O(n)
//! do. This pass finds, for each sum (product), the largest other one whose
//! terms are a strict subset of its own, takes it, and repeats on the terms
//! left; then it orders the tape again and drops the operations no output
//! needs.
//!
//! The values are the same sums added (products multiplied) in another
//! order: equal to rounding. The rewriting cannot make a cycle: along every
//! edge of the new tape the pair (largest original operand slot, term
//! count) strictly decreases (an original operand's operands are earlier
//! than itself; a sum used instead of terms has a subset of them, so no
//! larger operand and fewer terms).

use eom_tape::num::Num;
use eom_tape::tape::{Op, Tape};

/// A sum `c + Σ wᵢ xᵢ` or a product `c Π xᵢ^wᵢ`, its terms (factors) sorted
/// by slot.
struct Terms {
    product: bool,
    c: f64,
    t: Vec<(usize, f64)>,
}

/// The terms of a sum or product, if no slot appears twice.
fn terms(op: &Op) -> Option<Terms> {
    let (product, c, mut t): (bool, f64, Vec<(usize, f64)>) = match op {
        Op::Add(c0, ts) => (false, *c0, ts.iter().map(|&(c, x)| (x, c)).collect()),
        Op::Mul(c, fs) => (true, *c, fs.iter().map(|&(x, k)| (x, k.to_f64())).collect()),
        _ => return None,
    };
    t.sort_by_key(|&(x, _)| x);
    t.windows(2).all(|w| w[0].0 != w[1].0).then_some(Terms { product, c, t })
}

/// The weight of `a` in `b`, if `b` holds `a` once: for sums the ratio
/// `r` with `b`'s coefficients `r` times `a`'s (exactly: coefficients are
/// small rationals, and an inexact ratio would change the value beyond
/// rounding); for products 1, when every exponent is `a`'s.
fn fit(product: bool, a: &[(usize, f64)], b: &[(usize, f64)]) -> Option<f64> {
    let w = |x: usize| b.binary_search_by_key(&x, |&(s, _)| s).ok().map(|i| b[i].1);
    let r = if product { 1.0 } else { w(a[0].0)? / a[0].1 };
    (r.is_finite() && r != 0.0 && a.iter().all(|&(x, c)| w(x) == Some(r * c))).then_some(r)
}

/// The constant left in `b` (`c`) once `r` times `a` (constant `ac`) is
/// taken out, if exact: for sums `c − r ac`, only where `a` has no
/// constant or it is all of `c`; for products `c / ac`.
fn rest(product: bool, c: f64, r: f64, ac: f64) -> Option<f64> {
    if product {
        let q = c / ac;
        (q * ac == c && q.is_finite()).then_some(q)
    } else if ac == 0.0 {
        Some(c)
    } else {
        (c == r * ac).then_some(0.0)
    }
}

/// The tape with every sum and product rewritten over the largest sums
/// (products) its terms (factors) contain (see the module documentation),
/// reordered, unneeded operations dropped.
pub fn share(tape: Tape) -> Tape {
    let n = tape.ops.len();
    let all: Vec<Option<Terms>> = tape.ops.iter().map(terms).collect();
    let candidate = |s: &Terms| s.t.len() >= 2;
    // How many sums (products) of two or more terms contain each slot; each
    // such sum is filed under its rarest slot: a sum inside another holds
    // that slot too, and a rare slot's file is short (a common factor such
    // as the vehicle's mass is in hundreds of products).
    let mut count: [Vec<u32>; 2] = [vec![0; n], vec![0; n]];
    for s in all.iter().flatten().filter(|s| candidate(s)) {
        for &(x, _) in &s.t {
            count[s.product as usize][x] += 1;
        }
    }
    let mut filed: [Vec<Vec<u32>>; 2] = [vec![Vec::new(); n], vec![Vec::new(); n]];
    for (a, s) in all.iter().enumerate() {
        if let Some(s) = s
            && candidate(s)
        {
            let kind = s.product as usize;
            let rarest = s.t.iter().map(|&(x, _)| x).min_by_key(|&x| (count[kind][x], x)).unwrap_or_default();
            filed[kind][rarest].push(a as u32);
        }
    }
    let mut ops = tape.ops.clone();
    // the slots of the terms left of the sum being rewritten
    let mut inside = vec![false; n];
    for (b, s) in all.iter().enumerate() {
        let Some(Terms { product, c, t }) = s else { continue };
        let (product, size) = (*product, t.len());
        if size < 3 {
            continue;
        }
        let file = &filed[product as usize];
        let mut left = t.clone();
        for &(x, _) in &left {
            inside[x] = true;
        }
        let mut c = *c;
        let mut used: Vec<(f64, usize)> = Vec::new();
        loop {
            // candidates: wholly inside the terms left, strictly smaller
            // than the original, largest first
            let mut cands: Vec<(usize, usize)> = left
                .iter()
                .flat_map(|&(x, _)| &file[x])
                .map(|&a| a as usize)
                .filter(|&a| a != b)
                .filter_map(|a| {
                    let s = all[a].as_ref()?;
                    let len = s.t.len();
                    (len < size && s.t.iter().all(|&(x, _)| inside[x])).then_some((len, a))
                })
                .collect();
            cands.sort_by(|x, y| y.cmp(x));
            let pick = cands.into_iter().find_map(|(_, a)| {
                let s = all[a].as_ref()?;
                let r = fit(product, &s.t, &left)?;
                Some((a, r, rest(product, c, r, s.c)?))
            });
            let Some((a, r, c_left)) = pick else { break };
            c = c_left;
            used.push((r, a));
            let at = all[a].as_ref().map(|s| s.t.as_slice()).unwrap_or_default();
            for &(x, _) in at {
                inside[x] = false;
            }
            left.retain(|&(x, _)| inside[x]);
            if left.len() < 2 {
                break;
            }
        }
        for &(x, _) in &left {
            inside[x] = false;
        }
        if used.is_empty() {
            continue;
        }
        let kept = |x: usize| left.binary_search_by_key(&x, |&(s, _)| s).is_ok();
        ops[b] = match &tape.ops[b] {
            Op::Mul(_, fs) => Op::Mul(
                c,
                used.iter()
                    .map(|&(_, a)| (a, Num::int(1)))
                    .chain(fs.iter().copied().filter(|&(x, _)| kept(x)))
                    .collect(),
            ),
            Op::Add(_, ts) => {
                Op::Add(c, used.into_iter().chain(ts.iter().copied().filter(|&(_, x)| kept(x))).collect())
            }
            _ => continue,
        };
    }
    reorder(Tape { ops, outputs: tape.outputs })
}

/// The operations the outputs need, each after its operands (depth first
/// from the outputs in order, as [`crate::lower::tape::build`] orders them), the
/// slots renumbered.
fn reorder(tape: Tape) -> Tape {
    const NONE: usize = usize::MAX;
    let mut slot = vec![NONE; tape.ops.len()];
    let mut order: Vec<usize> = Vec::with_capacity(tape.ops.len());
    for &root in &tape.outputs {
        let mut stack: Vec<(usize, bool)> = vec![(root, false)];
        while let Some((i, done)) = stack.pop() {
            if slot[i] != NONE {
                continue;
            }
            if done {
                slot[i] = order.len();
                order.push(i);
                continue;
            }
            stack.push((i, true));
            for x in tape.ops[i].operands().into_iter().rev() {
                if slot[x] == NONE {
                    stack.push((x, false));
                }
            }
        }
    }
    tape.reordered(&order)
}

#[cfg(test)]
mod tests {
    use super::*;
    use eom_tape::tape::SymId;
    use proptest::prelude::*;

    /// Additions and multiplications of a tape, counted as binary operations
    /// (a sum of k terms is k − 1 additions, and its constant one more).
    fn binary_ops(t: &Tape) -> usize {
        t.ops
            .iter()
            .map(|o| match o {
                Op::Add(c0, ts) => ts.len() - 1 + (*c0 != 0.0) as usize,
                Op::Mul(_, fs) => fs.len() - 1,
                _ => 0,
            })
            .sum()
    }

    fn syms(n: usize) -> Vec<Op> {
        (0..n).map(|i| Op::Sym(SymId(i as u32))).collect()
    }

    /// The slot that loads symbol `i`.
    fn sym_slot(t: &Tape, i: u32) -> usize {
        t.ops.iter().position(|o| *o == Op::Sym(SymId(i))).unwrap_or_else(|| panic!("no symbol {i}: {t:?}"))
    }

    /// The sum of `terms` evaluated directly, and the sum of their
    /// magnitudes (the scale of its rounding).
    fn direct(c0: f64, terms: &[(f64, usize)], x: &[f64]) -> (f64, f64) {
        terms.iter().fold((c0, c0.abs()), |(s, m), &(c, i)| (s + c * x[i], m + (c * x[i]).abs()))
    }

    #[test]
    fn prefix_sums_add_one_term_each() {
        // S_k = x_0 + ... + x_k, k = 1..n−1, as the flat sums the pool
        // keeps: Σ k additions before, one each after
        let n = 12;
        let mut ops = syms(n);
        let mut outputs = Vec::new();
        for k in 1..n {
            outputs.push(ops.len());
            ops.push(Op::Add(0.0, (0..=k).map(|i| (1.0, i)).collect()));
        }
        let tape = Tape { ops, outputs };
        assert_eq!(binary_ops(&tape), (1..n).sum::<usize>());
        let shared = share(tape.clone());
        assert_eq!(binary_ops(&shared), n - 1);
        let x: Vec<f64> = (0..n).map(|i| 0.3 + 0.7 * i as f64).collect();
        let (a, b) = (tape.eval(&x, &mut Vec::new()), shared.eval(&x, &mut Vec::new()));
        for (k, (a, b)) in a.iter().zip(&b).enumerate() {
            let exact: f64 = x[..=k + 1].iter().sum();
            assert!((a - exact).abs() <= 1e-14 * exact && (b - exact).abs() <= 1e-14 * exact, "{k}: {a} {b} {exact}");
        }
    }

    #[test]
    fn a_sum_is_taken_with_its_ratio_and_constant() {
        // A = 1 + a − b; B = 3 + 3a − 3b + c = 3 A + c; C = 2 + 3a − 3b + c
        // cannot take A (its constant would be left inexactly split: 2 ≠ 3)
        let mut ops = syms(3);
        ops.push(Op::Add(1.0, vec![(1.0, 0), (-1.0, 1)]));
        ops.push(Op::Add(3.0, vec![(3.0, 0), (-3.0, 1), (1.0, 2)]));
        ops.push(Op::Add(2.0, vec![(3.0, 0), (-3.0, 1), (1.0, 2)]));
        let tape = Tape { ops, outputs: vec![3, 4, 5] };
        let shared = share(tape.clone());
        let b = &shared.ops[shared.outputs[1]];
        let a = shared.outputs[0];
        assert_eq!(b, &Op::Add(0.0, vec![(3.0, a), (1.0, sym_slot(&shared, 2))]), "{shared:?}");
        let Op::Add(_, c) = &shared.ops[shared.outputs[2]] else { panic!("{shared:?}") };
        assert_eq!(c.len(), 3, "{shared:?}");
        let x = [0.25, -1.5, 4.0];
        assert_eq!(tape.eval(&x, &mut Vec::new()), shared.eval(&x, &mut Vec::new()));
    }

    #[test]
    fn a_product_is_taken_when_its_exponents_match() {
        // A = 2 x y; B = 6 x y z = 3 A z; C = x² y z keeps its factors
        let mut ops = syms(3);
        let one = Num::int(1);
        ops.push(Op::Mul(2.0, vec![(0, one), (1, one)]));
        ops.push(Op::Mul(6.0, vec![(0, one), (1, one), (2, one)]));
        ops.push(Op::Mul(1.0, vec![(0, Num::int(2)), (1, one), (2, one)]));
        let tape = Tape { ops, outputs: vec![3, 4, 5] };
        let shared = share(tape.clone());
        let a = shared.outputs[0];
        assert_eq!(
            shared.ops[shared.outputs[1]],
            Op::Mul(3.0, vec![(a, one), (sym_slot(&shared, 2), one)]),
            "{shared:?}"
        );
        let Op::Mul(_, c) = &shared.ops[shared.outputs[2]] else { panic!("{shared:?}") };
        assert_eq!(c.len(), 3);
        let x = [0.5, -2.0, 3.0];
        assert_eq!(tape.eval(&x, &mut Vec::new()), shared.eval(&x, &mut Vec::new()));
    }

    #[test]
    fn a_later_sum_is_computed_first_and_unneeded_operations_go() {
        // B (slot 3) contains A (slot 4, after it); once B takes A, A is
        // computed first. The symbol only B's old terms read stays needed
        // by A; a dead operation (slot 5, no output) is dropped.
        let mut ops = syms(3);
        ops.push(Op::Add(0.0, vec![(1.0, 0), (1.0, 1), (1.0, 2)]));
        ops.push(Op::Add(0.0, vec![(1.0, 0), (1.0, 1)]));
        ops.push(Op::Mul(1.0, vec![(0, Num::int(1)), (2, Num::int(1))]));
        let tape = Tape { ops, outputs: vec![3, 4] };
        let shared = share(tape.clone());
        assert_eq!(shared.ops.len(), 5, "{shared:?}");
        let (b, a) = (shared.outputs[0], shared.outputs[1]);
        assert!(a < b, "{shared:?}");
        let x = [1.0, 2.0, 4.0];
        assert_eq!(shared.eval(&x, &mut Vec::new()), vec![7.0, 3.0]);
    }

    proptest! {
        /// Random sums of random subsets of symbols with small integer
        /// coefficients and constants (many nested in one another): the
        /// shared tape computes every sum to its rounding (the sum of the
        /// terms' magnitudes times a few ε), and never adds more.
        #[test]
        fn shared_sums_are_the_sums(
            sums in prop::collection::vec(
                (-2i32..3, prop::collection::vec((0usize..10, -3i32..4), 1..10)),
                1..40,
            ),
            x in prop::collection::vec(-10.0f64..10.0, 10),
        ) {
            let mut ops = syms(10);
            let mut outputs = Vec::new();
            let mut defs = Vec::new();
            for (c0, ts) in &sums {
                let mut ts: Vec<(f64, usize)> = ts.iter().filter(|t| t.1 != 0).map(|&(i, c)| (c as f64, i)).collect();
                ts.sort_by_key(|t| t.1);
                ts.dedup_by_key(|t| t.1);
                if ts.is_empty() {
                    continue;
                }
                outputs.push(ops.len());
                ops.push(Op::Add(*c0 as f64, ts.clone()));
                defs.push((*c0 as f64, ts));
            }
            let tape = Tape { ops, outputs };
            let shared = share(tape.clone());
            prop_assert!(binary_ops(&shared) <= binary_ops(&tape));
            let got = shared.eval(&x, &mut Vec::new());
            for ((c0, ts), g) in defs.iter().zip(&got) {
                let (want, scale) = direct(*c0, ts, &x);
                prop_assert!((g - want).abs() <= 16.0 * f64::EPSILON * scale, "{g} {want} {scale}");
            }
        }
    }
}
