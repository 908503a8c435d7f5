//! A straight-line program ("tape"): each operation writes one slot from
//! earlier slots, symbol values and constants; the symbolic engine builds
//! it from the common-subexpression-eliminated equations
//! (`eom_symbolic::lower::tape`), the interpreter and the FMUs evaluate it, and so
//! do generated functions too large to compile well (a model's Jacobians:
//! `eom_symbolic::emit`), which carry it as text.

use crate::func::Func;
use crate::num::Num;
pub use crate::power::pow_num;

/// Names one symbol: an index into the symbol values a tape is evaluated
/// with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SymId(pub u32);

/// One operation; operands are earlier slots.
#[derive(Clone, Debug, PartialEq)]
pub enum Op {
    /// A constant.
    Const(f64),
    /// The value of a symbol.
    Sym(SymId),
    /// `c0 + Σ cᵢ xᵢ`.
    Add(f64, Vec<(f64, usize)>),
    /// `c Π xᵢ^kᵢ`.
    Mul(f64, Vec<(usize, Num)>),
    /// `x^y`.
    Pow(usize, usize),
    /// `f(x)`.
    Fn(Func, usize),
    /// `atan2(y, x)`.
    Atan2(usize, usize),
}

impl Op {
    /// The slots this operation reads.
    pub fn operands(&self) -> Vec<usize> {
        match self {
            Op::Const(_) | Op::Sym(_) => Vec::new(),
            Op::Add(_, ts) => ts.iter().map(|&(_, x)| x).collect(),
            Op::Mul(_, fs) => fs.iter().map(|&(x, _)| x).collect(),
            Op::Pow(a, b) | Op::Atan2(a, b) => vec![*a, *b],
            Op::Fn(_, a) => vec![*a],
        }
    }
}

/// A straight-line program computing several expressions.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tape {
    /// Operations in evaluation order; operation `i` writes slot `i`.
    pub ops: Vec<Op>,
    /// The slot holding each requested expression.
    pub outputs: Vec<usize>,
}

impl Tape {
    /// The operations of `order` (slots of this tape, each operation after
    /// its operands, no slot twice), in that order, every slot renumbered;
    /// an operation left out must not be an operand or an output of the
    /// ones kept.
    pub fn reordered(&self, order: &[usize]) -> Tape {
        let mut slot = vec![usize::MAX; self.ops.len()];
        for (k, &i) in order.iter().enumerate() {
            slot[i] = k;
        }
        let s = |x: &usize| slot[*x];
        let ops = order
            .iter()
            .map(|&i| match &self.ops[i] {
                Op::Const(c) => Op::Const(*c),
                Op::Sym(y) => Op::Sym(*y),
                Op::Add(c, ts) => Op::Add(*c, ts.iter().map(|(k, x)| (*k, s(x))).collect()),
                Op::Mul(c, fs) => Op::Mul(*c, fs.iter().map(|(x, k)| (s(x), *k)).collect()),
                Op::Pow(a, b) => Op::Pow(s(a), s(b)),
                Op::Fn(f, a) => Op::Fn(*f, s(a)),
                Op::Atan2(a, b) => Op::Atan2(s(a), s(b)),
            })
            .collect();
        Tape { ops, outputs: self.outputs.iter().map(s).collect() }
    }

    /// Number of arithmetic operations (constants and symbol loads excluded):
    /// the node count after common-subexpression elimination.
    pub fn op_count(&self) -> usize {
        self.ops.iter().filter(|o| !matches!(o, Op::Const(_) | Op::Sym(_))).count()
    }
}

/// Text form of a tape: what an FMU carries in `resources/` (see
/// [`Tape::to_text`]).
pub const TEXT_HEADER: &str = "eom-tape 1";

/// Most operations a tape read from text may have (the 4 × 6 × 2
/// launcher's Jacobians, the largest tape eom writes, have about 10⁵).
pub const MAX_OPS: usize = 10_000_000;

