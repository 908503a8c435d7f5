//! Launchers of any size: the launcher contract, the compiled layouts and
//! the model files derived at run time (`--model`), against each other.
//!
//! The expected values are the other path's: the compiled model (the
//! macro's code) against the tape of the same model file derived at run
//! time (the interpreter's), two implementations of one derivation that
//! share no evaluation code; and identities that hold whatever the
//! model computes (the generated layouts, the flat reading of the
//! generated structs, `M_h = M_f + M_s`).

use eom_flight::PAPER_SCENARIO;
use eom_flight::launcher::{Launcher, LauncherInputs, LauncherParameters, LauncherRates, MODEL_TEXT, layouts};
use eom_flight::model::{LauncherModel, derived};
use eom_flight::run::{fly_case, state_at, steering};
use eom_flight::scenario::Scenario;
use eom_flight::sim::Flight;
use eom_runtime::Flat;

const ONE_TANK: &str = include_str!("../../../scenarios/examples/one-tank.toml");
const THREE_TANK: &str = include_str!("../../../scenarios/examples/three-tank.toml");

/// `models/launcher.eom` with `t` tanks, `k` slosh modes a tank and `b`
/// bending modes a plane: its three index lines edited, as the guide tells
/// a user to.
fn launcher_text(t: usize, k: usize, b: usize) -> String {
    let mut s = MODEL_TEXT.to_string();
    for (from, to) in [
        ("index j in 0..2;", format!("index j in 0..{t};")),
        ("index k in 0..3;", format!("index k in 0..{k};")),
        ("index i in 0..2;", format!("index i in 0..{b};")),
    ] {
        assert!(s.contains(from), "models/launcher.eom has no `{from}`");
        s = s.replacen(from, &to, 1);
    }
    s
}

fn derive(t: usize, k: usize, b: usize) -> LauncherModel {
    LauncherModel::derive(&launcher_text(t, k, b), &format!("launcher {t}x{k}x{b}")).unwrap_or_else(|e| panic!("{e}"))
}

fn scenario(text: &str, model: Option<&LauncherModel>) -> Scenario {
    Scenario::from_toml_with(text, model).unwrap_or_else(|e| panic!("{e:?}"))
}

/// The layout the derived path builds from the elaborated model is the
/// one the macro generated for the same file, at the built-in size and at
/// a resized one (the two are built by separate code).
#[test]
fn the_derived_layout_is_the_generated_one() {
    let eq = eom_symbolic::mechanics::derive_text(MODEL_TEXT).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(derived::layout_of(&eq.model), Launcher::LAYOUT);
    let eq = eom_symbolic::mechanics::derive_text(&launcher_text(3, 2, 1)).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(derived::layout_of(&eq.model), layouts::t3_k2_b1::Launcher::LAYOUT);
}

/// `Flat::from_flat` puts element `n` of the flat list where the layout
/// says: values numbered by their position, read back through the
/// generated structs' fields.
#[test]
fn flat_values_land_in_the_generated_fields() {
    let l = &Launcher::LAYOUT;
    let count = |n: usize| (0..n).map(|i| i as f64).collect::<Vec<_>>();
    let p = LauncherParameters::from_flat(&count(l.parameter_count()));
    assert_eq!(p.m, Launcher::P_M.offset as f64);
    assert_eq!(p.ms[1][2], (Launcher::P_MS.offset + 3 + 2) as f64);
    assert_eq!(p.Phz[1][1][1], (Launcher::P_PHZ.offset + (3 + 1) * 2 + 1) as f64);
    let r = LauncherRates::from_flat(&count(l.rate_count()));
    let ms = l.rate_offset("ms").unwrap_or_else(|| panic!("ms has rates"));
    assert_eq!(r.ms[1][2], [(ms + 2 * 5) as f64, (ms + 2 * 5 + 1) as f64]);
    assert_eq!(r.Izz, l.rate_offset("Izz").unwrap_or(usize::MAX) as f64);
    assert_eq!(l.rate_offset("cs"), None);
    let u = LauncherInputs::from_flat(&count(l.input_count()));
    assert_eq!(u.Qz[1], (Launcher::U_QZ.offset + 1) as f64);
    assert_eq!(u.gD, Launcher::U_GD.offset as f64);
}

