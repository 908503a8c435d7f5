// Both coordinates move with u + v: B = [[1, 1], [1, 1]] has no inverse.
eom::model! {
    model A {
        parameters { m }
        coordinates { x, y }
        quasi_velocities { u, v }
        kinematics {
            der(x) = u + v;
            der(y) = u + v;
        }
        kinetic = 1/2*m*(u^2 + v^2);
    }
}

fn main() {}
