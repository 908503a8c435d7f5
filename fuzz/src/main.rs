//! `eom-fuzz`: mutation fuzzing of the `eom` command's input readers on
//! the stable toolchain (cargo-fuzz needs nightly's sanitizer flags).
//!
//! Three targets, each run through the real command line in a child
//! process, so that a panic, a stack overflow, an abort on exhausted memory
//! or a hang is seen as what it is:
//!
//! * `model`: `eom derive FILE` (lexer, parser, elaboration, derivation,
//!   printing) on mutated model files;
//! * `state`: `eom eval MODEL --state FILE` on mutated state files;
//! * `scenario`: `eom fly FILE --check` on mutated scenarios;
//! * `tape`: mutated tapes (the text an FMU carries in its resources),
//!   read, interpreted and compiled by the JIT in a child of this program
//!   (`eom-fuzz --read-tape FILE SYMBOLS`), the two engines compared bit
//!   for bit ([`tape`]).
//!
//! Seeds are the repository's models, states and scenario, plus the inputs
//! under `fuzz/corpus/TARGET/` (among them every input that once broke eom).
//! Run `i` of a campaign draws its target, seed and mutations from the
//! ChaCha stream `i` of the seed, so a run is reproduced alone with
//! `--only I`, whatever the number of jobs.
//!
//! A run passes when the command exits 0, 1 or 2 within the budget (wall
//! time and address space) without Rust's messages of a panic, a stack
//! overflow or exhausted memory in its error output, and a success prints no non-finite number. A failing input is
//! saved under `--out`/crashes with the reason; the exit status is 1 if any
//! run failed.

mod mutate;
mod tape;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

const USAGE: &str = "usage: eom-fuzz --eom PATH [--seconds S] [--runs N] [--seed K] [--jobs J] [--only I] \
                     [--time-limit S] [--memory-mb M] [--out DIR] [--root DIR]";

/// A campaign stops after this many failing runs (their inputs are saved).
const MAX_FAILURES: usize = 20;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Target {
    Model,
    State,
    Scenario,
    Tape,
}

impl Target {
    const ALL: [Target; 4] = [Target::Model, Target::State, Target::Scenario, Target::Tape];
    fn name(self) -> &'static str {
        match self {
            Target::Model => "model",
            Target::State => "state",
            Target::Scenario => "scenario",
            Target::Tape => "tape",
        }
    }
    fn ext(self) -> &'static str {
        match self {
            Target::Model => "eom",
            Target::State => "json",
            Target::Scenario => "toml",
            Target::Tape => "tape",
        }
    }
}

/// A seed input: its text and, for a state file, the model it belongs to;
/// for a tape, the number of symbols it reads.
#[derive(Clone, Debug)]
struct Seed {
    text: String,
    model: Option<PathBuf>,
    symbols: usize,
}

#[derive(Clone, Debug)]
struct Options {
    eom: PathBuf,
    root: PathBuf,
    out: PathBuf,
    seconds: f64,
    runs: u64,
    seed: u64,
    jobs: usize,
    only: Option<u64>,
    time_limit: f64,
    memory_mb: u64,
}

