//! Function calls: the elementary functions, vectors and matrices,
//! rotations, `der()` as the total time derivative.

use super::*;
use crate::algebra::diff::derivative;
use crate::algebra::expr::{ExprId, Func, Pool, SymId, SymKind};
use crate::error::Loc;
use crate::syntax::ast::{self, Expr};

pub(super) const FUNCTIONS: [&str; 24] = [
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

impl Elab<'_> {
    pub(super) fn args(&mut self, n: &ast::Name, args: &[Expr], count: usize) -> R<Vec<Value>> {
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

    pub(super) fn scalars(&mut self, n: &ast::Name, args: &[Expr], count: usize) -> R<Vec<ExprId>> {
        let vs = self.args(n, args, count)?;
        let mut out = Vec::new();
        for (v, a) in vs.into_iter().zip(args) {
            out.push(self.scalar(v, a)?);
        }
        Ok(out)
    }

    pub(super) fn call(&mut self, n: &ast::Name, args: &[Expr]) -> R<Value> {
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
    pub(super) fn time_derivative(&mut self, e: ExprId, loc: &Loc) -> R<ExprId> {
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
