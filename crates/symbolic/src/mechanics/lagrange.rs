//! Lagrange's equations for ordinary coordinates.
//!
//! With `L = T − U`, velocities `v = der(q)`, Rayleigh function `D` and
//! generalized forces `Q`, Lagrange's equations
//! `d/dt(∂L/∂v) − ∂L/∂q + ∂D/∂v = Q` are written as `M(q,t) der(v) = f` with
//!
//! * `M_ij = ∂²L/∂v_i∂v_j` (symmetric; positive definite for a valid model),
//! * `f_i = Q_i − ∂D/∂v_i + ∂L/∂q_i − Σ_k ∂²L/∂v_i∂q_k v_k − ∂²L/∂v_i∂t`,
//!
//! where `∂/∂t` is taken along time-varying parameters too
//! (`∂/∂t = ∂/∂t|explicit + Σ_p ṗ ∂/∂p + Σ_p p̈ ∂/∂ṗ + ...`). The last two
//! terms of `f` are computed in one pass as the total time derivative of the
//! momentum `∂L/∂v_i` with the accelerations set to zero.
//!
//! The energies are expanded once before differentiating so that
//! cancellations (`sin² + cos² = 1`, like terms) happen before the
//! derivatives multiply the expression count.

use crate::algebra::diff::{DiffMemo, partial};
use crate::algebra::expr::SymId;
use crate::algebra::simplify::{ExpandMemo, expand};
use crate::elaborate::Model;
use crate::error::Errors;
use crate::mechanics::equations::{Equations, der_mask, momenta_and_mass, momentum_rate};
use crate::num::Num;

/// Derives Lagrange's equations of an elaborated model with ordinary
/// coordinates. Errors: a coordinate whose velocity is absent from the
/// kinetic energy (singular mass matrix), a needed parameter rate that was
/// not declared, an input inside the momenta.
pub fn derive(mut model: Model) -> Result<Equations, Errors> {
    let mut errors = Errors::default();
    let mut pool_owned = std::mem::take(&mut model.pool);
    let pool = &mut pool_owned;
    let mut memo = ExpandMemo::default();
    let t = expand(pool, model.kinetic, &mut memo);
    let u = expand(pool, model.potential, &mut memo);
    let d = expand(pool, model.dissipation, &mut memo);
    let l = pool.sub(t, u);
    let nv = model.velocities.len();
    let vel: Vec<SymId> = model.velocities.iter().map(|v| v.sym).collect();

    // One memo per velocity: a memo is valid for one derivative operator.
    let mut memos: Vec<DiffMemo> = vel.iter().map(|_| DiffMemo::default()).collect();
    let (momenta, mass) = momenta_and_mass(pool, &model, l, &mut memos, &mut errors);

    let active = der_mask(pool);
    let mut forces = Vec::with_capacity(nv);
    let mut der_memo = DiffMemo::default();
    let mut q_memos: Vec<DiffMemo> = Vec::new();
    let coord_syms: Vec<SymId> = model.coords.elements.iter().map(|c| c.sym).collect();
    q_memos.resize_with(coord_syms.len(), DiffMemo::default);
    for (i, v) in model.velocities.iter().enumerate() {
        let q = model.forces[i];
        let dd = partial(pool, d, v.sym, &mut DiffMemo::default());
        let dl = match v.coord {
            Some(c) => partial(pool, l, coord_syms[c], &mut q_memos[c]),
            None => pool.zero(),
        };
        let dp = match momentum_rate(pool, &model, momenta[i], active, &mut der_memo) {
            Ok(e) => e,
            Err((loc, msg)) => {
                errors.push(&loc, msg);
                pool.zero()
            }
        };
        let f = pool.add_terms(Num::ZERO, &[(Num::ONE, q), (Num::MINUS_ONE, dd), (Num::ONE, dl), (Num::MINUS_ONE, dp)]);
        // Derivatives of trigonometric terms bring back sin²: reduce again.
        forces.push(expand(pool, f, &mut memo));
    }
    let rates = model.kinematics.clone();
    let (zero, one) = (pool.zero(), pool.one());
    let inverse_kinematics = (0..nv * nv).map(|k| if k / nv == k % nv { one } else { zero }).collect();
    let errors = crate::mechanics::equations::with_fault(pool, &model, errors);
    model.pool = pool_owned;
    errors.finish(Equations {
        model,
        mass,
        forces,
        rates,
        kinetic: t,
        potential: u,
        dissipation: d,
        margins: vec![],
        norm_groups: vec![],
        inverse_kinematics,
    })
}
