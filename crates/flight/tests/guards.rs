//! Flight guards (issue 12): flights that leave their domain stop with the
//! case, the time and the reason instead of hanging or flying on, and
//! scenario values that only make a run huge are refused up front.

use eom_flight::PAPER_SCENARIO;
use eom_flight::error::FlyError;
use eom_flight::run::steering;
use eom_flight::scenario::Scenario;

fn edited(edits: &[(&str, &str)]) -> String {
    let mut s = PAPER_SCENARIO.to_string();
    for (from, to) in edits {
        assert!(s.contains(from), "the scenario has no `{from}`");
        s = s.replacen(from, to, 1);
    }
    s
}

fn guard_of(text: &str) -> (String, f64, String) {
    let sc = Scenario::from_toml(text).unwrap_or_else(|e| panic!("{e:?}"));
    match steering(&sc) {
        Err(FlyError::Guard { case, time, reason, .. }) => (case, time, reason),
        Err(e) => panic!("expected a guard, got {e}"),
        Ok(_) => panic!("expected a guard, the flight went through"),
    }
}

/// With every gain zero the aerodynamically unstable vehicle diverges once
/// the air loads grow: the flight stops on tumbling (it used to hang).
#[test]
fn an_uncontrolled_vehicle_stops_on_tumbling() {
    let text = edited(&[
        ("attitude_gain = 5.0", "attitude_gain = 0.0"),
        ("rate_gain = 4.5", "rate_gain = 0.0"),
        ("integral_gain = 1.0", "integral_gain = 0.0"),
    ]);
    let (case, time, reason) = guard_of(&text);
    assert_eq!(case, "design");
    assert!(reason.starts_with("tumbling"), "{reason}");
    assert!(time > 0.0 && time < 120.0, "{time}");
}

/// Thrust below weight: refused at lift-off with the thrust-to-weight ratio.
#[test]
fn a_vehicle_that_cannot_lift_off_is_refused_at_t_0() {
    let text = edited(&[("vacuum_thrust = 340.0e3", "vacuum_thrust = 200.0e3")]);
    let (_, time, reason) = guard_of(&text);
    assert_eq!(time, 0.0);
    // sea-level thrust of both engines over the lift-off weight (masses and
    // areas of the scenario; g at the pad 9.798 m/s², WGS-84 at 35° N)
    let p0 = 101_325.0;
    let thrust = 200e3 - p0 * 0.25 + 60e3 - p0 * 0.05;
    let weight = (4576.0 + 7135.0 + 13779.0 + 5512.0) * 9.798;
    let expected = format!("thrust-to-weight {:.3}", thrust / weight);
    assert!(reason.contains("cannot lift off") && reason.contains(&expected), "{reason} (expected {expected})");
}

/// A gimbal held at its limit: with a 0.1° limit (the smallest the
/// scenario takes) the calm design flight still flies, but the design
/// wind's aerodynamic moment saturates the gimbal for good.
#[test]
fn a_saturated_gimbal_stops_on_loss_of_control_authority() {
    let text = edited(&[("max_angle_deg = 10.0", "max_angle_deg = 0.1")]);
    let sc = Scenario::from_toml(&text).unwrap_or_else(|e| panic!("{e:?}"));
    let st = steering(&sc).unwrap_or_else(|e| panic!("{e}"));
    let wind = sc.cases.iter().find(|c| c.name == "wind").unwrap_or_else(|| panic!("no wind case"));
    match eom_flight::run::fly_case(&sc, wind, &st, &mut |_| {}) {
        Err(FlyError::Guard { reason, time, .. }) => {
            assert!(reason.contains("loss of control authority"), "{reason}");
            assert!(time > 5.0, "{time}");
        }
        Err(e) => panic!("expected a guard, got {e}"),
        Ok(_) => panic!("expected a guard, the flight went through"),
    }
}

#[test]
fn tiny_output_steps_and_long_names_are_refused_before_flying() {
    let text = edited(&[("output_step = 0.05", "output_step = 1e-5")]);
    let e = Scenario::from_toml(&text).err().unwrap_or_default();
    assert!(e.iter().any(|e| e.to_string().contains("flight.output_step")), "{e:?}");
    let long = "n".repeat(300);
    let text = edited(&[("name = \"nominal\"", &format!("name = \"{long}\""))]);
    let e = Scenario::from_toml(&text).err().unwrap_or_default();
    assert!(e.iter().any(|e| e.to_string().contains("cases[0].name") && e.to_string().contains("1 to 64")), "{e:?}");
}
