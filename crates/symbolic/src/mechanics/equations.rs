//! Derived equations of motion, whichever method derived them, and the
//! pieces both derivations share.
//!
//! Models with ordinary coordinates only go to Lagrange's equations
//! ([`crate::mechanics::lagrange`]); models with quasi-velocities to the
//! Boltzmann–Hamel equations ([`crate::mechanics::hamel`]). Both produce
//! [`Equations`]: `der(q) = B(q,t) w` and `M(q,t) der(w) = f`.

use crate::algebra::diff::{DiffMemo, derivative};
use crate::algebra::expr::{ExprId, Pool, SymId, SymKind};
use crate::algebra::simplify::{Sizes, sizes};
use crate::elaborate::Model;
use crate::error::{Errors, Loc};
use crate::lower::tape::Tape;

/// Derived equations of motion: `der(q) = rates(q, w, t)`, `M der(w) = f`.
#[derive(Clone, Debug)]
pub struct Equations {
    /// The elaborated model (owns the expression pool).
    pub model: Model,
    /// Mass matrix, row-major, `nv × nv`.
    pub mass: Vec<ExprId>,
    /// Force vector `f`, length `nv`.
    pub forces: Vec<ExprId>,
    /// Coordinate rates `der(q) = B(q,t) w`, length `nq`.
    pub rates: Vec<ExprId>,
    /// Kinetic energy (expanded), J.
    pub kinetic: ExprId,
    /// Potential energy (expanded), J.
    pub potential: ExprId,
    /// Rayleigh dissipation function (expanded), W.
    pub dissipation: ExprId,
    /// Kinematic singularity measures: each is `det(A_b)` for a square
    /// block of the kinematics and must stay away from zero (it is `cos θ`
    /// for 3-2-1 Euler angles: zero at gimbal lock). Empty for ordinary
    /// coordinates.
    pub margins: Vec<ExprId>,
    /// Groups of coordinates whose squared norm the kinematics conserve
    /// (unit quaternions): integrators renormalize them after each step.
    pub norm_groups: Vec<Vec<usize>>,
    /// The left inverse `A` of the kinematics matrix (`w = A der(q)`),
    /// row-major `nv × nq`; the identity for ordinary coordinates.
    pub inverse_kinematics: Vec<ExprId>,
}

/// Node counts of a derivation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    /// Sizes of the energies as elaborated, before expansion.
    pub energies: Sizes,
    /// Sizes of `M` and `f` as derived and simplified: `tree` counts every
    /// use of a shared node (what a tree representation would store), `dag`
    /// the distinct nodes.
    pub equations: Sizes,
    /// Arithmetic operations after common-subexpression elimination (the
    /// generated code), for `M`, `f` and the kinematics.
    pub cse_ops: usize,
}

impl Equations {
    /// Number of coordinates.
    pub fn nq(&self) -> usize {
        self.rates.len()
    }

    /// Number of velocities.
    pub fn nv(&self) -> usize {
        self.forces.len()
    }

    /// The pool.
    pub fn pool(&self) -> &Pool {
        &self.model.pool
    }

    /// Expressions in the order of [`Equations::tape`]: `M` row-major, `f`,
    /// the rates, `T`, `U`, `D`, then the kinematic singularity measures.
    pub fn outputs(&self) -> Vec<ExprId> {
        let mut v = self.mass.clone();
        v.extend(&self.forces);
        v.extend(&self.rates);
        v.extend([self.kinetic, self.potential, self.dissipation]);
        v.extend(&self.margins);
        v
    }

    /// The straight-line program of all outputs.
    pub fn tape(&self) -> Tape {
        crate::lower::tape::compile(&self.model.pool, &self.outputs())
    }

    /// Node counts.
    pub fn counts(&self) -> Counts {
        let p = &self.model.pool;
        let mut eq = self.mass.clone();
        eq.extend(&self.forces);
        let mut all = eq.clone();
        all.extend(&self.rates);
        Counts {
            energies: sizes(p, &[self.model.kinetic, self.model.potential, self.model.dissipation]),
            equations: sizes(p, &eq),
            cse_ops: crate::lower::tape::compile(p, &all).op_count(),
        }
    }
}

pub use eom_tape::layout::{Values, split_outputs};

/// The errors of a derivation, or only the pool's fault if it stopped
/// growing (the other errors then come from its placeholders): at the
/// model's name, since the derivation as a whole outgrew the limit.
pub(crate) fn with_fault(pool: &Pool, model: &Model, errors: Errors) -> Errors {
    match pool.fault() {
        Some(f) => Errors::from(crate::error::Error::new(
            &model.name_loc,
            format!("deriving the equations of motion of `{}`: {}", model.name, f.message()),
        )),
        None => errors,
    }
}

