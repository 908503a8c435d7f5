//! The equations of motion truncated to an order in declared small
//! quantities ([`crate::algebra::series::truncate`] applied to each).

use crate::algebra::expr::{ExprId, SymId, SymKind};
use crate::algebra::series::truncate;
use crate::error::{Errors, Loc};
use crate::mechanics::equations::Equations;
use crate::num::Num;
use rustc_hash::FxHashSet;

/// The equations `Σ_s M_rs der(w_s) − f_r = 0`, truncated to `order` in the
/// small quantities named by `small` (families of coordinates — with their
/// velocities and accelerations —, quasi-velocities — with their
/// accelerations —, parameters or inputs). Returns one expression per
/// velocity, in canonical form (each monomial once).
pub fn truncated_equations(eq: &mut Equations, small: &[String], order: usize) -> Result<Vec<ExprId>, Errors> {
    let mut errors = Errors::default();
    let m = &eq.model;
    let mut set: FxHashSet<SymId> = FxHashSet::default();
    let nv = m.velocities.len();
    // Acceleration symbols.
    let acc_names: Vec<String> = m.velocities.iter().map(|v| format!("der({})", m.pool.symbol(v.sym).name)).collect();
    let mut pool = std::mem::take(&mut eq.model.pool);
    let acc: Vec<ExprId> = acc_names.iter().enumerate().map(|(j, n)| pool.symbol_expr(n, SymKind::Acc(j))).collect();
    let m = &eq.model;
    for name in small {
        let mut found = false;
        for (table, kind) in [(&m.coords, 0), (&m.quasi, 1), (&m.params, 2), (&m.inputs, 3)] {
            for f in table.families.iter().filter(|f| &f.name == name) {
                found = true;
                for k in f.start..f.start + f.len() {
                    set.insert(table.elements[k].sym);
                    let vel = match kind {
                        0 => m.velocities.iter().position(|v| v.coord == Some(k)),
                        1 => Some(k),
                        _ => None,
                    };
                    if let Some(vi) = vel {
                        set.insert(m.velocities[vi].sym);
                        if let Some(s) = pool.as_sym(acc[vi]) {
                            set.insert(s);
                        }
                    }
                    if kind == 2 {
                        set.extend(m.param_rates[k].iter().copied());
                    }
                }
            }
        }
        if !found {
            errors.push(&Loc::None, format!("`{name}` in the small quantities is not a declared name"));
        }
    }
    let mut out = Vec::with_capacity(nv);
    if errors.is_empty() {
        for r in 0..nv {
            let mut terms: Vec<(Num, ExprId)> =
                (0..nv).map(|s| (Num::ONE, pool.mul2(eq.mass[r * nv + s], acc[s]))).collect();
            terms.push((Num::MINUS_ONE, eq.forces[r]));
            let e = pool.add_terms(Num::ZERO, &terms);
            match truncate(&mut pool, e, &set, order) {
                Ok(t) => out.push(t),
                Err(msg) => {
                    errors.push(&Loc::None, msg);
                    break;
                }
            }
        }
    }
    eq.model.pool = pool;
    errors.finish(out)
}
