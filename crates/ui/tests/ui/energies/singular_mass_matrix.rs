// The coordinate y has no velocity in the kinetic energy. The stub items
// keep code that uses the model from failing a second time.
eom::model! {
    model A {
        parameters { m, k }
        coordinates { x, y }
        kinetic = 1/2*m*der(x)^2;
        potential = 1/2*k*(x - y)^2;
    }
}

fn main() {
    let p = AParameters { m: 1.0, k: 2.0 };
    assert_eq!(A::NQ, 2);
    let _ = p;
}
