//! Elaboration: from the syntax tree to a model of flat scalar symbols and
//! energy expressions.
//!
//! Names are resolved, indexed families are expanded (`psi[k]` with
//! `k in 0..3` becomes the three coordinates `psi[0]`, `psi[1]`, `psi[2]`,
//! flattened row-major), `let`s are substituted, `sum`s unrolled and
//! vectors and matrices reduced to their scalar components. `der(e)` is the
//! total time derivative of `e`: through coordinates (their velocities),
//! through time-varying parameters (their declared rates) and through `t`.
//! Every mistake is recorded with the position of its token and elaboration
//! goes on, so that one run reports all of them.

mod calls;
mod declare;
mod forces;
mod kinematics;
pub mod model;
mod values;

use calls::FUNCTIONS;
pub use calls::quat_dcm;
pub use model::{Element, Family, Model, Table, Velocity};
pub use values::Value;

use crate::algebra::diff::DiffMemo;
use crate::algebra::expr::{ExprId, Limits, Pool, SymId, SymKind};
use crate::error::{Errors, Loc};
use crate::syntax::ast::{self, Expr};
use rustc_hash::FxHashMap;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Kind {
    Index,
    Param(usize),
    Input(usize),
    Coord(usize),
    Quasi(usize),
    Let(usize),
}

/// Marker: the error has been recorded.
pub(super) struct Bail;
pub(super) type R<T> = Result<T, Bail>;

/// Elaborates a parsed model. All errors found are returned together.
pub fn elaborate(m: &ast::Model) -> Result<Model, Errors> {
    let mut e = Elab::new(m);
    e.set_limits();
    e.declare();
    // past a size limit, nothing more is elaborated (it would take the
    // time the limit is there to spare)
    let model = if e.stopped { None } else { e.finish() };
    let Elab { errors, .. } = e;
    match model {
        Some(model) if errors.is_empty() => Ok(model),
        _ => Err(errors),
    }
}

struct Elab<'a> {
    ast: &'a ast::Model,
    pool: Pool,
    errors: Errors,
    indices: FxHashMap<String, (i64, i64)>,
    names: FxHashMap<String, (Kind, Loc)>,
    params: Table,
    param_rates: Vec<Vec<SymId>>,
    inputs: Table,
    coords: Table,
    quasi: Table,
    velocities: Vec<Velocity>,
    coord_rate: Vec<Option<ExprId>>,
    kinematics_loc: Vec<Option<Loc>>,
    time: SymId,
    env: Vec<(String, i64)>,
    let_memo: FxHashMap<(usize, Vec<i64>), Option<Value>>,
    let_active: Vec<usize>,
    der_memo: DiffMemo,
    der_mask: u64,
    /// Bounds on the work (the model's `limits`, else the defaults).
    limits: Limits,
    /// Terms expanded so far: declared elements, summands, forces.
    terms: u64,
    /// Current nesting of [`Elab::value`], counting through lets.
    level: usize,
    /// The pool's fault (or the terms limit) was reported: stop quietly.
    stopped: bool,
}

/// Deepest nesting of the elaboration of one expression, counting through
/// the lets it uses (a let used inside a let nests one level deeper):
/// bounds the recursion, whatever the chains of lets.
pub const MAX_ELABORATION_DEPTH: usize = 1_000;