impl Tape {
    /// The tape as text, one operation a line after the header
    /// [`TEXT_HEADER`], then `out` with the output slots. Each line is a
    /// letter and its fields: `c VALUE` constant, `s ID` symbol, `a C0 (K SLOT)*`
    /// sum, `m C (SLOT EXP)*` product (exponent `N` or `N/D` exact, else a
    /// float), `p BASE EXP` power, `f NAME SLOT` function, `t Y X` atan2.
    /// Floats are written so that they read back bit for bit.
    pub fn to_text(&self) -> String {
        use std::fmt::Write;
        let mut s = String::with_capacity(self.ops.len() * 16);
        s.push_str(TEXT_HEADER);
        s.push('\n');
        for op in &self.ops {
            match op {
                Op::Const(c) => writeln!(s, "c {c:?}"),
                Op::Sym(y) => writeln!(s, "s {}", y.0),
                Op::Add(c, ts) => write!(s, "a {c:?}")
                    .and_then(|_| ts.iter().try_for_each(|(k, i)| write!(s, " {k:?} {i}")))
                    .and_then(|_| writeln!(s)),
                Op::Mul(c, fs) => write!(s, "m {c:?}")
                    .and_then(|_| {
                        fs.iter().try_for_each(|(i, k)| match k {
                            Num::Rat(n, 1) => write!(s, " {i} {n}"),
                            Num::Rat(n, d) => write!(s, " {i} {n}/{d}"),
                            Num::Float(x) => write!(s, " {i} {x:?}"),
                        })
                    })
                    .and_then(|_| writeln!(s)),
                Op::Pow(a, b) => writeln!(s, "p {a} {b}"),
                Op::Fn(f, a) => writeln!(s, "f {} {a}", f.name()),
                Op::Atan2(a, b) => writeln!(s, "t {a} {b}"),
            }
            .expect("writing to a String");
        }
        s.push_str("out");
        for o in &self.outputs {
            s.push(' ');
            s.push_str(&o.to_string());
        }
        s.push('\n');
        s
    }

