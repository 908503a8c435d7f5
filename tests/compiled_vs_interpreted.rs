//! The macro's generated code and the interpreter give the same equations
//! at random states, for every example model; and the generated
//! factorization solves like an LU (common::generated_solve_matches_lu).

mod common;
use common::*;
use eom::Model;

eom::model!(file = "models/examples/cart_pole.eom");
eom::model!(file = "models/examples/double_pendulum.eom");
eom::model!(file = "models/examples/reel_pendulum.eom");
eom::model!(file = "models/examples/slosh_cart.eom");
eom::model!(file = "models/chain/chain8.eom");
eom::model!(file = "models/examples/rigid_body.eom");
eom::model!(file = "models/examples/rigid_body_quat.eom");
eom::model!(file = "models/bodies/planar_pendulum.eom");
mod cart4 {
    eom::model!(file = "models/chain/cart4.eom");
}
mod cart16 {
    eom::model!(file = "models/chain/cart16.eom");
}

fn check<M: Model<NQ, NV>, const NQ: usize, const NV: usize>(file: &str, seed: u64) {
    compiled_matches_interpreter::<M, NQ, NV>(file, seed, 25, 1e-13);
    generated_solve_matches_lu::<M, NQ, NV>(seed, 20);
}

#[test]
fn pendulums_on_a_cart() {
    check::<cart4::Cart, 5, 5>("models/chain/cart4.eom", 19);
    check::<cart16::Cart, 17, 17>("models/chain/cart16.eom", 20);
}

#[test]
fn cart_pole() {
    check::<CartPole, 2, 2>("models/examples/cart_pole.eom", 11);
}

#[test]
fn double_pendulum() {
    check::<DoublePendulum, 2, 2>("models/examples/double_pendulum.eom", 12);
}

#[test]
fn reel_pendulum() {
    check::<ReelPendulum, 1, 1>("models/examples/reel_pendulum.eom", 13);
}

#[test]
fn slosh_cart() {
    check::<SloshCart, 4, 4>("models/examples/slosh_cart.eom", 14);
}

#[test]
fn chain_of_eight_links() {
    check::<Chain, 8, 8>("models/chain/chain8.eom", 15);
}

#[test]
fn rigid_body_in_euler_angles() {
    check::<RigidBody, 6, 6>("models/examples/rigid_body.eom", 16);
}

#[test]
fn rigid_body_with_quaternion() {
    check::<RigidBodyQuat, 7, 6>("models/examples/rigid_body_quat.eom", 17);
    assert_eq!(<RigidBodyQuat as Model<7, 6>>::NORM_GROUPS, &[&[3usize, 4, 5, 6][..]]);
}

#[test]
fn planar_body_with_pendulum() {
    check::<PlanarPendulum, 4, 4>("models/bodies/planar_pendulum.eom", 18);
}

#[test]
fn generated_structs_have_the_declared_shapes() {
    let p = SloshCartParameters::default();
    assert_eq!(p.m.len(), 3);
    let json = serde_json::to_value(&p).unwrap_or_default();
    assert_eq!(json["L"].as_array().map(|a| a.len()), Some(3));
    // unknown fields are rejected
    let bad = serde_json::json!({"m0":1.0,"g":1.0,"m":[1.0,1.0,1.0],"L":[1.0,1.0,1.0],"h":[1.0,1.0,1.0],"c":[1.0,1.0,1.0],"extra":1.0});
    assert!(serde_json::from_value::<SloshCartParameters>(bad).is_err());
    assert_eq!(SloshCart::NQ, 4);
    assert_eq!(<SloshCart as Model<4, 4>>::VELOCITIES, ["x", "psi[0]", "psi[1]", "psi[2]"]);
}
