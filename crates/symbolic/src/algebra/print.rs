//! Printing expressions as model-language text and as LaTeX.
//!
//! Text output reads back as a model-language expression (`^` for powers,
//! `sqrt` for the power 1/2). LaTeX output uses `\frac`, `\sqrt`, `\dot{}`
//! for velocities and rates (`der(x)`), Greek letters for Greek names and
//! subscripts for indices (`psi[1]` → `\psi_{1}`).

use crate::algebra::expr::{ExprId, Node, Pool};
use crate::num::Num;
use std::fmt::Write;

/// Output syntax.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Syntax {
    /// Model-language text.
    Text,
    /// LaTeX (math mode).
    Latex,
}

const SUM: u8 = 1;
const PRODUCT: u8 = 2;
const POWER: u8 = 3;
const ATOM: u8 = 4;

/// Prints `e` as model-language text.
pub fn text(pool: &Pool, e: ExprId) -> String {
    render(pool, e, Syntax::Text)
}

/// Prints `e` as LaTeX.
pub fn latex(pool: &Pool, e: ExprId) -> String {
    render(pool, e, Syntax::Latex)
}

/// Most nodes an expression written out as a tree may have to be printed:
/// a DAG shares sub-expressions that its printed text repeats, so the text
/// can be exponentially longer than the DAG; past this the text would be
/// unreadable anyway.
pub const MAX_PRINTED_NODES: u64 = 200_000;

/// Prints `e` in the given syntax; an expression larger than
/// [`MAX_PRINTED_NODES`] written out is printed as a note of its sizes.
pub fn render(pool: &Pool, e: ExprId, syntax: Syntax) -> String {
    let tree = pool.tree_size(&[e]);
    if tree > MAX_PRINTED_NODES {
        let dag = pool.dag_size(&[e]);
        let note = format!(
            "not printed: {tree} nodes written out (more than {MAX_PRINTED_NODES}), {dag} distinct \
             (evaluate it with `eom eval`)"
        );
        return match syntax {
            Syntax::Text => format!("/* {note} */"),
            Syntax::Latex => format!("\\text{{({note})}}").replace("`", ""),
        };
    }
    let mut p = Printer { pool, syntax };
    p.expr(e).0
}

struct Printer<'a> {
    pool: &'a Pool,
    syntax: Syntax,
}

fn paren(s: (String, u8), min: u8, latex: bool) -> String {
    if s.1 >= min {
        s.0
    } else if latex {
        format!("\\left({}\\right)", s.0)
    } else {
        format!("({})", s.0)
    }
}

