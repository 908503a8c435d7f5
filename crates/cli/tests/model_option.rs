//! `--model FILE.eom` end to end: a model file with a mistake exits 2
//! naming its line and column, one that is not a launcher exits 2 listing
//! the contract's problems, a scenario of other sizes exits 2 naming both;
//! an edited launcher flies (`eom state` writes its keys, `eom eval`
//! evaluates them). The flights' agreement with the compiled path is
//! `eom-flight`'s `tests/launcher_models.rs`.

use crate::common::model_path;
use std::process::Command;

fn eom(args: &[&str]) -> (Option<i32>, String, String) {
    let run = Command::new(env!("CARGO_BIN_EXE_eom")).args(args).output().unwrap_or_else(|e| panic!("{e}"));
    (run.status.code(), String::from_utf8_lossy(&run.stdout).into(), String::from_utf8_lossy(&run.stderr).into())
}

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("eom-model-option-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
    dir
}

#[test]
fn a_bad_model_file_is_refused_with_its_place_or_its_problems() {
    let dir = scratch("bad");
    let text = std::fs::read_to_string(model_path("models/launcher.eom")).unwrap_or_default();
    let bad = dir.join("bad.eom");
    std::fs::write(&bad, text.replacen("let V = vec(u, v, w);", "let V = vec(u, v, w;", 1)).unwrap_or_default();
    let (code, _, err) = eom(&["fly", "--model", bad.to_str().unwrap_or(""), "--check"]);
    assert_eq!(code, Some(2), "{err}");
    let line = text.lines().position(|l| l.contains("let V = vec(u, v, w);")).map(|i| i + 1).unwrap_or(0);
    assert!(err.contains(&format!("bad.eom:{line}:24: expected `)`")), "{err}");
    for cmd in ["fly", "stability", "state"] {
        let mut args = vec![cmd, "--model", "MODEL"];
        let m = model_path("models/examples/double_pendulum.eom");
        args[2] = &m;
        if cmd == "state" {
            args.extend(["--out", "unused.json"]);
        } else {
            args.push("--out");
            args.push("unused");
        }
        let (code, _, err) = eom(&args);
        assert_eq!(code, Some(2), "{cmd}: {err}");
        assert!(err.contains("is not a launcher model") && err.contains("missing coordinate `xn`"), "{cmd}: {err}");
    }
    let (code, _, err) = eom(&["fly", "--model", "/nonexistent/x.eom", "--check"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("/nonexistent/x.eom"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_edited_launcher_flies_and_a_scenario_of_other_sizes_is_refused() {
    let dir = scratch("edit");
    let text = std::fs::read_to_string(model_path("models/launcher.eom")).unwrap_or_default();
    let edited = text
        .replacen("index j in 0..2;", "index j in 0..3;", 1)
        .replacen("index k in 0..3;", "index k in 0..2;", 1)
        .replacen("index i in 0..2;", "index i in 0..1;", 1);
    let model = dir.join("my-launcher.eom");
    std::fs::write(&model, edited).unwrap_or_default();
    let m = model.to_str().unwrap_or("");
    // the paper's scenario has two tanks and two bending modes
    let (code, _, err) = eom(&["fly", "--model", m, "--check"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("expected 3 tanks") && err.contains("found 2 tanks"), "{err}");
    assert!(err.contains("expected 1 frequencies") && err.contains("found 2 values"), "{err}");
    // the three-tank vehicle's state file has the edited model's keys
    let three = model_path("scenarios/examples/three-tank.toml");
    let state = dir.join("state.json");
    let (code, _, err) = eom(&[
        "state",
        "--scenario",
        &three,
        "--model",
        m,
        "--case",
        "wind",
        "--at",
        "30",
        "--out",
        state.to_str().unwrap_or(""),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&state).unwrap_or_default()).unwrap_or_default();
    assert!(v["coordinates"]["psi_z"].as_array().is_some_and(|a| a.len() == 3), "{v}");
    assert!(v["parameters"]["Phy"][2][1].as_array().is_some_and(|a| a.len() == 1), "{v}");
    // and `eom eval` evaluates it with that model
    let (code, _, err) = eom(&["eval", m, "--state", state.to_str().unwrap_or("")]);
    assert_eq!(code, Some(0), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The engines behind the command line: `eom eval` and `eom simulate` print
/// the same bytes with `--engine jit` and `--engine interpreter`; `--bench`
/// prints its one JSON line naming the engine; a bad engine or bench count,
/// or `--engine` without `--model` on a flight, is refused with exit 2.
#[test]
fn both_engines_give_the_same_output_and_bad_choices_are_refused() {
    let (model, state) = (model_path("models/examples/slosh_cart.eom"), model_path("models/states/slosh_cart.json"));
    let run = |cmd: &[&str], engine: &str| {
        let mut args = cmd.to_vec();
        args.extend(["--engine", engine]);
        let (code, out, err) = eom(&args);
        assert_eq!(code, Some(0), "{err}");
        out
    };
    let eval = ["eval", model.as_str(), "--state", state.as_str()];
    assert_eq!(run(&eval, "jit"), run(&eval, "interpreter"));
    let sim = ["simulate", model.as_str(), "--state", state.as_str(), "--until", "0.5"];
    assert_eq!(run(&sim, "jit"), run(&sim, "interpreter"));
    let mut bench = eval.to_vec();
    bench.extend(["--bench", "10"]);
    let line: serde_json::Value = serde_json::from_str(&run(&bench, "jit")).unwrap_or_default();
    assert_eq!((line["engine"].as_str(), line["evaluations"].as_u64()), (Some("jit"), Some(10)), "{line}");
    assert!(line["ns_per_evaluation"].as_f64().is_some_and(|x| x > 0.0) && line["compile_ms"].as_f64().is_some());
    for bad in [vec!["--engine", "llvm"], vec!["--bench", "0"]] {
        let mut args = eval.to_vec();
        args.extend(bad.iter().copied());
        let (code, _, err) = eom(&args);
        assert_eq!(code, Some(2), "{args:?}: {err}");
    }
    let (code, _, err) = eom(&["fly", "--engine", "interpreter", "--check"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--model"), "{err}");
}