impl<'a> Elab<'a> {
    pub(super) fn new(ast: &'a ast::Model) -> Elab<'a> {
        let mut pool = Pool::new();
        let t = pool.symbol_expr("t", SymKind::Time);
        let time = pool.as_sym(t).unwrap_or(SymId(0));
        Elab {
            ast,
            pool,
            errors: Errors::default(),
            indices: FxHashMap::default(),
            names: FxHashMap::default(),
            params: Table::default(),
            param_rates: Vec::new(),
            inputs: Table::default(),
            coords: Table::default(),
            quasi: Table::default(),
            velocities: Vec::new(),
            coord_rate: Vec::new(),
            kinematics_loc: Vec::new(),
            time,
            env: Vec::new(),
            let_memo: FxHashMap::default(),
            let_active: Vec::new(),
            der_memo: DiffMemo::default(),
            der_mask: 0,
            limits: Limits::default(),
            terms: 0,
            level: 0,
            stopped: false,
        }
    }

    /// Reads the model's `limits { ... }` block into the pool's and the
    /// elaboration's bounds.
    pub(super) fn set_limits(&mut self) {
        let mut limits = Limits::default();
        if let Some((_, entries)) = &self.ast.limits {
            for (name, v, at) in entries {
                match name.text.as_str() {
                    "nodes" => limits.nodes = usize::try_from(*v).unwrap_or(usize::MAX),
                    "depth" => match u32::try_from(*v) {
                        Ok(d) => limits.depth = d,
                        Err(_) => {
                            self.err(at, format!("the depth limit must be at most {}, found {v}", u32::MAX));
                        }
                    },
                    "coordinates" => limits.coordinates = *v,
                    // The parser admits only `nodes`, `depth`, `terms` and `coordinates`.
                    _ => limits.terms = *v,
                }
            }
        }
        self.limits = limits;
        self.pool.set_limits(limits);
    }

    /// Counts `n` more expanded terms (declared elements, summands, forces);
    /// past the limit, an error at `loc` and a stop.
    pub(super) fn count_terms(&mut self, n: u64, loc: &Loc, what: &str) -> R<()> {
        self.terms = self.terms.saturating_add(n);
        if self.terms <= self.limits.terms {
            return Ok(());
        }
        if self.stopped {
            return Err(Bail);
        }
        self.stopped = true;
        Err(self.err(
            loc,
            format!(
                "{what} expands the model past the limit of {} terms (declared elements, summands and \
                 forces; raise it with the model item `limits {{ terms: N }}`)",
                self.limits.terms
            ),
        ))
    }

    pub(super) fn err(&mut self, loc: &Loc, msg: impl Into<String>) -> Bail {
        self.errors.push(loc, msg);
        Bail
    }

    pub(super) fn claim(&mut self, name: &ast::Name, kind: Kind) -> bool {
        if name.text == "t" || FUNCTIONS.contains(&name.text.as_str()) || name.text == "sum" {
            self.err(
                &name.loc,
                format!("`{}` is reserved (time or a built-in function) and cannot be declared", name.text),
            );
            return false;
        }
        if let Some((_, prev)) = self.names.get(&name.text) {
            let at = match prev {
                Loc::Text { line, col } => format!(" (first declared at {line}:{col})"),
                _ => String::new(),
            };
            self.err(&name.loc, format!("duplicate declaration of `{}`{at}", name.text));
            return false;
        }
        self.names.insert(name.text.clone(), (kind, name.loc.clone()));
        true
    }

    /// An error at `loc` if the pool faulted and it was not reported yet.
    pub(super) fn check_pool(&mut self, loc: &Loc) -> R<()> {
        if self.stopped {
            return Err(Bail);
        }
        match self.pool.fault() {
            Some(f) => {
                self.stopped = true;
                Err(self.err(loc, f.message()))
            }
            None => Ok(()),
        }
    }
}

/// Parses and elaborates a model file's text.
pub fn from_text(src: &str) -> Result<Model, Errors> {
    let ast = crate::syntax::parse::parse_text(src)?;
    elaborate(&ast)
}

/// The position of the first `der(...)` in an expression, if any.
pub(super) fn find_der(e: &Expr) -> Option<Loc> {
    match e {
        Expr::Call(n, args) => {
            if n.text == "der" {
                return Some(n.loc.clone());
            }
            args.iter().find_map(find_der)
        }
        Expr::Var(_, sub) => sub.iter().find_map(find_der),
        Expr::Sum(_, _, b) | Expr::Neg(b, _) | Expr::Field(b, _) => find_der(b),
        Expr::Pow(a, b, _) => find_der(a).or_else(|| find_der(b)),
        Expr::Chain(a, rest) => find_der(a).or_else(|| rest.iter().find_map(|(_, _, b)| find_der(b))),
        Expr::Num(..) => None,
    }
}
