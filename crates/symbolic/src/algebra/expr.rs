//! Expressions as a hash-consed DAG with canonicalizing constructors.
//!
//! Every distinct sub-expression is stored once in a [`Pool`] and named by an
//! [`ExprId`]; building `a*b` twice returns the same id. The constructors
//! ([`Pool::add`], [`Pool::mul`], [`Pool::pow`], [`Pool::func`]) keep
//! expressions in a canonical form, so that equal expressions built in
//! different orders get the same id and like terms meet:
//!
//! * sums are flattened, constants folded, like terms collected
//!   (`2x + 3x = 5x`), zero terms dropped, and `c·X·sin²a + c·X·cos²a = c·X`;
//! * products are flattened, numeric factors folded, equal bases collected
//!   (`x·x = x²`), `x^0 = 1`, `0·x = 0`, and a number times a sum is
//!   distributed (`-(a+b) = -a-b`);
//! * `(x^a)^n = x^(a n)` for integer `n` only (so `sqrt(x^2)` stays `|x|`-like);
//! * odd and even functions take the sign out (`sin(-x) = -sin x`, `cos(-x) = cos x`),
//!   `sin 0 = 0`, `cos 0 = 1`, `exp(ln x) = x`, `ln(exp x) = x`.
//!
//! Operands of sums and products are ordered by id, which is deterministic
//! for a given sequence of constructions.

use crate::num::Num;
use rustc_hash::FxHashMap;
use std::hash::BuildHasher;

/// Names one expression in a [`Pool`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ExprId(pub u32);

pub use eom_tape::{Func, SymId};

/// `Some(true)` for odd functions (f(-x) = -f(x)), `Some(false)` for even ones.
fn parity(f: Func) -> Option<bool> {
    match f {
        Func::Sin | Func::Tan | Func::Asin | Func::Atan | Func::Sinh | Func::Tanh => Some(true),
        Func::Cos | Func::Cosh => Some(false),
        _ => None,
    }
}

/// What a symbol stands for. The indices refer to the tables of the model
/// that created the symbol (parameters, inputs, coordinates, velocities).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SymKind {
    /// Time `t`, seconds.
    Time,
    /// A parameter (flattened index).
    Param(usize),
    /// The `order`-th time derivative of a time-varying parameter.
    ParamRate(usize, u8),
    /// An input.
    Input(usize),
    /// A generalized coordinate.
    Coord(usize),
    /// A velocity of the state (ordinary velocity or quasi-velocity).
    Vel(usize),
    /// The time derivative of a velocity (appears only while deriving).
    Acc(usize),
    /// A placeholder used by algorithms (free variable in tests, CSE temps).
    Free(usize),
}

/// A named symbol.
#[derive(Clone, Debug)]
pub struct Symbol {
    /// Name as printed (`psi[1]`, `der(x)`, `t`).
    pub name: String,
    /// Role of the symbol.
    pub kind: SymKind,
}

/// One node of the DAG. See the module documentation for the invariants.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// A numeric constant.
    Num(Num),
    /// A symbol.
    Sym(SymId),
    /// `c0 + Σ cᵢ tᵢ`: at least one term, terms sorted by id, no term a
    /// number or a sum, no product term with a coefficient other than one.
    Add(Num, Box<[(Num, ExprId)]>),
    /// `c Π bᵢ^eᵢ`: bases sorted by id, none a number or a product, exponents
    /// non-zero; not a single factor `b^1` with `c = 1`.
    Mul(Num, Box<[(ExprId, Num)]>),
    /// `b^e` where the product form does not apply (symbolic exponent, or a
    /// fractional power of a product or of a number).
    Pow(ExprId, ExprId),
    /// `f(x)`.
    Fn(Func, ExprId),
    /// `atan2(y, x)`, the angle of the point (x, y) in (-π, π].
    Atan2(ExprId, ExprId),
}

