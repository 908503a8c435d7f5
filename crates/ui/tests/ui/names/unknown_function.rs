eom::model! {
    model A {
        parameters { m, k }
        coordinates { x }
        kinetic = 1/2*m*der(x)^2;
        potential = 1/2*k*sinc(x)^2;
    }
}

fn main() {}
