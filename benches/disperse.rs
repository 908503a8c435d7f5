//! Dispersion throughput: flights per second of the built-in campaign (its
//! case `elastic_wind_quasi_static`, 120 s, the built-in dispersions) on
//! this machine's cores,
//! the way `eom disperse` flies them (rayon over the runs of a chunk); and
//! one run alone (draws, scenario, schedule, flight, metrics). The issue's
//! target: 10⁴ flights in under 3 minutes on 2 cores (≥ 55 flights/s).

use criterion::{Criterion, criterion_group, criterion_main};
use eom_flight::PAPER_SCENARIO;
use eom_flight::scenario::Scenario;
use eom_studies::dispersion::prepare;
use rayon::prelude::*;
use std::hint::black_box;

fn disperse(c: &mut Criterion) {
    let sc = Scenario::from_toml(PAPER_SCENARIO).unwrap_or_else(|e| panic!("{e:?}"));
    let p = prepare(&sc).unwrap_or_else(|e| panic!("{e}"));
    let mut g = c.benchmark_group("disperse");
    g.sample_size(10);
    g.bench_function("one_run", |b| b.iter(|| p.run_one(1, black_box(3))));
    let batch = 32u64;
    let threads = rayon::current_num_threads();
    g.throughput(criterion::Throughput::Elements(batch));
    g.bench_function(format!("{batch}_runs_on_{threads}_threads"), |b| {
        b.iter(|| (0..batch).into_par_iter().map(|i| p.run_one(1, i)).collect::<Vec<_>>())
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = disperse
}
criterion_main!(benches);
