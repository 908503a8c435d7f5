//! The example models of the specification derive and evaluate unchanged
//! (the rigid bodies through the Boltzmann–Hamel equations);
//! this repository keeps identical copies under models/examples so a clone
//! without ../shared tests them too.

use crate::common::*;

const ORDINARY: [&str; 4] = ["cart_pole", "double_pendulum", "reel_pendulum", "slosh_cart"];
const QUASI: [&str; 2] = ["rigid_body", "rigid_body_quat"];

fn shared_dir() -> Option<std::path::PathBuf> {
    let d = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/spec/examples");
    d.is_dir().then_some(d)
}

#[test]
fn copies_match_the_specification() {
    let Some(dir) = shared_dir() else {
        eprintln!("../shared/spec/examples not present: comparing nothing");
        return;
    };
    for name in ORDINARY.iter().chain(QUASI.iter()) {
        let spec = std::fs::read_to_string(dir.join(format!("{name}.eom"))).unwrap_or_default();
        let ours = std::fs::read_to_string(model_path(&format!("models/examples/{name}.eom"))).unwrap_or_default();
        assert!(!spec.is_empty(), "{name}: missing in shared");
        assert_eq!(spec, ours, "{name}: models/examples copy differs from the specification");
    }
}

#[test]
fn ordinary_examples_derive_and_evaluate() {
    let dirs: Vec<std::path::PathBuf> =
        std::iter::once(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/examples"))
            .chain(shared_dir())
            .collect();
    for dir in dirs {
        for name in ORDINARY.iter().chain(QUASI.iter()) {
            let src = std::fs::read_to_string(dir.join(format!("{name}.eom"))).unwrap_or_default();
            let it = eom::interp::Interpreter::from_text(&src).unwrap_or_else(|e| panic!("{name}: {e}"));
            let mut rng = Rng::new(7);
            for _ in 0..10 {
                let mut pt = unit_quaternions(&it, random_point(&it, &mut rng));
                if let Some(s) = it.eq.pool().find_symbol("Ixz") {
                    // A physical inertia tensor: |Ixz| < sqrt(Ixx Izz).
                    pt.values[s.0 as usize] *= 0.2;
                }
                let ev = eval(&it, &pt);
                assert!(ev.mass.iter().chain(ev.forces.iter()).all(|v| v.is_finite()), "{name}: finite");
                // M is symmetric (computed entry by entry, not mirrored) and positive definite.
                assert!(
                    (ev.mass.clone() - ev.mass.transpose()).abs().max() <= 1e-14 * ev.mass.abs().max(),
                    "{name}: symmetric"
                );
                assert!(ev.mass.clone().cholesky().is_some(), "{name}: positive definite");
                // T = ½ wᵀ M w for these scleronomic models with kinetic energy quadratic in w
                // (the reel pendulum's T has the extra ½ m L̇²).
                if *name != "reel_pendulum" {
                    let w = nalgebra::DVector::from_vec(pt.state(&it.eq)[it.eq.nq()..].to_vec());
                    close(ev.energy.kinetic, 0.5 * (w.transpose() * &ev.mass * &w)[0], 1e-12, name);
                }
            }
        }
    }
}
