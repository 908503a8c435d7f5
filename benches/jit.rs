//! The tape engines against the macro's compiled code, side by side in one
//! run: `der(x)` (the equations and the solve of `M der(w) = f`, as an
//! integrator's right-hand side) of the 2 × 3 × 2 launcher and the
//! 16-link pendulum on a cart, by the compiled code (`compiled`), the JIT
//! (`jit`) and the interpreter (`interpreter`), ns per call; and the JIT's
//! compilation of each tape (`compile`).
//!
//! The tape engines evaluate at the same point as the compiled code (the
//! state files' values for the launcher, written out for the cart).

use criterion::{Criterion, criterion_group, criterion_main};
use eom::Model;
use eom::engine::Engine;
use eom::interp::Interpreter;
use eom::runtime::Flat;
use nalgebra::SVector;
use std::hint::black_box;

mod l {
    eom::model!(file = "../models/launcher.eom");
}
mod k16 {
    eom::model!(file = "../models/chain/cart16.eom");
}

/// A model file's interpreter with `engine` and the symbol values of the
/// state file `state` (JSON text).
fn tape(src: &str, state: &str, engine: Engine) -> (Interpreter, Vec<f64>) {
    let eq = eom::symbolic::mechanics::derive_text(src).unwrap_or_else(|e| panic!("{e}"));
    let (it, error) = Interpreter::with_engine(eq, engine);
    assert_eq!(error, None);
    let point = eom::state::parse_state(&it.eq, state).unwrap_or_else(|e| panic!("{e}"));
    (it, point.values)
}

fn bench_tapes(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    src: &str,
    state: &str,
) {
    for engine in [Engine::Jit, Engine::Interpreter] {
        let (it, syms) = tape(src, state, engine);
        let mut dx = vec![0.0; it.eq.nq() + it.eq.nv()];
        g.bench_function(format!("{name}/{engine}"), |b| {
            b.iter(|| it.tape_model().derivatives(black_box(&syms), &mut dx).map(|_| dx[0]))
        });
    }
    let eq = eom::symbolic::mechanics::derive_text(src).unwrap_or_else(|e| panic!("{e}"));
    let (it, _) = Interpreter::with_engine(eq, Engine::Interpreter);
    let program = it.tape_model().program().clone();
    g.bench_function(format!("{name}/compile"), |b| {
        b.iter(|| eom_jit::JitProgram::compile(black_box(&program)).map(|j| j.chunks()))
    });
}

fn jit(c: &mut Criterion) {
    let mut g = c.benchmark_group("jit");
    g.sample_size(20);
    let launcher = include_str!("../models/launcher.eom");
    let state = include_str!("../models/states/launcher.json");
    // the compiled launcher at the state file's point: its coordinates,
    // velocities, parameters, rates and inputs in the model's order (the
    // generated layout's, as the derivation's: a test)
    let (it, syms) = tape(launcher, state, Engine::Interpreter);
    let m = &it.eq.model;
    let of = |ids: Vec<u32>| -> Vec<f64> { ids.iter().map(|&s| syms[s as usize]).collect() };
    let q = SVector::<f64, 23>::from_column_slice(&of(m.coords.elements.iter().map(|e| e.sym.0).collect()));
    let w = SVector::<f64, 22>::from_column_slice(&of(m.velocities.iter().map(|v| v.sym.0).collect()));
    let p = l::LauncherParameters::from_flat(&of(m.params.elements.iter().map(|e| e.sym.0).collect()));
    let r = l::LauncherRates::from_flat(&of(m.param_rates.iter().flatten().map(|s| s.0).collect()));
    let u = l::LauncherInputs::from_flat(&of(m.inputs.elements.iter().map(|e| e.sym.0).collect()));
    let t = syms[m.time.0 as usize];
    g.bench_function("launcher_2x3x2/compiled", |b| {
        b.iter(|| {
            l::Launcher::accelerations(black_box(t), black_box(&q), black_box(&w), black_box(&p), &r, black_box(&u))
                .map(|(_, a)| a[0])
        })
    });
    drop(it);
    bench_tapes(&mut g, "launcher_2x3x2", launcher, state);
    let cart = include_str!("../models/chain/cart16.eom");
    let cart_state = format!(
        r#"{{"t": 0.0, "parameters": {{"m0": 2.0, "m": {m}, "l": {l}, "g": 9.81}}, "inputs": {{"F": 1.0}},
            "coordinates": {{"x": 0.1, "th": {th}}}, "velocities": {{"x": 0.2, "th": {om}}}}}"#,
        m = serde_json::json!(vec![1.0; 16]),
        l = serde_json::json!(vec![0.5; 16]),
        th = serde_json::json!((0..16).map(|i| 0.15 + 0.05 * i as f64).collect::<Vec<_>>()),
        om = serde_json::json!((0..16).map(|i| 0.17 - 0.03 * i as f64).collect::<Vec<_>>()),
    );
    bench_tapes(&mut g, "cart16", cart, &cart_state);
    // the compiled code at the same points
    let qk = SVector::<f64, 17>::from_fn(|i, _| if i == 0 { 0.1 } else { 0.15 + 0.05 * (i - 1) as f64 });
    let wk = SVector::<f64, 17>::from_fn(|i, _| if i == 0 { 0.2 } else { 0.17 - 0.03 * (i - 1) as f64 });
    let pk = k16::CartParameters { m0: 2.0, m: [1.0; 16], l: [0.5; 16], g: 9.81 };
    let uk = k16::CartInputs { F: 1.0 };
    let rk = <k16::Cart as Model<17, 17>>::Rates::default();
    g.bench_function("cart16/compiled", |b| {
        b.iter(|| {
            k16::Cart::accelerations(
                black_box(0.0),
                black_box(&qk),
                black_box(&wk),
                black_box(&pk),
                &rk,
                black_box(&uk),
            )
            .map(|(_, a)| a[0])
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = jit
}
criterion_main!(benches);
