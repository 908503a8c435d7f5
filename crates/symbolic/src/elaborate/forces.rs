//! Generalized forces: each `forces { ... }` entry elaborated onto the
//! coordinates or quasi-velocities it acts on.

use super::*;
use crate::algebra::expr::ExprId;
use crate::syntax::ast::{self, Expr};

impl Elab<'_> {
    pub(super) fn scalar_item(&mut self, e: &Expr) -> Option<ExprId> {
        let v = self.value(e).ok()?;
        self.scalar(v, e).ok()
    }

    pub(super) fn force(
        &mut self,
        f: &ast::Force,
        forces: &mut [ExprId],
        coord_forces: &mut [ExprId],
        given: &mut [bool],
    ) {
        let (family, quasi) = match self.names.get(&f.target.text) {
            Some((Kind::Coord(k), _)) => (self.coords.families[*k].clone(), false),
            Some((Kind::Quasi(k), _)) => (self.quasi.families[*k].clone(), true),
            _ => {
                self.err(
                    &f.target.loc,
                    format!("force on `{}`, which is not a declared coordinate or quasi-velocity", f.target.text),
                );
                return;
            }
        };
        if f.indices.len() != family.dims.len() {
            self.err(
                &f.target.loc,
                format!(
                    "wrong number of indices for `{}`: it has {}, {} given",
                    family.name,
                    family.dims.len(),
                    f.indices.len()
                ),
            );
            return;
        }
        // Index variables range over their family dimension; numbers pick one value.
        let mut choices: Vec<Vec<(Option<String>, i64)>> = Vec::new();
        for (d, ix) in f.indices.iter().enumerate() {
            let lo = family.lows[d];
            let hi = lo + family.dims[d] as i64;
            match ix {
                Expr::Var(n, sub) if sub.is_empty() && self.indices.contains_key(&n.text) => {
                    choices.push((lo..hi).map(|v| (Some(n.text.clone()), v)).collect());
                }
                other => {
                    let Ok(v) = self.index_value(other) else { return };
                    if v < lo || v >= hi {
                        self.err(other.loc(), format!("index {v} is outside {lo}..{hi} of `{}`", family.name));
                        return;
                    }
                    choices.push(vec![(None, v)]);
                }
            }
        }
        let mut combos: Vec<Vec<(Option<String>, i64)>> = vec![vec![]];
        for c in choices {
            combos = combos
                .into_iter()
                .flat_map(|p| {
                    c.iter().map(move |x| {
                        let mut q = p.clone();
                        q.push(x.clone());
                        q
                    })
                })
                .collect();
        }
        if self.count_terms(combos.len() as u64, &f.target.loc, "this force").is_err() {
            return;
        }
        for combo in combos {
            let mut flat = 0usize;
            for (d, (_, v)) in combo.iter().enumerate() {
                flat = flat * family.dims[d] + (v - family.lows[d]) as usize;
            }
            let base = self.env.len();
            for (n, v) in &combo {
                if let Some(n) = n {
                    self.env.push((n.clone(), *v));
                }
            }
            let value = self.value(&f.value).and_then(|v| self.scalar(v, &f.value));
            self.env.truncate(base);
            let Ok(value) = value else { return };
            let k = family.start + flat;
            // A quasi-velocity's force is its own; a coordinate's is its
            // velocity's when ordinary, else it is projected through B later.
            let (slot, seen) = if quasi {
                (&mut forces[k], k)
            } else {
                match self.velocities.iter().position(|v| v.coord == Some(k)) {
                    Some(vi) => (&mut forces[vi], vi),
                    None => (&mut coord_forces[k], self.velocities.len() + k),
                }
            };
            if given[seen] {
                self.err(
                    &f.target.loc,
                    format!("duplicate declaration: force on `{}` given twice", family.element_name(flat)),
                );
                return;
            }
            given[seen] = true;
            *slot = value;
        }
    }
}
