eom::model!(file = "tests/ui/files/no_such_model.eom");

fn main() {}
