eom::model! {
    model A {
        parameters { m }
        coordinates { x }
        kinetic = 1/2*mass*der(x)^2;
    }
}

fn main() {}
