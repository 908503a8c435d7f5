//! Kinematics: the coordinate rates `der(q) = B(q) w` of a model with
//! quasi-velocities, checked linear in them.

use super::*;
use crate::algebra::expr::ExprId;
use crate::syntax::ast::{self, Expr};

impl Elab<'_> {
    /// One kinematics line: `der(q) = e;` or `der(vec(a, b, c)) = v;`. The
    /// right side may use coordinates, parameters, time and quasi-velocities.
    pub(super) fn kinematic(&mut self, k: &ast::Kinematic) {
        let targets: Vec<&Expr> = match &k.lhs {
            Expr::Call(n, args) if n.text == "vec" && args.len() == 3 => args.iter().collect(),
            other => vec![other],
        };
        let mut coords = Vec::new();
        for t in &targets {
            let resolved = match t {
                Expr::Var(n, sub) => match self.names.get(&n.text).cloned() {
                    Some((Kind::Coord(f), _)) => {
                        let fam = self.coords.families[f].clone();
                        self.element(n, sub, &fam).ok()
                    }
                    _ => {
                        self.err(&n.loc, format!("kinematics for `{}`, which is not a declared coordinate", n.text));
                        None
                    }
                },
                other => {
                    self.err(
                        other.loc(),
                        "the left side of a kinematics line is `der(coordinate)` or `der(vec(q1, q2, q3))`",
                    );
                    None
                }
            };
            match resolved {
                Some(c) => coords.push(c),
                None => return,
            }
        }
        // The right side may not use `der` (the mask is still empty, so any
        // `der` would silently be zero): check the syntax tree.
        if let Some(loc) = find_der(&k.rhs) {
            self.err(&loc, "`der` cannot appear on the right side of kinematics: write the rates in quasi-velocities");
            return;
        }
        let Ok(v) = self.value(&k.rhs) else { return };
        let comps: Vec<ExprId> = match (v, coords.len()) {
            (Value::Scalar(s), 1) => vec![s],
            (Value::Vector(c), 3) => c.to_vec(),
            (other, n) => {
                let want = if n == 1 { "a scalar" } else { "a vector" };
                self.err(k.rhs.loc(), format!("expected {want} on the right side, found {}", other.kind()));
                return;
            }
        };
        for (c, e) in coords.into_iter().zip(comps) {
            if self.coord_rate[c].is_some() {
                let name = self.coords.elements[c].name.clone();
                self.err(&k.loc, format!("duplicate declaration: kinematics for `{name}` given twice"));
                continue;
            }
            self.coord_rate[c] = Some(e);
            self.kinematics_loc[c] = Some(k.loc.clone());
        }
    }
}
