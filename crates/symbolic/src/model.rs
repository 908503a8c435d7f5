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

use crate::ast::{self, BinOp, Expr};
use crate::diff::{DiffMemo, derivative};
use crate::error::{Errors, Loc};
use crate::expr::{ExprId, Func, Limits, Pool, SymId, SymKind};
use crate::num::Num;
use rustc_hash::FxHashMap;

/// An indexed (or scalar) family of declared names.
#[derive(Clone, Debug)]
pub struct Family {
    /// Declared name.
    pub name: String,
    /// Size along each index (empty for a scalar).
    pub dims: Vec<usize>,
    /// Lower bound of each index range (values are `lo..lo+dim`).
    pub lows: Vec<i64>,
    /// The index variable of each dimension, as declared (`ms[j, k]`:
    /// `j`, `k`).
    pub indices: Vec<String>,
    /// First flat element in the table the family belongs to.
    pub start: usize,
    /// Declaration position.
    pub loc: Loc,
    /// For time-varying parameters: the highest rate supplied by the caller.
    pub varying: Option<u8>,
}

impl Family {
    /// Number of scalar elements.
    pub fn len(&self) -> usize {
        self.dims.iter().product()
    }

    /// True for a family with no element (never, for a valid model).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Name of the element at flat offset `k`: `psi[1]`, `Phi[0,2]`, or the
    /// family name for a scalar.
    pub fn element_name(&self, k: usize) -> String {
        if self.dims.is_empty() {
            return self.name.clone();
        }
        let idx = self.unflatten(k);
        let parts: Vec<String> = idx.iter().map(|v| v.to_string()).collect();
        format!("{}[{}]", self.name, parts.join(","))
    }

    /// Index values of flat offset `k`.
    pub fn unflatten(&self, mut k: usize) -> Vec<i64> {
        let mut idx = vec![0i64; self.dims.len()];
        for d in (0..self.dims.len()).rev() {
            idx[d] = self.lows[d] + (k % self.dims[d]) as i64;
            k /= self.dims[d];
        }
        idx
    }
}

/// One scalar element of a family.
#[derive(Clone, Debug)]
pub struct Element {
    /// Element name (`psi[1]`).
    pub name: String,
    /// Its symbol.
    pub sym: SymId,
    /// The family it belongs to.
    pub family: usize,
}

/// A velocity of the state.
#[derive(Clone, Debug)]
pub struct Velocity {
    /// Key in state files: the quasi-velocity's name, or the coordinate's
    /// name for an ordinary velocity.
    pub name: String,
    /// Its symbol (`der(x)` for ordinary velocities).
    pub sym: SymId,
    /// The coordinate whose ordinary velocity this is, if it is one.
    pub coord: Option<usize>,
}

/// A table of declared names of one kind.
#[derive(Clone, Debug, Default)]
pub struct Table {
    /// Families in declaration order.
    pub families: Vec<Family>,
    /// Scalar elements, flattened.
    pub elements: Vec<Element>,
}

impl Table {
    /// Number of scalar elements.
    pub fn len(&self) -> usize {
        self.elements.len()
    }
    /// True if empty.
    pub fn is_empty(&self) -> bool {
        self.elements.is_empty()
    }
}

/// An elaborated model: every quantity a scalar expression in one pool.
#[derive(Clone, Debug)]
pub struct Model {
    /// The model's name.
    pub name: String,
    /// Where the name was written.
    pub name_loc: Loc,
    /// The expression arena.
    pub pool: Pool,
    /// Time `t`, s.
    pub time: SymId,
    /// Parameters.
    pub params: Table,
    /// For each parameter element, the symbols of its declared rates, first
    /// rate first (empty for a constant parameter).
    pub param_rates: Vec<Vec<SymId>>,
    /// Inputs.
    pub inputs: Table,
    /// Generalized coordinates.
    pub coords: Table,
    /// Velocities of the state, in state order.
    pub velocities: Vec<Velocity>,
    /// Declaration positions of quasi-velocity families (empty without).
    pub quasi: Table,
    /// `der(q)` for each coordinate, in terms of state velocities.
    pub kinematics: Vec<ExprId>,
    /// Where each coordinate's kinematics line is (`None`: ordinary velocity).
    pub kinematics_loc: Vec<Option<Loc>>,
    /// Kinetic energy T, J.
    pub kinetic: ExprId,
    /// Potential energy U, J.
    pub potential: ExprId,
    /// Rayleigh dissipation function D, W.
    pub dissipation: ExprId,
    /// Generalized force conjugate to each velocity (for a quasi-velocity:
    /// the force or moment along it; for an ordinary velocity: the force on
    /// its coordinate).
    pub forces: Vec<ExprId>,
    /// Generalized forces given on coordinates that kinematics names; the
    /// derivation projects them on the quasi-velocities through `B`.
    pub coord_forces: Vec<ExprId>,
    /// Small quantities declared by `small(order) { ... }` (family names),
    /// and the truncation order.
    pub small: Option<(Vec<String>, usize)>,
}

/// A value of the model language during elaboration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    /// A scalar.
    Scalar(ExprId),
    /// A 3-vector.
    Vector([ExprId; 3]),
    /// A 3×3 matrix, row by row.
    Matrix([ExprId; 9]),
}

