//! The output layout of an equations-of-motion tape: what the values of
//! one evaluation mean. The symbolic engine writes its tapes' outputs in
//! this order (`eom_symbolic::mechanics::equations::Equations::outputs`); every
//! evaluator of such a tape (the runtime's `TapeModel`, the FMUs, the
//! interpreter) reads them through [`split_outputs`].
//!
//! For a model with `nq` coordinates and `nv` velocities the outputs are
//! `M` (row-major, `nv × nv`), `f` (`nv`), `der(q)` (`nq`), `T`, `U`, `D`,
//! then the kinematic singularity measures (any number), as in
//! `M(q, p, t) der(w) = f(q, w, p, u, t)`, `der(q) = B(q) w`.

/// Number of outputs of the fixed part of the layout (`M`, `f`, the
/// rates and the three energies) for `nq` coordinates and `nv` velocities;
/// the singularity measures follow.
pub fn fixed_outputs(nq: usize, nv: usize) -> usize {
    nv * nv + nv + nq + 3
}

/// The values of one evaluation, split by meaning (see [`split_outputs`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Values<'a> {
    /// `M`, row-major (`nv × nv`).
    pub mass: &'a [f64],
    /// `f` (`nv`).
    pub forces: &'a [f64],
    /// `der(q)` (`nq`).
    pub rates: &'a [f64],
    /// Kinetic energy `T`, J.
    pub kinetic: f64,
    /// Potential energy `U`, J.
    pub potential: f64,
    /// Rayleigh dissipation function `D`, W (half the dissipated power for a
    /// function quadratic in the velocities).
    pub dissipation: f64,
    /// The kinematic singularity measure: the smallest magnitude of the
    /// model's measures with the sign of their product (`+∞` without any).
    pub margin: f64,
}

/// Splits the output values `out` of a model with `nq` coordinates and `nv`
/// velocities. `out` must hold at least [`fixed_outputs`]`(nq, nv)` values.
pub fn split_outputs(out: &[f64], nq: usize, nv: usize) -> Values<'_> {
    let (mass, rest) = out.split_at(nv * nv);
    let (forces, rest) = rest.split_at(nv);
    let (rates, rest) = rest.split_at(nq);
    let margins = &rest[3..];
    let margin =
        margins.iter().fold(f64::INFINITY, |m, v| m.min(v.abs())) * margins.iter().map(|v| v.signum()).product::<f64>();
    Values { mass, forces, rates, kinetic: rest[0], potential: rest[1], dissipation: rest[2], margin }
}
