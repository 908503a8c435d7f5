//! The trait generated models implement, and its adapter to [`System`].

use crate::elimination::Elimination;
pub use crate::energy::Energy;
use crate::error::EvalError;
use crate::layout::Flat;
use crate::linsolve::solve_spd;
use crate::system::System;
use nalgebra::{SMatrix, SVector};
use serde::{Serialize, de::DeserializeOwned};

/// Below this the kinematic singularity measure is a singular attitude
/// (gimbal lock): for 3-2-1 Euler angles the measure is `cos θ`, so the
/// state is refused within about 0.006° of θ = ±90°, where the Euler rates
/// are 10⁴ times the body rates.
pub const SINGULARITY_MARGIN: f64 = 1e-4;

/// [`Model::accelerations`] by [`Model::dynamics`] and [`solve_planned`]:
/// the generated models' path when their straight-line factorization
/// fails (a pivot test or a non-finite solution), out of line so that
/// the fast path stays small. The same errors as [`Model::accelerations`]'s
/// default: the kinematic singularity first, then the solve's.
#[cold]
#[inline(never)]
pub fn accelerations_planned<M: Model<NQ, NV>, const NQ: usize, const NV: usize>(
    t: f64,
    q: &SVector<f64, NQ>,
    w: &SVector<f64, NV>,
    p: &M::Parameters,
    r: &M::Rates,
    u: &M::Inputs,
) -> Result<(SVector<f64, NQ>, SVector<f64, NV>), EvalError> {
    let d = M::dynamics(t, q, w, p, r, u);
    kinematic_check(d.margin)?;
    solve_planned(M::elimination(), &d.mass, &d.forces).map(|a| (d.rates, a))
}

/// The kinematic singularity measure `margin` checked against
/// [`SINGULARITY_MARGIN`]: [`EvalError::KinematicSingularity`] below it or
/// for NaN.
pub fn kinematic_check(margin: f64) -> Result<(), EvalError> {
    if margin.is_nan() || margin.abs() < SINGULARITY_MARGIN {
        return Err(EvalError::KinematicSingularity { margin });
    }
    Ok(())
}

/// One evaluation of the equations: `M der(w) = f`, `der(q) = B w`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dynamics<const NQ: usize, const NV: usize> {
    /// Mass matrix `M` (symmetric).
    pub mass: SMatrix<f64, NV, NV>,
    /// Force vector `f`.
    pub forces: SVector<f64, NV>,
    /// Coordinate rates `der(q)`.
    pub rates: SVector<f64, NQ>,
    /// Kinematic singularity measure: the `det A_b` of the square blocks of
    /// the kinematics with the smallest magnitude, carrying the sign of
    /// their product (so that it changes sign when the motion crosses a
    /// singular attitude); `+∞` when there is none. Below
    /// [`SINGULARITY_MARGIN`] in magnitude the kinematics are singular.
    pub margin: f64,
}

/// The un-solved parts of the Jacobians of `der(x) = F(x, u, t)`, `x = (q,
/// w)`, at given accelerations `a` (see `linearize` of a generated model):
/// `∂(B w)/∂x`, `∂(B w)/∂u` and the right sides
/// `g_k = ∂f/∂x_k − (∂M/∂x_k) a`, `∂f/∂u_j − (∂M/∂u_j) a`.
///
/// With `a = M⁻¹ f` the acceleration Jacobians are `M⁻¹ g`. A caller that
/// constrains some velocities (their accelerations held at zero, `a` the
/// constrained solution) gets the constrained Jacobians from the free rows:
/// `∂a_f/∂x = M_ff⁻¹ g_f`.
#[derive(Clone, Debug, PartialEq)]
pub struct JacobianTerms<const NQ: usize, const NV: usize, const N: usize, const NU: usize> {
    /// `∂(B w)/∂x`, `NQ × N`.
    pub rates_x: SMatrix<f64, NQ, N>,
    /// `∂(B w)/∂u`, `NQ × NU`.
    pub rates_u: SMatrix<f64, NQ, NU>,
    /// `∂f/∂x − (∂M/∂x) a`, `NV × N` (column k: state component k).
    pub accel_x: SMatrix<f64, NV, N>,
    /// `∂f/∂u − (∂M/∂u) a`, `NV × NU`.
    pub accel_u: SMatrix<f64, NV, NU>,
}