/// Bounds on a pool's growth: every algorithm of the engine works on the
/// pool, so these bound the memory and (through the depth) the recursion of
/// any derivation, whatever the input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Most the pool stores, counted in node entries: a node with `k`
    /// operands (terms of a sum, factors of a product) counts `k + 1`, so
    /// the limit bounds memory (about 0.15 kB an entry).
    pub nodes: usize,
    /// Deepest expression (a symbol or a number has depth 1, `sin(x)` 2).
    pub depth: u32,
    /// Most terms the elaboration of a model expands: declared elements,
    /// summands of `sum`, forces (see [`crate::elaborate::elaborate`]; the
    /// pool itself does not use it).
    pub terms: u64,
    /// Most coordinates, and most velocities, a model may declare (checked
    /// when the index ranges are known, before any derivation: the
    /// derivation's work and memory grow with the square of the count and
    /// faster; the pool itself does not use it).
    pub coordinates: u64,
}

impl Limits {
    /// Default node limit: 16 million entries, about 2.5 GB. The 4×6×2
    /// launcher stores about 0.9 million, the 64-link chain 9.5 million.
    pub const NODES: usize = 16_000_000;
    /// Default depth limit. The bundled models reach a depth of a few dozen;
    /// the engine's recursive algorithms (derivatives, expansion, printing)
    /// stay within a thread's stack of 8 MiB at this depth.
    pub const DEPTH: u32 = 1_000;
    /// Default terms limit: one million (the 4×6×2 launcher expands a few
    /// thousand).
    pub const TERMS: u64 = 1_000_000;
    /// Default coordinates limit: one thousand. A cart with a thousand slosh
    /// pendulums derives in 2.7 s and 100 MB, two thousand in 11 s and
    /// 280 MB, four thousand in 56 s and 0.96 GB (`eom derive --summary`,
    /// release build, 2 cores); ten thousand aborted on a 0.8 GB
    /// allocation after 4.6 minutes before the limit. The bundled models
    /// have at most 64.
    pub const COORDINATES: u64 = 1_000;
}

impl Default for Limits {
    fn default() -> Limits {
        Limits { nodes: Limits::NODES, depth: Limits::DEPTH, terms: Limits::TERMS, coordinates: Limits::COORDINATES }
    }
}

/// Why a pool stopped growing. Once faulted, a pool stores nothing new:
/// every constructor returns a placeholder, so the computation in progress
/// finishes quickly, and its caller must report the fault and discard the
/// results.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fault {
    /// More than `limit` nodes were needed.
    Nodes(usize),
    /// An expression deeper than `limit` was built.
    Depth(u32),
    /// `0^(-k)`: a division by an expression that is identically zero.
    DivisionByZero,
    /// A constant overflowed to infinity or became NaN.
    NonFinite,
}

impl Fault {
    /// What went wrong and, for a limit, how to raise it.
    pub fn message(self) -> String {
        match self {
            Fault::Nodes(n) => format!(
                "the expressions grow past the limit of {n} stored node entries (a node counts one more \
                 than its operands; raise the limit with the model item `limits {{ nodes: N }}`, at about \
                 0.15 kB an entry)"
            ),
            Fault::Depth(n) => format!(
                "an expression nests deeper than the limit of {n} levels \
                 (raise it with the model item `limits {{ depth: N }}`; a deeper expression may overflow the stack)"
            ),
            Fault::DivisionByZero => "division by zero: the divisor is identically zero".to_string(),
            Fault::NonFinite => "a constant overflows the range of f64 (about ±1.8e308) or is not a number".to_string(),
        }
    }
}

/// The arena of expressions.
#[derive(Clone, Debug, Default)]
pub struct Pool {
    nodes: Vec<Node>,
    masks: Vec<u64>,
    depths: Vec<u32>,
    /// Node entries stored (see [`Limits::nodes`]).
    entries: usize,
    /// The ids of the nodes, by the hash of their node (stored once, in
    /// `nodes`).
    index: hashbrown::HashTable<ExprId>,
    syms: Vec<Symbol>,
    sym_index: FxHashMap<String, SymId>,
    limits: Limits,
    fault: Option<Fault>,
}

fn sym_bit(s: SymId) -> u64 {
    1u64 << (s.0 % 64)
}

impl Pool {
    /// An empty pool.
    pub fn new() -> Pool {
        Pool::default()
    }

    /// Sets the bounds on the pool's growth (see [`Limits`]).
    pub fn set_limits(&mut self, limits: Limits) {
        self.limits = limits;
    }

