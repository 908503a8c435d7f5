eom::model!(file = "models/examples/cart_pole.eom", linearise);

fn main() {}
