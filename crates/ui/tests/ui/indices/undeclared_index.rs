eom::model! {
    model A {
        parameters { m[k] }
        coordinates { x }
        kinetic = 1/2*der(x)^2;
    }
}

fn main() {}