    /// The first fault, if the pool stopped growing (see [`Fault`]).
    pub fn fault(&self) -> Option<Fault> {
        self.fault
    }

    /// The depth of an expression: 1 for a symbol or number, one more than
    /// its deepest operand otherwise.
    pub fn depth(&self, e: ExprId) -> u32 {
        self.depths[e.0 as usize]
    }

    /// Records a fault (the first one stays) and returns the placeholder
    /// every constructor returns from then on.
    fn faulted(&mut self, f: Fault) -> ExprId {
        self.fault.get_or_insert(f);
        ExprId(0)
    }

    /// The node behind an id.
    pub fn node(&self, e: ExprId) -> &Node {
        &self.nodes[e.0 as usize]
    }

    /// Node entries stored: each node counts one more than its operands
    /// (what [`Limits::nodes`] bounds).
    pub fn entries(&self) -> usize {
        self.entries
    }

    /// Number of distinct nodes stored.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// True when nothing was stored yet.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// A bloom mask of the symbols an expression may depend on: if bit
    /// `s % 64` is clear, the expression does not depend on symbol `s`.
    pub fn mask(&self, e: ExprId) -> u64 {
        self.masks[e.0 as usize]
    }

    /// True if `e` may depend on `s` (exact `false`, possible false positive).
    pub fn may_depend(&self, e: ExprId, s: SymId) -> bool {
        self.mask(e) & sym_bit(s) != 0
    }

    /// The symbol table entry.
    pub fn symbol(&self, s: SymId) -> &Symbol {
        &self.syms[s.0 as usize]
    }

    /// All symbols, by id.
    pub fn symbols(&self) -> &[Symbol] {
        &self.syms
    }

    /// The symbol of this name, if declared.
    pub fn find_symbol(&self, name: &str) -> Option<SymId> {
        self.sym_index.get(name).copied()
    }

    fn intern(&mut self, n: Node) -> ExprId {
        let hash = rustc_hash::FxBuildHasher.hash_one(&n);
        if let Some(&id) = self.index.find(hash, |&id| self.nodes[id.0 as usize] == n) {
            return id;
        }
        if self.fault.is_some() && !self.nodes.is_empty() {
            return ExprId(0);
        }
        let finite = |c: &Num| !matches!(c, Num::Float(x) if !x.is_finite());
        // Depth below this node and its operand count (see `Limits::nodes`).
        let (below, operands) = match &n {
            Node::Num(c) => {
                if !finite(c) {
                    return self.faulted(Fault::NonFinite);
                }
                (0, 0)
            }
            Node::Sym(_) => (0, 0),
            Node::Add(c, ts) => {
                if !finite(c) || !ts.iter().all(|(c, _)| finite(c)) {
                    return self.faulted(Fault::NonFinite);
                }
                (ts.iter().map(|(_, t)| self.depth(*t)).max().unwrap_or(0), ts.len())
            }
            Node::Mul(c, fs) => {
                if !finite(c) || !fs.iter().all(|(_, k)| finite(k)) {
                    return self.faulted(Fault::NonFinite);
                }
                (fs.iter().map(|(b, _)| self.depth(*b)).max().unwrap_or(0), fs.len())
            }
            Node::Pow(a, b) | Node::Atan2(a, b) => (self.depth(*a).max(self.depth(*b)), 0),
            Node::Fn(_, a) => (self.depth(*a), 0),
        };
        let (depth, entries) = (below + 1, operands + 1);
        if !self.nodes.is_empty() {
            if depth > self.limits.depth {
                return self.faulted(Fault::Depth(self.limits.depth));
            }
            if self.entries + entries > self.limits.nodes {
                return self.faulted(Fault::Nodes(self.limits.nodes));
            }
        }
        self.entries += entries;
        let mask = match &n {
            Node::Num(_) => 0,
            Node::Sym(s) => sym_bit(*s),
            Node::Add(_, ts) => ts.iter().fold(0, |m, (_, t)| m | self.mask(*t)),
            Node::Mul(_, fs) => fs.iter().fold(0, |m, (b, _)| m | self.mask(*b)),
            Node::Pow(a, b) | Node::Atan2(a, b) => self.mask(*a) | self.mask(*b),
            Node::Fn(_, a) => self.mask(*a),
        };
        let id = ExprId(self.nodes.len() as u32);
        self.nodes.push(n);
        self.masks.push(mask);
        self.depths.push(depth);
        let nodes = &self.nodes;
        self.index.insert_unique(hash, id, |&id| rustc_hash::FxBuildHasher.hash_one(&nodes[id.0 as usize]));
        id
    }

