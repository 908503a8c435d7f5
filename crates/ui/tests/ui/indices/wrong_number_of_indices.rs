eom::model! {
    model A {
        index k in 0..2;
        parameters { m[k] }
        coordinates { x[k] }
        kinetic = sum(k: 1/2*m[k, k]*der(x[k])^2);
    }
}

fn main() {}
