//! The design flight's pitch-over solved for a burnout target
//! (`guidance.gravity_turn.target_flight_path_deg`): the shooting inverts
//! the fixed-kick flight, fits a heavier vehicle that the fixed kick
//! crashes, and says when no kick meets the target.

use eom_flight::error::FlyError;
use eom_flight::guidance::{GravityTurn, Steering};
use eom_flight::run::{Loads, design_case, fly_with, solve_kick, steering};
use eom_flight::scenario::{GravityTurnSpec, Scenario};

mod common;
use common::scenario;

/// The burnout flight-path angle, deg, of the design flight of `gt`
/// (flown here, not by the shooting).
fn burnout_gamma(sc: &Scenario, gt: &GravityTurnSpec) -> f64 {
    let mut gamma = f64::NAN;
    let design = Steering::GravityTurn(GravityTurn::new(gt));
    fly_with(sc, &design_case(), design, Loads::None, &mut |_, _, d| {
        let v = d.velocity_ned;
        gamma = (-v.z).atan2(v.xy().norm()).to_degrees();
    })
    .unwrap_or_else(|e| panic!("{e}"));
    gamma
}

fn gravity_turn(sc: &Scenario) -> GravityTurnSpec {
    sc.guidance.gravity_turn.clone().unwrap_or_else(|| panic!("a gravity turn"))
}

/// Asked for the burnout angle the paper scenario's fixed 0.35° kick
/// gives, from a first guess of 2°, the shooting returns that kick (to
/// the 0.01° of γ it solves to, through dγ/dκ), and its flight meets the
/// target.
#[test]
fn the_shooting_inverts_the_fixed_kick() {
    let sc = scenario(&[]);
    let gt = gravity_turn(&sc);
    let gamma = burnout_gamma(&sc, &gt);
    assert!(gamma > 30.0 && gamma < 60.0, "γ {gamma}");
    let guess = GravityTurnSpec { kick_angle_deg: 2.0, ..gt.clone() };
    let solved = solve_kick(&sc, &guess, gamma).unwrap_or_else(|e| panic!("{e}"));
    // dγ/dκ by a central difference, for the kick error 0.01° of γ allows
    let h = 0.01;
    let slope = (burnout_gamma(&sc, &GravityTurnSpec { kick_angle_deg: 0.35 + h, ..gt.clone() })
        - burnout_gamma(&sc, &GravityTurnSpec { kick_angle_deg: 0.35 - h, ..gt.clone() }))
        / (2.0 * h);
    assert!(slope < 0.0, "γ falls as the kick grows: {slope}");
    let allowed = 0.01 / slope.abs();
    assert!((solved.kick_angle_deg - 0.35).abs() <= allowed, "kick {} vs 0.35 (±{allowed})", solved.kick_angle_deg);
    assert!((burnout_gamma(&sc, &solved) - gamma).abs() < 0.01);
}

/// 2 000 kg more second stage: the fixed kick turns the heavier vehicle
/// over until it falls back (ground impact, the guard naming the kick);
/// with a target the design flight finds a smaller kick and burns out on
/// it, and every case flies that programme.
#[test]
fn a_heavier_vehicle_meets_the_target_the_fixed_kick_misses() {
    let heavy = [("mass = 7135.0", "mass = 9135.0")];
    let fixed = scenario(&heavy);
    match steering(&fixed) {
        Err(FlyError::Guard { reason, .. }) => {
            assert!(reason.contains("ground impact") && reason.contains("kick_angle_deg"), "{reason}")
        }
        Err(e) => panic!("another failure: {e}"),
        Ok(_) => panic!("the fixed kick flew the heavy vehicle"),
    }
    let target = [heavy[0], ("blend = 10.0 ", "target_flight_path_deg = 35.0\nblend = 10.0 ")];
    let sc = scenario(&target);
    let solved = solve_kick(&sc, &gravity_turn(&sc), 35.0).unwrap_or_else(|e| panic!("{e}"));
    assert!(solved.kick_angle_deg < 0.35, "a heavier vehicle needs a smaller kick: {}", solved.kick_angle_deg);
    assert!((burnout_gamma(&sc, &solved) - 35.0).abs() < 0.01);
    let st = steering(&sc).unwrap_or_else(|e| panic!("{e}"));
    let nominal = sc.cases.iter().find(|c| c.name == "nominal").cloned().unwrap_or_else(|| panic!("nominal"));
    let run = eom_flight::run::fly_case(&sc, &nominal, &st, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
    let gamma = run.column("gamma_deg");
    let last = gamma.last().copied().unwrap_or(f64::NAN);
    // the programme flown open loop with liquid and structure free stays
    // within a few tenths of a degree of the design flight's
    assert!((last - 35.0).abs() < 0.5, "nominal burns out at γ {last}");
}

/// A target beyond what any kick reaches is refused, naming the angle the
/// nearest kick reaches; a vehicle that cannot lift off says so.
#[test]
fn an_unreachable_target_is_refused_with_what_is_reached() {
    let sc = scenario(&[("blend = 10.0 ", "target_flight_path_deg = 88.9\nblend = 10.0 ")]);
    let e = steering(&sc).err().unwrap_or_else(|| panic!("met 88.9°")).to_string();
    assert!(e.contains("no kick angle") && e.contains("0.001°") && e.contains("shallower than the target"), "{e}");
    let sc = scenario(&[
        ("mass = 7135.0", "mass = 60000.0"),
        ("blend = 10.0 ", "target_flight_path_deg = 40\nblend = 10.0 "),
    ]);
    let e = steering(&sc).err().unwrap_or_else(|| panic!("flew")).to_string();
    assert!(e.contains("cannot lift off"), "{e}");
}
