eom::model! {
    model A {
        parameters { m, g, l }
        coordinates { th }
        kinetic = 1/2*m*l^2*der(th)^2;
        potential = -m*g*l*cos(th, 2);
    }
}

fn main() {}
