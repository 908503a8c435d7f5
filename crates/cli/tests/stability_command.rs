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
        // a step so small that the count overflows (it panicked once)
        ("1:1e-300:100", "at most 100000"),
        ("1:1e-5:100", "at most 100000"),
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

/// A slosh peak that rises through 0 dB between two analysis times passes
/// from gain to phase stabilization: the summary lists the change, the
/// peaks table shows it (gain below 0 dB before, above after), and the
/// printed table says so beside a gain-stabilized margin near 0 dB
/// instead of leaving it to read as an alarm.
#[test]
fn a_peak_passing_through_0_db_is_labelled_as_a_change_of_stabilization() {
    let dir = std::env::temp_dir().join(format!("eom-stability-change-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let run = eom(&["stability", "--times", "106:1:112", "--out", dir.to_str().unwrap_or(""), "--quiet"]);
    assert_eq!(run.status.code(), Some(0), "{}", String::from_utf8_lossy(&run.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("stability_summary.json")).unwrap_or_default())
            .unwrap_or_default();
    let peaks = std::fs::read_to_string(dir.join("peaks.csv")).unwrap_or_default();
    // (time, config, label) -> (gain dB, stabilization)
    let row = |t: f64, config: &str, label: &str| -> Option<(f64, String)> {
        peaks.lines().skip(1).find_map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (c[0].parse::<f64>().ok()? == t && c[1] == config && c[2] == label)
                .then(|| Some((c[4].parse().ok()?, c[6].to_string())))?
        })
    };
    let configs = summary["configs"].as_array().cloned().unwrap_or_default();
    let slosh = configs.iter().find(|c| c["config"] == "slosh").cloned().unwrap_or_default();
    let changes = slosh["stabilization_changes"].as_array().cloned().unwrap_or_default();
    assert!(!changes.is_empty(), "{summary}");
    for ch in &changes {
        let label = ch["label"].as_str().unwrap_or("");
        let (t0, t1) = (ch["previous_time_s"].as_f64().unwrap_or(0.0), ch["time_s"].as_f64().unwrap_or(0.0));
        let before = row(t0, "slosh", label).unwrap_or_else(|| panic!("{label} at {t0}"));
        let after = row(t1, "slosh", label).unwrap_or_else(|| panic!("{label} at {t1}"));
        assert_eq!(after.1, ch["to"].as_str().unwrap_or(""), "{ch}");
        assert_ne!(before.1, after.1, "{ch}");
        // gain-stabilized below 0 dB, phase-stabilized above
        let sign = |s: &str| if s == "gain" { -1.0 } else { 1.0 };
        assert!(before.0 * sign(&before.1) > 0.0 && after.0 * sign(&after.1) > 0.0, "{ch}: {before:?} {after:?}");
    }
    let text = String::from_utf8_lossy(&run.stdout);
    let line = text.lines().find(|l| l.starts_with("min gain-stabilized peak margin")).unwrap_or("");
    let e = &slosh["min_gain_stabilized_margin_db"];
    let near_change = changes.iter().any(|ch| ch["label"] == e["label"] && ch["previous_time_s"] == e["time_s"]);
    assert!(near_change, "the smallest gain margin is the crossing: {e} {changes:?}");
    assert!(line.contains("-stabilized from"), "{line}");
}
