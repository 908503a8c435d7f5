//! What the flight asks of a launcher model's equations, whichever way
//! they are evaluated: compiled by the macro ([`super::compiled`]) or
//! derived from a model file at run time and evaluated from its tape
//! ([`super::derived`]).

use super::contract::Shape;
use eom_runtime::EvalError;
use nalgebra::DMatrix;

/// The symbol values of one evaluation besides time and state: the model's
/// parameters, their rates and its inputs, each a flat list in the model's
/// declaration order ([`Shape`]'s offsets; `eom_runtime::layout::Flat`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Values {
    /// Parameter values.
    pub p: Vec<f64>,
    /// Rates of the time-varying parameters (each element's rates
    /// together, first rate first).
    pub r: Vec<f64>,
    /// Inputs.
    pub u: Vec<f64>,
}

impl Values {
    /// Zeros in the sizes of `shape`.
    pub fn zeros(shape: &Shape) -> Values {
        let (np, nr, nu) = shape.counts();
        Values { p: vec![0.0; np], r: vec![0.0; nr], u: vec![0.0; nu] }
    }
}

/// The un-solved parts of the Jacobians of `der(x) = F(x, u, t)` at given
/// accelerations `a` (`eom_runtime::JacobianTerms`, in dense matrices):
/// `∂(B w)/∂x` (`nq × n`), `∂(B w)/∂u` (`nq × nu`), `∂f/∂x − (∂M/∂x) a`
/// (`nv × n`) and `∂f/∂u − (∂M/∂u) a` (`nv × nu`), `n = nq + nv`.
#[derive(Clone, Debug, PartialEq)]
pub struct Terms {
    /// `∂(B w)/∂x`.
    pub rates_x: DMatrix<f64>,
    /// `∂(B w)/∂u`.
    pub rates_u: DMatrix<f64>,
    /// `∂f/∂x − (∂M/∂x) a`.
    pub accel_x: DMatrix<f64>,
    /// `∂f/∂u − (∂M/∂u) a`.
    pub accel_u: DMatrix<f64>,
}

/// A launcher model's equations `der(q) = B(q) w`, `M(q, p, t) der(w) =
/// f(q, w, p, r, u, t)`, for states `q` (the quaternion of unit norm), `w`
/// and [`Values`] in the sizes of its [`Shape`].
pub trait Equations: Send + Sync {
    /// The model's sizes and offsets.
    fn shape(&self) -> &Shape;

    /// `der(q)` then `der(w)` into `dx` (`nq + nv`), the velocities marked
    /// in `locked` held at zero acceleration: their rows and columns of `M`
    /// replaced by the identity's and their forces by zero
    /// ([`eom_runtime::lock`]), so that the free accelerations solve `M_ff
    /// a_f = f_f` (the constrained motion). Fails on a kinematic
    /// singularity, a mass matrix that is not positive definite or a
    /// non-finite result.
    fn accelerations(
        &self,
        t: f64,
        q: &[f64],
        w: &[f64],
        v: &Values,
        locked: &[bool],
        dx: &mut [f64],
    ) -> Result<(), EvalError>;

    /// The mass matrix `M` (`nv × nv`) with the velocities in `locked`
    /// held ([`eom_runtime::lock`]).
    fn mass(&self, t: f64, q: &[f64], w: &[f64], v: &Values, locked: &[bool]) -> DMatrix<f64>;

    /// [`Terms`] at accelerations `acc`.
    fn jacobian_terms(&self, t: f64, q: &[f64], w: &[f64], v: &Values, acc: &[f64]) -> Result<Terms, EvalError>;
}

#[cfg(test)]
mod tests {
    use super::*;
    use eom_runtime::lock;

    /// A locked velocity of a 3 × 3 system: the other two solve their own
    /// 2 × 2 block (by hand: [[4, 1], [1, 3]] a = [1, 2] gives a =
    /// [1/11, 7/11]).
    #[test]
    fn a_locked_velocity_leaves_the_free_block() {
        let mut m = vec![4.0, 2.0, 1.0, 2.0, 5.0, 2.0, 1.0, 2.0, 3.0];
        let mut f = vec![1.0, 9.0, 2.0];
        lock(&mut m, &mut f, &[false, true, false]);
        let a = eom_runtime::solve_spd(DMatrix::from_row_slice(3, 3, &m), &nalgebra::DVector::from_vec(f)).unwrap();
        assert!((a[0] - 1.0 / 11.0).abs() < 1e-15 && a[1] == 0.0 && (a[2] - 7.0 / 11.0).abs() < 1e-15);
    }
}
