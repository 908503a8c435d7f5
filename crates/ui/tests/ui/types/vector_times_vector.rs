eom::model! {
    model A {
        parameters { m }
        coordinates { x }
        let r = vec(x, 0, 0);
        kinetic = 1/2*m*(der(r)*der(r));
    }
}

fn main() {}
