// trybuild compiles this in target/tests/trybuild/eom-ui, which is what
// CARGO_MANIFEST_DIR names there: the path climbs back to the repository.
eom::model!(file = "../../../../eom-ui/tests/ui/files/bad_model.eom");

fn main() {}
