//! `eom fly` end to end: a bad scenario exits 2 and writes nothing; the
//! built-in scenario writes every case, the summary and the figures.

use eom::flight::PAPER_SCENARIO;
use eom::flight::scenario::Scenario;

/// The paper's scenario with one edit (`from` must occur in it).
fn edited(from: &str, to: &str) -> String {
    assert!(PAPER_SCENARIO.contains(from), "the scenario has no `{from}`");
    PAPER_SCENARIO.replacen(from, to, 1)
}

#[test]
fn eom_fly_with_a_bad_scenario_exits_2_and_writes_nothing() {
    let dir = std::env::temp_dir().join(format!("eom-bad-scenario-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap_or_default();
    let file = dir.join("bad.toml");
    std::fs::write(&file, edited("mass = 1500.0", "mass = -1500.0")).unwrap_or_default();
    let out = dir.join("out");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_eom"))
        .args(["fly", file.to_str().unwrap_or(""), "--out", out.to_str().unwrap_or(""), "--quiet"])
        .output()
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(run.status.code(), Some(2));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("vehicle.structure[0].mass"), "{err}");
    assert!(!out.exists(), "nothing is written");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn eom_fly_writes_every_case_the_summary_and_the_figures() {
    let dir = std::env::temp_dir().join(format!("eom-fly-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = dir.join("out");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_eom"))
        .args(["fly", "--out", out.to_str().unwrap_or(""), "--quiet"])
        .output()
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(run.status.code(), Some(0), "{}", String::from_utf8_lossy(&run.stderr));
    let table = String::from_utf8_lossy(&run.stdout);
    for needle in
        ["nominal", "elastic_no_slosh_wind", "peak sloshing moment, wind / no wind", "settling", "damping sweep"]
    {
        assert!(table.contains(needle), "{table}");
    }
    let sc = Scenario::from_toml(PAPER_SCENARIO).unwrap_or_else(|e| panic!("{e:?}"));
    for case in &sc.cases {
        let csv = std::fs::read_to_string(out.join(format!("{}.csv", case.name))).unwrap_or_default();
        // header and one row per output step, 0 to 120 s
        assert_eq!(csv.lines().count(), 1 + 2401, "{}", case.name);
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap_or_default())
            .unwrap_or_default();
    assert_eq!(summary["cases"].as_array().map(|a| a.len()), Some(sc.cases.len()));
    assert!(summary["sloshing_moment_wind_ratio"].as_f64().is_some_and(|r| r > 1.0));
    assert_eq!(summary["sweep"].as_array().map(|a| a.len()), Some(6));
    let sweep = std::fs::read_to_string(out.join("sweep.csv")).unwrap_or_default();
    assert_eq!(sweep.lines().count(), 1 + 6, "{sweep}");
    for fig in [
        "fig5_pitch_rate",
        "fig6_pitch_rate_wind",
        "fig7_sloshing_moment",
        "slosh_moment_parts",
        "fig8_wind_body",
        "slosh_angles",
        "settling",
        "trajectory",
        "sweep_damping",
    ] {
        for ext in ["png", "svg"] {
            let meta = std::fs::metadata(out.join(format!("{fig}.{ext}")));
            assert!(meta.map(|m| m.len() > 1000).unwrap_or(false), "{fig}.{ext}");
        }
    }
    // no temporary file is left, in the results or beside them; the results
    // carry the marker that lets a later run replace them
    let marker = eom::studies::output::MARKER;
    assert!(out.join(marker).exists());
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .map(|d| {
            d.filter_map(|e| e.ok())
                .filter(|e| e.file_name().to_string_lossy().starts_with('.') && e.file_name() != marker)
                .collect()
        })
        .unwrap_or_default();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    let beside: Vec<_> =
        std::fs::read_dir(&dir).map(|d| d.filter_map(|e| e.ok()).map(|e| e.file_name()).collect()).unwrap_or_default();
    assert_eq!(beside.len(), 1, "{beside:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--out` naming a plain file is bad input (exit 2) and the file stays.
#[test]
fn eom_fly_into_a_plain_file_exits_2_and_leaves_it() {
    let dir = std::env::temp_dir().join(format!("eom-fly-file-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap_or_default();
    let file = dir.join("afile");
    std::fs::write(&file, "keep me").unwrap_or_default();
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_eom"))
        .args(["fly", "--out", file.to_str().unwrap_or(""), "--quiet"])
        .output()
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(run.status.code(), Some(2));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("is not a directory"), "{err}");
    assert_eq!(std::fs::read_to_string(&file).unwrap_or_default(), "keep me");
    let _ = std::fs::remove_dir_all(&dir);
}

/// An uncontrolled vehicle (every gain zero) stops on a guard with exit 1,
/// naming the case, time and reason; the output folder is left as it was.
#[test]
fn a_guarded_failure_exits_1_and_leaves_the_output_folder_as_it_was() {
    let dir = std::env::temp_dir().join(format!("eom-fly-guard-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap_or_default();
    let file = dir.join("uncontrolled.toml");
    let text = edited("attitude_gain = 5.0", "attitude_gain = 0.0")
        .replacen("rate_gain = 4.5", "rate_gain = 0.0", 1)
        .replacen("integral_gain = 1.0", "integral_gain = 0.0", 1);
    std::fs::write(&file, text).unwrap_or_default();
    let out = dir.join("out");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_eom"))
        .args(["fly", file.to_str().unwrap_or(""), "--out", out.to_str().unwrap_or(""), "--quiet"])
        .output()
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(run.status.code(), Some(1));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("case `design`: stopped at t =") && err.contains("tumbling"), "{err}");
    assert!(!out.exists(), "no partial results");
    let left: Vec<_> =
        std::fs::read_dir(&dir).map(|d| d.flatten().map(|e| e.file_name()).collect()).unwrap_or_default();
    assert_eq!(left.len(), 1, "only the scenario remains: {left:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