impl Value {
    fn kind(&self) -> &'static str {
        match self {
            Value::Scalar(_) => "a scalar",
            Value::Vector(_) => "a vector",
            Value::Matrix(_) => "a matrix",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Index,
    Param(usize),
    Input(usize),
    Coord(usize),
    Quasi(usize),
    Let(usize),
}

/// Marker: the error has been recorded.
struct Bail;
type R<T> = Result<T, Bail>;

const FUNCTIONS: [&str; 24] = [
    "sin",
    "cos",
    "tan",
    "asin",
    "acos",
    "atan",
    "atan2",
    "sinh",
    "cosh",
    "tanh",
    "exp",
    "ln",
    "sqrt",
    "der",
    "vec",
    "dot",
    "cross",
    "norm2",
    "mat",
    "transpose",
    "rot_x",
    "rot_y",
    "rot_z",
    "quat_dcm",
];

/// Elaborates a parsed model. All errors found are returned together.
pub fn elaborate(m: &ast::Model) -> Result<Model, Errors> {
    let mut e = Elab::new(m);
    e.set_limits();
    e.declare();
    let model = e.finish();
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
    fn new(ast: &'a ast::Model) -> Elab<'a> {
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
    fn set_limits(&mut self) {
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
                    // The parser admits only `nodes`, `depth` and `terms`.
                    _ => limits.terms = *v,
                }
            }
        }
        self.limits = limits;
        self.pool.set_limits(limits);
    }