/// Equations of motion `der(q) = B(q,t) w`, `M(q,t) der(w) = f(q,w,t,p,u)`
/// with `NQ` coordinates and `NV` velocities, as emitted by `eom::model!`.
///
/// `Parameters` holds every parameter value (for a time-varying parameter,
/// its current value), `Rates` the declared rates of the time-varying
/// parameters, `Inputs` the inputs; all are plain structs with fields named
/// as in the model file.
pub trait Model<const NQ: usize, const NV: usize> {
    /// Parameter values.
    type Parameters: Clone + Default + Serialize + DeserializeOwned + Flat;
    /// Rates of the time-varying parameters (first rate first).
    type Rates: Clone + Default + Serialize + DeserializeOwned + Flat;
    /// Inputs.
    type Inputs: Clone + Default + Serialize + DeserializeOwned + Flat;
    /// The model's name.
    const NAME: &'static str;
    /// Coordinate names, in state order.
    const COORDINATES: [&'static str; NQ];
    /// Velocity names, in state order.
    const VELOCITIES: [&'static str; NV];
    /// Groups of coordinates kept at unit norm (quaternions), by index.
    const NORM_GROUPS: &'static [&'static [usize]];
    /// Structural non-zeros `(row, column)` of the mass matrix's lower
    /// triangle, diagonal included (`None`: treat `M` as dense).
    const MASS_PATTERN: Option<&'static [(usize, usize)]> = None;

    /// The elimination plan for [`Model::MASS_PATTERN`] that
    /// [`Model::accelerations`] solves with (generated models build it once);
    /// `None`: a dense Cholesky.
    fn elimination() -> Option<&'static Elimination> {
        None
    }

    /// Mass matrix, forces, coordinate rates and the kinematic singularity
    /// measure, computed together (they share sub-expressions).
    fn dynamics(
        t: f64,
        q: &SVector<f64, NQ>,
        w: &SVector<f64, NV>,
        p: &Self::Parameters,
        r: &Self::Rates,
        u: &Self::Inputs,
    ) -> Dynamics<NQ, NV>;

    /// The kinematic singularity measure alone (see [`Dynamics::margin`]).
    fn kinematic_margin(t: f64, q: &SVector<f64, NQ>, p: &Self::Parameters, r: &Self::Rates) -> f64;

    /// Energies at a point.
    fn energy(
        t: f64,
        q: &SVector<f64, NQ>,
        w: &SVector<f64, NV>,
        p: &Self::Parameters,
        r: &Self::Rates,
        u: &Self::Inputs,
    ) -> Energy;

    /// `der(q)` and `der(w) = M⁻¹ f`; an error for a singular mass matrix,
    /// non-finite values or singular kinematics (gimbal lock). Small
    /// generated models override it with the evaluation and the
    /// factorization in one body (the same values and errors).
    fn accelerations(
        t: f64,
        q: &SVector<f64, NQ>,
        w: &SVector<f64, NV>,
        p: &Self::Parameters,
        r: &Self::Rates,
        u: &Self::Inputs,
    ) -> Result<(SVector<f64, NQ>, SVector<f64, NV>), EvalError> {
        let d = Self::dynamics(t, q, w, p, r, u);
        kinematic_check(d.margin)?;
        let a = Self::solve_mass(&d.mass, &d.forces)?;
        Ok((d.rates, a))
    }

