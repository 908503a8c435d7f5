// Not under the crate's directory as trybuild builds it (its own project
// under the target directory): found beside this file.
eom::model!(file = "bad_model.eom");

fn main() {}