    /// Counts `n` more expanded terms (declared elements, summands, forces);
    /// past the limit, an error at `loc` and a stop.
    fn count_terms(&mut self, n: u64, loc: &Loc, what: &str) -> R<()> {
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

    fn err(&mut self, loc: &Loc, msg: impl Into<String>) -> Bail {
        self.errors.push(loc, msg);
        Bail
    }

    fn claim(&mut self, name: &ast::Name, kind: Kind) -> bool {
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

    fn family_dims(&mut self, d: &ast::Decl) -> Option<(Vec<usize>, Vec<i64>)> {
        let mut dims = Vec::new();
        let mut lows = Vec::new();
        let mut elements = 1u64;
        for ix in &d.indices {
            match self.indices.get(&ix.text) {
                Some(&(lo, hi)) => {
                    // Ranges were checked against the terms limit when declared.
                    let n = (hi - lo).max(0) as usize;
                    dims.push(n);
                    lows.push(lo);
                    elements = elements.saturating_mul(n as u64);
                }
                None => {
                    self.err(
                        &ix.loc,
                        format!("undeclared index `{}` (declare it with `index {} in 0..N;`)", ix.text, ix.text),
                    );
                    return None;
                }
            }
        }
        self.count_terms(elements, &d.name.loc, &format!("the family `{}`", d.name.text)).ok()?;
        Some((dims, lows))
    }

    fn declare_table(&mut self, decls: &[ast::Decl], which: &str) -> Table {
        let mut table = Table::default();
        for d in decls {
            let fam = table.families.len();
            let kind = match which {
                "parameter" => Kind::Param(fam),
                "input" => Kind::Input(fam),
                "coordinate" => Kind::Coord(fam),
                _ => Kind::Quasi(fam),
            };
            if !self.claim(&d.name, kind) {
                continue;
            }
            let Some((dims, lows)) = self.family_dims(d) else {
                self.names.remove(&d.name.text);
                continue;
            };
            let f = Family {
                name: d.name.text.clone(),
                dims,
                lows,
                indices: d.indices.iter().map(|ix| ix.text.clone()).collect(),
                start: table.elements.len(),
                loc: d.name.loc.clone(),
                varying: d.varying,
            };
            for k in 0..f.len() {
                let name = f.element_name(k);
                let idx = table.elements.len();
                let sk = match which {
                    "parameter" => SymKind::Param(idx),
                    "input" => SymKind::Input(idx),
                    "coordinate" => SymKind::Coord(idx),
                    _ => SymKind::Vel(idx),
                };
                let e = self.pool.symbol_expr(&name, sk);
                let sym = self.pool.as_sym(e).unwrap_or(SymId(0));
                table.elements.push(Element { name, sym, family: fam });
            }
            table.families.push(f);
        }
        table
    }

    fn declare(&mut self) {
        let ast = self.ast;
        for ix in &ast.indices {
            let size = ix.hi as i128 - ix.lo as i128;
            if size > self.limits.terms as i128 {
                self.err(
                    &ix.name.loc,
                    format!(
                        "index `{}` has {size} values, more than the limit of {} terms \
                         (raise it with the model item `limits {{ terms: N }}`)",
                        ix.name.text, self.limits.terms
                    ),
                );
                continue;
            }
            if self.claim(&ix.name, Kind::Index) {
                self.indices.insert(ix.name.text.clone(), (ix.lo, ix.hi));
            }
        }
        self.params = self.declare_table(&ast.parameters, "parameter");
        for el in self.params.elements.clone() {
            let order = self.params.families[el.family].varying.unwrap_or(0);
            let mut rates = Vec::new();
            let mut name = el.name.clone();
            for k in 1..=order {
                name = format!("der({name})");
                let e = self.pool.symbol_expr(&name, SymKind::ParamRate(self.param_rates.len(), k));
                rates.push(self.pool.as_sym(e).unwrap_or(SymId(0)));
            }
            self.param_rates.push(rates);
        }
        self.inputs = self.declare_table(&ast.inputs, "input");
        self.coords = self.declare_table(&ast.coordinates, "coordinate");
        if let Some((_, q)) = &ast.quasi_velocities {
            self.quasi = self.declare_table(q, "quasi-velocity");
        }
        for (i, l) in ast.lets.iter().enumerate() {
            if self.claim(&l.name, Kind::Let(i)) {
                for ix in &l.indices {
                    if !self.indices.contains_key(&ix.text) {
                        self.err(&ix.loc, format!("undeclared index `{}`", ix.text));
                    }
                }
            }
        }
        if ast.coordinates.is_empty() {
            let loc = ast.name.as_ref().map(|n| n.loc.clone()).unwrap_or(Loc::None);
            self.err(&loc, "the model declares no coordinates (`coordinates { ... }`)");
        }
    }

    fn finish(&mut self) -> Option<Model> {
        let ast = self.ast;
        let name = ast.name.clone()?;
        if let (Some((loc, _)), None) = (&ast.kinematics, &ast.quasi_velocities) {
            self.err(
                loc,
                "`kinematics` needs `quasi_velocities`: without them every coordinate keeps its ordinary velocity",
            );
            return None;
        }
        if let (Some((loc, _)), None) = (&ast.quasi_velocities, &ast.kinematics) {
            self.err(loc, "`quasi_velocities` need `kinematics { der(q) = ...; }` relating them to the coordinates");
            return None;
        }
        // Quasi-velocities are the first velocities of the state.
        for el in self.quasi.elements.clone() {
            self.velocities.push(Velocity { name: el.name.clone(), sym: el.sym, coord: None });
        }
        self.coord_rate = vec![None; self.coords.len()];
        self.kinematics_loc = vec![None; self.coords.len()];
        if let Some((_, lines)) = &ast.kinematics {
            for k in lines {
                self.kinematic(k);
            }
        }
        // Coordinates that kinematics does not name keep their ordinary velocities.
        for (i, c) in self.coords.elements.clone().iter().enumerate() {
            if self.coord_rate[i].is_some() {
                continue;
            }
            let e = self.pool.symbol_expr(&format!("der({})", c.name), SymKind::Vel(self.velocities.len()));
            let sym = self.pool.as_sym(e).unwrap_or(SymId(0));
            self.velocities.push(Velocity { name: c.name.clone(), sym, coord: Some(i) });
            self.coord_rate[i] = Some(e);
        }
        self.der_mask = self.pool.symbols().iter().enumerate().fold(0u64, |m, (i, s)| match s.kind {
            SymKind::Param(p) if self.param_rates[p].is_empty() => m,
            SymKind::Free(_) => m,
            _ => m | 1u64 << (i % 64),
        });

        let kinetic = match &ast.kinetic {
            Some((_, e)) => self.scalar_item(e),
            None => {
                let loc = ast.end.clone().unwrap_or(name.loc.clone());
                self.err(&loc, "missing `kinetic = ...;`: a model needs its kinetic energy");
                None
            }
        };
        let potential = match &ast.potential {
            Some((_, e)) => self.scalar_item(e),
            None => Some(self.pool.zero()),
        };
        let dissipation = match &ast.dissipation {
            Some((_, e)) => self.scalar_item(e),
            None => Some(self.pool.zero()),
        };
        let zero = self.pool.zero();
        let mut forces = vec![zero; self.velocities.len()];
        let mut coord_forces = vec![zero; self.coords.len()];
        let mut given = vec![false; self.velocities.len() + self.coords.len()];
        for f in &ast.forces {
            self.force(f, &mut forces, &mut coord_forces, &mut given);
        }
        let kinematics: Vec<ExprId> = self.coord_rate.iter().map(|r| r.unwrap_or(zero)).collect();
        let small = ast.small.as_ref().map(|(_, order, names)| {
            for n in names {
                if !matches!(
                    self.names.get(&n.text),
                    Some((Kind::Coord(_) | Kind::Quasi(_) | Kind::Param(_) | Kind::Input(_), _))
                ) {
                    self.err(
                        &n.loc,
                        format!(
                            "`{}` in `small` is not a declared coordinate, quasi-velocity, parameter or input",
                            n.text
                        ),
                    );
                }
            }
            (names.iter().map(|n| n.text.clone()).collect(), *order)
        });
        Some(Model {
            name: name.text.clone(),
            name_loc: name.loc.clone(),
            pool: std::mem::take(&mut self.pool),
            time: self.time,
            params: std::mem::take(&mut self.params),
            param_rates: std::mem::take(&mut self.param_rates),
            inputs: std::mem::take(&mut self.inputs),
            coords: std::mem::take(&mut self.coords),
            velocities: std::mem::take(&mut self.velocities),
            quasi: std::mem::take(&mut self.quasi),
            kinematics,
            kinematics_loc: std::mem::take(&mut self.kinematics_loc),
            kinetic: kinetic?,
            potential: potential?,
            dissipation: dissipation?,
            forces,
            coord_forces,
            small,
        })
    }

    /// One kinematics line: `der(q) = e;` or `der(vec(a, b, c)) = v;`. The
    /// right side may use coordinates, parameters, time and quasi-velocities.
    fn kinematic(&mut self, k: &ast::Kinematic) {
        let targets: Vec<&Expr> = match &k.lhs {
            Expr::Call(n, args) if n.text == "vec" && args.len() == 3 => args.iter().collect(),
            other => vec![other],
        };
        let mut coords = Vec::new();
        for t in &targets {
            let resolved = match t {
                Expr::Var(n, sub) => match self.names.get(&n.text).cloned() {
                    Some((Kind::Coord(f), _)) => {
                        let fam = self.coords.families[f].clone();
                        self.element(n, sub, &fam).ok()
                    }
                    _ => {
                        self.err(&n.loc, format!("kinematics for `{}`, which is not a declared coordinate", n.text));
                        None
                    }
                },
                other => {
                    self.err(
                        other.loc(),
                        "the left side of a kinematics line is `der(coordinate)` or `der(vec(q1, q2, q3))`",
                    );
                    None
                }
            };
            match resolved {
                Some(c) => coords.push(c),
                None => return,
            }
        }
        // The right side may not use `der` (the mask is still empty, so any
        // `der` would silently be zero): check the syntax tree.
        if let Some(loc) = find_der(&k.rhs) {
            self.err(&loc, "`der` cannot appear on the right side of kinematics: write the rates in quasi-velocities");
            return;
        }
        let Ok(v) = self.value(&k.rhs) else { return };
        let comps: Vec<ExprId> = match (v, coords.len()) {
            (Value::Scalar(s), 1) => vec![s],
            (Value::Vector(c), 3) => c.to_vec(),
            (other, n) => {
                let want = if n == 1 { "a scalar" } else { "a vector" };
                self.err(k.rhs.loc(), format!("expected {want} on the right side, found {}", other.kind()));
                return;
            }
        };
        for (c, e) in coords.into_iter().zip(comps) {
            if self.coord_rate[c].is_some() {
                let name = self.coords.elements[c].name.clone();
                self.err(&k.loc, format!("duplicate declaration: kinematics for `{name}` given twice"));
                continue;
            }
            self.coord_rate[c] = Some(e);
            self.kinematics_loc[c] = Some(k.loc.clone());
        }
    }

    fn scalar_item(&mut self, e: &Expr) -> Option<ExprId> {
        let v = self.value(e).ok()?;
        self.scalar(v, e).ok()
    }

    fn force(&mut self, f: &ast::Force, forces: &mut [ExprId], coord_forces: &mut [ExprId], given: &mut [bool]) {
        let (family, quasi) = match self.names.get(&f.target.text) {
            Some((Kind::Coord(k), _)) => (self.coords.families[*k].clone(), false),
            Some((Kind::Quasi(k), _)) => (self.quasi.families[*k].clone(), true),
            _ => {
                self.err(
                    &f.target.loc,
                    format!("force on `{}`, which is not a declared coordinate or quasi-velocity", f.target.text),
                );
                return;
            }
        };
        if f.indices.len() != family.dims.len() {
            self.err(
                &f.target.loc,
                format!(
                    "wrong number of indices for `{}`: it has {}, {} given",
                    family.name,
                    family.dims.len(),
                    f.indices.len()
                ),
            );
            return;
        }
        // Index variables range over their family dimension; numbers pick one value.
        let mut choices: Vec<Vec<(Option<String>, i64)>> = Vec::new();
        for (d, ix) in f.indices.iter().enumerate() {
            let lo = family.lows[d];
            let hi = lo + family.dims[d] as i64;
            match ix {
                Expr::Var(n, sub) if sub.is_empty() && self.indices.contains_key(&n.text) => {
                    choices.push((lo..hi).map(|v| (Some(n.text.clone()), v)).collect());
                }
                other => {
                    let Ok(v) = self.index_value(other) else { return };
                    if v < lo || v >= hi {
                        self.err(other.loc(), format!("index {v} is outside {lo}..{hi} of `{}`", family.name));
                        return;
                    }
                    choices.push(vec![(None, v)]);
                }
            }
        }
        let mut combos: Vec<Vec<(Option<String>, i64)>> = vec![vec![]];
        for c in choices {
            combos = combos
                .into_iter()
                .flat_map(|p| {
                    c.iter().map(move |x| {
                        let mut q = p.clone();
                        q.push(x.clone());
                        q
                    })
                })
                .collect();
        }
        if self.count_terms(combos.len() as u64, &f.target.loc, "this force").is_err() {
            return;
        }
        for combo in combos {
            let mut flat = 0usize;
            for (d, (_, v)) in combo.iter().enumerate() {
                flat = flat * family.dims[d] + (v - family.lows[d]) as usize;
            }
            let base = self.env.len();
            for (n, v) in &combo {
                if let Some(n) = n {
                    self.env.push((n.clone(), *v));
                }
            }
            let value = self.value(&f.value).and_then(|v| self.scalar(v, &f.value));
            self.env.truncate(base);
            let Ok(value) = value else { return };
            let k = family.start + flat;
            // A quasi-velocity's force is its own; a coordinate's is its
            // velocity's when ordinary, else it is projected through B later.
            let (slot, seen) = if quasi {
                (&mut forces[k], k)
            } else {
                match self.velocities.iter().position(|v| v.coord == Some(k)) {
                    Some(vi) => (&mut forces[vi], vi),
                    None => (&mut coord_forces[k], self.velocities.len() + k),
                }
            };
            if given[seen] {
                self.err(
                    &f.target.loc,
                    format!("duplicate declaration: force on `{}` given twice", family.element_name(flat)),
                );
                return;
            }
            given[seen] = true;
            *slot = value;
        }
    }

    fn scalar(&mut self, v: Value, at: &Expr) -> R<ExprId> {
        match v {
            Value::Scalar(s) => Ok(s),
            other => Err(self.err(at.loc(), format!("expected a scalar, found {}", other.kind()))),
        }
    }

    fn index_value(&mut self, e: &Expr) -> R<i64> {
        let overflow = |el: &mut Self, loc: &Loc| el.err(loc, "index arithmetic overflows 64-bit integers");
        match e {
            Expr::Num(n, loc) => match n.as_int() {
                Some(v) => i64::try_from(v).map_err(|_| self.err(loc, format!("index {v} is out of range"))),
                None => Err(self.err(loc, "an index must be an integer")),
            },
            Expr::Var(n, sub) if sub.is_empty() => {
                if let Some((_, v)) = self.env.iter().rev().find(|(k, _)| *k == n.text) {
                    return Ok(*v);
                }
                if self.indices.contains_key(&n.text) {
                    Err(self.err(
                        &n.loc,
                        format!("index `{}` is not bound here (use it inside `sum({}: ...)`)", n.text, n.text),
                    ))
                } else {
                    Err(self.err(&n.loc, format!("undeclared index `{}`", n.text)))
                }
            }
            Expr::Chain(first, rest) => {
                let mut acc = self.index_value(first)?;
                for (op, loc, b) in rest {
                    let b = self.index_value(b)?;
                    acc = match op {
                        BinOp::Add => acc.checked_add(b),
                        BinOp::Sub => acc.checked_sub(b),
                        BinOp::Mul => acc.checked_mul(b),
                        BinOp::Div => {
                            return Err(self.err(loc, "an index expression uses `+`, `-` and `*` only"));
                        }
                    }
                    .ok_or_else(|| overflow(self, loc))?;
                }
                Ok(acc)
            }
            Expr::Neg(a, loc) => self.index_value(a)?.checked_neg().ok_or_else(|| overflow(self, loc)),
            other => Err(self.err(other.loc(), "an index must be an index variable or an integer expression")),
        }
    }

    /// Resolves `name[indices]` of a family to the flat element.
    fn element(&mut self, n: &ast::Name, sub: &[Expr], family: &Family) -> R<usize> {
        if sub.len() != family.dims.len() {
            return Err(self.err(
                &n.loc,
                format!("wrong number of indices for `{}`: it has {}, {} given", n.text, family.dims.len(), sub.len()),
            ));
        }
        let mut flat = 0usize;
        for (d, ix) in sub.iter().enumerate() {
            let v = self.index_value(ix)?;
            let lo = family.lows[d];
            let hi = lo + family.dims[d] as i64;
            if v < lo || v >= hi {
                return Err(self.err(ix.loc(), format!("index {v} is outside the range {lo}..{hi} of `{}`", n.text)));
            }
            flat = flat * family.dims[d] + (v - lo) as usize;
        }
        Ok(family.start + flat)
    }

    /// The value of an expression, bounded: past [`MAX_ELABORATION_DEPTH`]
    /// levels (through lets), or once the pool faulted (see
    /// [`crate::expr::Fault`]), an error at the expression and a stop.
    fn value(&mut self, e: &Expr) -> R<Value> {
        if self.stopped {
            return Err(Bail);
        }
        if self.level >= MAX_ELABORATION_DEPTH {
            self.stopped = true;
            return Err(self.err(
                e.loc(),
                format!(
                    "expression nested deeper than {MAX_ELABORATION_DEPTH} levels, counting through the \
                     lets it uses (a chain of lets defined in terms of each other is this deep)"
                ),
            ));
        }
        self.level += 1;
        let v = self.value_of(e);
        self.level -= 1;
        self.check_pool(e.loc())?;
        v
    }

    /// An error at `loc` if the pool faulted and it was not reported yet.
    fn check_pool(&mut self, loc: &Loc) -> R<()> {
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

    fn value_of(&mut self, e: &Expr) -> R<Value> {
        match e {
            Expr::Num(n, _) => Ok(Value::Scalar(self.pool.num(*n))),
            Expr::Var(n, sub) => self.var(n, sub),
            Expr::Call(n, args) => self.call(n, args),
            Expr::Sum(_, vars, body) => {
                let mut ranges = Vec::new();
                for v in vars {
                    let r = match &v.range {
                        Some((lo, hi)) => (self.index_value(lo)?, self.index_value(hi)?),
                        None => match self.indices.get(&v.name.text) {
                            Some(&r) => r,
                            None => {
                                return Err(self.err(
                                    &v.name.loc,
                                    format!(
                                        "undeclared index `{}` (declare it, or give a range: `sum({} in 0..N: ...)`)",
                                        v.name.text, v.name.text
                                    ),
                                ));
                            }
                        },
                    };
                    ranges.push((v.name.text.clone(), r));
                }
                let mut combo: Vec<i64> = ranges.iter().map(|(_, (lo, _))| *lo).collect();
                if ranges.iter().any(|(_, (lo, hi))| hi <= lo) {
                    return Ok(Value::Scalar(self.pool.zero()));
                }
                let mut summands = Vec::new();
                loop {
                    self.count_terms(1, e.loc(), "this `sum`")?;
                    let base = self.env.len();
                    for (k, (name, _)) in ranges.iter().enumerate() {
                        self.env.push((name.clone(), combo[k]));
                    }
                    let v = self.value(body);
                    self.env.truncate(base);
                    summands.push(v?);
                    // next combination, last index fastest
                    let mut d = ranges.len();
                    loop {
                        if d == 0 {
                            return self.sum_values(summands, e.loc());
                        }
                        d -= 1;
                        combo[d] += 1;
                        if combo[d] < ranges[d].1.1 {
                            break;
                        }
                        combo[d] = ranges[d].1.0;
                    }
                }
            }
            Expr::Field(inner, f) => {
                let v = self.value(inner)?;
                let k = match f.text.as_str() {
                    "x" => 0,
                    "y" => 1,
                    "z" => 2,
                    other => {
                        return Err(
                            self.err(&f.loc, format!("unknown component `.{other}`: expected `.x`, `.y` or `.z`"))
                        );
                    }
                };
                match v {
                    Value::Vector(c) => Ok(Value::Scalar(c[k])),
                    other => Err(self.err(&f.loc, format!("`.{}` needs a vector, found {}", f.text, other.kind()))),
                }
            }
            Expr::Neg(a, _) => {
                let v = self.value(a)?;
                Ok(self.map(v, |p, x| p.neg(x)))
            }
            Expr::Chain(first, rest) => {
                let mut operands = vec![(BinOp::Add, e.loc(), self.value(first)?)];
                for (op, loc, b) in rest {
                    operands.push((*op, loc, self.value(b)?));
                }
                self.chain(operands)
            }
            Expr::Pow(a, b, loc) => {
                let va = self.value(a)?;
                let vb = self.value(b)?;
                let x = self.scalar(va, a)?;
                let y = self.scalar(vb, b)?;
                if self.pool.is_zero(x) && self.pool.as_num(y).is_some_and(|k| k.is_negative()) {
                    return Err(self.err(loc, "division by zero: a negative power of zero"));
                }
                Ok(Value::Scalar(self.pool.pow(x, y)))
            }
        }
    }

    /// `a op b op c ...` left to right (the first operator is ignored): a
    /// chain of scalars is one sum or one product, built at once (no
    /// intermediate partial sums); other values fold pairwise.
    fn chain(&mut self, operands: Vec<(BinOp, &Loc, Value)>) -> R<Value> {
        let additive = matches!(operands.get(1), Some((BinOp::Add | BinOp::Sub, ..)));
        if operands.iter().all(|(_, _, v)| matches!(v, Value::Scalar(_))) {
            let mut ids = Vec::with_capacity(operands.len());
            for (op, loc, v) in &operands {
                let Value::Scalar(x) = *v else { continue };
                if *op == BinOp::Div && self.pool.is_zero(x) {
                    return Err(self.err(loc, "division by zero"));
                }
                let sign = if matches!(op, BinOp::Sub | BinOp::Div) { Num::MINUS_ONE } else { Num::ONE };
                ids.push((x, sign));
            }
            let r = if additive {
                let terms: Vec<(Num, ExprId)> = ids.into_iter().map(|(x, c)| (c, x)).collect();
                self.pool.add_terms(Num::ZERO, &terms)
            } else {
                self.pool.mul_factors(Num::ONE, ids)
            };
            return Ok(Value::Scalar(r));
        }
        let mut it = operands.into_iter();
        let Some((_, _, mut acc)) = it.next() else { return Ok(Value::Scalar(self.pool.zero())) };
        for (op, loc, v) in it {
            acc = self.binary(op, acc, v, loc)?;
        }
        Ok(acc)
    }

    /// The sum of `sum(...)`'s summands, all scalars at once or pairwise.
    fn sum_values(&mut self, summands: Vec<Value>, loc: &Loc) -> R<Value> {
        let operands = summands.into_iter().map(|v| (BinOp::Add, loc, v)).collect();
        self.chain(operands)
    }

    fn map(&mut self, v: Value, mut f: impl FnMut(&mut Pool, ExprId) -> ExprId) -> Value {
        match v {
            Value::Scalar(s) => Value::Scalar(f(&mut self.pool, s)),
            Value::Vector(c) => Value::Vector(c.map(|x| f(&mut self.pool, x))),
            Value::Matrix(c) => Value::Matrix(c.map(|x| f(&mut self.pool, x))),
        }
    }

    fn binary(&mut self, op: BinOp, a: Value, b: Value, loc: &Loc) -> R<Value> {
        use Value::*;
        let p = &mut self.pool;
        Ok(match (op, a, b) {
            (BinOp::Add, Scalar(x), Scalar(y)) => Scalar(p.add2(x, y)),
            (BinOp::Sub, Scalar(x), Scalar(y)) => Scalar(p.sub(x, y)),
            (BinOp::Add, Vector(x), Vector(y)) => Vector([0, 1, 2].map(|i| p.add2(x[i], y[i]))),
            (BinOp::Sub, Vector(x), Vector(y)) => Vector([0, 1, 2].map(|i| p.sub(x[i], y[i]))),
            (BinOp::Add, Matrix(x), Matrix(y)) => Matrix(std::array::from_fn(|i| p.add2(x[i], y[i]))),
            (BinOp::Sub, Matrix(x), Matrix(y)) => Matrix(std::array::from_fn(|i| p.sub(x[i], y[i]))),
            (BinOp::Mul, Scalar(x), Scalar(y)) => Scalar(p.mul2(x, y)),
            (BinOp::Mul, Scalar(s), Vector(v)) | (BinOp::Mul, Vector(v), Scalar(s)) => Vector(v.map(|c| p.mul2(s, c))),
            (BinOp::Mul, Scalar(s), Matrix(m)) | (BinOp::Mul, Matrix(m), Scalar(s)) => Matrix(m.map(|c| p.mul2(s, c))),
            (BinOp::Mul, Matrix(m), Vector(v)) => Vector(std::array::from_fn(|i| {
                let t: Vec<ExprId> = (0..3).map(|k| p.mul2(m[3 * i + k], v[k])).collect();
                p.add(&t)
            })),
            (BinOp::Mul, Matrix(a), Matrix(b)) => Matrix(std::array::from_fn(|ij| {
                let (i, j) = (ij / 3, ij % 3);
                let t: Vec<ExprId> = (0..3).map(|k| p.mul2(a[3 * i + k], b[3 * k + j])).collect();
                p.add(&t)
            })),
            (BinOp::Div, _, Scalar(s)) if p.is_zero(s) => {
                return Err(self.err(loc, "division by zero"));
            }
            (BinOp::Div, x, Scalar(s)) => {
                let r = p.powi(s, -1);
                return self.binary(BinOp::Mul, x, Scalar(r), loc);
            }
            (op, a, b) => {
                let what = match op {
                    BinOp::Add => "add",
                    BinOp::Sub => "subtract",
                    BinOp::Mul => "multiply",
                    BinOp::Div => "divide",
                };
                let hint = if op == BinOp::Mul && matches!((a, b), (Vector(_), Vector(_))) {
                    " (use `dot(a, b)` or `cross(a, b)`)"
                } else {
                    ""
                };
                return Err(self.err(loc, format!("cannot {what} {} and {}{hint}", a.kind(), b.kind())));
            }
        })
    }

    fn var(&mut self, n: &ast::Name, sub: &[Expr]) -> R<Value> {
        if n.text == "t" && sub.is_empty() {
            return Ok(Value::Scalar(self.pool.sym(self.time)));
        }
        let Some((kind, _)) = self.names.get(&n.text).cloned() else {
            if FUNCTIONS.contains(&n.text.as_str()) {
                return Err(self.err(&n.loc, format!("`{}` is a function: call it as `{}(...)`", n.text, n.text)));
            }
            return Err(self.err(&n.loc, format!("unknown symbol `{}`", n.text)));
        };
        let table = match kind {
            Kind::Param(f) => Some((&self.params, f)),
            Kind::Input(f) => Some((&self.inputs, f)),
            Kind::Coord(f) => Some((&self.coords, f)),
            Kind::Quasi(f) => Some((&self.quasi, f)),
            _ => None,
        };
        if let Some((table, f)) = table {
            let family = table.families[f].clone();
            let k = self.element(n, sub, &family)?;
            let sym = match kind {
                Kind::Param(_) => self.params.elements[k].sym,
                Kind::Input(_) => self.inputs.elements[k].sym,
                Kind::Coord(_) => self.coords.elements[k].sym,
                _ => self.quasi.elements[k].sym,
            };
            return Ok(Value::Scalar(self.pool.sym(sym)));
        }
        match kind {
            Kind::Index => match sub.is_empty() {
                true => {
                    let v = self.index_value(&Expr::Var(n.clone(), vec![]))?;
                    Ok(Value::Scalar(self.pool.int(v as i128)))
                }
                false => Err(self.err(&n.loc, format!("index `{}` cannot be indexed", n.text))),
            },
            Kind::Let(i) => self.let_value(i, n, sub),
            _ => Err(self.err(&n.loc, format!("unknown symbol `{}`", n.text))),
        }
    }

    fn let_value(&mut self, i: usize, n: &ast::Name, sub: &[Expr]) -> R<Value> {
        let l = &self.ast.lets[i];
        if sub.len() != l.indices.len() {
            return Err(self.err(
                &n.loc,
                format!("wrong number of indices for `{}`: it has {}, {} given", n.text, l.indices.len(), sub.len()),
            ));
        }
        let mut vals = Vec::new();
        for (d, ix) in sub.iter().enumerate() {
            let v = self.index_value(ix)?;
            if let Some(&(lo, hi)) = self.indices.get(&l.indices[d].text)
                && (v < lo || v >= hi)
            {
                return Err(self.err(ix.loc(), format!("index {v} is outside the range {lo}..{hi} of `{}`", n.text)));
            }
            vals.push(v);
        }
        let key = (i, vals.clone());
        if let Some(v) = self.let_memo.get(&key) {
            return v.ok_or(Bail);
        }
        if self.let_active.contains(&i) {
            return Err(self.err(&n.loc, format!("`{}` is defined in terms of itself", n.text)));
        }
        self.let_active.push(i);
        // A let sees only its own indices, not the caller's bindings.
        let saved = std::mem::take(&mut self.env);
        for (d, ix) in l.indices.iter().enumerate() {
            self.env.push((ix.text.clone(), vals[d]));
        }
        let v = self.value(&l.value);
        self.env = saved;
        self.let_active.pop();
        self.let_memo.insert(key, v.as_ref().ok().copied());
        v
    }

    fn args(&mut self, n: &ast::Name, args: &[Expr], count: usize) -> R<Vec<Value>> {
        if args.len() != count {
            return Err(self.err(
                &n.loc,
                format!("wrong number of arguments to `{}`: expected {count}, found {}", n.text, args.len()),
            ));
        }
        let mut out = Vec::with_capacity(count);
        let mut failed = false;
        for a in args {
            match self.value(a) {
                Ok(v) => out.push(v),
                Err(Bail) => failed = true,
            }
        }
        if failed { Err(Bail) } else { Ok(out) }
    }

    fn scalars(&mut self, n: &ast::Name, args: &[Expr], count: usize) -> R<Vec<ExprId>> {
        let vs = self.args(n, args, count)?;
        let mut out = Vec::new();
        for (v, a) in vs.into_iter().zip(args) {
            out.push(self.scalar(v, a)?);
        }
        Ok(out)
    }

    fn vector(&mut self, v: Value, at: &Expr) -> R<[ExprId; 3]> {
        match v {
            Value::Vector(c) => Ok(c),
            other => Err(self.err(at.loc(), format!("expected a vector, found {}", other.kind()))),
        }
    }

    fn call(&mut self, n: &ast::Name, args: &[Expr]) -> R<Value> {
        let name = n.text.as_str();
        if let Some(f) = Func::from_name(name) {
            let a = self.scalars(n, args, 1)?;
            return Ok(Value::Scalar(self.pool.func(f, a[0])));
        }
        match name {
            "sqrt" => {
                let a = self.scalars(n, args, 1)?;
                Ok(Value::Scalar(self.pool.sqrt(a[0])))
            }
            "atan2" => {
                let a = self.scalars(n, args, 2)?;
                Ok(Value::Scalar(self.pool.atan2(a[0], a[1])))
            }
            "vec" => {
                let a = self.scalars(n, args, 3)?;
                Ok(Value::Vector([a[0], a[1], a[2]]))
            }
            "mat" => {
                let a = self.scalars(n, args, 9)?;
                Ok(Value::Matrix(std::array::from_fn(|i| a[i])))
            }
            "dot" | "cross" => {
                let vs = self.args(n, args, 2)?;
                let a = self.vector(vs[0], &args[0])?;
                let b = self.vector(vs[1], &args[1])?;
                let p = &mut self.pool;
                if name == "dot" {
                    let t: Vec<ExprId> = (0..3).map(|i| p.mul2(a[i], b[i])).collect();
                    Ok(Value::Scalar(p.add(&t)))
                } else {
                    Ok(Value::Vector(std::array::from_fn(|i| {
                        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
                        let x = p.mul2(a[j], b[k]);
                        let y = p.mul2(a[k], b[j]);
                        p.sub(x, y)
                    })))
                }
            }
            "norm2" => {
                let vs = self.args(n, args, 1)?;
                let a = self.vector(vs[0], &args[0])?;
                let p = &mut self.pool;
                let t: Vec<ExprId> = (0..3).map(|i| p.powi(a[i], 2)).collect();
                Ok(Value::Scalar(p.add(&t)))
            }
            "transpose" => {
                let vs = self.args(n, args, 1)?;
                match vs[0] {
                    Value::Matrix(m) => Ok(Value::Matrix(std::array::from_fn(|ij| m[3 * (ij % 3) + ij / 3]))),
                    other => Err(self.err(args[0].loc(), format!("expected a matrix, found {}", other.kind()))),
                }
            }
            "rot_x" | "rot_y" | "rot_z" => {
                let a = self.scalars(n, args, 1)?;
                let p = &mut self.pool;
                let c = p.func(Func::Cos, a[0]);
                let s = p.func(Func::Sin, a[0]);
                let ms = p.neg(s);
                let (o, z) = (p.one(), p.zero());
                // Aerospace convention: components from the rotated-from frame to the rotated frame.
                Ok(Value::Matrix(match name {
                    "rot_x" => [o, z, z, z, c, s, z, ms, c],
                    "rot_y" => [c, z, ms, z, o, z, s, z, c],
                    _ => [c, s, z, ms, c, z, z, z, o],
                }))
            }
            "quat_dcm" => {
                let q = self.scalars(n, args, 4)?;
                Ok(Value::Matrix(quat_dcm(&mut self.pool, [q[0], q[1], q[2], q[3]])))
            }
            "der" => {
                let vs = self.args(n, args, 1)?;
                let v = vs[0];
                let mut out = Vec::new();
                let comps: Vec<ExprId> = match v {
                    Value::Scalar(s) => vec![s],
                    Value::Vector(c) => c.to_vec(),
                    Value::Matrix(c) => c.to_vec(),
                };
                for c in comps {
                    out.push(self.time_derivative(c, &n.loc)?);
                }
                Ok(match v {
                    Value::Scalar(_) => Value::Scalar(out[0]),
                    Value::Vector(_) => Value::Vector([out[0], out[1], out[2]]),
                    Value::Matrix(_) => Value::Matrix(std::array::from_fn(|i| out[i])),
                })
            }
            "sum" => Err(self.err(&n.loc, "`sum` is written `sum(k: expression)`")),
            _ => {
                if self.names.contains_key(name) {
                    Err(self.err(&n.loc, format!("`{name}` is not a function (index it with `[...]`, not `(...)`)")))
                } else {
                    Err(self.err(&n.loc, format!("unknown function `{name}`")))
                }
            }
        }
    }

    /// The total time derivative along the motion, as `der` in a model file.
    fn time_derivative(&mut self, e: ExprId, loc: &Loc) -> R<ExprId> {
        let coord_rate = self.coord_rate.clone();
        let param_rates = self.param_rates.clone();
        let params = self.params.clone();
        let inputs = self.inputs.clone();
        let mut failure: Option<String> = None;
        let r = derivative(
            &mut self.pool,
            e,
            self.der_mask,
            &mut |p: &mut Pool, s: SymId| -> Result<ExprId, ()> {
                match p.symbol(s).kind {
                    SymKind::Time => Ok(p.one()),
                    SymKind::Coord(i) => coord_rate[i].ok_or(()),
                    SymKind::Param(i) => match param_rates[i].first() {
                        Some(r) => Ok(p.sym(*r)),
                        None => Ok(p.zero()),
                    },
                    SymKind::ParamRate(i, k) => match param_rates[i].get(k as usize) {
                        Some(r) => Ok(p.sym(*r)),
                        None => {
                            let el = &params.elements[i];
                            let fam = &params.families[el.family];
                            failure = Some(format!(
                                "`der` needs rate {} of parameter `{}`, but it is declared with {k}: declare `{}(t, {})`",
                                k + 1,
                                el.name,
                                fam.name,
                                k + 1
                            ));
                            Err(())
                        }
                    },
                    SymKind::Input(i) => {
                        failure = Some(format!(
                            "`der` of input `{}`: inputs have no time derivative (declare it as a time-varying parameter `{}(t)` instead)",
                            inputs.elements[i].name, inputs.families[inputs.elements[i].family].name
                        ));
                        Err(())
                    }
                    SymKind::Vel(_) | SymKind::Acc(_) => {
                        failure = Some(format!(
                            "`der` of the velocity `{}`: accelerations cannot appear in energies or forces",
                            p.symbol(s).name
                        ));
                        Err(())
                    }
                    SymKind::Free(_) => Ok(p.zero()),
                }
            },
            &mut self.der_memo,
        );
        match r {
            Ok(v) => Ok(v),
            Err(()) => Err(self.err(loc, failure.unwrap_or_else(|| "cannot differentiate here".to_string()))),
        }
    }
}

/// The direction-cosine matrix of a unit quaternion `(e0, e1, e2, e3)`,
/// scalar first, taking components from the reference frame to the body
/// frame (the same sense as `rot_x(phi)*rot_y(theta)*rot_z(psi)`).
pub fn quat_dcm(p: &mut Pool, q: [ExprId; 4]) -> [ExprId; 9] {
    let [e0, e1, e2, e3] = q;
    let sq = |p: &mut Pool, a: ExprId| p.powi(a, 2);
    let two = p.int(2);
    let prod = |p: &mut Pool, a: ExprId, b: ExprId| {
        let m = p.mul2(a, b);
        p.mul2(two, m)
    };
    let (s0, s1, s2, s3) = (sq(p, e0), sq(p, e1), sq(p, e2), sq(p, e3));
    let d = |p: &mut Pool, plus: [ExprId; 2], minus: [ExprId; 2]| {
        let a = p.add(&plus);
        let b = p.add(&minus);
        p.sub(a, b)
    };
    let c11 = d(p, [s0, s1], [s2, s3]);
    let c22 = d(p, [s0, s2], [s1, s3]);
    let c33 = d(p, [s0, s3], [s1, s2]);
    let (e1e2, e0e3, e1e3, e0e2, e2e3, e0e1) =
        (prod(p, e1, e2), prod(p, e0, e3), prod(p, e1, e3), prod(p, e0, e2), prod(p, e2, e3), prod(p, e0, e1));
    let c12 = p.add2(e1e2, e0e3);
    let c13 = p.sub(e1e3, e0e2);
    let c21 = p.sub(e1e2, e0e3);
    let c23 = p.add2(e2e3, e0e1);
    let c31 = p.add2(e1e3, e0e2);
    let c32 = p.sub(e2e3, e0e1);
    [c11, c12, c13, c21, c22, c23, c31, c32, c33]
}

/// Parses and elaborates a model file's text.
pub fn from_text(src: &str) -> Result<Model, Errors> {
    let ast = crate::parse::parse_text(src)?;
    elaborate(&ast)
}

/// The position of the first `der(...)` in an expression, if any.
fn find_der(e: &Expr) -> Option<Loc> {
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
