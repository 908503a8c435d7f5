eom::model! {
    model A {
        parameters { m }
        coordinates { x, m }
        kinetic = 1/2*der(x)^2;
    }
}

fn main() {}
