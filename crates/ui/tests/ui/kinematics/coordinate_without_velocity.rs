// `y` has no kinematics line, so it keeps its ordinary velocity, but that
// velocity does not appear in the kinetic energy.
eom::model! {
    model A {
        parameters { m }
        coordinates { x, y }
        quasi_velocities { u }
        kinematics { der(x) = u; }
        kinetic = 1/2*m*u^2;
        potential = y^2;
    }
}

fn main() {}