    /// Reads [`Tape::to_text`] back, checking that every operand is an
    /// earlier slot, every symbol below `n_symbols`, every constant finite,
    /// every exponent within 32-bit integers (or a finite float) and the
    /// size at most [`MAX_OPS`]: a tape read from a file (an FMU's
    /// resources, which anyone can edit) is valid before it is laid out,
    /// interpreted or compiled. An error names the line (1-based) and what
    /// is wrong.
    pub fn from_text(text: &str, n_symbols: usize) -> Result<Tape, String> {
        let mut lines = text.lines().enumerate();
        match lines.next() {
            Some((_, h)) if h == TEXT_HEADER => {}
            _ => return Err(format!("line 1: expected the header `{TEXT_HEADER}`")),
        }
        let mut ops = Vec::new();
        for (n, line) in lines {
            let at = |m: String| format!("line {}: {m}", n + 1);
            let mut f = line.split_ascii_whitespace();
            let tag = f.next().ok_or_else(|| at("empty line".into()))?;
            let fields: Vec<&str> = f.collect();
            let here = ops.len();
            let slot = |t: &str| -> Result<usize, String> {
                match t.parse::<usize>() {
                    Ok(i) if i < here => Ok(i),
                    Ok(i) => Err(at(format!("slot {i} is not an earlier operation"))),
                    Err(_) => Err(at(format!("expected a slot number, found `{t}`"))),
                }
            };
            let float = |t: &str| -> Result<f64, String> {
                match t.parse::<f64>() {
                    Ok(x) if x.is_finite() => Ok(x),
                    Ok(x) => Err(at(format!("a constant must be finite, found `{x}`"))),
                    Err(_) => Err(at(format!("expected a number, found `{t}`"))),
                }
            };
            // exponents as generated code applies them: integers and the
            // parts of a rational within i32
            let int = |t: &str| -> Option<i128> { t.parse::<i32>().ok().map(i128::from) };
            if here >= MAX_OPS {
                return Err(at(format!("more than {MAX_OPS} operations")));
            }
            let arity = |k: usize| -> Result<(), String> {
                if fields.len() == k {
                    Ok(())
                } else {
                    Err(at(format!("`{tag}` takes {k} fields, found {}", fields.len())))
                }
            };
            let op = match tag {
                "out" => {
                    let outputs = fields.iter().map(|t| slot(t)).collect::<Result<Vec<_>, _>>()?;
                    return Ok(Tape { ops, outputs });
                }
                "c" => {
                    arity(1)?;
                    Op::Const(float(fields[0])?)
                }
                "s" => {
                    arity(1)?;
                    match fields[0].parse::<u32>() {
                        Ok(y) if (y as usize) < n_symbols => Op::Sym(SymId(y)),
                        _ => return Err(at(format!("`{}` is not a symbol below {n_symbols}", fields[0]))),
                    }
                }
                "a" | "m" if fields.is_empty() || fields.len().is_multiple_of(2) => {
                    return Err(at(format!("`{tag}` takes a coefficient and pairs")));
                }
                "a" => Op::Add(
                    float(fields[0])?,
                    fields[1..].chunks(2).map(|p| Ok((float(p[0])?, slot(p[1])?))).collect::<Result<_, String>>()?,
                ),
                "m" => Op::Mul(
                    float(fields[0])?,
                    fields[1..]
                        .chunks(2)
                        .map(|p| {
                            let k = match p[1].split_once('/') {
                                Some((a, b)) => match (int(a), int(b)) {
                                    (Some(a), Some(b)) if b > 0 => Num::rat(a, b),
                                    _ => {
                                        return Err(at(format!(
                                            "bad exponent `{}` (a ratio of 32-bit integers)",
                                            p[1]
                                        )));
                                    }
                                },
                                None => match int(p[1]) {
                                    Some(a) => Num::int(a),
                                    None if p[1].parse::<i128>().is_ok() => {
                                        return Err(at(format!("exponent `{}` out of the 32-bit range", p[1])));
                                    }
                                    None => Num::float(float(p[1])?),
                                },
                            };
                            Ok((slot(p[0])?, k))
                        })
                        .collect::<Result<_, String>>()?,
                ),
                "p" => {
                    arity(2)?;
                    Op::Pow(slot(fields[0])?, slot(fields[1])?)
                }
                "f" => {
                    arity(2)?;
                    let func =
                        Func::from_name(fields[0]).ok_or_else(|| at(format!("unknown function `{}`", fields[0])))?;
                    Op::Fn(func, slot(fields[1])?)
                }
                "t" => {
                    arity(2)?;
                    Op::Atan2(slot(fields[0])?, slot(fields[1])?)
                }
                other => return Err(at(format!("unknown operation `{other}`"))),
            };
            ops.push(op);
        }
        Err("the tape ends without its `out` line".into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tape from a file is valid before anything evaluates it: every
    /// non-finite constant, out-of-range exponent and forward operand is
    /// refused with its line.
    #[test]
    fn a_bad_tape_is_refused_with_its_line() {
        let cases = [
            ("eom-tape 1\nc inf\nout 0\n", "line 2: a constant must be finite"),
            ("eom-tape 1\nc NaN\nout 0\n", "line 2: a constant must be finite"),
            ("eom-tape 1\ns 0\na 1e999 1.0 0\nout 1\n", "line 3: a constant must be finite"),
            ("eom-tape 1\ns 0\nm 1.0 0 4294967298\nout 1\n", "line 3: exponent `4294967298` out of the 32-bit range"),
            ("eom-tape 1\ns 0\nm 1.0 0 1/0\nout 1\n", "line 3: bad exponent `1/0`"),
            ("eom-tape 1\ns 0\nm 1.0 0 -170141183460469231731687303715884105728/3\nout 1\n", "line 3: bad exponent"),
            ("eom-tape 1\ns 0\nm 1.0 0 nan\nout 1\n", "line 3: a constant must be finite"),
            ("eom-tape 1\ns 0\np 0 1\nout 1\n", "line 3: slot 1 is not an earlier operation"),
            ("eom-tape 1\ns 0\nout 3\n", "line 3: slot 3 is not an earlier operation"),
        ];
        for (text, want) in cases {
            let e = Tape::from_text(text, 1).err().unwrap_or_default();
            assert!(e.starts_with(want), "{text:?}: {e}");
        }
        // the forms that stay valid: rational and float exponents
        let t = Tape::from_text("eom-tape 1\ns 0\nm 2.5 0 -3/2 0 0.37\nout 1\n", 1).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(t.ops[1], Op::Mul(2.5, vec![(0, Num::rat(-3, 2)), (0, Num::float(0.37))]));
    }
}
