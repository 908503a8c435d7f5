//! `eom fmu`: the archive's layout and model description, checked against
//! what the model says by hand; bad input. (fmpy imports and simulates the
//! FMUs in `.ci/run`: tests/fmu/check_fmus.py.)

use crate::common::model_path;
use std::collections::BTreeMap;
use std::io::Read;
use std::process::Command;

fn eom(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_eom")).args(args).output().unwrap_or_else(|e| panic!("{e}"));
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stderr).into())
}

fn dir() -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("eom-fmu-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap_or_else(|e| panic!("{e}"));
    d
}

/// The archive's files by name.
fn unzip(path: &std::path::Path) -> BTreeMap<String, Vec<u8>> {
    let f = std::fs::File::open(path).unwrap_or_else(|e| panic!("{e}"));
    let mut z = zip::ZipArchive::new(f).unwrap_or_else(|e| panic!("{e}"));
    let mut files = BTreeMap::new();
    for i in 0..z.len() {
        let mut e = z.by_index(i).unwrap_or_else(|e| panic!("{e}"));
        let mut data = Vec::new();
        e.read_to_end(&mut data).unwrap_or_else(|e| panic!("{e}"));
        let name = e.name().unwrap_or_else(|e| panic!("{e}")).to_string();
        files.insert(name, data);
    }
    files
}

/// The value of attribute `key` in an XML element's text.
fn attr<'a>(element: &'a str, key: &str) -> Option<&'a str> {
    let start = element.find(&format!(" {key}=\""))? + key.len() + 3;
    Some(&element[start..start + element[start..].find('"')?])
}

/// The variables' value references by name, and the elements of a tag.
fn variables(xml: &str, tag: &str) -> BTreeMap<String, String> {
    xml.lines()
        .filter(|l| l.trim_start().starts_with(&format!("<{tag} ")))
        .filter_map(|l| Some((attr(l, "name")?.to_string(), attr(l, "valueReference")?.to_string())))
        .collect()
}

fn elements<'a>(xml: &'a str, tag: &str) -> Vec<&'a str> {
    xml.lines().filter(|l| l.trim_start().starts_with(&format!("<{tag} "))).collect()
}

const DOUBLE_PENDULUM_STATE: &str = r#"{ "parameters": {"m1": 1.0, "m2": 0.5, "l1": 1.0, "l2": 0.7, "g": 9.81},
  "coordinates": {"th1": 0.5, "th2": -0.3}, "velocities": {"th1": 0.0, "th2": 0.4} }"#;

