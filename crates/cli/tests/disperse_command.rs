//! `eom disperse` and `eom merge` end to end: a small campaign writes the
//! table, statistics and figures; `--only I` prints run I's row as the
//! table has it; a job array's environment picks the shard; bad options,
//! scenarios and folders exit 2 and name what is wrong.

use eom::studies::dispersion::table::{self, Status};
use std::path::{Path, PathBuf};
use std::process::Command;

fn eom(args: &[&str], env: &[(&str, &str)]) -> std::process::Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_eom"));
    c.args(args);
    for k in ["SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_MIN", "SLURM_ARRAY_TASK_MAX"] {
        c.env_remove(k);
    }
    c.env_remove("JOB_COMPLETION_INDEX");
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().unwrap_or_else(|e| panic!("{e}"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("eom-disperse-cmd-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// The built-in scenario cut to 30 s (every dispersion acts by then).
fn short_scenario(dir: &Path, extra: &str) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap_or_else(|e| panic!("{e}"));
    let path = dir.join("short.toml");
    let text = eom::flight::PAPER_SCENARIO.replacen("duration = 120.0", "duration = 30.0", 1) + extra;
    std::fs::write(&path, text).unwrap_or_else(|e| panic!("{e}"));
    path
}

fn text(o: &std::process::Output) -> (String, String) {
    (String::from_utf8_lossy(&o.stdout).to_string(), String::from_utf8_lossy(&o.stderr).to_string())
}

#[test]
fn a_campaign_writes_its_results_and_a_run_is_printed_alone() {
    let dir = tmp("campaign");
    let sc = short_scenario(&dir, "");
    let (s, out) = (sc.to_str().unwrap_or(""), dir.join("out"));
    let run = eom(&["disperse", s, "--runs", "5", "--seed", "9", "--out", out.to_str().unwrap_or(""), "--quiet"], &[]);
    let (stdout, stderr) = text(&run);
    assert_eq!(run.status.code(), Some(0), "{stderr}");
    assert!(stdout.contains("5 runs, 5 ok, 0 failed") && stdout.contains("peak_sloshing_moment_nm"), "{stdout}");
    for f in ["runs.parquet", "statistics.json", "campaign.json", "scenario.toml", "figures/scatter.png"] {
        assert!(out.join(f).exists(), "{f}");
    }
    let st: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("statistics.json")).unwrap_or_default())
            .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(st["runs"], 5);
    assert_eq!(st["failed"], 0);
    let t = table::read(&out.join("runs.parquet")).unwrap_or_else(|e| panic!("{e}"));
    // run 3 alone: the same draws and metrics, to the last bit
    let only = eom(&["disperse", s, "--runs", "5", "--seed", "9", "--only", "3"], &[]);
    let (json, stderr) = text(&only);
    assert_eq!(only.status.code(), Some(0), "{stderr}");
    let row: serde_json::Value = serde_json::from_str(&json).unwrap_or_else(|e| panic!("{e}: {json}"));
    assert_eq!(row["run"], 3);
    assert_eq!(row["status"], "ok");
    let r = &t.rows[3];
    assert_eq!(r.status, Status::Ok);
    for (name, v) in t.layout.drawn.iter().zip(&r.drawn) {
        assert_eq!(row["drawn"][name].as_f64(), Some(*v), "{name}");
    }
    for (name, v) in t.layout.metrics.iter().zip(&r.metrics) {
        assert_eq!(row["metrics"][name].as_f64(), *v, "{name}");
    }
    // the same command again resumes: nothing left to fly
    let again =
        eom(&["disperse", s, "--runs", "5", "--seed", "9", "--out", out.to_str().unwrap_or(""), "--quiet"], &[]);
    let (stdout, _) = text(&again);
    assert!(stdout.contains("0 flown") && stdout.contains("5 already on disk"), "{stdout}");
    // another seed into the same folder is refused
    let other =
        eom(&["disperse", s, "--runs", "5", "--seed", "8", "--out", out.to_str().unwrap_or(""), "--quiet"], &[]);
    assert_eq!(other.status.code(), Some(2));
    assert!(text(&other).1.contains("seed 9, not 8"), "{}", text(&other).1);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_job_array_environment_picks_the_shard() {
    let dir = tmp("array");
    let sc = short_scenario(&dir, "");
    let s = sc.to_str().unwrap_or("");
    let mut shards = Vec::new();
    for (k, env) in [
        (0u64, vec![("SLURM_ARRAY_TASK_ID", "1"), ("SLURM_ARRAY_TASK_MIN", "1"), ("SLURM_ARRAY_TASK_MAX", "2")]),
        (1, vec![("JOB_COMPLETION_INDEX", "1")]),
    ] {
        let out = dir.join(format!("shard-{k}"));
        let mut args = vec!["disperse", s, "--runs", "4", "--out", out.to_str().unwrap_or(""), "--quiet"];
        if k == 1 {
            args.extend(["--shards", "2"]);
        }
        let run = eom(&args, &env);
        let (stdout, stderr) = text(&run);
        assert_eq!(run.status.code(), Some(0), "{stderr}");
        assert!(stdout.contains(&format!("shard {k}/2 of 4 runs")), "{stdout}");
        let c: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("campaign.json")).unwrap_or_default())
                .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(c["shard"]["index"], k);
        assert!(!out.join("runs.parquet").exists(), "a shard leaves the whole table to merge");
        shards.push(out);
    }
    let merged = dir.join("merged");
    let mut args = vec!["merge"];
    args.extend(shards.iter().map(|p| p.to_str().unwrap_or("")));
    args.extend(["--out", merged.to_str().unwrap_or(""), "--quiet"]);
    let run = eom(&args, &[]);
    assert_eq!(run.status.code(), Some(0), "{}", text(&run).1);
    let t = table::read(&merged.join("runs.parquet")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(t.rows.iter().map(|r| r.run).collect::<Vec<_>>(), vec![0, 1, 2, 3]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_input_exits_2_naming_what_is_wrong() {
    let dir = tmp("bad");
    let sc = short_scenario(&dir, "");
    let s = sc.to_str().unwrap_or("");
    let out = dir.join("never");
    let o = out.to_str().unwrap_or("");
    for (args, env, says) in [
        (vec!["disperse", s, "--runs", "0", "--out", o], vec![], "--runs: expected 1 to 10000000 runs"),
        (vec!["disperse", s, "--runs", "10000001", "--out", o], vec![], "--runs: expected 1 to 10000000 runs"),
        (vec!["disperse", s, "--runs", "4", "--shard", "4/4", "--out", o], vec![], "--shard: expected K/N"),
        (vec!["disperse", s, "--runs", "4", "--only", "4"], vec![], "--only"),
        (vec!["disperse", s, "--runs", "4", "--threads", "0", "--out", o], vec![], "--threads"),
        (vec!["disperse", s, "--runs", "4", "--out", o], vec![("JOB_COMPLETION_INDEX", "0")], "--shards N"),
        (vec!["disperse", s, "--runs", "4", "--out", o], vec![("SLURM_ARRAY_TASK_ID", "x")], "SLURM_ARRAY_TASK_ID"),
    ] {
        let run = eom(&args, &env);
        assert_eq!(run.status.code(), Some(2), "{args:?}");
        assert!(text(&run).1.contains(says), "{args:?}: {}", text(&run).1);
        assert!(!out.exists(), "nothing is written");
    }
    // a bad dispersion, a scenario without [dispersions], a folder of other files
    let bad = short_scenario(
        &dir.join("b"),
        "\n[[dispersions.values]]\nname = \"x\"\nkeys = [\"site.latitude_deg\"]\ndistribution = \"normal\"\nsigma = -1.0\n",
    );
    let run = eom(&["disperse", bad.to_str().unwrap_or(""), "--runs", "2", "--out", o], &[]);
    assert_eq!(run.status.code(), Some(2));
    assert!(text(&run).1.contains("`dispersions.values[13].sigma`: expected a positive number"), "{}", text(&run).1);
    let cut = eom::flight::PAPER_SCENARIO.split("[dispersions]").next().unwrap_or("").to_string();
    let plain = dir.join("plain.toml");
    std::fs::write(&plain, cut).unwrap_or_else(|e| panic!("{e}"));
    let run = eom(&["disperse", plain.to_str().unwrap_or(""), "--runs", "2", "--out", o], &[]);
    assert_eq!(run.status.code(), Some(2));
    assert!(text(&run).1.contains("`dispersions`: expected a [dispersions] table"), "{}", text(&run).1);
    let busy = dir.join("busy");
    std::fs::create_dir_all(&busy).unwrap_or_else(|e| panic!("{e}"));
    std::fs::write(busy.join("notes.txt"), "mine").unwrap_or_else(|e| panic!("{e}"));
    let run = eom(&["disperse", s, "--runs", "2", "--out", busy.to_str().unwrap_or(""), "--quiet"], &[]);
    assert_eq!(run.status.code(), Some(2));
    assert!(text(&run).1.contains("holds no eom campaign"), "{}", text(&run).1);
    assert_eq!(std::fs::read_dir(&busy).map(|d| d.count()).unwrap_or(0), 1, "the folder is left as it was");
    let run = eom(&["merge", busy.to_str().unwrap_or(""), "--out", o], &[]);
    assert_eq!(run.status.code(), Some(2));
    let err = text(&run).1;
    assert!(err.contains("no campaign.json"), "{err}");
    // the shard folder is input, not --out
    assert!(err.starts_with(&format!("{}: no campaign.json", busy.display())), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
