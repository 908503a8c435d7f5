//! The `eom` command: derive, evaluate and simulate model files, fly the
//! paper's launcher, analyse its stability, run dispersion campaigns, export
//! FMUs, and the tank model; one module
//! per subcommand (`cmd`).

mod cmd;

use clap::{Parser, Subcommand};
use cmd::Fail;
use cmd::simulate::MethodName;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "eom",
    version,
    about = "Equations of motion from energies: derive, evaluate and simulate model files; fly the paper's launcher, analyse its stability, run dispersion campaigns; export FMUs; tank pendulum models",
    after_help = "Exit status: 0 success; 2 bad input (model, state, scenario, option or output path: every problem listed, up to 200 lines); 1 a numerical or runtime failure (what, when, and the state)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the derived mass matrix, forces and kinematics, with node counts.
    Derive {
        /// Model file (*.eom).
        model: PathBuf,
        /// Print LaTeX instead of text.
        #[arg(long)]
        latex: bool,
        /// Also print the symbolic Jacobians of der(x) = F(x, u, t).
        #[arg(long)]
        linearize: bool,
        /// Also print the equations truncated in these small quantities
        /// (comma-separated family names; overrides the model's `small` block).
        #[arg(long, value_delimiter = ',')]
        small: Option<Vec<String>>,
        /// Truncation order (default: the model's, else 1).
        #[arg(long)]
        order: Option<usize>,
        /// Print only the truncated equations (of --small or the model's
        /// `small` block), long ones broken into lines of about 100
        /// characters, not the full equations first.
        #[arg(long)]
        truncated_only: bool,
    },
    /// Evaluate the equations at one state and print JSON.
    Eval {
        /// Model file (*.eom).
        model: PathBuf,
        /// State file (JSON: t, parameters, parameter_rates, coordinates, velocities, inputs).
        #[arg(long)]
        state: PathBuf,
    },
    /// Fly the paper's launcher (or the scenario given): first-stage 6-DoF
    /// flight with slosh, wind, guidance and control; CSV histories, a
    /// summary and plots in the output folder.
    Fly {
        /// Scenario file (TOML); default: the paper's launcher, built in
        /// (scenarios/paper-launcher.toml).
        scenario: Option<PathBuf>,
        /// Output folder.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Only read and check the scenario (every bad key and value: exit
        /// 2) and list the flights it has; fly nothing, write nothing.
        #[arg(long)]
        check: bool,
    },
    /// Frozen-time stability along the nominal trajectory: closed- and
    /// open-loop modes (rigid, slosh, bending, actuator, controller) with and
    /// without slosh, the pitch loop's margins, Bode and Nichols charts.
    Stability {
        /// Scenario file (TOML); default: the paper's launcher, built in.
        scenario: Option<PathBuf>,
        /// Analysis times A:STEP:B, s (default 1:1:duration, the whole burn).
        #[arg(long)]
        times: Option<String>,
        /// Output folder.
        #[arg(long, default_value = "out-stability")]
        out: PathBuf,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// A dispersion (Monte Carlo) campaign: N flights of the scenario's
    /// [dispersions] case with values drawn from their distributions, in
    /// parallel; a Parquet table (one row per run), statistics.json and
    /// figures. Inside a Slurm job array or a Kubernetes indexed Job, flies
    /// that task's shard; `eom merge` joins the shards. Run again, the same
    /// command resumes (the runs on disk are skipped).
    Disperse {
        /// Scenario file (TOML) with a [dispersions] table; default: the
        /// paper's launcher, built in, with its documented dispersions.
        scenario: Option<PathBuf>,
        /// Runs in the whole campaign.
        #[arg(long)]
        runs: u64,
        /// Seed: run I draws from ChaCha8 (seed) on stream I.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Fly shard K of N (from 0): runs ⌊K·runs/N⌋ to ⌊(K+1)·runs/N⌋.
        /// Default: from SLURM_ARRAY_TASK_ID/_COUNT (or _MIN/_MAX) or
        /// JOB_COMPLETION_INDEX with --shards; else the whole campaign.
        #[arg(long)]
        shard: Option<String>,
        /// The shard count of a Kubernetes indexed Job (its completions).
        #[arg(long)]
        shards: Option<u64>,
        /// Fly run I alone and print its row as JSON (writes nothing).
        #[arg(long)]
        only: Option<u64>,
        /// Worker threads (default: one per core; RAYON_NUM_THREADS).
        #[arg(long)]
        threads: Option<usize>,
        /// Output folder (a shard's, or the whole campaign's).
        #[arg(long, default_value = "out-disperse")]
        out: PathBuf,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Merge the shard folders of one dispersion campaign: checks they
    /// belong together and that no run is missing or repeated, then writes
    /// the whole table, statistics.json and figures.
    Merge {
        /// Shard folders written by `eom disperse --shard`.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output folder.
        #[arg(long, default_value = "out-merge")]
        out: PathBuf,
        /// No summary table.
        #[arg(long)]
        quiet: bool,
    },
    /// Export a model file as a Functional Mock-up Unit (FMI 3.0 or 2.0; Model
    /// Exchange and Co-Simulation in one archive, Linux x86-64). Start values
    /// come from --state, else from states/NAME.json beside the model, else 0.
    #[command(allow_negative_numbers = true)]
    Fmu {
        /// Model file (*.eom).
        model: PathBuf,
        /// State file (JSON, as for `eval`): start values of parameters, inputs and states.
        #[arg(long)]
        state: Option<PathBuf>,
        /// FMI version.
        #[arg(long, value_enum, default_value = "3")]
        fmi: cmd::fmu::FmiVersion,
        /// Default tolerance of the co-simulation integrator (relative and
        /// absolute; the parameter eom.tolerance in the FMU).
        #[arg(long, default_value_t = 1e-9)]
        tolerance: f64,
        /// The co-simulation integrator.
        #[arg(long, value_enum, default_value = "dopri5")]
        integrator: cmd::fmu::IntegratorName,
        /// Output file (*.fmu).
        #[arg(long)]
        out: PathBuf,
    },
    /// Write the launcher model's state file (parameters, rates, inputs,
    /// coordinates, velocities: the JSON of eval, simulate and fmu) at a time
    /// of a case's flight.
    #[command(allow_negative_numbers = true)]
    State {
        /// Scenario file (TOML); the paper's launcher if absent.
        #[arg(long)]
        scenario: Option<PathBuf>,
        /// The case flown.
        #[arg(long, default_value = "nominal")]
        case: String,
        /// Time, s from lift-off.
        #[arg(long, default_value_t = 0.0)]
        at: f64,
        /// Model whose keys to write (a launcher model with the flight's names or a
        /// subset of them, e.g. fewer tanks or modes); models/launcher.eom if absent.
        #[arg(long)]
        model: Option<PathBuf>,
        /// Output file (JSON).
        #[arg(long)]
        out: PathBuf,
    },
    /// The equivalent pendulum model of a cylindrical tank (the paper's Eq. 1).
    #[command(allow_negative_numbers = true)]
    Tank {
        /// Tank diameter, m.
        #[arg(long)]
        diameter: f64,
        /// Liquid depth above the flat bottom, m.
        #[arg(long)]
        fill_height: f64,
        /// Liquid density, kg/m³.
        #[arg(long)]
        density: f64,
        /// Number of slosh modes.
        #[arg(long)]
        modes: usize,
        /// Axial acceleration for the frequencies, m/s² (default standard gravity).
        #[arg(long, default_value_t = 9.80665)]
        acceleration: f64,
        /// Damping ratio of every mode.
        #[arg(long, default_value_t = 0.0)]
        damping: f64,
        /// Print JSON: {"liquid_mass", "modes": [{"mass", "length", "hinge", "bob", "frequency_hz", "damping_ratio"}], "fixed": {...}}.
        #[arg(long)]
        json: bool,
    },
    /// Integrate a model file from a state (interpreted, no Rust needed).
    #[command(allow_negative_numbers = true)]
    Simulate {
        /// Model file (*.eom).
        model: PathBuf,
        /// Initial state file (JSON, as for `eval`); parameters and inputs stay constant,
        /// time-varying parameters follow the Taylor polynomial of their given rates.
        #[arg(long)]
        state: PathBuf,
        /// Final time, s.
        #[arg(long)]
        until: f64,
        /// Output CSV (columns t, coordinates, velocities, T, U, D); standard output if absent.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Integration method.
        #[arg(long, value_enum, default_value = "dopri5")]
        method: MethodName,
        /// Output interval, s (and the step of rk4).
        #[arg(long, default_value_t = 0.01)]
        dt: f64,
        /// Tolerance of the adaptive methods (relative and absolute).
        #[arg(long, default_value_t = 1e-9)]
        tol: f64,
    },
}

/// On SIGINT, SIGTERM or SIGHUP: removes this process's temporary files
/// and staging directories (see `eom_runtime::temporaries`) and exits with
/// 128 + the signal number, as a shell reports a process killed by it.
fn remove_temporaries_on_signals() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else { return };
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
        Command::Derive { model, latex, linearize, small, order, truncated_only } => {
            cmd::derive::run(&model, latex, linearize, small, order, truncated_only)
        }
        Command::Eval { model, state } => cmd::eval::run(&model, &state),
        Command::Simulate { model, state, until, out, method, dt, tol } => {
            cmd::simulate::run(&model, &state, until, out, method, dt, tol)
        }
        Command::Fly { scenario, out, quiet, check } => cmd::fly::run(scenario.as_deref(), &out, quiet, check),
        Command::Stability { scenario, times, out, quiet } => {
            cmd::stability::run(scenario.as_deref(), times.as_deref(), &out, quiet)
        }
        Command::Disperse { scenario, runs, seed, shard, shards, only, threads, out, quiet } => {
            let opts = cmd::disperse::Options { runs, seed, shard, shards, only, threads, quiet };
            cmd::disperse::run(scenario.as_deref(), &opts, &out)
        }
        Command::Fmu { model, state, fmi, tolerance, integrator, out } => {
            cmd::fmu::run(&model, state.as_deref(), fmi, tolerance, integrator, &out)
        }
        Command::State { scenario, case, at, model, out } => {
            cmd::state::run(scenario.as_deref(), &case, at, model.as_deref(), &out)
        }
        Command::Merge { dirs, out, quiet } => cmd::disperse::merge(&dirs, &out, quiet),
        Command::Tank { diameter, fill_height, density, modes, acceleration, damping, json } => {
            cmd::tank::run(diameter, fill_height, density, modes, acceleration, damping, json)
        }
    }
}
