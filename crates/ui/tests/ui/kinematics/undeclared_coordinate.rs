eom::model! {
    model A {
        parameters { m }
        coordinates { x }
        quasi_velocities { u }
        kinematics { der(y) = u; }
        kinetic = 1/2*m*u^2;
    }
}

fn main() {}