/// A model that is not a launcher is refused with every problem named.
#[test]
fn the_contract_names_every_problem() {
    let pendulum = include_str!("../../../models/examples/double_pendulum.eom");
    let e = LauncherModel::derive(pendulum, "double_pendulum.eom").err().unwrap_or_else(|| panic!("accepted"));
    for part in ["missing coordinate `xn`", "missing coordinate `psi_z[_, _]`", "missing parameter `ms[_, _]`"] {
        assert!(e.contains(part), "`{part}` not in:\n{e}");
    }
    assert!(e.contains("th1") && e.contains("not one the flight drives"), "{e}");
    // the launcher with a constant mass, an input the flight does not know
    // and misshapen slosh angles
    let edited = MODEL_TEXT.replacen("m(t), Ixx(t)", "m, Ixx(t)", 1).replacen("inputs { Fx,", "inputs { Fw, Fx,", 1);
    let e = LauncherModel::derive(&edited, "edited").err().unwrap_or_else(|| panic!("accepted"));
    assert!(e.contains("parameter `m` must be time-varying"), "{e}");
    assert!(e.contains("input `Fw` is not one the flight computes"), "{e}");
}

/// A scenario whose sizes are not the model's is refused naming both.
#[test]
fn a_mismatched_scenario_names_both_sizes() {
    let builtin = LauncherModel::builtin();
    let errs = Scenario::from_toml_with(THREE_TANK, Some(&builtin)).err().unwrap_or_else(|| panic!("accepted"));
    let text = errs.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("\n");
    for part in ["`vehicle.tanks`: expected 2 tanks", "found 3 tanks", "`vehicle.slosh_modes`", "found 2"] {
        assert!(text.contains(part), "`{part}` not in:\n{text}");
    }
    assert!(text.contains("`bending.frequencies_hz`: expected 2 frequencies") && text.contains("found 1 values"));
    let m = derive(3, 2, 1);
    let errs = Scenario::from_toml_with(PAPER_SCENARIO, Some(&m)).err().unwrap_or_else(|| panic!("accepted"));
    let text = errs.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("\n");
    assert!(text.contains("expected 3 tanks") && text.contains("found 2 tanks"), "{text}");
    assert!(text.contains("cases[6].quasi_static_modes[0]"), "{text}");
}

/// The scenario picks the compiled layout its sizes fit.
#[test]
fn a_scenario_flies_the_compiled_layout_of_its_size() {
    for (text, size) in [(PAPER_SCENARIO, (2, 3, 2)), (ONE_TANK, (1, 1, 1)), (THREE_TANK, (3, 2, 1))] {
        let sh = scenario(text, None).model.shape().clone();
        assert_eq!((sh.tanks, sh.modes, sh.bending), size);
        assert!(LauncherModel::compiled(size.0, size.1, size.2).is_some());
    }
}

/// The largest difference of `a` and `b` over the largest magnitude of `a`.
fn relative(a: &[f64], b: &[f64]) -> f64 {
    let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs())) / scale
}

/// The flight's right side through the compiled model and through the
/// derived tape, at states of an elastic flight with every slosh angle,
/// bending coordinate and their rates moved off zero (where the terms
/// that vanish at rest show): the model's rates and accelerations agree
/// to rounding, at each compiled size.
#[test]
fn compiled_and_derived_right_sides_agree_at_each_size() {
    for (text, (t, k, b)) in [(PAPER_SCENARIO, (2, 3, 2)), (ONE_TANK, (1, 1, 1)), (THREE_TANK, (3, 2, 1))] {
        let compiled = scenario(text, None);
        let tape = scenario(text, Some(&derive(t, k, b)));
        let (fc, mut x) = state_at(&compiled, "elastic_wind", 55.0).unwrap_or_else(|e| panic!("{e}"));
        let sh = fc.shape().clone();
        for c in sh.psi_z..sh.nq {
            let n = (c - sh.psi_z) as f64;
            x[c] += if c < sh.eta_y { 0.02 * (1.0 + 0.1 * n) } else { 0.003 * (1.0 + n) };
            x[sh.nq + sh.velocity_of(c)] += 0.01 * (-1f64).powi(c as i32);
        }
        let case = compiled.cases.iter().find(|c| c.name == "elastic_wind").cloned().unwrap_or_else(|| panic!("case"));
        let st = steering(&compiled).unwrap_or_else(|e| panic!("{e}"));
        let ft = Flight::new(&tape, &case, st).unwrap_or_else(|e| panic!("{e}"));
        let (mut dc, mut dt) = (vec![0.0; x.len()], vec![0.0; x.len()]);
        fc.evaluate(55.0, &x, &mut dc).unwrap_or_else(|e| panic!("{e}"));
        ft.evaluate(55.0, &x, &mut dt).unwrap_or_else(|e| panic!("{e}"));
        let (q, w) = (0..sh.nq, sh.nq..sh.nq + sh.nv);
        let (eq, ew) = (relative(&dc[q.clone()], &dt[q]), relative(&dc[w.clone()], &dt[w.clone()]));
        assert!(eq < 1e-13 && ew < 1e-11, "{t}×{k}×{b}: rates {eq:e}, accelerations {ew:e}");
        // and the slosh accelerations on their own (small beside u̇)
        let slosh = sh.nq + sh.velocity_of(sh.psi_z)..sh.nq + sh.velocity_of(sh.eta_y);
        let es = relative(&dc[slosh.clone()], &dt[slosh]);
        assert!(es < 1e-10, "{t}×{k}×{b}: slosh accelerations {es:e}");
    }
}

