//! The `eom` command: derive, evaluate and simulate model files, fly the
//! paper's launcher, analyse its stability, run dispersion campaigns, export
//! FMUs, and the tank model; one module
//! per subcommand (`cmd`).

mod cmd;

use clap::{Parser, Subcommand};
use cmd::Fail;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "eom",
    version,
    about = "Equations of motion from energies. Model tools (any model file): derive, eval, simulate, fmu, state. Launcher studies: fly, stability, disperse, merge, tank.",
    after_help = "Exit status: 0 success; 2 bad input (model, state, scenario, option or output path: every problem listed, up to 200 lines); 1 a numerical or runtime failure (what, when, and the state)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    // Model tools: any model file.
    /// Print the derived mass matrix, forces and kinematics, with node counts.
    Derive(cmd::derive::Args),
    /// Evaluate the equations at one state and print JSON.
    Eval(cmd::eval::Args),
    /// Integrate a model file from a state (interpreted, no Rust needed).
    #[command(allow_negative_numbers = true)]
    Simulate(cmd::simulate::Args),
    /// Export a model file as a Functional Mock-up Unit (FMI 3.0 or 2.0; Model
    /// Exchange and Co-Simulation in one archive, Linux x86-64). Start values
    /// come from --state, else from states/NAME.json beside the model, else 0.
    #[command(allow_negative_numbers = true)]
    Fmu(cmd::fmu::Args),
    /// Write the launcher model's state file (parameters, rates, inputs,
    /// coordinates, velocities: the JSON of eval, simulate and fmu) at a time
    /// of a case's flight.
    #[command(allow_negative_numbers = true)]
    State(cmd::state::Args),
    // Launcher studies: the launcher model through a scenario.
    /// Fly the paper's launcher (or the scenario given): first-stage 6-DoF
    /// flight with slosh, wind, guidance and control; CSV histories, a
    /// summary and plots in the output folder.
    Fly(cmd::fly::Args),
    /// Frozen-time stability along the nominal trajectory: closed- and
    /// open-loop modes (rigid, slosh, bending, actuator, controller) with and
    /// without slosh, the pitch loop's margins, Bode and Nichols charts.
    Stability(cmd::stability::Args),
    /// A dispersion (Monte Carlo) campaign: N flights of the scenario's
    /// [dispersions] case with values drawn from their distributions, in
    /// parallel; a Parquet table (one row per run), statistics.json and
    /// figures. Inside a Slurm job array or a Kubernetes indexed Job, flies
    /// that task's shard; `eom merge` joins the shards. Run again, the same
    /// command resumes (the runs on disk are skipped).
    Disperse(cmd::disperse::Args),
    /// Merge the shard folders of one dispersion campaign: checks they
    /// belong together and that no run is missing or repeated, then writes
    /// the whole table, statistics.json and figures.
    Merge(cmd::disperse::MergeArgs),
    /// The equivalent pendulum model of a tank's liquid: a flat cylinder
    /// (the paper's Eq. 1, closed form), a domed tank, a sphere or a wall
    /// contour (finite elements); positions from the tank's lowest point.
    #[command(allow_negative_numbers = true)]
    Tank(cmd::tank::Args),
}

/// On SIGINT, SIGTERM, SIGHUP or SIGXFSZ (a file-size limit reached while
/// writing a result): removes this process's temporary files
/// and staging directories (see `eom_runtime::temporaries`) and exits with
/// 128 + the signal number, as a shell reports a process killed by it.
fn remove_temporaries_on_signals() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM, SIGXFSZ};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP, SIGXFSZ]) else { return };
    std::thread::spawn(move || {
        if let Some(sig) = signals.forever().next() {
            eom_runtime::temporaries::remove_temporaries();
            eprintln!("eom: stopped by signal {sig}; its temporary files are removed");
            std::process::exit(128 + sig);
        }
    });
}

fn main() -> ExitCode {
    // before anything that could execute an instruction this processor lacks
    if let Err(msg) = eom_runtime::cpu::check() {
        eprintln!("{msg}");
        return ExitCode::from(1);
    }
    remove_temporaries_on_signals();
    let cli = Cli::parse();
    match run(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Fail(code, msg)) => {
            eprintln!("{}", bounded(&msg));
            ExitCode::from(code)
        }
    }
}

/// At most [`MAX_LINES`] lines of at most [`MAX_LINE`] characters of a
/// message, with a count of what was left out.
fn bounded(msg: &str) -> String {
    let lines: Vec<&str> = msg.lines().collect();
    let mut out: Vec<String> = lines
        .iter()
        .take(MAX_LINES)
        .map(|l| match l.char_indices().nth(MAX_LINE) {
            Some((i, _)) => format!("{}… ({} more characters)", &l[..i], l.chars().count() - MAX_LINE),
            None => l.to_string(),
        })
        .collect();
    if lines.len() > MAX_LINES {
        out.push(format!("… and {} more lines", lines.len() - MAX_LINES));
    }
    out.join("\n")
}

/// Most lines of an error message.
const MAX_LINES: usize = 200;
/// Most characters of one line of an error message.
const MAX_LINE: usize = 1000;

fn run(cmd: Command) -> Result<(), Fail> {
    match cmd {
        Command::Derive(a) => cmd::derive::run(a),
        Command::Eval(a) => cmd::eval::run(a),
        Command::Simulate(a) => cmd::simulate::run(a),
        Command::Fmu(a) => cmd::fmu::run(a),
        Command::State(a) => cmd::state::run(a),
        Command::Fly(a) => cmd::fly::run(a),
        Command::Stability(a) => cmd::stability::run(a),
        Command::Disperse(a) => cmd::disperse::run(a),
        Command::Merge(a) => cmd::disperse::merge(a),
        Command::Tank(a) => cmd::tank::run(a),
    }
}