fn parse_args() -> Result<Options, String> {
    let mut o = Options {
        eom: PathBuf::new(),
        root: PathBuf::from("."),
        out: PathBuf::from("target/fuzz"),
        seconds: 60.0,
        runs: u64::MAX,
        seed: 1,
        jobs: std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
        only: None,
        time_limit: 20.0,
        memory_mb: 4096,
    };
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut i = 0;
    while i < args.len() {
        let key = args[i].as_str();
        let value = args.get(i + 1).ok_or_else(|| format!("{key} needs a value\n{USAGE}"))?;
        let num = |what: &str| value.parse::<f64>().map_err(|_| format!("{key}: expected {what}, found `{value}`"));
        match key {
            "--eom" => o.eom = PathBuf::from(value),
            "--root" => o.root = PathBuf::from(value),
            "--out" => o.out = PathBuf::from(value),
            "--seconds" => o.seconds = num("seconds")?,
            "--runs" => o.runs = num("a count")? as u64,
            "--seed" => o.seed = num("an integer")? as u64,
            "--jobs" => o.jobs = (num("a count")? as usize).max(1),
            "--only" => o.only = Some(num("a run index")? as u64),
            "--time-limit" => o.time_limit = num("seconds")?,
            "--memory-mb" => o.memory_mb = num("megabytes")? as u64,
            _ => return Err(format!("unknown option `{key}`\n{USAGE}")),
        }
        i += 2;
    }
    if o.eom.as_os_str().is_empty() {
        return Err(format!("--eom is required\n{USAGE}"));
    }
    // Each run works in its own directory: absolute paths.
    o.eom = std::fs::canonicalize(&o.eom).map_err(|e| format!("--eom {}: {e}", o.eom.display()))?;
    o.root = std::fs::canonicalize(&o.root).map_err(|e| format!("--root {}: {e}", o.root.display()))?;
    Ok(o)
}

fn read(path: &Path) -> Option<String> {
    std::fs::read_to_string(path).ok()
}

