//! Sines and cosines of one argument paired in a tape, and the leading
//! pairs batched four at a time (`eom_tape::trig::sin_cos_array`).

use crate::algebra::expr::Func;
use crate::lower::tape::{Op, Tape};

/// The most angles of one `sin_cos_array` call. Measured with batches of
/// 2, 4, 8 and 16 (a scratch timing loop of the n-link carts'
/// `accelerations`, the binaries alternated, docs/notes/speed-history.md "Sines and
/// cosines four angles at a time"): 4 was as fast as the best on each
/// cart, where 16 made the 16-link cart slower than one call an angle.
/// Tapes over [`INLINE_OPS`] operations keep one `sin_cos` call an angle:
/// batched, the launcher's evaluation took 2 348 ns instead of 2 115 (the
/// smallest of six criterion runs each, alternated).
pub(crate) const TRIG_BATCH: usize = 4;

/// The sine–cosine pairs of a symbol (`(Sin x, Cos x)` or `(Cos x, Sin
/// x)` at `i, i + 1`) that follow the tape's loads and constants, one after
/// the other, where [`pair_sin_cos`] puts them: each as its position `i`
/// and the slot of its argument `x`.
pub(crate) fn leading_pairs(tape: &Tape) -> Vec<(usize, usize)> {
    let ops = &tape.ops;
    let mut i = ops.iter().position(|op| !matches!(op, Op::Const(_) | Op::Sym(_))).unwrap_or(ops.len());
    let mut out = Vec::new();
    while let (Some(Op::Fn(f, a)), Some(Op::Fn(g, b))) = (ops.get(i), ops.get(i + 1)) {
        let pair = matches!((f, g), (Func::Sin, Func::Cos) | (Func::Cos, Func::Sin));
        if !(pair && a == b && matches!(ops[*a], Op::Sym(_))) {
            break;
        }
        out.push((i, *a));
        i += 2;
    }
    out
}

/// The tape reordered for one call of `eom_tape::trig::sin_cos` an angle
/// (in a small tape, those of the leading symbols four angles a call,
/// [`leading_pairs`], [`TRIG_BATCH`]):
/// the sine and the cosine of a symbol (a coordinate, mostly) first, in
/// pairs, where no other value is live across the calls; the sine and
/// cosine of a computed argument together where the first of them was.
/// Each operation still follows its operands (an operation moved earlier
/// goes just after another of the same operand, or to the front with a
/// symbol operand); the slots are renumbered.
///
/// Measured against the platform's `sin` and `cos`, which LLVM merged into
/// one `sincos` call at the first use (`cargo bench --bench rhs` and
/// `--bench fly`, docs/notes/speed-history.md "Sine and cosine"): the n-link cart's
/// evaluation and solve 132 → 112 ns (4 links), 321 → 277 ns (8),
/// 1 597 → 1 533 ns (16); the launcher model's 2.77 → 2.71 µs. The kernels
/// inlined instead cost the launcher 2.6 % in spills, and its calls left in
/// place 3.9 %.
pub(crate) fn pair_sin_cos(tape: &Tape) -> Tape {
    let ops = &tape.ops;
    let mut partner: Vec<Option<usize>> = vec![None; ops.len()];
    let mut first_of: rustc_hash::FxHashMap<(usize, bool), usize> = rustc_hash::FxHashMap::default();
    for (i, op) in ops.iter().enumerate() {
        if let Op::Fn(f @ (Func::Sin | Func::Cos), a) = op {
            let sine = *f == Func::Sin;
            match first_of.get(&(*a, !sine)) {
                Some(&j) if partner[j].is_none() => {
                    partner[j] = Some(i);
                    partner[i] = Some(j);
                }
                Some(_) => {}
                None => {
                    first_of.entry((*a, sine)).or_insert(i);
                }
            }
        }
    }
    let loads = |i: usize| matches!(ops[i], Op::Const(_) | Op::Sym(_));
    let of_symbol = |i: usize| matches!(ops[i], Op::Fn(_, a) if matches!(ops[a], Op::Sym(_)));
    let mut order: Vec<usize> = (0..ops.len()).filter(|&i| loads(i)).collect();
    // pairs of a symbol first, where no other value is live across the calls
    for (i, p) in partner.iter().enumerate() {
        if let Some(p) = *p
            && p > i
            && of_symbol(i)
        {
            order.extend([i, p]);
        }
    }
    // the rest in order, a pair where the first of the two was
    for (i, p) in partner.iter().enumerate() {
        match *p {
            _ if loads(i) => {}
            None => order.push(i),
            Some(_) if of_symbol(i) => {}
            Some(p) if p > i => order.extend([i, p]),
            Some(_) => {}
        }
    }
    tape.reordered(&order)
}
