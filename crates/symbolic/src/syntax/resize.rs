//! New sizes for a model's index ranges: one model file compiled at
//! several sizes (the launcher's compiled layouts, `eom-launcher`).

use crate::error::Errors;
use crate::syntax::ast::Model;

/// Sets each `(name, n)` of `sizes`: the declaration `index name in
/// lo..hi` becomes `lo..lo + n`. An index the model does not declare, or a
/// size of 0, is an error at the model's name.
pub fn resize(model: &mut Model, sizes: &[(String, usize)]) -> Result<(), Errors> {
    let mut errors = Errors::default();
    let at = model.name.as_ref().map(|n| n.loc.clone()).unwrap_or(crate::error::Loc::None);
    for (name, n) in sizes {
        match model.indices.iter_mut().find(|i| i.name.text == *name) {
            Some(_) if *n == 0 => {
                errors.push(&at, format!("index `{name}` sized 0: an index range has at least one value"))
            }
            Some(i) => i.hi = i.lo + *n as i64,
            None => {
                let declared: Vec<&str> = model.indices.iter().map(|i| i.name.text.as_str()).collect();
                errors.push(&at, format!("no index `{name}` to size (the model declares {})", declared.join(", ")));
            }
        }
    }
    if errors.0.is_empty() { Ok(()) } else { Err(errors) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_replace_the_declared_ranges() {
        let src = "model M { index j in 1..3; parameters { m[j] } coordinates { x[j] } kinetic = 1/2*sum(j: m[j]*der(x[j])^2); }";
        let mut m = crate::syntax::parse::parse_text(src).unwrap_or_else(|e| panic!("{e}"));
        resize(&mut m, &[("j".into(), 5)]).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((m.indices[0].lo, m.indices[0].hi), (1, 6));
        let e = resize(&mut m, &[("k".into(), 2), ("j".into(), 0)]).err().unwrap_or_else(|| panic!("accepted"));
        let text = e.to_string();
        assert!(text.contains("no index `k`") && text.contains("declares j") && text.contains("sized 0"), "{text}");
    }
}
