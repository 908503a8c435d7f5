//! `eom stability` end to end: bad times exit 2 and write nothing; a short
//! analysis writes the mode table, the margins, the peaks, the responses at
//! the chosen times, the summary and the figures, with every closed-loop
//! mode of the paper's flight stable at the scenario's slosh damping.

fn eom(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_eom")).args(args).output().unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn bad_times_exit_2_and_write_nothing() {
    let out = std::env::temp_dir().join(format!("eom-stability-bad-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = out.to_str().unwrap_or("");
    for (times, says) in [
        ("1:0:10", "STEP must be positive"),
        ("0:1:10", "0 < A"),
        ("1:1:500", "≤ 120"),
        ("1:1", "A:STEP:B"),
        ("a:1:3", "A:STEP:B"),
    ] {
        let run = eom(&["stability", "--times", times, "--out", o, "--quiet"]);
        assert_eq!(run.status.code(), Some(2), "{times}");
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(err.contains(says), "{times}: {err}");
        assert!(!out.exists(), "nothing is written");
    }
}

#[test]
fn a_short_analysis_writes_its_tables_and_figures() {
    let dir = std::env::temp_dir().join(format!("eom-stability-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let run = eom(&["stability", "--times", "20:50:120", "--out", dir.to_str().unwrap_or(""), "--quiet"]);
    assert_eq!(run.status.code(), Some(0), "{}", String::from_utf8_lossy(&run.stderr));
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(text.contains("min slosh damping") && text.contains("no_slosh"), "{text}");
    for f in [
        "modes.csv",
        "margins.csv",
        "peaks.csv",
        "stability_summary.json",
        "response_lift_off.csv",
        "response_max_q.csv",
        "response_burnout.csv",
        "mode_map.png",
        "damping.svg",
        "margins.png",
        "bode_max_q.png",
        "nichols_burnout.svg",
    ] {
        assert!(dir.join(f).exists(), "{f} missing");
    }
    // three times × two configurations in the margins table
    let margins = std::fs::read_to_string(dir.join("margins.csv")).unwrap_or_default();
    assert_eq!(margins.lines().count(), 1 + 3 * 2, "{margins}");
    // every tank's first slosh mode appears, labelled, in both planes of the
    // slosh configuration's closed loop, and never in the no-slosh one
    let modes = std::fs::read_to_string(dir.join("modes.csv")).unwrap_or_default();
    for plane in ["pitch", "yaw"] {
        for tank in 0..2 {
            let label = format!(",slosh {tank} 0 {plane},");
            assert_eq!(modes.lines().filter(|l| l.contains(",slosh,closed,") && l.contains(&label)).count(), 3);
            assert_eq!(modes.lines().filter(|l| l.contains(",no_slosh,") && l.contains(&label)).count(), 0);
        }
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("stability_summary.json")).unwrap_or_default())
            .unwrap_or_default();
    assert_eq!(summary["configs"][0]["unstable_modes"], 0, "{summary}");
    let _ = std::fs::remove_dir_all(&dir);
}
