eom::model! {
    model A {
        parameters { m }
        inputs { F }
        coordinates { x }
        kinetic = 1/2*m*der(x)^2;
        forces { y: F }
    }
}

fn main() {}