fn files(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| {
            d.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.extension().is_some_and(|e| e == ext)).collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// The seeds of each target, from the repository at `root`.
fn seeds(root: &Path) -> Vec<(Target, Vec<Seed>)> {
    let plain = |paths: Vec<PathBuf>| -> Vec<Seed> {
        paths.iter().filter_map(|p| read(p)).map(|text| Seed { text, model: None, symbols: 0 }).collect()
    };
    let mut models = Vec::new();
    for dir in ["models/examples", "models/chain", "models/bodies", "models", "fuzz/corpus/model"] {
        models.extend(files(&root.join(dir), "eom"));
    }
    let mut states = Vec::new();
    for (model, state) in [
        ("models/examples/slosh_cart.eom", "models/states/slosh_cart.json"),
        ("models/examples/rigid_body_quat.eom", "models/states/rigid_body_quat.json"),
        ("tests/models/launcher_1x1.eom", "tests/models/states/launcher_1x1.json"),
    ] {
        if let Some(text) = read(&root.join(state)) {
            states.push(Seed { text, model: Some(root.join(model)), symbols: 0 });
        }
    }
    let slosh = root.join("models/examples/slosh_cart.eom");
    for p in files(&root.join("fuzz/corpus/state"), "json") {
        if let Some(text) = read(&p) {
            states.push(Seed { text, model: Some(slosh.clone()), symbols: 0 });
        }
    }
    let mut scenarios = files(&root.join("scenarios"), "toml");
    scenarios.extend(files(&root.join("scenarios/examples"), "toml"));
    scenarios.extend(files(&root.join("fuzz/corpus/scenario"), "toml"));
    // tapes: the derived tapes of the examples and the small chains (the
    // larger models' derivations would slow a debug build's start)
    let mut tapes = Vec::new();
    let small = files(&root.join("models/examples"), "eom")
        .into_iter()
        .chain(["chain/chain2.eom", "chain/chain4.eom", "chain/cart4.eom"].iter().map(|f| root.join("models").join(f)));
    for p in small {
        if let Some(eq) = read(&p).and_then(|src| eom_symbolic::mechanics::derive_text(&src).ok()) {
            tapes.push(Seed { text: eq.tape().to_text(), model: None, symbols: eq.pool().symbols().len() });
        }
    }
    vec![
        (Target::Model, plain(models)),
        (Target::State, states),
        (Target::Scenario, plain(scenarios)),
        (Target::Tape, tapes),
    ]
}

/// What one run found wrong, if anything.
fn judge(target: Target, code: Option<i32>, timed_out: bool, stdout: &str, stderr: &str) -> Option<String> {
    if timed_out {
        return Some("over the time budget".into());
    }
    // Rust's own messages for a panic, a stack overflow and exhausted memory.
    if stderr.contains("panicked at")
        || stderr.contains("overflowed its stack")
        || stderr.contains("memory allocation of")
    {
        return Some(format!("crashed: {}", stderr.lines().find(|l| !l.trim().is_empty()).unwrap_or("")));
    }
    match code {
        None => return Some("killed by a signal (stack overflow, abort, memory budget)".into()),
        Some(0) => {}
        Some(1 | 2) => return None,
        Some(c) => return Some(format!("exit status {c} (the contract is 0, 1 or 2)")),
    }
    let non_finite = match target {
        Target::Model => stdout.contains("NaN") || stdout.contains("inf*") || stdout.contains(" inf"),
        Target::State => stdout.contains("null") || stdout.contains("NaN"),
        Target::Scenario | Target::Tape => false,
    };
    non_finite.then(|| "printed a non-finite result with exit status 0".into())
}

struct Outcome {
    target: Target,
    failure: Option<String>,
}

fn run_one(o: &Options, seeds: &[(Target, Vec<Seed>)], i: u64, work: &Path) -> Result<(Outcome, String), String> {
    let mut rng = ChaCha8Rng::seed_from_u64(o.seed);
    rng.set_stream(i);
    let live: Vec<&(Target, Vec<Seed>)> = seeds.iter().filter(|(_, s)| !s.is_empty()).collect();
    let (target, list) = live[rng.random_range(0..live.len())];
    let seed = &list[rng.random_range(0..list.len())];
    let input = mutate::input(&mut rng, &seed.text);
    std::fs::create_dir_all(work).map_err(|e| format!("{}: {e}", work.display()))?;
    let file = work.join(format!("input.{}", target.ext()));
    std::fs::write(&file, &input).map_err(|e| format!("{}: {e}", file.display()))?;
    let (out_path, err_path) = (work.join("stdout"), work.join("stderr"));
    let stdout = std::fs::File::create(&out_path).map_err(|e| e.to_string())?;
    let stderr = std::fs::File::create(&err_path).map_err(|e| e.to_string())?;
    let mut cmd = Command::new("prlimit");
    cmd.arg(format!("--as={}", o.memory_mb * 1024 * 1024)).arg("--");
    match target {
        Target::Model => cmd.arg(&o.eom).arg("derive").arg(&file),
        Target::State => {
            cmd.arg(&o.eom).arg("eval").arg(seed.model.as_deref().unwrap_or(Path::new("?"))).arg("--state").arg(&file)
        }
        Target::Scenario => cmd.arg(&o.eom).arg("fly").arg(&file).arg("--check"),
        Target::Tape => {
            let me = std::env::current_exe().map_err(|e| format!("cannot find eom-fuzz itself: {e}"))?;
            cmd.arg(me).arg("--read-tape").arg(&file).arg(seed.symbols.to_string())
        }
    };
    let mut child = cmd
        .current_dir(work)
        .stdin(Stdio::null())
        .stdout(stdout)
        .stderr(stderr)
        .spawn()
        .map_err(|e| format!("cannot run prlimit and {}: {e}", o.eom.display()))?;
    let start = Instant::now();
    let mut timed_out = false;
    let status = loop {
        if let Some(s) = child.try_wait().map_err(|e| e.to_string())? {
            break s;
        }
        if start.elapsed().as_secs_f64() > o.time_limit {
            timed_out = true;
            let _ = child.kill();
            break child.wait().map_err(|e| e.to_string())?;
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    let out = std::fs::read(&out_path).map(|b| String::from_utf8_lossy(&b).into_owned()).unwrap_or_default();
    let err = std::fs::read(&err_path).map(|b| String::from_utf8_lossy(&b).into_owned()).unwrap_or_default();
    let failure = judge(*target, status.code(), timed_out, &out, &err);
    Ok((Outcome { target: *target, failure }, input))
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.get(1).is_some_and(|a| a == "--read-tape") {
        let (file, symbols) = (args.get(2).map_or("", String::as_str), args.get(3).map_or("", String::as_str));
        std::process::exit(tape::check(file, symbols));
    }
    let o = match parse_args() {
        Ok(o) => o,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let seeds = seeds(&o.root);
    if seeds.iter().all(|(_, s)| s.is_empty()) {
        eprintln!("no seed inputs under {} (give --root, the repository)", o.root.display());
        std::process::exit(2);
    }
    for (t, s) in &seeds {
        eprintln!("eom-fuzz: {} seeds for `{}`", s.len(), t.name());
    }
    let crashes = o.out.join("crashes");
    let next = Arc::new(AtomicU64::new(o.only.unwrap_or(0)));
    let last = o.only.map_or(o.runs, |i| i + 1);
    let failures = Arc::new(AtomicUsize::new(0));
    let counts = Arc::new(Mutex::new([0u64; 4]));
    let start = Instant::now();
    let fatal = Arc::new(Mutex::new(None::<String>));
    std::thread::scope(|scope| {
        for j in 0..o.jobs {
            let (o, seeds, next, failures, counts, fatal, crashes) =
                (&o, &seeds, &next, &failures, &counts, &fatal, &crashes);
            scope.spawn(move || {
                let work = o.out.join(format!("work-{j}"));
                loop {
                    if start.elapsed().as_secs_f64() > o.seconds {
                        break;
                    }
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    if i >= last || failures.load(Ordering::SeqCst) >= MAX_FAILURES {
                        break;
                    }
                    match run_one(o, seeds, i, &work) {
                        Ok((outcome, input)) => {
                            if let Ok(mut c) = counts.lock() {
                                c[Target::ALL.iter().position(|t| *t == outcome.target).unwrap_or(0)] += 1;
                            }
                            if let Some(why) = outcome.failure {
                                failures.fetch_add(1, Ordering::SeqCst);
                                let _ = std::fs::create_dir_all(crashes);
                                let name = format!("{}-{i}.{}", outcome.target.name(), outcome.target.ext());
                                let _ = std::fs::write(crashes.join(&name), &input);
                                eprintln!(
                                    "eom-fuzz: run {i} ({}) failed: {why}; input saved as {}",
                                    outcome.target.name(),
                                    crashes.join(&name).display()
                                );
                            }
                        }
                        Err(e) => {
                            if let Ok(mut f) = fatal.lock() {
                                f.get_or_insert(e);
                            }
                            break;
                        }
                    }
                }
            });
        }
    });
    if let Ok(Some(e)) = fatal.lock().map(|f| f.clone()) {
        eprintln!("eom-fuzz: {e}");
        std::process::exit(2);
    }
    let c = counts.lock().map(|c| *c).unwrap_or_default();
    let total: u64 = c.iter().sum();
    let n = failures.load(Ordering::SeqCst);
    println!(
        "eom-fuzz: {total} runs in {:.0} s (model {}, state {}, scenario {}, tape {}), seed {}, {n} failed",
        start.elapsed().as_secs_f64(),
        c[0],
        c[1],
        c[2],
        c[3],
        o.seed
    );
    if n > 0 {
        std::process::exit(1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_contract_of_a_run() {
        assert_eq!(judge(Target::Model, Some(2), false, "", "k.eom:1:23: expected `}`"), None);
        assert_eq!(judge(Target::Scenario, Some(2), false, "", "floating-point number overflowed"), None);
        assert_eq!(judge(Target::State, Some(0), false, "{\"kinetic\": 1.0}", ""), None);
        let fails = [
            judge(Target::Model, Some(101), false, "", "thread 'main' panicked at src/x.rs:1:1"),
            judge(Target::Model, None, false, "", "thread 'main' has overflowed its stack"),
            judge(Target::Model, None, false, "", ""),
            judge(Target::Model, Some(3), false, "", ""),
            judge(Target::Model, Some(0), true, "", ""),
            judge(Target::Model, Some(0), false, "M = inf*m", ""),
            judge(Target::State, Some(0), false, "{\"kinetic\": null}", ""),
        ];
        assert!(fails.iter().all(Option::is_some), "{fails:?}");
    }
}