    /// Declares (or finds) a symbol by name and returns it as an expression.
    pub fn symbol_expr(&mut self, name: &str, kind: SymKind) -> ExprId {
        let s = match self.sym_index.get(name) {
            Some(&s) => s,
            None => {
                let s = SymId(self.syms.len() as u32);
                self.syms.push(Symbol { name: name.to_string(), kind });
                self.sym_index.insert(name.to_string(), s);
                s
            }
        };
        self.intern(Node::Sym(s))
    }

    /// The expression for an existing symbol.
    pub fn sym(&mut self, s: SymId) -> ExprId {
        self.intern(Node::Sym(s))
    }

    /// The symbol an expression is, if it is one.
    pub fn as_sym(&self, e: ExprId) -> Option<SymId> {
        match self.node(e) {
            Node::Sym(s) => Some(*s),
            _ => None,
        }
    }

    /// A numeric constant.
    pub fn num(&mut self, c: Num) -> ExprId {
        self.intern(Node::Num(c))
    }

    /// The integer `n`.
    pub fn int(&mut self, n: i128) -> ExprId {
        self.num(Num::int(n))
    }

    /// Zero.
    pub fn zero(&mut self) -> ExprId {
        self.num(Num::ZERO)
    }

    /// One.
    pub fn one(&mut self) -> ExprId {
        self.num(Num::ONE)
    }

    /// The value if `e` is a numeric constant.
    pub fn as_num(&self, e: ExprId) -> Option<Num> {
        match self.node(e) {
            Node::Num(c) => Some(*c),
            _ => None,
        }
    }

    /// True if `e` is the constant zero.
    pub fn is_zero(&self, e: ExprId) -> bool {
        matches!(self.node(e), Node::Num(c) if c.is_zero())
    }

    /// Splits `e` into a numeric coefficient and a term with coefficient one:
    /// `e = c · t`. For a constant, `t` is the constant one.
    pub fn split_coeff(&mut self, e: ExprId) -> (Num, ExprId) {
        match self.node(e).clone() {
            Node::Num(c) => (c, self.one()),
            Node::Mul(c, fs) if !c.is_one() => (c, self.build_mul(Num::ONE, fs.into_vec())),
            _ => (Num::ONE, e),
        }
    }

    /// `Σ cᵢ eᵢ + c0`, canonical.
    pub fn add_terms(&mut self, c0: Num, terms: &[(Num, ExprId)]) -> ExprId {
        let mut constant = c0;
        let mut flat: Vec<(Num, ExprId)> = Vec::with_capacity(terms.len());
        for &(c, e) in terms {
            if c.is_zero() {
                continue;
            }
            match self.node(e).clone() {
                Node::Num(v) => constant = constant.add(c.mul(v)),
                Node::Add(k, ts) => {
                    constant = constant.add(c.mul(k));
                    flat.extend(ts.iter().map(|&(ci, t)| (c.mul(ci), t)));
                }
                Node::Mul(k, fs) if !k.is_one() => {
                    let t = self.build_mul(Num::ONE, fs.into_vec());
                    flat.push((c.mul(k), t));
                }
                _ => flat.push((c, e)),
            }
        }
        flat.sort_by_key(|&(_, t)| t);
        let mut merged: Vec<(Num, ExprId)> = Vec::with_capacity(flat.len());
        for (c, t) in flat {
            match merged.last_mut() {
                Some((ci, ti)) if *ti == t => *ci = ci.add(c),
                _ => merged.push((c, t)),
            }
        }
        merged.retain(|(c, _)| !c.is_zero());
        self.pythagoras(&mut merged);
        self.build_add(constant, merged)
    }

