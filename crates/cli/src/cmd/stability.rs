//! `eom stability`: frozen-time stability along the nominal trajectory.

use super::{Fail, emit};

use std::path::PathBuf;

/// The command line of `eom stability`.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario file (TOML); default: the paper's launcher, built in.
    pub scenario: Option<PathBuf>,
    /// Analysis times A:STEP:B, s (default 1:1:duration, the whole burn).
    #[arg(long)]
    pub times: Option<String>,
    /// Output folder.
    #[arg(long, default_value = "out-stability")]
    pub out: PathBuf,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    #[command(flatten)]
    pub model: super::ModelArg,
}

/// Parses `A:STEP:B` (seconds).
fn parse_times(spec: &str) -> Result<(f64, f64, f64), Fail> {
    let parts: Vec<&str> = spec.split(':').collect();
    let bad = || Fail(2, format!("--times: expected A:STEP:B in seconds (e.g. 1:1:120), got `{spec}`"));
    if parts.len() != 3 {
        return Err(bad());
    }
    let n = |s: &str| s.trim().parse::<f64>().map_err(|_| bad());
    Ok((n(parts[0])?, n(parts[1])?, n(parts[2])?))
}

/// `eom stability`: checks the scenario and the times (exit 2), flies the
/// nominal flights, linearizes and analyses at every time with a progress
/// bar, writes the tables and figures and prints the summary (exit 1 on a
/// numerical failure).
pub fn run(a: Args) -> Result<(), Fail> {
    let Args { scenario, times, out, quiet, model } = a;
    let (scenario, times, out) = (scenario.as_deref(), times.as_deref(), out.as_path());
    use eom::flight::error::FlyError;
    use eom::studies::stability;
    let sc = super::scenario(scenario, &model)?;
    let (a, step, b) = match times {
        Some(s) => parse_times(s)?,
        None => (1.0, 1.0, sc.flight.duration),
    };
    let times = stability::times(a, step, b, sc.flight.duration).map_err(|e| Fail(2, e))?;
    eom::studies::output::check(out).map_err(|e| Fail(2, e.to_string()))?;
    let n = times.len() as u64;
    let bar = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        let b = indicatif::ProgressBar::new(2 * n);
        b.set_style(
            indicatif::ProgressStyle::with_template("{msg:>10} [{bar:40}] {percent:>3}% {elapsed_precise}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        b
    };
    let names = stability::configurations();
    let mut done = 0u64;
    let result = stability::run(&sc, &times, &mut |c, _| {
        done += 1;
        bar.set_message(names.get(c).map(|n| n.0).unwrap_or_default());
        bar.set_position(done);
    })
    .and_then(|r| stability::write(out, &r).map(|_| r));
    bar.finish_and_clear();
    match result {
        Ok(report) => {
            emit(format!("{}\nresults in {}\n", stability::table(&report.summary), out.display()));
            Ok(())
        }
        Err(e @ (FlyError::Scenario(_) | FlyError::Output { .. })) => Err(Fail(2, e.to_string())),
        Err(e) => Err(Fail(1, e.to_string())),
    }
}
