eom::model! {
    model A {
        parameters { m }
        coordinates { x }
        kinetic = 1/2*m*;
    }
}

fn main() {}