#[test]
fn fmi3_archive_and_model_structure_of_the_double_pendulum() {
    let d = dir();
    let state = d.join("dp.json");
    std::fs::write(&state, DOUBLE_PENDULUM_STATE).unwrap_or_else(|e| panic!("{e}"));
    let out = d.join("dp3.fmu");
    let model = model_path("models/examples/double_pendulum.eom");
    let (code, err) =
        eom(&["fmu", &model, "--state", state.to_str().unwrap_or(""), "--out", out.to_str().unwrap_or("")]);
    assert_eq!(code, 0, "{err}");
    let files = unzip(&out);
    let names: Vec<&str> = files.keys().map(String::as_str).collect();
    assert_eq!(
        names,
        [
            "binaries/x86_64-linux/DoublePendulum.so",
            "modelDescription.xml",
            "resources/eom-model.json",
            "resources/eom-model.tape"
        ]
    );
    let xml = String::from_utf8_lossy(&files["modelDescription.xml"]).to_string();
    assert!(xml.contains("fmiVersion=\"3.0\"") && xml.contains("modelIdentifier=\"DoublePendulum\""), "{xml}");
    let vr = variables(&xml, "Float64");
    let v = |n: &str| vr.get(n).unwrap_or_else(|| panic!("no variable {n} in {xml}")).clone();
    // the states, and which variable is whose derivative (by hand: the
    // velocities der(th) are states and the derivatives of th; the
    // accelerations der(th,2) are the derivatives of der(th))
    let float = elements(&xml, "Float64");
    let of = |n: &str| float.iter().find(|l| attr(l, "name") == Some(n)).and_then(|l| attr(l, "derivative"));
    assert_eq!(of("der(th1)"), Some(v("th1").as_str()));
    assert_eq!(of("der(th2,2)"), Some(v("der(th2)").as_str()));
    let start = |n: &str| float.iter().find(|l| attr(l, "name") == Some(n)).and_then(|l| attr(l, "start"));
    assert_eq!((start("th1"), start("der(th2)"), start("m2")), (Some("0.5"), Some("0.4"), Some("0.5")));
    // Dependencies by hand. The velocities are derivatives of the angles
    // and depend on themselves alone; the accelerations of the coupled
    // pendulum on both angles and both rates (M has cos(th1 − th2), f the
    // product sin(th1 − th2) der(th)²); T on all four states, U on the
    // angles, D (no dissipation) on nothing; nothing depends on time.
    let deps = |tag: &str, n: &str| -> Vec<String> {
        let e = elements(&xml, tag).into_iter().find(|l| attr(l, "valueReference") == Some(v(n).as_str()));
        let e = e.unwrap_or_else(|| panic!("no {tag} for {n}"));
        attr(e, "dependencies").unwrap_or("").split_whitespace().map(String::from).collect()
    };
    let set = |ns: &[&str]| -> Vec<String> {
        let mut s: Vec<String> = ns.iter().map(|n| v(n)).collect();
        s.sort_by_key(|x| x.parse::<u32>().unwrap_or(0));
        s
    };
    let all = set(&["th1", "th2", "der(th1)", "der(th2)"]);
    assert_eq!(deps("ContinuousStateDerivative", "der(th1)"), set(&["der(th1)"]));
    assert_eq!(deps("ContinuousStateDerivative", "der(th1,2)"), all);
    assert_eq!(deps("ContinuousStateDerivative", "der(th2,2)"), all);
    assert_eq!(deps("Output", "kinetic_energy"), all);
    assert_eq!(deps("Output", "potential_energy"), set(&["th1", "th2"]));
    assert!(deps("Output", "dissipation_function").is_empty());
    // the order of the continuous states: coordinates, then velocities
    let order: Vec<&str> =
        elements(&xml, "ContinuousStateDerivative").iter().filter_map(|l| attr(l, "valueReference")).collect();
    assert_eq!(order, [v("der(th1)"), v("der(th2)"), v("der(th1,2)"), v("der(th2,2)")]);
    // the initial unknowns: the accelerations and the outputs
    let initial: Vec<&str> =
        elements(&xml, "InitialUnknown").iter().filter_map(|l| attr(l, "valueReference")).collect();
    assert_eq!(initial.len(), 2 + 3, "{initial:?}");
}

#[test]
fn fmi2_archive_and_the_launcher_with_its_bundled_state() {
    let d = dir();
    let out = d.join("launcher2.fmu");
    let (code, err) =
        eom(&["fmu", &model_path("models/launcher.eom"), "--fmi", "2", "--out", out.to_str().unwrap_or("")]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("models/states/launcher.json"), "the bundled state is used and named: {err}");
    let files = unzip(&out);
    assert!(files.contains_key("binaries/linux64/Launcher.so"), "{:?}", files.keys());
    let xml = String::from_utf8_lossy(&files["modelDescription.xml"]).to_string();
    assert!(xml.contains("fmiVersion=\"2.0\""), "{xml}");
    let vr = variables(&xml, "ScalarVariable");
    // 23 coordinates (3 + 4 quaternion + 12 pendulum angles + 4 bending)
    // and 22 velocities
    let derivatives = &xml[xml.find("<Derivatives>").unwrap_or(0)..xml.find("</Derivatives>").unwrap_or(0)];
    assert_eq!(derivatives.matches("<Unknown index").count(), 23 + 22);
    for n in [
        "e0",
        "der(e0)",
        "u",
        "der(u)",
        "psi_z[1,2]",
        "der(psi_z[1,2])",
        "der(psi_z[1,2],2)",
        "ms[0,0]",
        "der(ms[0,0])",
        "der(ms[0,0],2)",
        "Fx",
        "gD",
        "eom.tolerance",
        "kinetic_energy",
    ] {
        assert!(vr.contains_key(n), "no variable {n}");
    }
    // the time-varying mass is an input, the constant damping a parameter
    let line = |n: &str| xml.lines().find(|l| attr(l, "name") == Some(n)).unwrap_or("");
    assert_eq!(attr(line("m"), "causality"), Some("input"));
    assert_eq!(attr(line("cs[0,0]"), "causality"), Some("parameter"));
    // the rigid part's mass at lift-off from the flight's vehicle (start value > 0)
    assert!(line("m").contains("start=\"3"), "{}", line("m"));
}

