//! The JIT and the interpreter give the same results bit for bit: every
//! output of every bundled model's tape (the examples of the model-language
//! specification, the chains, the n-link carts and the launcher) at
//! pseudo-random symbol values, and the accelerations of `eom eval`'s solve.

use eom_interpreter::engine::Engine;
use eom_interpreter::interp::Interpreter;

/// Symbol values in [0.2, 1.2), from a linear congruential sequence (any
/// values would do: the two engines compute the same operations).
fn values(n: usize, seed: u64) -> Vec<f64> {
    let mut x = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (0..n)
        .map(|_| {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            0.2 + (x >> 11) as f64 / (1u64 << 53) as f64
        })
        .collect()
}

#[test]
fn every_bundled_model_evaluates_alike_in_both_engines() {
    let launcher = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/launcher.eom"))
        .unwrap_or_else(|e| panic!("{e}"));
    let models = eom_models::MODELS.iter().map(|m| (m.name, m.source.to_string())).chain([("launcher", launcher)]);
    for (name, src) in models {
        let eq = || eom_symbolic::mechanics::derive_text(&src).unwrap_or_else(|e| panic!("{name}: {e}"));
        let (jit, error) = Interpreter::with_engine(eq(), Engine::Jit);
        assert_eq!(error, None, "{name}");
        let (interp, _) = Interpreter::with_engine(eq(), Engine::Interpreter);
        assert_eq!((jit.engine(), interp.engine()), ("jit", "interpreter"), "{name}");
        let n = jit.tape_model().layout.symbols;
        for seed in 0..3 {
            let v = values(n, seed);
            let (a, b) = (jit.evaluate(&v), interp.evaluate(&v));
            let bits = |m: &[f64]| m.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(a.mass.as_slice()), bits(b.mass.as_slice()), "{name}: M");
            assert_eq!(bits(a.forces.as_slice()), bits(b.forces.as_slice()), "{name}: f");
            assert_eq!(bits(a.rates.as_slice()), bits(b.rates.as_slice()), "{name}: der(q)");
            assert_eq!(a.energy, b.energy, "{name}: energies");
            let (mut da, mut db) = (vec![0.0; jit.eq.nq() + jit.eq.nv()], vec![0.0; interp.eq.nq() + interp.eq.nv()]);
            let (ra, rb) = (jit.tape_model().derivatives(&v, &mut da), interp.tape_model().derivatives(&v, &mut db));
            assert_eq!(ra.is_ok(), rb.is_ok(), "{name}");
            assert_eq!(bits(&da), bits(&db), "{name}: der(x)");
        }
    }
}