    /// Solves `M a = f` for the symmetric positive definite mass matrix
    /// (entries outside [`Model::MASS_PATTERN`] are not read). Generated
    /// models override it with their straight-line LDLᵀ factorization over
    /// the pattern; the default, and the generated code's path for every
    /// failure, is [`solve_planned`] with [`Model::elimination`], so the
    /// errors are the same: [`EvalError::NonFinite`] for a non-finite entry,
    /// [`EvalError::SingularMassMatrix`] for a pivot below `n ε M_jj`.
    fn solve_mass(mass: &SMatrix<f64, NV, NV>, forces: &SVector<f64, NV>) -> Result<SVector<f64, NV>, EvalError> {
        solve_planned(Self::elimination(), mass, forces)
    }
}

/// `M a = f` by the pattern-following elimination `plan`, or a dense
/// Cholesky when there is none.
pub fn solve_planned<const NV: usize>(
    plan: Option<&Elimination>,
    mass: &SMatrix<f64, NV, NV>,
    forces: &SVector<f64, NV>,
) -> Result<SVector<f64, NV>, EvalError> {
    match plan {
        Some(plan) => plan.solve(mass, forces),
        None => solve_spd(*mass, forces),
    }
}

/// How far the squared norm of a unit-norm group (a quaternion) may drift
/// from 1 before [`Compiled`] projects the state back: `|‖e‖² − 1| > DRIFT`.
/// The equations are evaluated on the normalized group whatever the drift,
/// so the drift does not enter the motion; the projection only keeps it
/// bounded, and each one restarts the integrator (Dormand–Prince 5(4) at
/// its usual tolerances drifts by about 1e-9 a step, so this is seldom).
pub const DRIFT: f64 = 2e-6;

/// True if a group of `x` has drifted from unit norm by more than
/// [`DRIFT`] (squared norm).
pub fn groups_drifted(x: &[f64], groups: &[&[usize]]) -> bool {
    groups.iter().any(|g| (g.iter().map(|&i| x[i] * x[i]).sum::<f64>() - 1.0).abs() > DRIFT)
}

/// Scales each group of `x` to unit norm; true if anything changed.
pub fn normalize_groups(x: &mut [f64], groups: &[&[usize]]) -> bool {
    let mut changed = false;
    for g in groups {
        let n = g.iter().map(|&i| x[i] * x[i]).sum::<f64>().sqrt();
        if n > 0.0 && n.is_finite() && n != 1.0 {
            for &i in g.iter() {
                x[i] /= n;
            }
            changed = true;
        }
    }
    changed
}

/// A quantity given by its value and rates at `t0`, `c = [y, ẏ, ÿ, ...]`,
/// followed along its Taylor polynomial to `t0 + dt`: writes
/// `out[d] = Σ_{k ≥ d} c[k] dtᵏ⁻ᵈ / (k − d)!`, the value and the same rates
/// at `t0 + dt` (`out` as long as `c`).
pub fn taylor(c: &[f64], dt: f64, out: &mut [f64]) {
    for (d, o) in out.iter_mut().enumerate() {
        let mut acc = 0.0;
        let mut term = 1.0; // dt^(k-d) / (k-d)!
        for (j, ck) in c.iter().skip(d).enumerate() {
            acc += ck * term;
            term *= dt / (j + 1) as f64;
        }
        *o = acc;
    }
}

/// Everything one evaluation of a compiled model takes besides time.
type Args<M, const NQ: usize, const NV: usize> = (
    SVector<f64, NQ>,
    SVector<f64, NV>,
    <M as Model<NQ, NV>>::Parameters,
    <M as Model<NQ, NV>>::Rates,
    <M as Model<NQ, NV>>::Inputs,
);

/// A compiled model with its parameters and a *drive* callback, as a
/// [`System`]. Unit-norm groups (quaternions) are evaluated normalized, and
/// the state is projected back to unit norm only past [`DRIFT`]. At every
/// evaluation the callback receives the time and the state and may set the
/// inputs and the current values and rates of the time-varying parameters
/// (starting from the constant parameters given here, default rates and
/// default inputs).
pub struct Compiled<M, F, const NQ: usize, const NV: usize>
where
    M: Model<NQ, NV>,
{
    /// Constant parameter values.
    pub parameters: M::Parameters,
    /// Sets inputs and time-varying parameters: `(t, x, parameters, rates, inputs)`.
    pub drive: F,
    model: std::marker::PhantomData<M>,
}