/// Each compiled model flown from its model file (`--model`) is the
/// compiled flight: the wind case of each example vehicle, whose steps
/// the integrator chooses alike on both (the rounding of the two solves
/// differs, 1e-16 relative), to 1e-9 of each quantity's scale. (An
/// elastic case's 8.4 Hz mode holds Dormand–Prince at its stability
/// limit, where a rounding difference flips a step's acceptance: the two
/// flights then agree to the integrator's tolerance, not to rounding;
/// the right sides above agree to rounding there too.)
#[test]
fn each_compiled_model_flown_from_its_file_is_the_compiled_flight() {
    for (text, (t, k, nb)) in [(PAPER_SCENARIO, (2, 3, 2)), (ONE_TANK, (1, 1, 1)), (THREE_TANK, (3, 2, 1))] {
        let compiled = scenario(text, None);
        let tape = scenario(text, Some(&derive(t, k, nb)));
        // the design flight of each (the three-tank's solves for its kick)
        let (sa, sb) = (steering(&compiled), steering(&tape));
        let (sa, sb) = (sa.unwrap_or_else(|e| panic!("{e}")), sb.unwrap_or_else(|e| panic!("{e}")));
        let case = compiled.cases.iter().find(|c| c.name == "wind").cloned().unwrap_or_else(|| panic!("case"));
        let a = fly_case(&compiled, &case, &sa, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
        let b = fly_case(&tape, &case, &sb, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(a.columns, b.columns);
        assert_eq!(a.rows.len(), b.rows.len());
        let last_slosh = format!("psi_z_{}_{}_deg", t - 1, k - 1);
        for name in [
            "altitude_m",
            "gamma_deg",
            "theta_deg",
            "q_radps",
            "alpha_deg",
            "delta_p_deg",
            "sloshing_moment_pitch_nm",
            "hinge_moment_pitch_nm",
            last_slosh.as_str(),
        ] {
            let e = relative(&a.column(name), &b.column(name));
            assert!(e < 1e-9, "{t}×{k}×{nb}, {name}: {e:e}");
        }
    }
}

/// The three-tank vehicle flies (compiled), with every pendulum's angles
/// in its history, and its slosh loads keep `M_h = M_f + M_s` (the hinge
/// load is the frozen liquid's reaction and the sloshing part) at every
/// output, in both planes, while the sloshing part is not small.
#[test]
fn three_tanks_fly_and_their_hinge_load_is_frozen_plus_sloshing() {
    let sc = scenario(THREE_TANK, None);
    let st = steering(&sc).unwrap_or_else(|e| panic!("{e}"));
    let case = sc.cases.iter().find(|c| c.name == "wind").cloned().unwrap_or_else(|| panic!("case"));
    let run = fly_case(&sc, &case, &st, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
    for c in ["psi_z_2_1_deg", "psi_y_0_0_deg", "eta_z_0_m"] {
        assert!(run.columns.iter().any(|n| n == c), "no column {c}");
    }
    assert!(!run.columns.iter().any(|n| n == "psi_z_0_2_deg" || n == "eta_z_1_m"));
    let peak = run.column("sloshing_moment_pitch_nm").iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(peak > 100.0, "sloshing moment {peak} N m");
    for plane in ["pitch", "yaw"] {
        let h = run.column(&format!("hinge_moment_{plane}_nm"));
        let f = run.column(&format!("frozen_moment_{plane}_nm"));
        let s = run.column(&format!("sloshing_moment_{plane}_nm"));
        let scale = h.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..h.len() {
            assert!((h[i] - f[i] - s[i]).abs() <= 1e-9 * scale, "{plane}, row {i}: {} vs {}", h[i], f[i] + s[i]);
        }
    }
}
