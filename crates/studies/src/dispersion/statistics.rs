//! Statistics of a campaign (`statistics.json`): per metric and per draw,
//! over the runs that flew to the end, the count, mean, standard deviation
//! (with n − 1), min, max and the percentiles P1, P50, P90, P99 and P99.73
//! (the 3σ one-sided level of launcher load practice), with the count of
//! failed runs and the first failures.
//!
//! Percentiles interpolate linearly between order statistics: with the n
//! values sorted, `x_(1) ≤ … ≤ x_(n)`, P_p is at rank `h = (n − 1) p/100`
//! (from 0), `x_⌊h⌋ + (h − ⌊h⌋)(x_⌊h⌋+1 − x_⌊h⌋)` (Hyndman & Fan 1996,
//! definition 7: the default of numpy, pandas and R, so readers of the
//! table get the same numbers).

use super::Campaign;
use super::table::{Row, Status};
use serde::Serialize;

/// The percentiles reported, % (key suffixes `p1`, `p50`, …, `p99_73`).
pub const PERCENTILES: &[(&str, f64)] = &[("p1", 1.0), ("p50", 50.0), ("p90", 90.0), ("p99", 99.0), ("p99_73", 99.73)];

/// One column's statistics.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Column {
    /// Name.
    pub name: String,
    /// Values (runs flown to the end with the value defined).
    pub count: usize,
    /// Runs flown to the end without a value (e.g. not settled by burnout).
    pub undefined: usize,
    /// Mean.
    pub mean: Option<f64>,
    /// Standard deviation (n − 1).
    pub sigma: Option<f64>,
    /// Smallest.
    pub min: Option<f64>,
    /// Largest.
    pub max: Option<f64>,
    /// P1, P50, P90, P99, P99.73 ([`PERCENTILES`]).
    pub percentiles: Vec<(String, Option<f64>)>,
}

/// A failed run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Failure {
    /// Run index.
    pub run: u64,
    /// Time, s (`None`: before the flight).
    pub time_s: Option<f64>,
    /// Why.
    pub reason: String,
}

/// The campaign's statistics.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Statistics {
    /// The campaign (its shard is the whole).
    pub scenario_sha256: String,
    /// Seed.
    pub seed: u64,
    /// Runs.
    pub runs: u64,
    /// The case flown.
    pub case: String,
    /// Runs flown to the end.
    pub ok: usize,
    /// Runs that failed.
    pub failed: usize,
    /// The first 100 failures, by run.
    pub failures: Vec<Failure>,
    /// Per metric.
    pub metrics: Vec<Column>,
    /// Per dispersion (its draws, over the runs flown to the end).
    pub drawn: Vec<Column>,
}

/// The linearly interpolated percentile `p` (%) of `sorted` (ascending, not
/// empty): see the module documentation.
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * p / 100.0;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// The statistics of `values` (`None`: undefined) named `name`.
pub fn column(name: &str, values: impl Iterator<Item = Option<f64>>) -> Column {
    let mut undefined = 0;
    let mut v: Vec<f64> = Vec::new();
    for x in values {
        match x {
            Some(x) => v.push(x),
            None => undefined += 1,
        }
    }
    let n = v.len();
    let mean = (n > 0).then(|| v.iter().sum::<f64>() / n as f64);
    let sigma =
        mean.filter(|_| n > 1).map(|m| (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt());
    v.sort_by(f64::total_cmp);
    Column {
        name: name.to_string(),
        count: n,
        undefined,
        mean,
        sigma,
        min: v.first().copied(),
        max: v.last().copied(),
        percentiles: PERCENTILES.iter().map(|(k, p)| (k.to_string(), (n > 0).then(|| percentile(&v, *p)))).collect(),
    }
}

/// The statistics of the campaign's `rows` (sorted by run).
pub fn of(c: &Campaign, rows: &[Row]) -> Statistics {
    let ok: Vec<&Row> = rows.iter().filter(|r| r.status == Status::Ok).collect();
    let failures: Vec<Failure> = rows
        .iter()
        .filter_map(|r| match &r.status {
            Status::Failed { time, reason } => Some(Failure { run: r.run, time_s: *time, reason: reason.clone() }),
            Status::Ok => None,
        })
        .collect();
    Statistics {
        scenario_sha256: c.scenario_sha256.clone(),
        seed: c.seed,
        runs: c.runs,
        case: c.case.clone(),
        ok: ok.len(),
        failed: failures.len(),
        failures: failures.into_iter().take(100).collect(),
        metrics: c.metrics.iter().enumerate().map(|(i, m)| column(m, ok.iter().map(|r| r.metrics[i]))).collect(),
        drawn: c.drawn.iter().enumerate().map(|(i, d)| column(d, ok.iter().map(|r| Some(r.drawn[i])))).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_interpolate_as_numpy_does() {
        // numpy.percentile([1, 2, 3, 4, 10], [1, 50, 90, 99.73]) =
        // 1.04, 3.0, 7.6, 9.9352 (by hand: h = 4 p/100)
        let v = [1.0, 2.0, 3.0, 4.0, 10.0];
        for (p, want) in [(1.0, 1.04), (50.0, 3.0), (90.0, 7.6), (99.73, 9.9352), (0.0, 1.0), (100.0, 10.0)] {
            assert!((percentile(&v, p) - want).abs() < 1e-12, "P{p}");
        }
        assert_eq!(percentile(&[5.0], 99.0), 5.0);
    }

    #[test]
    fn column_counts_undefined_and_uses_n_minus_1() {
        let c = column("x", [Some(2.0), None, Some(4.0), Some(9.0)].into_iter());
        assert_eq!((c.count, c.undefined), (3, 1));
        assert_eq!(c.mean, Some(5.0));
        // ((−3)² + (−1)² + 4²) / 2 = 13
        assert!((c.sigma.unwrap() - 13f64.sqrt()).abs() < 1e-15);
        assert_eq!((c.min, c.max), (Some(2.0), Some(9.0)));
        let empty = column("y", [None].into_iter());
        assert_eq!((empty.mean, empty.sigma, empty.percentiles[0].1), (None, None, None));
    }
}