    /// Applies `c·X·sin²a + c·X·cos²a = c·X` to sorted, merged terms.
    fn pythagoras(&mut self, terms: &mut Vec<(Num, ExprId)>) {
        loop {
            let mut found = None;
            'outer: for (i, &(c, t)) in terms.iter().enumerate() {
                let node = self.node(t).clone();
                let Node::Mul(_, fs) = node else { continue };
                for (k, &(b, e)) in fs.iter().enumerate() {
                    let bn = self.node(b).clone();
                    let (Node::Fn(Func::Sin, a), Some(n)) = (bn, e.as_int()) else {
                        continue;
                    };
                    if n < 2 {
                        continue;
                    }
                    let mut rest: Vec<(ExprId, Num)> = fs.to_vec();
                    if n == 2 {
                        rest.remove(k);
                    } else {
                        rest[k].1 = Num::int(n - 2);
                    }
                    let rest = self.build_mul(Num::ONE, rest);
                    let cos = self.func(Func::Cos, a);
                    let cos2 = self.powi(cos, 2);
                    let partner = self.mul2(rest, cos2);
                    if let Some(j) = terms.iter().position(|&(cj, tj)| tj == partner && cj == c) {
                        found = Some((i, j, c, rest));
                        break 'outer;
                    }
                }
            }
            let Some((i, j, c, rest)) = found else { return };
            let (hi, lo) = if i > j { (i, j) } else { (j, i) };
            terms.remove(hi);
            terms.remove(lo);
            // Re-merge the remainder `c·rest` (it may be a number or meet a term).
            let (k, r) = self.split_coeff(rest);
            let c = c.mul(k);
            if let Some(pos) = terms.iter().position(|&(_, t)| t == r) {
                terms[pos].0 = terms[pos].0.add(c);
                if terms[pos].0.is_zero() {
                    terms.remove(pos);
                }
            } else {
                terms.push((c, r));
            }
            terms.sort_by_key(|&(_, t)| t);
        }
    }

    fn build_add(&mut self, mut constant: Num, mut terms: Vec<(Num, ExprId)>) -> ExprId {
        // A term equal to the constant one (from pythagoras) folds into the constant.
        let one = self.one();
        terms.retain(|&(c, t)| {
            if t == one {
                constant = constant.add(c);
                false
            } else {
                true
            }
        });
        match terms.len() {
            0 => self.num(constant),
            1 if constant.is_zero() => {
                let (c, t) = terms[0];
                self.scale(c, t)
            }
            _ => self.intern(Node::Add(constant, terms.into_boxed_slice())),
        }
    }

    /// `c · e`.
    pub fn scale(&mut self, c: Num, e: ExprId) -> ExprId {
        if c.is_one() {
            return e;
        }
        let k = self.num(c);
        self.mul2(k, e)
    }

    /// Sum of expressions.
    pub fn add(&mut self, es: &[ExprId]) -> ExprId {
        let terms: Vec<(Num, ExprId)> = es.iter().map(|&e| (Num::ONE, e)).collect();
        self.add_terms(Num::ZERO, &terms)
    }

    /// `a + b`.
    pub fn add2(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.add_terms(Num::ZERO, &[(Num::ONE, a), (Num::ONE, b)])
    }

    /// `a - b`.
    pub fn sub(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.add_terms(Num::ZERO, &[(Num::ONE, a), (Num::MINUS_ONE, b)])
    }

    /// `-a`.
    pub fn neg(&mut self, a: ExprId) -> ExprId {
        self.scale(Num::MINUS_ONE, a)
    }

    /// Product of expressions.
    pub fn mul(&mut self, es: &[ExprId]) -> ExprId {
        let fs: Vec<(ExprId, Num)> = es.iter().map(|&e| (e, Num::ONE)).collect();
        self.mul_factors(Num::ONE, fs)
    }

    /// `a · b`.
    pub fn mul2(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.mul_factors(Num::ONE, vec![(a, Num::ONE), (b, Num::ONE)])
    }

    /// `a / b`.
    pub fn div(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.mul_factors(Num::ONE, vec![(a, Num::ONE), (b, Num::MINUS_ONE)])
    }

    /// `c Π eᵢ^kᵢ` for numeric exponents, canonical.
    pub fn mul_factors(&mut self, c: Num, factors: Vec<(ExprId, Num)>) -> ExprId {
        let mut coeff = c;
        let mut flat: Vec<(ExprId, Num)> = Vec::with_capacity(factors.len());
        for (e, k) in factors {
            if k.is_zero() {
                continue;
            }
            match self.node(e) {
                &Node::Num(v) => match v.pow_exact(k) {
                    Some(r) => coeff = coeff.mul(r),
                    None if matches!(v, Num::Float(_)) || matches!(k, Num::Float(_)) => {
                        coeff = coeff.mul(Num::float(v.to_f64().powf(k.to_f64())))
                    }
                    None if v.is_zero() => return self.faulted(Fault::DivisionByZero),
                    None => {
                        let ke = self.num(k);
                        let p = self.intern(Node::Pow(e, ke));
                        flat.push((p, Num::ONE));
                    }
                },
                Node::Mul(m, fs) => {
                    if let Some(n) = k.as_int() {
                        coeff = coeff.mul(m.powi(n).unwrap_or(Num::ONE));
                        flat.extend(fs.iter().map(|&(b, ei)| (b, ei.mul(k))));
                    } else if m.is_one() && fs.len() == 1 && fs[0].1.is_one() {
                        flat.push((fs[0].0, k));
                    } else {
                        let ke = self.num(k);
                        let p = self.intern(Node::Pow(e, ke));
                        flat.push((p, Num::ONE));
                    }
                }
                _ => flat.push((e, k)),
            }
        }
        if coeff.is_zero() {
            return self.zero();
        }
        flat.sort_by_key(|&(b, _)| b);
        let mut merged: Vec<(ExprId, Num)> = Vec::with_capacity(flat.len());
        for (b, k) in flat {
            match merged.last_mut() {
                Some((bi, ki)) if *bi == b => *ki = ki.add(k),
                _ => merged.push((b, k)),
            }
        }
        merged.retain(|(_, k)| !k.is_zero());
        // A number times a single sum is distributed.
        if merged.len() == 1
            && merged[0].1.is_one()
            && !coeff.is_one()
            && let Node::Add(k0, ts) = self.node(merged[0].0).clone()
        {
            let scaled: Vec<(Num, ExprId)> = ts.iter().map(|&(ci, t)| (ci.mul(coeff), t)).collect();
            return self.add_terms(k0.mul(coeff), &scaled);
        }
        self.build_mul(coeff, merged)
    }

    fn build_mul(&mut self, coeff: Num, factors: Vec<(ExprId, Num)>) -> ExprId {
        if factors.is_empty() {
            return self.num(coeff);
        }
        if coeff.is_one() && factors.len() == 1 && factors[0].1.is_one() {
            return factors[0].0;
        }
        self.intern(Node::Mul(coeff, factors.into_boxed_slice()))
    }

    /// `b^e`.
    pub fn pow(&mut self, b: ExprId, e: ExprId) -> ExprId {
        match self.as_num(e) {
            Some(k) => self.mul_factors(Num::ONE, vec![(b, k)]),
            None => {
                if self.is_zero(b) {
                    return self.zero();
                }
                if self.as_num(b).is_some_and(|c| c.is_one()) {
                    return self.one();
                }
                self.intern(Node::Pow(b, e))
            }
        }
    }

    /// `b^n`.
    pub fn powi(&mut self, b: ExprId, n: i128) -> ExprId {
        self.mul_factors(Num::ONE, vec![(b, Num::int(n))])
    }

    /// `sqrt(x) = x^(1/2)`.
    pub fn sqrt(&mut self, x: ExprId) -> ExprId {
        self.mul_factors(Num::ONE, vec![(x, Num::rat(1, 2))])
    }

    /// If `e` carries a leading minus sign (negative coefficient, negative
    /// number, or a sum whose first term is negative), returns `-e`.
    pub fn negated(&mut self, e: ExprId) -> Option<ExprId> {
        let neg = match self.node(e) {
            Node::Num(c) => c.is_negative(),
            Node::Mul(c, _) => c.is_negative(),
            Node::Add(_, ts) => ts[0].0.is_negative(),
            _ => false,
        };
        neg.then(|| self.neg(e))
    }

    /// `f(x)`, canonical. `tan x` is stored as `sin x / cos x`, so that
    /// products such as `tan θ cos θ` meet as `sin θ`.
    pub fn func(&mut self, f: Func, x: ExprId) -> ExprId {
        if f == Func::Tan {
            let s = self.func(Func::Sin, x);
            let c = self.func(Func::Cos, x);
            return self.div(s, c);
        }
        if let Some(c) = self.as_num(x) {
            if c.is_zero() {
                match f {
                    Func::Sin | Func::Tan | Func::Asin | Func::Atan | Func::Sinh | Func::Tanh => {
                        return self.zero();
                    }
                    Func::Cos | Func::Cosh | Func::Exp => return self.one(),
                    _ => {}
                }
            }
            if f == Func::Ln && c.is_one() {
                return self.zero();
            }
            if matches!(c, Num::Float(_)) {
                return self.num(Num::float(f.apply(c.to_f64())));
            }
        }
        match (f, self.node(x).clone()) {
            (Func::Exp, Node::Fn(Func::Ln, a)) | (Func::Ln, Node::Fn(Func::Exp, a)) => return a,
            _ => {}
        }
        if let Some(odd) = parity(f)
            && let Some(m) = self.negated(x)
        {
            let v = self.func(f, m);
            return if odd { self.neg(v) } else { v };
        }
        self.intern(Node::Fn(f, x))
    }

    /// `atan2(y, x)`.
    pub fn atan2(&mut self, y: ExprId, x: ExprId) -> ExprId {
        if let (Some(a), Some(b)) = (self.as_num(y), self.as_num(x))
            && (matches!(a, Num::Float(_)) || matches!(b, Num::Float(_)))
        {
            return self.num(Num::float(a.to_f64().atan2(b.to_f64())));
        }
        self.intern(Node::Atan2(y, x))
    }

    /// Number of distinct nodes reachable from the roots (the DAG size).
    pub fn dag_size(&self, roots: &[ExprId]) -> usize {
        let mut seen = rustc_hash::FxHashSet::default();
        let mut stack: Vec<ExprId> = roots.to_vec();
        while let Some(e) = stack.pop() {
            if !seen.insert(e) {
                continue;
            }
            stack.extend(self.children(e));
        }
        seen.len()
    }

    /// Number of nodes of the roots written out as trees (each shared
    /// sub-expression counted every time it is used): what a tree
    /// representation would store. Saturates at `u64::MAX`.
    pub fn tree_size(&self, roots: &[ExprId]) -> u64 {
        let mut memo: FxHashMap<ExprId, u64> = FxHashMap::default();
        let mut total = 0u64;
        for &r in roots {
            total = total.saturating_add(self.tree_size_of(r, &mut memo));
        }
        total
    }

    fn tree_size_of(&self, e: ExprId, memo: &mut FxHashMap<ExprId, u64>) -> u64 {
        if let Some(&v) = memo.get(&e) {
            return v;
        }
        let mut v = 1u64;
        for c in self.children(e) {
            v = v.saturating_add(self.tree_size_of(c, memo));
        }
        memo.insert(e, v);
        v
    }

    /// The symbols the expressions `roots` depend on, sorted by id (a
    /// structural dependency: a symbol whose terms cancelled is not listed).
    pub fn symbols_in(&self, roots: &[ExprId]) -> Vec<SymId> {
        let mut seen = vec![false; self.nodes.len()];
        let mut found = std::collections::BTreeSet::new();
        let mut stack: Vec<ExprId> = roots.to_vec();
        while let Some(e) = stack.pop() {
            if std::mem::replace(&mut seen[e.0 as usize], true) {
                continue;
            }
            if let Node::Sym(s) = self.node(e) {
                found.insert(*s);
            }
            stack.extend(self.children(e));
        }
        found.into_iter().collect()
    }

    /// The direct operands of a node.
    pub fn children(&self, e: ExprId) -> Vec<ExprId> {
        match self.node(e) {
            Node::Num(_) | Node::Sym(_) => vec![],
            Node::Add(_, ts) => ts.iter().map(|&(_, t)| t).collect(),
            Node::Mul(_, fs) => fs.iter().map(|&(b, _)| b).collect(),
            Node::Pow(a, b) | Node::Atan2(a, b) => vec![*a, *b],
            Node::Fn(_, a) => vec![*a],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symbols_in_lists_each_symbol_once() {
        let mut p = Pool::new();
        let (x, y, z) = syms(&mut p);
        let s = p.add2(x, y);
        let c = p.func(Func::Sin, s);
        let a = p.mul2(c, x);
        assert_eq!(p.symbols_in(&[a]), vec![SymId(0), SymId(1)]);
        assert_eq!(p.symbols_in(&[a, z]), vec![SymId(0), SymId(1), SymId(2)]);
        let k = p.num(Num::int(3));
        assert!(p.symbols_in(&[k]).is_empty());
    }

    fn syms(p: &mut Pool) -> (ExprId, ExprId, ExprId) {
        (
            p.symbol_expr("x", SymKind::Free(0)),
            p.symbol_expr("y", SymKind::Free(1)),
            p.symbol_expr("z", SymKind::Free(2)),
        )
    }

    #[test]
    fn hash_consing_shares_nodes() {
        let mut p = Pool::new();
        let (x, y, _) = syms(&mut p);
        let a = p.mul2(x, y);
        let b = p.mul2(y, x);
        assert_eq!(a, b);
        let n = p.len();
        let _ = p.mul2(x, y);
        assert_eq!(p.len(), n);
    }

    #[test]
    fn like_terms_and_powers_collect() {
        let mut p = Pool::new();
        let (x, y, _) = syms(&mut p);
        let two_x = p.scale(Num::int(2), x);
        let three_x = p.scale(Num::int(3), x);
        let s = p.add2(two_x, three_x);
        assert_eq!(s, p.scale(Num::int(5), x));
        let xx = p.mul2(x, x);
        assert_eq!(xx, p.powi(x, 2));
        let d = p.div(xx, x);
        assert_eq!(d, x);
        let z = p.sub(y, y);
        assert!(p.is_zero(z));
        let half = p.num(Num::rat(1, 2));
        let h2 = p.add2(half, half);
        assert_eq!(h2, p.one());
    }

    #[test]
    fn distribution_of_numbers_over_sums() {
        let mut p = Pool::new();
        let (x, y, _) = syms(&mut p);
        let s = p.add2(x, y);
        let ns = p.neg(s);
        let back = p.add(&[ns, x, y]);
        assert!(p.is_zero(back));
    }

    #[test]
    fn pythagoras_in_sums() {
        let mut p = Pool::new();
        let (x, y, z) = syms(&mut p);
        let s = p.func(Func::Sin, x);
        let c = p.func(Func::Cos, x);
        let s2 = p.powi(s, 2);
        let c2 = p.powi(c, 2);
        let a = p.mul(&[y, z, s2]);
        let b = p.mul(&[z, c2, y]);
        let three = p.int(3);
        let a3 = p.mul2(three, a);
        let b3 = p.mul2(three, b);
        let sum = p.add(&[a3, b3, x]);
        let yz = p.mul2(y, z);
        let yz3 = p.mul2(three, yz);
        assert_eq!(sum, p.add2(yz3, x));
        let one = p.add2(s2, c2);
        assert_eq!(one, p.one());
    }

    #[test]
    fn parity_and_inverse_functions() {
        let mut p = Pool::new();
        let (x, _, _) = syms(&mut p);
        let mx = p.neg(x);
        let s = p.func(Func::Sin, mx);
        let sx = p.func(Func::Sin, x);
        assert_eq!(s, p.neg(sx));
        let c = p.func(Func::Cos, mx);
        assert_eq!(c, p.func(Func::Cos, x));
        let e = p.func(Func::Exp, x);
        assert_eq!(p.func(Func::Ln, e), x);
    }

    #[test]
    fn fractional_powers_keep_their_meaning() {
        let mut p = Pool::new();
        let (x, _, _) = syms(&mut p);
        let r = p.sqrt(x);
        assert_eq!(p.powi(r, 2), x);
        let x2 = p.powi(x, 2);
        let r2 = p.sqrt(x2);
        assert_ne!(r2, x, "sqrt(x^2) is |x|, not x");
        let four = p.int(4);
        assert_eq!(p.sqrt(four), p.int(2));
    }
}
