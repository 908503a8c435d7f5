//! Runtime of eom: what generated equations of motion plug into.
//!
//! * [`model`]: the [`Model`] trait the `eom::model!` macro implements, and
//!   [`Compiled`], which turns a model plus a callback for inputs and
//!   time-varying parameters into a first-order [`System`];
//! * [`system`]: the first-order system `der(x) = F(t, x)` with
//!   `x = (q, w)`, as integrators see it;
//! * [`linsolve`]: the solve of `M der(w) = f` by Cholesky;
//! * [`elimination`]: the same solve following the sparsity pattern of `M`
//!   (leaves first, no fill for the launcher's pendulums);
//! * [`integrate`]: fixed-step RK4, adaptive Dormand–Prince 5(4) and an
//!   implicit L-stable ESDIRK behind one function, with failures that report the
//!   time and the state;
//! * [`layout`]: where a compiled model's families lie in its state;
//! * [`attitude`]: quaternion to direction cosines and 3-2-1 Euler angles;
//! * [`record`]: CSV output written atomically (temporary file and rename);
//! * [`tape_model`]: a model evaluated from its tape (the interpreter and
//!   the FMUs: models the macro did not compile);
//! * [`interrupt`]: a request to stop every integration in progress;
//! * [`cpu`]: whether the processor has the features the build uses.
//!
//! Units are SI throughout; time is in seconds.

pub mod attitude;
pub mod cpu;
pub mod elimination;
pub mod energy;
pub mod error;
pub mod integrate;
pub mod interrupt;
pub mod layout;
pub mod linsolve;
pub mod model;
pub mod record;
pub mod system;
pub mod tape_model;
pub mod temporaries;

pub use elimination::Elimination;
pub use error::{EvalError, SimError, SimErrorKind};
pub use integrate::{Method, Options, Stats, integrate, integrate_with_steps, same_point};
pub use layout::Flat;
pub use linsolve::{Cholesky, lock, solve_spd};
pub use model::{
    Compiled, DRIFT, Dynamics, Energy, JacobianTerms, Model, SINGULARITY_MARGIN, accelerations_planned, groups_drifted,
    kinematic_check, normalize_groups, solve_planned, taylor,
};
pub use record::CsvRecorder;
pub use system::System;
pub use tape_model::{TapeLayout, TapeModel, TapeSystem};

/// Paths that generated code uses (`::eom::__private`, re-exported by the
/// `eom` facade); not part of the public API.
#[doc(hidden)]
pub mod __private {
    pub use crate::layout::{Family as LayoutFamily, Flat, Layout};
    pub use crate::{
        Cholesky, Dynamics, Elimination, Energy, EvalError, JacobianTerms, Model, accelerations_planned,
        kinematic_check, solve_planned,
    };
    pub use eom_tape::lanes::{Lanes, sin_cos_lanes};
    pub use eom_tape::trig::{cos, sin, sin_cos, sin_cos_array};
    pub use eom_tape::{Program, Tape};
    pub use nalgebra;
    pub use serde;
}