impl Printer<'_> {
    fn latex(&self) -> bool {
        self.syntax == Syntax::Latex
    }

    fn num(&self, c: Num) -> (String, u8) {
        match c {
            Num::Rat(n, 1) => (n.to_string(), if n < 0 { SUM } else { ATOM }),
            Num::Rat(n, d) if self.latex() => {
                let s = format!("\\frac{{{}}}{{{d}}}", n.abs());
                (if n < 0 { format!("-{s}") } else { s }, if n < 0 { SUM } else { ATOM })
            }
            Num::Rat(n, d) => (format!("{n}/{d}"), if n < 0 { SUM } else { PRODUCT }),
            Num::Float(x) => (format!("{x:?}"), if x < 0.0 { SUM } else { ATOM }),
        }
    }

    fn expr(&mut self, e: ExprId) -> (String, u8) {
        match self.pool.node(e) {
            Node::Num(c) => self.num(*c),
            Node::Sym(s) => {
                let name = &self.pool.symbol(*s).name;
                (if self.latex() { latex_name(name) } else { name.clone() }, ATOM)
            }
            Node::Add(c0, ts) => {
                let mut out = String::new();
                let mut parts: Vec<(Num, ExprId)> = ts.to_vec();
                let c0 = *c0;
                for (i, (c, t)) in parts.drain(..).enumerate() {
                    let neg = c.is_negative();
                    let body = self.term(c.abs_num(), t);
                    if i == 0 {
                        if neg {
                            out.push('-');
                        }
                    } else {
                        out.push_str(if neg { " - " } else { " + " });
                    }
                    out.push_str(&body);
                }
                if !c0.is_zero() {
                    out.push_str(if c0.is_negative() { " - " } else { " + " });
                    out.push_str(&self.num(c0.abs_num()).0);
                }
                (out, SUM)
            }
            Node::Mul(c, fs) => {
                let neg = c.is_negative();
                let body = self.product(c.abs_num(), fs);
                if neg { (format!("-{}", body.0), SUM) } else { body }
            }
            Node::Pow(b, x) => {
                let b = self.expr(*b);
                let x = self.expr(*x);
                let l = self.latex();
                if l {
                    (format!("{}^{{{}}}", paren(b, ATOM, l), x.0), POWER)
                } else {
                    (format!("{}^{}", paren(b, ATOM, l), paren(x, ATOM, l)), POWER)
                }
            }
            Node::Fn(f, a) => {
                let a = self.expr(*a);
                if self.latex() {
                    let name = match f.name() {
                        "asin" => "\\arcsin".to_string(),
                        "acos" => "\\arccos".to_string(),
                        "atan" => "\\arctan".to_string(),
                        n => format!("\\{n}"),
                    };
                    (format!("{name}\\left({}\\right)", a.0), ATOM)
                } else {
                    (format!("{}({})", f.name(), a.0), ATOM)
                }
            }
            Node::Atan2(y, x) => {
                let y = self.expr(*y).0;
                let x = self.expr(*x).0;
                if self.latex() {
                    (format!("\\operatorname{{atan2}}\\left({y}, {x}\\right)"), ATOM)
                } else {
                    (format!("atan2({y}, {x})"), ATOM)
                }
            }
        }
    }

    /// A positive coefficient times a term, for use inside a sum.
    fn term(&mut self, c: Num, t: ExprId) -> String {
        let body = self.expr(t);
        if c.is_one() {
            return paren(body, PRODUCT, self.latex());
        }
        let cs = self.num(c).0;
        let sep = if self.latex() { " " } else { "*" };
        format!("{cs}{sep}{}", paren(body, PRODUCT, self.latex()))
    }

    fn factor(&mut self, b: ExprId, k: Num) -> String {
        let base = self.expr(b);
        let l = self.latex();
        if k.is_one() {
            return paren(base, POWER, l);
        }
        if k == Num::rat(1, 2) {
            return if l { format!("\\sqrt{{{}}}", base.0) } else { format!("sqrt({})", base.0) };
        }
        let ks = match k {
            Num::Rat(n, 1) => n.to_string(),
            _ => {
                let s = self.num(k);
                if l { s.0 } else { format!("({})", s.0) }
            }
        };
        if l { format!("{}^{{{ks}}}", paren(base, ATOM, l)) } else { format!("{}^{ks}", paren(base, ATOM, l)) }
    }

    fn product(&mut self, c: Num, fs: &[(ExprId, Num)]) -> (String, u8) {
        let l = self.latex();
        let sep = if l { " " } else { "*" };
        let mut num: Vec<String> = Vec::new();
        let mut den: Vec<String> = Vec::new();
        let (cn, cd) = match c {
            Num::Rat(n, d) => (Num::int(n), d),
            f => (f, 1),
        };
        if !cn.is_one() {
            num.push(self.num(cn).0);
        }
        if cd != 1 {
            den.push(cd.to_string());
        }
        for &(b, k) in fs {
            if k.is_negative() {
                den.push(self.factor(b, k.neg()));
            } else {
                num.push(self.factor(b, k));
            }
        }
        if den.is_empty() {
            return (num.join(sep), PRODUCT);
        }
        let n = if num.is_empty() { "1".to_string() } else { num.join(sep) };
        if l {
            (format!("\\frac{{{n}}}{{{}}}", den.join(sep)), ATOM)
        } else {
            let d = if den.len() == 1 { den[0].clone() } else { format!("({})", den.join(sep)) };
            (format!("{n}/{d}"), PRODUCT)
        }
    }
}