impl<M, F, const NQ: usize, const NV: usize> Compiled<M, F, NQ, NV>
where
    M: Model<NQ, NV>,
    F: Fn(f64, &[f64], &mut M::Parameters, &mut M::Rates, &mut M::Inputs) -> Result<(), String>,
{
    /// Wraps a model.
    pub fn new(parameters: M::Parameters, drive: F) -> Self {
        Compiled { parameters, drive, model: std::marker::PhantomData }
    }

    fn point(&self, t: f64, x: &[f64]) -> Result<Args<M, NQ, NV>, EvalError> {
        let mut p = self.parameters.clone();
        let mut r = M::Rates::default();
        let mut u = M::Inputs::default();
        (self.drive)(t, x, &mut p, &mut r, &mut u).map_err(EvalError::Callback)?;
        let mut q = SVector::<f64, NQ>::from_column_slice(&x[..NQ]);
        normalize_groups(q.as_mut_slice(), M::NORM_GROUPS);
        let w = SVector::<f64, NV>::from_column_slice(&x[NQ..NQ + NV]);
        Ok((q, w, p, r, u))
    }
}

impl<M, F, const NQ: usize, const NV: usize> System for Compiled<M, F, NQ, NV>
where
    M: Model<NQ, NV>,
    F: Fn(f64, &[f64], &mut M::Parameters, &mut M::Rates, &mut M::Inputs) -> Result<(), String>,
{
    fn nq(&self) -> usize {
        NQ
    }
    fn nv(&self) -> usize {
        NV
    }
    fn state_names(&self) -> Vec<String> {
        let vel =
            M::VELOCITIES.iter().map(|v| if M::COORDINATES.contains(v) { format!("der({v})") } else { v.to_string() });
        M::COORDINATES.iter().map(|s| s.to_string()).chain(vel).collect()
    }
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), EvalError> {
        let (q, w, p, r, u) = self.point(t, x)?;
        let (qd, wd) = M::accelerations(t, &q, &w, &p, &r, &u)?;
        dx[..NQ].copy_from_slice(qd.as_slice());
        dx[NQ..NQ + NV].copy_from_slice(wd.as_slice());
        Ok(())
    }
    fn energy(&self, t: f64, x: &[f64]) -> Result<Energy, EvalError> {
        let (q, w, p, r, u) = self.point(t, x)?;
        Ok(M::energy(t, &q, &w, &p, &r, &u))
    }
    /// Renormalizes the unit-norm groups once they have drifted by more
    /// than [`DRIFT`] (the equations see them normalized anyway).
    fn project(&self, x: &mut [f64]) -> bool {
        groups_drifted(x, M::NORM_GROUPS) && normalize_groups(x, M::NORM_GROUPS)
    }
    fn output_state(&self, x: &mut [f64]) {
        normalize_groups(x, M::NORM_GROUPS);
    }
    fn margin(&self, t: f64, x: &[f64]) -> Result<f64, EvalError> {
        let (q, _, p, r, _) = self.point(t, x)?;
        Ok(M::kinematic_margin(t, &q, &p, &r))
    }
}

#[cfg(test)]
mod taylor_tests {
    use super::taylor;

    #[test]
    fn taylor_follows_the_polynomial() {
        // y = 2 + 3t − 0.5t² + t³/6 about t0: at dt = 0.4
        let c = [2.0, 3.0, -1.0, 1.0];
        let mut out = [0.0; 4];
        taylor(&c, 0.4, &mut out);
        let dt = 0.4f64;
        let expect = [2.0 + 3.0 * dt - 0.5 * dt * dt + dt.powi(3) / 6.0, 3.0 - dt + 0.5 * dt * dt, -1.0 + dt, 1.0];
        for (a, b) in out.iter().zip(expect) {
            assert!((a - b).abs() < 1e-14, "{a} {b}");
        }
    }
}