/// The momenta `P_r = ∂T/∂w_r` and the mass matrix `M_rs = ∂P_r/∂w_s`
/// (row-major), with one derivative memo per velocity in `memos`; a row of
/// structural zeros (a velocity absent from `T`) is an error at the
/// declaration of its coordinate or quasi-velocity.
pub(crate) fn momenta_and_mass(
    pool: &mut Pool,
    model: &Model,
    t: ExprId,
    memos: &mut [DiffMemo],
    errors: &mut Errors,
) -> (Vec<ExprId>, Vec<ExprId>) {
    let vel: Vec<SymId> = model.velocities.iter().map(|v| v.sym).collect();
    let nv = vel.len();
    let momenta: Vec<ExprId> =
        vel.iter().map(|&v| crate::algebra::diff::partial(pool, t, v, &mut DiffMemo::default())).collect();
    let mut mass = Vec::with_capacity(nv * nv);
    for &p in &momenta {
        for (j, &v) in vel.iter().enumerate() {
            mass.push(crate::algebra::diff::partial(pool, p, v, &mut memos[j]));
        }
    }
    let quasi = !model.quasi.is_empty();
    for (i, v) in model.velocities.iter().enumerate() {
        if (0..nv).all(|j| pool.is_zero(mass[i * nv + j])) {
            let (loc, what) = match v.coord {
                Some(c) => {
                    let loc = model.coords.families[model.coords.elements[c].family].loc.clone();
                    let what = if quasi {
                        format!(
                            "coordinate `{}` has no kinematics line and its velocity does not appear in the kinetic energy",
                            v.name
                        )
                    } else {
                        format!("the velocity of `{}` does not appear in the kinetic energy", v.name)
                    };
                    (loc, what)
                }
                None => (
                    model.quasi.families[model.quasi.elements[i].family].loc.clone(),
                    format!("the quasi-velocity `{}` does not appear in the kinetic energy", v.name),
                ),
            };
            errors.push(&loc, format!("{what}: the mass matrix is singular"));
        }
    }
    (momenta, mass)
}

/// Symbols whose total time derivative is non-zero with accelerations held at zero.
pub(crate) fn der_mask(pool: &Pool) -> u64 {
    pool.symbols().iter().enumerate().fold(0u64, |m, (i, s)| match s.kind {
        SymKind::Vel(_) | SymKind::Acc(_) | SymKind::Free(_) => m,
        _ => m | 1u64 << (i % 64),
    })
}

/// `d/dt` of a momentum with accelerations held at zero:
/// `Σ_k ∂p/∂q_k der(q_k) + ∂p/∂t` (through parameter rates too).
pub(crate) fn momentum_rate(
    pool: &mut Pool,
    model: &Model,
    p: ExprId,
    active: u64,
    memo: &mut DiffMemo,
) -> Result<ExprId, (Loc, String)> {
    let mut failure: Option<(Loc, String)> = None;
    let r = derivative(
        pool,
        p,
        active,
        &mut |pool: &mut Pool, s: SymId| -> Result<ExprId, ()> {
            match pool.symbol(s).kind {
                SymKind::Time => Ok(pool.one()),
                SymKind::Coord(i) => Ok(model.kinematics[i]),
                SymKind::Param(i) => Ok(match model.param_rates[i].first() {
                    Some(r) => pool.sym(*r),
                    None => pool.zero(),
                }),
                SymKind::ParamRate(i, k) => match model.param_rates[i].get(k as usize) {
                    Some(r) => Ok(pool.sym(*r)),
                    None => {
                        let el = &model.params.elements[i];
                        let fam = &model.params.families[el.family];
                        failure = Some((
                            fam.loc.clone(),
                            format!(
                                "Lagrange's equations need rate {} of parameter `{}` (its rate {k} appears in a momentum): \
                                 declare it as `{}(t, {})`",
                                k + 1,
                                el.name,
                                fam.name,
                                k + 1
                            ),
                        ));
                        Err(())
                    }
                },
                SymKind::Input(i) => {
                    let el = &model.inputs.elements[i];
                    let fam = &model.inputs.families[el.family];
                    failure = Some((
                        fam.loc.clone(),
                        format!(
                            "input `{}` appears in a momentum ∂L/∂v, so its rate is needed, but inputs have none: \
                             make it a time-varying parameter `{}(t)`",
                            el.name, fam.name
                        ),
                    ));
                    Err(())
                }
                SymKind::Vel(_) | SymKind::Acc(_) | SymKind::Free(_) => Ok(pool.zero()),
            }
        },
        memo,
    );
    r.map_err(|()| failure.unwrap_or((Loc::None, "cannot differentiate a momentum".into())))
}
