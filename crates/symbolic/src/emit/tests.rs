//! Tests of the emitted code's shape (what it computes is tested against
//! the interpreter by the facade's integration tests).

use super::*;
use crate::algebra::expr::{Func, SymKind};
use crate::lower::tape::Op;

/// The generated code of the model file `path` (below the workspace's
/// root) and the text of its `fn NAME`, up to the next function.
fn function(path: &str, linearize: bool, name: &str) -> String {
    let file = format!("{}/../../{path}", env!("CARGO_MANIFEST_DIR"));
    let src = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{file}: {e}"));
    let eq = crate::mechanics::derive_text(&src).unwrap_or_else(|_| panic!("{file} derives"));
    let code = generate(&eq, Options { linearize }).to_string();
    let at = code.find(&format!("fn {name} (")).unwrap_or_else(|| panic!("{path}: no fn {name}"));
    let rest = &code[at + 4..];
    let end = rest.find("fn ").unwrap_or(rest.len());
    rest[..end].to_string()
}

/// Sines and cosines paired for one `sin_cos` call each: of a symbol at
/// the front, of a computed argument where the first of the two was;
/// every operand still before its use, and the values the same bit for
/// bit (the interpreter evaluates the reordered tape).
#[test]
fn sines_and_cosines_are_paired() {
    use crate::algebra::expr::Pool;
    let mut p = Pool::new();
    let x = p.symbol_expr("x", SymKind::Free(0));
    let y = p.symbol_expr("y", SymKind::Free(1));
    let xy = p.mul2(x, y);
    let sx = p.func(Func::Sin, x);
    let a = p.add2(xy, sx);
    let sa = p.func(Func::Sin, a);
    let ca = p.func(Func::Cos, a);
    let cx = p.func(Func::Cos, x);
    let cy = p.func(Func::Cos, y);
    let out1 = p.mul2(sa, cx);
    let out2 = p.add2(ca, cy);
    let tape = crate::lower::tape::build(&p, &[out1, out2]);
    let paired = pair_sin_cos(&tape);
    let ops = &paired.ops;
    for (i, op) in ops.iter().enumerate() {
        assert!(op.operands().iter().all(|&a| a < i), "operation {i} before its operands: {ops:?}");
    }
    let arg = |i: usize| match ops[i] {
        Op::Fn(f, a) => Some((f, a)),
        _ => None,
    };
    let first_fn = ops.iter().position(|o| matches!(o, Op::Fn(..))).unwrap();
    // sin x and cos x first, then sin a and cos a side by side
    assert!(ops[..first_fn].iter().all(|o| matches!(o, Op::Sym(_) | Op::Const(_))));
    let (f0, a0) = arg(first_fn).unwrap();
    let (f1, a1) = arg(first_fn + 1).unwrap();
    assert_eq!((a0, [f0, f1].contains(&Func::Sin) && [f0, f1].contains(&Func::Cos)), (a1, true));
    let sa_at = ops.iter().position(|o| matches!(o, Op::Fn(Func::Sin, a) if *a != a0)).unwrap();
    assert!(matches!(ops[sa_at + 1], Op::Fn(Func::Cos, b) if Some(b) == arg(sa_at).map(|(_, a)| a)));
    let at = [0.7, -1.3];
    let (before, after) = (tape.eval(&at, &mut Vec::new()), paired.eval(&at, &mut Vec::new()));
    assert_eq!(
        before.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        after.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
}

/// The launcher's evaluation takes the sines and cosines of its 12
/// slosh angles as lane families of its three modes (`psi_z[j, k]` and
/// `psi_y[j, k]` of each tank `j`), one vector of four lanes each: four
/// calls of `sin_cos_lanes`, no scalar call, nothing else trigonometric.
#[test]
fn the_launcher_takes_its_angles_in_lanes() {
    let dynamics = function("models/launcher.eom", false, "dynamics");
    assert_eq!(dynamics.matches("sin_cos_lanes (").count(), 4);
    assert_eq!(dynamics.matches("sin_cos (").count(), 0);
    assert!(!dynamics.contains("sin_cos_array"));
    assert!(!dynamics.contains("f64 :: sin") && !dynamics.contains("f64 :: cos"));
}

/// The 16-link cart's evaluation takes the sines and cosines of its 16
/// link angles in four calls of `sin_cos_array`, four angles each, and
/// nothing else trigonometric; each angle's two values are read from
/// its lane.
#[test]
fn a_small_model_takes_its_angles_four_at_a_time() {
    let dynamics = function("models/chain/cart16.eom", false, "dynamics");
    assert_eq!(dynamics.matches("sin_cos_array (").count(), 4);
    assert_eq!(dynamics.matches("[f64 ; 4usize]").count(), 8);
    assert_eq!(dynamics.matches("sin_cos").count(), 4);
    for n in 0..4 {
        assert_eq!(dynamics.matches(&format!("(trig_s [{n}usize] , trig_c [{n}usize])")).count(), 4);
    }
    assert!(!dynamics.contains("f64 :: sin") && !dynamics.contains("f64 :: cos"));
}

/// The leading pairs are the launcher's 12 slosh angles, one pair an
/// angle, each of a symbol; a model with one angle keeps the scalar
/// `sin_cos` (a batch is two angles or more).
#[test]
fn leading_pairs_are_the_symbols_sines_and_cosines() {
    let file = format!("{}/../../models/launcher.eom", env!("CARGO_MANIFEST_DIR"));
    let src = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{file}: {e}"));
    let eq = crate::mechanics::derive_text(&src).unwrap_or_else(|_| panic!("{file} derives"));
    let tape = pair_sin_cos(&crate::lower::tape::compile(&eq.model.pool, &eq.mass));
    let lead = leading_pairs(&tape);
    assert_eq!(lead.len(), 12);
    let mut angles: Vec<usize> = lead
        .iter()
        .map(|&(i, x)| match (&tape.ops[i], &tape.ops[i + 1]) {
            (Op::Fn(_, a), Op::Fn(_, b)) if *a == x && *b == x => x,
            other => panic!("not a pair of slot {x} at {i}: {other:?}"),
        })
        .collect();
    angles.sort_unstable();
    angles.dedup();
    assert_eq!(angles.len(), 12, "one pair an angle");
    assert!(angles.iter().all(|&a| matches!(tape.ops[a], Op::Sym(_))));
    let cart = function("models/examples/cart_pole.eom", false, "dynamics");
    assert!(!cart.contains("sin_cos_array") && cart.matches("sin_cos").count() <= 1, "{cart}");
}

/// A small model's `accelerations` is one body: the first pivot after
/// M's entries and before the forces' last operation, M never stored,
/// the runtime's path only on failure. The launcher keeps the trait's
/// (no second copy of its evaluation).
#[test]
fn small_models_evaluate_and_solve_in_one_body() {
    let acc = function("models/chain/cart4.eom", false, "accelerations");
    let pivot = acc.find("let d0 : f64 =").unwrap_or_else(|| panic!("no first pivot: {acc}"));
    let last_op = acc.rfind("let v").unwrap_or_else(|| panic!("no tape: {acc}"));
    assert!(pivot < last_op, "the factorization after the whole tape");
    // M's entries read where the tape computed them: the last one (the
    // cart's 4 × 4 entry, m[3] l[3]²) is a temporary, not `mass [`
    assert!(!acc.contains("mass") && !acc.contains("zeros"));
    assert!(acc.contains("ok &=") && acc.contains("accelerations_planned"));
    let file = format!("{}/../../models/launcher.eom", env!("CARGO_MANIFEST_DIR"));
    let src = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{file}: {e}"));
    let eq = crate::mechanics::derive_text(&src).unwrap_or_else(|_| panic!("{file} derives"));
    assert!(!generate(&eq, Options { linearize: false }).to_string().contains("fn accelerations ("));
}

#[test]
fn large_jacobians_are_a_tape_and_small_ones_code() {
    // the 2×3×2 launcher: its Jacobians (11 270 operations) are read
    // from their tape, and its evaluation is code
    let paper = function("models/launcher.eom", true, "jacobian_terms");
    assert!(paper.contains("Tape :: from_text"), "{}", &paper[..400]);
    assert!(!paper.contains("tmp ["));
    let dynamics = function("models/launcher.eom", true, "dynamics");
    assert!(dynamics.contains("tmp [") && !dynamics.contains("Tape"));
    // a small model's Jacobians are compiled: the 16-link chain's
    let small = function("models/chain/chain16.eom", true, "jacobian_terms");
    assert!(!small.contains("Tape") && small.contains("j . accel_x"), "{}", &small[..400]);
}
