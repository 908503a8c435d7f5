eom::model! {
    model A {
        index k in 0 to 3;
        coordinates { x }
        kinetic = 1/2*der(x)^2;
    }
}

fn main() {}
