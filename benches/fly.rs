//! One 120 s flight of the paper's launcher (2 tanks × 3 modes × 2 planes,
//! 2 bending modes per plane; the macro's generated model), and where the
//! time of a right-hand-side evaluation goes: the whole evaluation
//! (`rhs/flight`: schedule, environment, aerodynamics, propulsion, control,
//! model and solve, slosh diagnostics) against the generated model alone
//! (`rhs/model`: `Launcher::dynamics` and the pattern-following solve).
//! The number of evaluations per flight is printed.

use criterion::{Criterion, criterion_group, criterion_main};
use eom_flight::PAPER_SCENARIO;
use eom_flight::launcher::{Launcher, LauncherInputs, LauncherParameters, LauncherRates};
use eom_flight::run::{fly_case, steering};
use eom_flight::scenario::Scenario;
use eom_flight::sim::Flight;
use eom_runtime::{Flat, Model};
use nalgebra::SVector;
use std::hint::black_box;

fn fly(c: &mut Criterion) {
    let sc = Scenario::from_toml(PAPER_SCENARIO).unwrap_or_else(|e| panic!("{e:?}"));
    // the design flight once: every case flies its pitch programme
    let st = steering(&sc).unwrap_or_else(|e| panic!("{e}"));
    let mut g = c.benchmark_group("fly");
    g.sample_size(10);
    for name in ["wind", "elastic_wind", "elastic_wind_quasi_static"] {
        let i = sc.cases.iter().position(|c| c.name == name).unwrap_or(0);
        if let Ok(run) = fly_case(&sc, &sc.cases[i], &st, &mut |_| {}) {
            println!(
                "flight {name}: {} rhs evaluations, {} steps accepted, {} rejected, {} outputs",
                run.stats.rhs_evals, run.stats.accepted, run.stats.rejected, run.stats.outputs
            );
        }
        g.bench_function(format!("flight/{name}"), |b| {
            b.iter(|| fly_case(black_box(&sc), &sc.cases[i], &st, &mut |_| {}).map(|r| r.rows.len()))
        });
    }
    // the same with outputs every 0.5 s (what a dispersion study keeps)
    let mut coarse = sc.clone();
    coarse.flight.output_step = 0.5;
    let i = sc.cases.iter().position(|c| c.name == "wind").unwrap_or(0);
    g.bench_function("flight/wind_output_0.5s", |b| {
        b.iter(|| fly_case(black_box(&coarse), &sc.cases[i], &st, &mut |_| {}).map(|r| r.rows.len()))
    });
    // and with tolerance 1e-5 as well
    coarse.flight.tolerance = 1e-5;
    g.bench_function("flight/wind_output_0.5s_tol_1e-5", |b| {
        b.iter(|| fly_case(black_box(&coarse), &sc.cases[i], &st, &mut |_| {}).map(|r| r.rows.len()))
    });
    if let Ok(run) = fly_case(&coarse, &sc.cases[i], &st, &mut |_| {}) {
        println!("flight wind (0.5 s outputs, tol 1e-5): {} rhs evaluations", run.stats.rhs_evals);
    }
    // the wind case through the model file derived at run time (`--model
    // models/launcher.eom`: the tape evaluator), beside the compiled one
    let derived = eom_flight::model::LauncherModel::derive(eom_flight::launcher::MODEL_TEXT, "models/launcher.eom")
        .unwrap_or_else(|e| panic!("{e}"));
    let tape = Scenario { model: derived, ..sc.clone() };
    g.bench_function("flight/wind_model_file", |b| {
        b.iter(|| fly_case(black_box(&tape), &sc.cases[i], &st, &mut |_| {}).map(|r| r.rows.len()))
    });
    g.finish();
    // one evaluation at a mid-flight state (t = 60 s of the wind case)
    let i = sc.cases.iter().position(|c| c.name == "elastic_wind").unwrap_or(0);
    let run = fly_case(&sc, &sc.cases[i], &st, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
    let flight = Flight::new(&sc, &sc.cases[i], st.clone()).unwrap_or_else(|e| panic!("{e}"));
    let t = 60.0;
    let _ = run;
    let mut x = flight.initial_state();
    let sink_t = t;
    let _ = eom_runtime::integrate(
        &flight,
        0.0,
        &flight.initial_state(),
        sink_t,
        &eom_runtime::Options {
            method: eom_runtime::Method::dopri5(1e-6),
            output_step: Some(sink_t),
            ..Default::default()
        },
        &mut |_, y| {
            x = y.to_vec();
            Ok(())
        },
    );
    let mut dx = vec![0.0; x.len()];
    let mut g = c.benchmark_group("rhs");
    g.bench_function("flight", |b| b.iter(|| flight.evaluate(black_box(t), black_box(&x), &mut dx).map(|d| d.mass)));
    let s = flight.schedule().at(t);
    let mut v = flight.parameters(&s, 15.0);
    let (p, r) = (LauncherParameters::from_flat(&v.p), LauncherRates::from_flat(&v.r));
    let u = LauncherInputs { Fx: 370e3, gD: 9.8, ..Default::default() };
    let (nq, nv) = (Launcher::NQ, Launcher::NV);
    let q = SVector::<f64, { Launcher::NQ }>::from_column_slice(&x[..nq]);
    let w = SVector::<f64, { Launcher::NV }>::from_column_slice(&x[nq..nq + nv]);
    g.bench_function("model", |b| {
        b.iter(|| {
            Launcher::accelerations(black_box(t), black_box(&q), black_box(&w), black_box(&p), &r, black_box(&u))
                .map(|a| a.1[0])
        })
    });
    // the same through the flight's launcher-model interface (flat values
    // read into the generated structs, the mass matrix locked, the solve)
    v.u[flight.shape().loads[0]] = 370e3;
    v.u[flight.shape().gravity[2]] = 9.8;
    let mut out = vec![0.0; nq + nv];
    let none = vec![false; nv];
    g.bench_function("model/equations", |b| {
        b.iter(|| {
            flight
                .model()
                .equations()
                .accelerations(black_box(t), &x[..nq], &x[nq..nq + nv], black_box(&v), &none, &mut out)
                .map(|_| out[nq])
        })
    });
    g.bench_function("schedule", |b| b.iter(|| flight.schedule().at(black_box(t)).len()));
    g.finish();
}

// Criterion's own plots need a system font, which plotters (built here with
// an embedded font for the flight figures) does not look up: no plots.
criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = fly
}
criterion_main!(benches);
