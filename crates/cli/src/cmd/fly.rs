//! `eom fly`: flies the paper's launcher or a scenario file.

use super::{Fail, emit};

use std::path::PathBuf;

/// The command line of `eom fly`.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario file (TOML); default: the paper's launcher, built in
    /// (scenarios/paper-launcher.toml).
    pub scenario: Option<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Only read and check the scenario (every bad key and value: exit
    /// 2) and list the flights it has; fly nothing, write nothing.
    #[arg(long)]
    pub check: bool,
    #[command(flatten)]
    pub model: super::ModelArg,
}

/// `eom fly`: checks the scenario (exit 2 naming every bad key), flies its
/// cases with a progress bar, prints the summary table (exit 1 on a
/// numerical failure, with its time and state).
pub fn run(a: Args) -> Result<(), Fail> {
    let Args { scenario, out, quiet, check, model } = a;
    let (scenario, out) = (scenario.as_deref(), out.as_path());
    use eom::flight::error::FlyError;
    use eom::studies::fly::fly;
    use eom::studies::fly::summary::table;
    let sc = super::scenario(scenario, &model)?;
    // the flights in order: the cases, then two per damping ratio of the sweep
    let mut names: Vec<String> = sc.cases.iter().map(|c| c.name.clone()).collect();
    for z in sc.sweep.iter().flat_map(|s| s.slosh_damping.iter()) {
        names.extend([format!("calm, ζ = {z:.0e}"), format!("wind, ζ = {z:.0e}")]);
    }
    if check {
        emit(format!("the scenario is valid: {} flights ({})\n", names.len(), names.join("; ")));
        return Ok(());
    }
    let bar = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        let total = (sc.flight.duration * 10.0).round() as u64 * names.len() as u64;
        let b = indicatif::ProgressBar::new(total);
        b.set_style(
            indicatif::ProgressStyle::with_template("{msg:>22} [{bar:40}] {percent:>3}% {elapsed_precise}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        b
    };
    let per_case = (sc.flight.duration * 10.0).round() as u64;
    let result = fly(&sc, out, &mut |i, t| {
        bar.set_message(names.get(i).cloned().unwrap_or_default());
        bar.set_position(i as u64 * per_case + (t * 10.0).round() as u64);
    });
    bar.finish_and_clear();
    match result {
        Ok(summary) => {
            emit(format!("{}\nresults in {}\n", table(&summary), out.display()));
            Ok(())
        }
        Err(e @ (FlyError::Simulation { .. } | FlyError::Guard { .. })) => Err(Fail(1, e.to_string())),
        Err(e @ FlyError::Io { .. }) => Err(Fail(1, e.to_string())),
        Err(e) => Err(Fail(2, e.to_string())),
    }
}
