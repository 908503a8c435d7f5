//! The evaluation inside an FMU against the compiled model: `der(x)` of the
//! launcher (2 tanks × 3 modes × 2 bending modes) at its bundled lift-off
//! state (`models/states/launcher.json`), ns per call.
//!
//! * `fmu_tape`: the generic evaluator of the FMU binary (the tape compiled
//!   by the JIT at instantiation, its solve too), [`eom_runtime::TapeModel::derivatives`];
//! * `fmu_call`: the same through the instance, as `fmi3GetContinuousStateDerivatives`
//!   and `fmi2GetDerivatives` run it (a copy of the symbol vector per call);
//! * `compiled`: the macro's code for the same model and point,
//!   `Launcher::accelerations` (pattern-following elimination).

use criterion::{Criterion, criterion_group, criterion_main};
use eom::Model;
use eom::flight::launcher::{Launcher, LauncherInputs, LauncherParameters, LauncherRates};
use eom::interp::Interpreter;
use eom_fmu::instance::{Instance, Kind};
use eom_fmu::model::FmuModel;
use nalgebra::SVector;
use std::hint::black_box;

fn fmu(c: &mut Criterion) {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let text = std::fs::read_to_string(format!("{root}/models/states/launcher.json")).expect("bundled state");
    let it = Interpreter::from_text(eom::flight::launcher::MODEL_TEXT).expect("launcher derives");
    let point = eom::state::parse_state(&it.eq, &text).expect("state");
    let ex = eom::fmu::exported(&it.eq, &point, 1e-9, eom::fmu::Integrator::Dopri5).expect("export");
    let tape = eom::symbolic::lower::tape::Tape::from_text(&ex.tape_text, ex.desc.symbols).expect("tape");
    let model = FmuModel::new(ex.desc, tape).expect("model");
    let mut syms = model.start_symbols();
    let x = model.start_state();
    model.load_state(&mut syms, point.t, &x);
    let mut dx = vec![0.0; x.len()];
    // what is timed is a successful evaluation, not an error's early return
    model.derivatives(&syms, &mut dx).expect("der(x) at the lift-off state");
    let mut g = c.benchmark_group("fmu");
    g.bench_function("launcher_2x3x2/fmu_tape", |b| {
        b.iter(|| model.derivatives(black_box(&syms), &mut dx).map(|_| dx[30]))
    });
    let mut inst = Instance::with_model("bench", Kind::ModelExchange, model);
    inst.enter_initialization("bench").expect("init");
    inst.derivatives("bench").expect("der(x) through the instance");
    g.bench_function("launcher_2x3x2/fmu_call", |b| b.iter(|| black_box(&inst).derivatives("bench").map(|d| d[30])));
    let v: serde_json::Value = serde_json::from_str(&text).expect("json");
    let p: LauncherParameters = serde_json::from_value(v["parameters"].clone()).expect("parameters");
    let r: LauncherRates = serde_json::from_value(v["parameter_rates"].clone()).expect("rates");
    let u: LauncherInputs = serde_json::from_value(v["inputs"].clone()).expect("inputs");
    let q = SVector::<f64, 23>::from_column_slice(&x[..23]);
    let w = SVector::<f64, 22>::from_column_slice(&x[23..]);
    Launcher::accelerations(point.t, &q, &w, &p, &r, &u).expect("the compiled accelerations");
    g.bench_function("launcher_2x3x2/compiled", |b| {
        b.iter(|| {
            Launcher::accelerations(black_box(point.t), black_box(&q), black_box(&w), black_box(&p), &r, black_box(&u))
                .map(|(_, a)| a[7])
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = fmu
}
criterion_main!(benches);
