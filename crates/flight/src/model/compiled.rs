//! A launcher model compiled by the macro, behind [`Equations`]: the flat
//! [`Values`] read into the generated structs (`eom_runtime::layout::Flat`),
//! the generated `dynamics` and `solve_mass`, and its `jacobian_terms`
//! (generated with `linearize`, an inherent function: the crate's
//! `compiled!` macro names it for one model type).

use super::contract::{ContractError, Shape};
use super::equations::{Equations, Terms, Values};
use eom_runtime::layout::{Flat, Layout};
use eom_runtime::{EvalError, Model, kinematic_check, lock};
use nalgebra::SVector;
use std::marker::PhantomData;

/// The `jacobian_terms` of a compiled model `M` as dense [`Terms`].
pub type TermsFn<M, const NQ: usize, const NV: usize> = fn(
    f64,
    &SVector<f64, NQ>,
    &SVector<f64, NV>,
    &<M as Model<NQ, NV>>::Parameters,
    &<M as Model<NQ, NV>>::Rates,
    &<M as Model<NQ, NV>>::Inputs,
    &SVector<f64, NV>,
) -> Terms;

/// The compiled model `M` (`NQ` coordinates, `NV` velocities).
pub struct Compiled<M: Model<NQ, NV>, const NQ: usize, const NV: usize> {
    shape: Shape,
    terms: TermsFn<M, NQ, NV>,
    model: PhantomData<fn() -> M>,
}

impl<M: Model<NQ, NV>, const NQ: usize, const NV: usize> Compiled<M, NQ, NV> {
    /// The model with its generated `layout`, checked against the launcher
    /// contract, and its Jacobian terms `terms` (the crate's `compiled!`
    /// macro writes them for a model type).
    pub fn new(layout: &Layout, terms: TermsFn<M, NQ, NV>) -> Result<Self, ContractError> {
        let shape = Shape::new(M::NAME, layout, M::NORM_GROUPS)?;
        Ok(Compiled { shape, terms, model: PhantomData })
    }

    fn structs(v: &Values) -> (M::Parameters, M::Rates, M::Inputs) {
        (M::Parameters::from_flat(&v.p), M::Rates::from_flat(&v.r), M::Inputs::from_flat(&v.u))
    }
}

impl<M: Model<NQ, NV>, const NQ: usize, const NV: usize> Equations for Compiled<M, NQ, NV> {
    fn shape(&self) -> &Shape {
        &self.shape
    }

    fn accelerations(
        &self,
        t: f64,
        q: &[f64],
        w: &[f64],
        v: &Values,
        locked: &[bool],
        dx: &mut [f64],
    ) -> Result<(), EvalError> {
        let (p, r, u) = Self::structs(v);
        let (qv, wv) = (SVector::<f64, NQ>::from_column_slice(q), SVector::<f64, NV>::from_column_slice(w));
        let mut d = M::dynamics(t, &qv, &wv, &p, &r, &u);
        kinematic_check(d.margin)?;
        // locked in place: a copy of M in the solve was a tenth of the
        // evaluation's memory traffic
        lock(d.mass.as_mut_slice(), d.forces.as_mut_slice(), locked);
        let a = M::solve_mass(&d.mass, &d.forces)?;
        dx[..NQ].copy_from_slice(d.rates.as_slice());
        dx[NQ..NQ + NV].copy_from_slice(a.as_slice());
        Ok(())
    }

    fn mass(&self, t: f64, q: &[f64], w: &[f64], v: &Values, locked: &[bool]) -> nalgebra::DMatrix<f64> {
        let (p, r, u) = Self::structs(v);
        let (qv, wv) = (SVector::<f64, NQ>::from_column_slice(q), SVector::<f64, NV>::from_column_slice(w));
        let mut d = M::dynamics(t, &qv, &wv, &p, &r, &u);
        lock(d.mass.as_mut_slice(), d.forces.as_mut_slice(), locked);
        nalgebra::DMatrix::from_column_slice(NV, NV, d.mass.as_slice())
    }

    fn jacobian_terms(&self, t: f64, q: &[f64], w: &[f64], v: &Values, acc: &[f64]) -> Result<Terms, EvalError> {
        let (p, r, u) = Self::structs(v);
        let (qv, wv) = (SVector::<f64, NQ>::from_column_slice(q), SVector::<f64, NV>::from_column_slice(w));
        Ok((self.terms)(t, &qv, &wv, &p, &r, &u, &SVector::<f64, NV>::from_column_slice(acc)))
    }
}

/// A [`Compiled`] launcher model from its generated type `$m` (a model
/// compiled with `linearize`): its layout, and its `jacobian_terms` turned
/// into dense [`Terms`].
macro_rules! compiled {
    ($m:ty) => {
        crate::model::compiled::Compiled::<$m, { <$m>::NQ }, { <$m>::NV }>::new(&<$m>::LAYOUT, |t, q, w, p, r, u, a| {
            let j = <$m>::jacobian_terms(t, q, w, p, r, u, a);
            let dense = |rows: usize, cols: usize, s: &[f64]| nalgebra::DMatrix::from_column_slice(rows, cols, s);
            let (nq, nv, n, nu) = (<$m>::NQ, <$m>::NV, <$m>::NQ + <$m>::NV, <$m>::NU);
            crate::model::Terms {
                rates_x: dense(nq, n, j.rates_x.as_slice()),
                rates_u: dense(nq, nu, j.rates_u.as_slice()),
                accel_x: dense(nv, n, j.accel_x.as_slice()),
                accel_u: dense(nv, nu, j.accel_u.as_slice()),
            }
        })
    };
}

pub(crate) use compiled;
