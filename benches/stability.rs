//! The frozen-time stability analysis of the paper's launcher: one
//! analysis of 120 times (1 s to 120 s) for one configuration (slosh free,
//! bending free): at each time the linearization (model Jacobian terms and
//! the dual-number loop), the eigen-decomposition of both planes' closed and
//! open loops with participation factors, and the pitch loop's
//! pole–residue transfer function with its margins on 1200 frequencies;
//! then the responses at the 4 chosen times. The nominal flight is flown
//! once outside the timing (`stability/nominal_flight` times it alone); the
//! whole command (`stability/run`: two configurations, their flights, no
//! files) is timed too. All on one thread.

use criterion::{Criterion, criterion_group, criterion_main};
use eom_flight::PAPER_SCENARIO;
use eom_flight::run::steering;
use eom_flight::scenario::Scenario;
use eom_flight::sim::Flight;
use eom_studies::stability::{analyse, configurations, nominal, run};
use std::hint::black_box;

fn stability(c: &mut Criterion) {
    let sc = Scenario::from_toml(PAPER_SCENARIO).unwrap_or_else(|e| panic!("{e:?}"));
    let st = steering(&sc).unwrap_or_else(|e| panic!("{e}"));
    let (_, case) = configurations().remove(0);
    let nom = nominal(&sc, &case, &st).unwrap_or_else(|e| panic!("{e}"));
    let flight = Flight::new(&sc, &case, st.clone()).unwrap_or_else(|e| panic!("{e}"));
    let times: Vec<f64> = (1..=120).map(f64::from).collect();
    let states: Vec<Vec<f64>> = times.iter().map(|&t| nom.at(t).unwrap_or_else(|| panic!("no state"))).collect();
    let mut g = c.benchmark_group("stability");
    g.sample_size(10);
    g.bench_function("analysis_120_times", |b| {
        b.iter(|| {
            let mut n = 0;
            for (t, x) in times.iter().zip(&states) {
                let (p, _, _) = analyse(&flight, *t, black_box(x), 0.0).unwrap_or_else(|e| panic!("{e}"));
                n += p.planes[0].closed.len();
            }
            for t in [1.0, 27.0, 74.0, 120.0] {
                let x = nom.at(t).unwrap_or_else(|| panic!("no state"));
                let (_, _, r) = analyse(&flight, t, &x, 0.0).unwrap_or_else(|e| panic!("{e}"));
                n += r.gain_db.len();
            }
            n
        })
    });
    g.bench_function("one_time", |b| {
        b.iter(|| analyse(&flight, 74.0, black_box(&states[73]), 0.0).map(|p| p.0.planes.len()))
    });
    g.bench_function("linearize", |b| {
        b.iter(|| {
            eom_studies::stability::linearize::linearize(&flight, 74.0, black_box(&states[73]))
                .map(|l| l.closed[(30, 30)])
        })
    });
    g.bench_function("nominal_flight", |b| b.iter(|| nominal(black_box(&sc), &case, &st).map(|n| n.t.len())));
    g.bench_function("run", |b| b.iter(|| run(black_box(&sc), &times, &mut |_, _| {}).map(|r| r.configs.len())));
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = stability
}
criterion_main!(benches);
