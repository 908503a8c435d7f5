// `sizes(...)` names an index the model does not declare, and sizes
// another to zero: both reported, at the model file.
eom::model!(file = "../../../../../models/chain/cart4.eom", sizes(j = 3, i = 0));

fn main() {}
