//! Errors of evaluation and integration, carrying the time and the state.

use std::fmt;

/// A failure to evaluate the equations at one point.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EvalError {
    /// The Cholesky factorization of the mass matrix failed: it is singular
    /// or not positive definite at this state.
    #[error("the mass matrix is singular or not positive definite (Cholesky failed)")]
    SingularMassMatrix,
    /// A computed quantity was NaN or infinite.
    #[error("non-finite {what}")]
    NonFinite {
        /// What was not finite (`mass matrix`, `forces`, `inputs`, ...).
        what: String,
    },
    /// The kinematics `der(q) = B w` are singular here: for Euler angles,
    /// gimbal lock (θ = ±90° for the 3-2-1 sequence). Use quaternion
    /// attitude for motions through it.
    #[error("singular kinematics (gimbal lock): singularity measure {margin:e} (cos θ for 3-2-1 Euler angles)")]
    KinematicSingularity {
        /// The measure (`|det A|` of the offending block).
        margin: f64,
    },
    /// The callback supplying inputs or parameters failed.
    #[error("{0}")]
    Callback(String),
}

/// What went wrong in a simulation.
#[derive(Clone, Debug, PartialEq)]
pub enum SimErrorKind {
    /// The equations could not be evaluated.
    Eval(EvalError),
    /// The adaptive step size fell below the minimum.
    StepSizeCollapse,
    /// The step limit was reached.
    MaxSteps,
    /// The state became NaN or infinite.
    NonFiniteState,
    /// A sink (recorder) failed.
    Output(String),
    /// Invalid integrator settings or initial state.
    BadInput(String),
    /// The implicit method's Newton iteration or linear algebra failed.
    Solver(String),
    /// A stop was requested from outside the run ([`crate::interrupt`]).
    Interrupted,
}

impl fmt::Display for SimErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimErrorKind::Eval(e) => write!(f, "{e}"),
            SimErrorKind::StepSizeCollapse => write!(f, "step size collapsed below the minimum"),
            SimErrorKind::MaxSteps => write!(f, "maximum number of steps reached"),
            SimErrorKind::NonFiniteState => write!(f, "the state became non-finite"),
            SimErrorKind::Output(m) => write!(f, "output failed: {m}"),
            SimErrorKind::BadInput(m) => write!(f, "bad input: {m}"),
            SimErrorKind::Solver(m) => write!(f, "solver failure: {m}"),
            SimErrorKind::Interrupted => write!(f, "interrupted"),
        }
    }
}

/// A simulation failure, with the time and the state where it happened.
#[derive(Clone, Debug, PartialEq)]
pub struct SimError {
    /// What went wrong.
    pub kind: SimErrorKind,
    /// Time, s.
    pub t: f64,
    /// State `(q, w)` at that time.
    pub state: Vec<f64>,
    /// Names of the state components.
    pub names: Vec<String>,
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} at t = {} s; state:", self.kind, self.t)?;
        for (i, v) in self.state.iter().enumerate() {
            let n = self.names.get(i).map(String::as_str).unwrap_or("?");
            write!(f, " {n} = {v:e}")?;
            if i + 1 < self.state.len() {
                write!(f, ",")?;
            }
        }
        Ok(())
    }
}

impl std::error::Error for SimError {}
