//! The syntax tree of a model file, as parsed, before names are resolved.

use crate::error::Loc;
use crate::num::Num;

/// A name with its position.
#[derive(Clone, Debug)]
pub struct Name {
    /// The identifier.
    pub text: String,
    /// Where it was written.
    pub loc: Loc,
}

/// A declaration in `parameters`, `inputs`, `coordinates` or `quasi_velocities`:
/// `x`, `psi[k]`, `Phi[i, j]`, or for parameters `L(t)` / `x0(t, 2)` / `m[k](t)`.
#[derive(Clone, Debug)]
pub struct Decl {
    /// Declared name.
    pub name: Name,
    /// Index variables that size the family.
    pub indices: Vec<Name>,
    /// For time-varying parameters: the highest rate the caller supplies.
    pub varying: Option<u8>,
}

/// The operators of a [`Expr::Chain`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
}

/// An expression as written.
#[derive(Clone, Debug)]
pub enum Expr {
    /// A number.
    Num(Num, Loc),
    /// A name, possibly indexed: `x`, `psi[k]`, `r[j, k]`.
    Var(Name, Vec<Expr>),
    /// A call: `sin(x)`, `der(e)`, `vec(a, b, c)`.
    Call(Name, Vec<Expr>),
    /// `sum(j, k: body)`, or with explicit ranges `sum(k in 0..i+1: body)`.
    Sum(Name, Vec<SumVar>, Box<Expr>),
    /// A component: `e.x`.
    Field(Box<Expr>, Name),
    /// `-e`.
    Neg(Box<Expr>, Loc),
    /// `a op b op c ...` of one precedence level (`+ -`, or `* /`), applied
    /// left to right: the first operand, then each operator with its
    /// position and its right operand. A flat list rather than nested
    /// pairs, so that a sum of many terms is no deeper than one term.
    Chain(Box<Expr>, Vec<(BinOp, Loc, Expr)>),
    /// `a ^ b`, with the position of the operator.
    Pow(Box<Expr>, Box<Expr>, Loc),
}

impl Expr {
    /// The position of the expression (its first or central token).
    pub fn loc(&self) -> &Loc {
        match self {
            Expr::Num(_, l) | Expr::Neg(_, l) | Expr::Pow(_, _, l) => l,
            // The last operator: it forms the chain's value (as the
            // outermost operator of `(a op b) op c`).
            Expr::Chain(_, ops) if !ops.is_empty() => &ops[ops.len() - 1].1,
            Expr::Var(n, _) | Expr::Call(n, _) | Expr::Sum(n, _, _) => &n.loc,
            Expr::Field(e, _) | Expr::Chain(e, _) => e.loc(),
        }
    }
}

/// A summation variable: a declared index over its range, or any name over
/// an explicit range `lo..hi` (index expressions, `hi` exclusive).
#[derive(Clone, Debug)]
pub struct SumVar {
    /// The variable.
    pub name: Name,
    /// Explicit range.
    pub range: Option<(Expr, Expr)>,
}

/// `der(lhs) = rhs;` in `kinematics`.
#[derive(Clone, Debug)]
pub struct Kinematic {
    /// The argument of `der` on the left: a coordinate or `vec(...)` of coordinates.
    pub lhs: Expr,
    /// The `der` keyword's position.
    pub loc: Loc,
    /// The right-hand side.
    pub rhs: Expr,
}

/// `target: expr` in `forces`.
#[derive(Clone, Debug)]
pub struct Force {
    /// Coordinate or quasi-velocity the force is conjugate to.
    pub target: Name,
    /// Its indices (index variables range over the family; numbers pick one).
    pub indices: Vec<Expr>,
    /// The generalized force.
    pub value: Expr,
}

/// `let name[indices] = value;`
#[derive(Clone, Debug)]
pub struct Let {
    /// Name.
    pub name: Name,
    /// Index variables.
    pub indices: Vec<Name>,
    /// Definition.
    pub value: Expr,
}

/// `index j in lo..hi;`
#[derive(Clone, Debug)]
pub struct Index {
    /// Name.
    pub name: Name,
    /// First value.
    pub lo: i64,
    /// One past the last value.
    pub hi: i64,
}

/// One entry of `limits { ... }`: the limit's name, its value, and the
/// value's position.
pub type Limit = (Name, u64, Loc);

/// A whole model.
#[derive(Clone, Debug, Default)]
pub struct Model {
    /// The model's name (`model NAME { ... }`).
    pub name: Option<Name>,
    /// Index ranges.
    pub indices: Vec<Index>,
    /// Parameters.
    pub parameters: Vec<Decl>,
    /// Inputs.
    pub inputs: Vec<Decl>,
    /// Generalized coordinates.
    pub coordinates: Vec<Decl>,
    /// Quasi-velocities, with the position of the block keyword.
    pub quasi_velocities: Option<(Loc, Vec<Decl>)>,
    /// Kinematic equations, with the position of the block keyword.
    pub kinematics: Option<(Loc, Vec<Kinematic>)>,
    /// Named sub-expressions, in order.
    pub lets: Vec<Let>,
    /// Kinetic energy, J.
    pub kinetic: Option<(Loc, Expr)>,
    /// Potential energy, J.
    pub potential: Option<(Loc, Expr)>,
    /// Rayleigh dissipation function, W.
    pub dissipation: Option<(Loc, Expr)>,
    /// Generalized forces.
    pub forces: Vec<Force>,
    /// Position of `forces` blocks (for error messages).
    pub forces_loc: Option<Loc>,
    /// Small quantities for truncated equations: `small(order) { names }`,
    /// with the keyword's position.
    pub small: Option<(Loc, usize, Vec<Name>)>,
    /// Raised bounds on the work of a derivation: `limits { nodes: N,
    /// depth: N, terms: N }`, with the keyword's position.
    pub limits: Option<(Loc, Vec<Limit>)>,
    /// Position of the closing brace (for "missing" errors).
    pub end: Option<Loc>,
}
