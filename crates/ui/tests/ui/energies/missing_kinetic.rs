eom::model! {
    model A {
        parameters { k }
        coordinates { x }
        potential = 1/2*k*x^2;
    }
}

fn main() {}
