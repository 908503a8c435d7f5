//! What the flight's integration tests share: the paper's scenario with
//! textual edits.

use eom_flight::PAPER_SCENARIO;
use eom_flight::scenario::Scenario;

/// The paper's scenario with each `(from, to)` replacing the first `from`
/// (which must be there), read and checked.
pub fn scenario(edits: &[(&str, &str)]) -> Scenario {
    let mut s = PAPER_SCENARIO.to_string();
    for (from, to) in edits {
        assert!(s.contains(from), "the scenario has no `{from}`");
        s = s.replacen(from, to, 1);
    }
    Scenario::from_toml(&s).unwrap_or_else(|e| panic!("{e:?}"))
}