trait AbsNum {
    fn abs_num(self) -> Num;
}
impl AbsNum for Num {
    fn abs_num(self) -> Num {
        if self.is_negative() { self.neg() } else { self }
    }
}

const GREEK: [&str; 24] = [
    "alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota", "kappa", "lambda", "mu", "nu", "xi",
    "omicron", "pi", "rho", "sigma", "tau", "upsilon", "phi", "chi", "psi", "omega",
];

/// LaTeX for a symbol name: `der(x)` → `\dot{x}`, `psi[1,2]` → `\psi_{1,2}`,
/// `th1` → `th_{1}`, `c_cart` → `c_{cart}`, Greek names → Greek letters.
pub fn latex_name(name: &str) -> String {
    if let Some(inner) = name.strip_prefix("der(").and_then(|s| s.strip_suffix(')')) {
        if let Some(inner2) = inner.strip_prefix("der(").and_then(|s| s.strip_suffix(')')) {
            return format!("\\ddot{{{}}}", latex_name(inner2));
        }
        return format!("\\dot{{{}}}", latex_name(inner));
    }
    let (base, sub) = match name.find('[') {
        Some(i) => (&name[..i], Some(name[i + 1..].trim_end_matches(']').to_string())),
        None => (name, None),
    };
    let (base, mut subs) = match base.split_once('_') {
        Some((b, s)) => (b.to_string(), vec![s.to_string()]),
        None => {
            let digits = base.trim_start_matches(|c: char| !c.is_ascii_digit());
            let stem = &base[..base.len() - digits.len()];
            if !digits.is_empty() && !stem.is_empty() && digits.chars().all(|c| c.is_ascii_digit()) {
                (stem.to_string(), vec![digits.to_string()])
            } else {
                (base.to_string(), vec![])
            }
        }
    };
    subs.extend(sub);
    let mut out = String::new();
    let lower = base.to_ascii_lowercase();
    if GREEK.contains(&lower.as_str()) {
        let g = if base.chars().next().is_some_and(|c| c.is_uppercase()) {
            let mut c = lower.chars();
            let first = c.next().map(|f| f.to_ascii_uppercase()).unwrap_or('X');
            format!("\\{first}{}", c.as_str())
        } else {
            format!("\\{lower}")
        };
        out.push_str(&g);
    } else if base.len() > 1 {
        let _ = write!(out, "\\mathrm{{{base}}}");
    } else {
        out.push_str(&base);
    }
    if !subs.is_empty() {
        let _ = write!(out, "_{{{}}}", subs.join(","));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algebra::expr::{Func, SymKind};

    #[test]
    fn text_round_shapes() {
        let mut p = Pool::new();
        let x = p.symbol_expr("x", SymKind::Free(0));
        let y = p.symbol_expr("y", SymKind::Free(1));
        let s = p.func(Func::Sin, x);
        let x2 = p.powi(x, 2);
        let half = p.num(Num::rat(1, 2));
        let a = p.mul(&[half, x2, y]);
        let b = p.sub(a, s);
        assert_eq!(text(&p, b), "-sin(x) + 1/2*x^2*y");
        let d = p.div(x, y);
        assert_eq!(text(&p, d), "x/y");
        assert_eq!(latex(&p, d), "\\frac{x}{y}");
        let r = p.sqrt(y);
        assert_eq!(latex(&p, r), "\\sqrt{y}");
    }

    #[test]
    fn latex_names() {
        assert_eq!(latex_name("psi[1]"), "\\psi_{1}");
        assert_eq!(latex_name("der(th)"), "\\dot{\\mathrm{th}}");
        assert_eq!(latex_name("der(theta)"), "\\dot{\\theta}");
        assert_eq!(latex_name("m1"), "m_{1}");
        assert_eq!(latex_name("c_cart"), "c_{cart}");
        assert_eq!(latex_name("Phi[0,1]"), "\\Phi_{0,1}");
    }
}
