//! Derivation time and node counts, for the example models, for n-link
//! planar chains (n = 2, 4, 8, 16) written in the model language, and for
//! the launcher as its tanks × modes × bending modes grow (1×1×1, 2×3×2,
//! 3×4×3, 4×6×2): `derive/NAME` is the symbolic derivation alone,
//! `codegen/NAME` derivation and Rust generation, what the macro does.
//!
//! Printed once per model: node counts of energies and equations as trees
//! (every use of a shared node counted) and as DAGs (distinct nodes), the
//! operation count after common-subexpression elimination, and the size of
//! the generated Rust code in bytes.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

/// The macro's expansion as it was measured before the Jacobians became an
/// option: with them (what `eom::model!(file = ..., linearize)` does).
const LINEARIZE: eom_symbolic::emit::Options = eom_symbolic::emit::Options { linearize: true };

const MODELS: [&str; 15] = [
    "models/examples/rigid_body.eom",
    "models/examples/rigid_body_quat.eom",
    "models/bodies/planar_pendulum.eom",
    "models/examples/cart_pole.eom",
    "models/examples/double_pendulum.eom",
    "models/examples/reel_pendulum.eom",
    "models/examples/slosh_cart.eom",
    "models/chain/chain2.eom",
    "models/chain/chain4.eom",
    "models/chain/chain8.eom",
    "models/chain/chain16.eom",
    "tests/models/launcher_1x1.eom",
    "models/launcher.eom",
    "tests/models/launcher_3x4.eom",
    "tests/models/launcher_4x6.eom",
];

fn derive(c: &mut Criterion) {
    let mut g = c.benchmark_group("derive");
    g.sample_size(10);
    for path in MODELS {
        let src = std::fs::read_to_string(format!("{}/../{path}", env!("CARGO_MANIFEST_DIR"))).unwrap_or_default();
        let name = path.rsplit('/').next().unwrap_or(path).trim_end_matches(".eom");
        if let Ok(eq) = eom_symbolic::mechanics::derive_text(&src) {
            let k = eq.counts();
            let code = eom_symbolic::emit::generate(&eq, LINEARIZE).to_string().len();
            println!(
                "counts {name}: energies tree {} dag {}; equations tree {} dag {}; cse ops {}; generated {} bytes",
                k.energies.tree, k.energies.dag, k.equations.tree, k.equations.dag, k.cse_ops, code
            );
        }
        g.bench_function(format!("derive/{name}"), |b| {
            b.iter(|| eom_symbolic::mechanics::derive_text(black_box(&src)).map(|e| e.nv()))
        });
        g.bench_function(format!("codegen/{name}"), |b| {
            b.iter(|| eom_symbolic::expand::expand_text(black_box(&src), LINEARIZE).map(|t| t.is_empty()))
        });
    }
    g.finish();
}

// Criterion's own plots need a system font, which plotters (built here with
// an embedded font for the flight figures) does not look up: no plots.
criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = derive
}
criterion_main!(benches);
