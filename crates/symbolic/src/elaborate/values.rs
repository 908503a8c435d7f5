//! Expressions elaborated into values (scalars, vectors, matrices):
//! names resolved, indices evaluated, lets substituted, operators applied
//! component by component.

use super::*;
use crate::algebra::expr::{ExprId, Pool};
use crate::error::Loc;
use crate::num::Num;
use crate::syntax::ast::{self, BinOp, Expr};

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
    /// What the value is, for error messages.
    pub(super) fn kind(&self) -> &'static str {
        match self {
            Value::Scalar(_) => "a scalar",
            Value::Vector(_) => "a vector",
            Value::Matrix(_) => "a matrix",
        }
    }
}

impl Elab<'_> {
    pub(super) fn scalar(&mut self, v: Value, at: &Expr) -> R<ExprId> {
        match v {
            Value::Scalar(s) => Ok(s),
            other => Err(self.err(at.loc(), format!("expected a scalar, found {}", other.kind()))),
        }
    }

    pub(super) fn index_value(&mut self, e: &Expr) -> R<i64> {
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
    pub(super) fn element(&mut self, n: &ast::Name, sub: &[Expr], family: &Family) -> R<usize> {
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
    /// [`crate::algebra::expr::Fault`]), an error at the expression and a stop.
    pub(super) fn value(&mut self, e: &Expr) -> R<Value> {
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

    pub(super) fn value_of(&mut self, e: &Expr) -> R<Value> {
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
    pub(super) fn chain(&mut self, operands: Vec<(BinOp, &Loc, Value)>) -> R<Value> {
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
    pub(super) fn sum_values(&mut self, summands: Vec<Value>, loc: &Loc) -> R<Value> {
        let operands = summands.into_iter().map(|v| (BinOp::Add, loc, v)).collect();
        self.chain(operands)
    }

    pub(super) fn map(&mut self, v: Value, mut f: impl FnMut(&mut Pool, ExprId) -> ExprId) -> Value {
        match v {
            Value::Scalar(s) => Value::Scalar(f(&mut self.pool, s)),
            Value::Vector(c) => Value::Vector(c.map(|x| f(&mut self.pool, x))),
            Value::Matrix(c) => Value::Matrix(c.map(|x| f(&mut self.pool, x))),
        }
    }

    pub(super) fn binary(&mut self, op: BinOp, a: Value, b: Value, loc: &Loc) -> R<Value> {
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

    pub(super) fn var(&mut self, n: &ast::Name, sub: &[Expr]) -> R<Value> {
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

    pub(super) fn let_value(&mut self, i: usize, n: &ast::Name, sub: &[Expr]) -> R<Value> {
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

    pub(super) fn vector(&mut self, v: Value, at: &Expr) -> R<[ExprId; 3]> {
        match v {
            Value::Vector(c) => Ok(c),
            other => Err(self.err(at.loc(), format!("expected a vector, found {}", other.kind()))),
        }
    }
}