#[test]
fn bad_exports_are_refused_with_the_reason() {
    let d = dir();
    let model = model_path("models/examples/double_pendulum.eom");
    let (code, err) = eom(&["fmu", &model, "--out", d.join("x.zip").to_str().unwrap_or("")]);
    assert_eq!(code, 2);
    assert!(err.contains(".fmu"), "{err}");
    let (code, err) = eom(&["fmu", &model, "--out", d.to_str().unwrap_or("")]);
    assert_eq!(code, 2, "{err}");
    let bad = d.join("bad.json");
    std::fs::write(&bad, r#"{ "parameters": {"m1": 1.0, "m2": 0.5, "l1": 1.0, "l2": 0.7, "g": 9.81, "mass": 3.0} }"#)
        .unwrap_or_else(|e| panic!("{e}"));
    let (code, err) =
        eom(&["fmu", &model, "--state", bad.to_str().unwrap_or(""), "--out", d.join("b.fmu").to_str().unwrap_or("")]);
    assert_eq!(code, 2);
    assert!(err.contains("parameters.mass"), "{err}");
    assert!(!d.join("b.fmu").exists() && !d.join(".b.fmu.tmp").exists());
    let (code, err) = eom(&["fmu", &model, "--tolerance", "0", "--out", d.join("c.fmu").to_str().unwrap_or("")]);
    assert_eq!(code, 2);
    assert!(err.contains("--tolerance"), "{err}");
    // no state and no bundled state: zeros, with a warning
    let (code, err) = eom(&["fmu", &model, "--out", d.join("z.fmu").to_str().unwrap_or("")]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("warning: no --state"), "{err}");
}

/// FMI requires unique variable names and a C identifier for the model:
/// a model that names a coordinate `time` (the FMU's independent variable)
/// exported with duplicate names and exit 0; a non-ASCII model name became
/// the model identifier and the binary's name.
#[test]
fn names_fmi_refuses_are_errors_or_made_identifiers() {
    let d = dir();
    let dup = d.join("dup.eom");
    std::fs::write(&dup, "model Dup { parameters { m } coordinates { time } kinetic = 1/2*m*der(time)^2; }")
        .unwrap_or_else(|e| panic!("{e}"));
    let out = d.join("dup.fmu");
    let (code, err) = eom(&["fmu", dup.to_str().unwrap_or_default(), "--out", out.to_str().unwrap_or_default()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("two variables named `time`"), "{err}");
    assert!(!out.exists(), "nothing written");
    let fohn = d.join("fohn.eom");
    std::fs::write(&fohn, "model Föhn { parameters { m } coordinates { x } kinetic = 1/2*m*der(x)^2; }")
        .unwrap_or_else(|e| panic!("{e}"));
    let out = d.join("fohn.fmu");
    let (code, err) = eom(&["fmu", fohn.to_str().unwrap_or_default(), "--out", out.to_str().unwrap_or_default()]);
    assert_eq!(code, 0, "{err}");
    let files = unzip(&out);
    assert!(files.contains_key("binaries/x86_64-linux/F_hn.so"), "{:?}", files.keys());
    let xml = String::from_utf8_lossy(&files["modelDescription.xml"]).to_string();
    let root = elements(&xml, "fmiModelDescription");
    assert_eq!(attr(root[0], "modelName"), Some("Föhn"));
    for tag in ["ModelExchange", "CoSimulation"] {
        assert_eq!(attr(elements(&xml, tag)[0], "modelIdentifier"), Some("F_hn"), "{tag}");
    }
}
