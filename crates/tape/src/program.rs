//! A tape laid out for evaluation: one flat instruction array, the sums'
//! terms and the products' factors each in one array of their own, exponents
//! classified once. [`Tape::program`] builds it; [`Program::eval`] is how
//! every tape is evaluated (the interpreter, the FMUs, the Jacobians that
//! generated code carries as a tape).
//!
//! A tape's `Op::Mul` holds its exponents as exact rationals (64 bytes a
//! factor with its slot, each classified again at every evaluation); here
//! a factor is 24 bytes and its power decided, which made the launcher's
//! Jacobian tape (11 437 operations, 30 645 operands) twice as fast to
//! evaluate: 180 → 90 µs (docs/notes/speed-history.md "Build times"); products of two
//! factors and sums of two unit terms as instructions of their own, 36 %
//! less again (docs/notes/speed-history.md "Shared partial sums").

use crate::func::Func;
use crate::num::Num;
use crate::power::Power;
use crate::tape::{Op, Tape};

/// One instruction; operands are earlier slots, a sum's terms and a
/// product's factors the next ones of their arrays, up to `end`.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Code {
    Const(f64),
    Sym(u32),
    Add {
        c: f64,
        end: u32,
    },
    Mul {
        c: f64,
        end: u32,
    },
    /// `x + y`, `x − y`, `x y`: the shapes of most of a tape's operations
    /// (of the launcher's Jacobians, 54 % are products of two factors and
    /// 16 % sums of two terms of unit coefficients), without a loop or an
    /// exponent to apply.
    Add2(u32, u32),
    Sub2(u32, u32),
    Mul2(u32, u32),
    Pow(u32, u32),
    Fn(Func, u32),
    Atan2(u32, u32),
}

/// A tape laid out for evaluation (see the module documentation).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Program {
    code: Vec<Code>,
    terms: Vec<(f64, u32)>,
    factors: Vec<(u32, Power)>,
    outputs: Vec<u32>,
}

/// `x + y` or `x − y` as one instruction, for a sum of two terms without a
/// constant whose coefficients are ±1, not both −1.
fn pair_sum(c: f64, ts: &[(f64, usize)]) -> Option<Code> {
    let &[(ka, a), (kb, b)] = ts else { return None };
    let (a, b) = (a as u32, b as u32);
    if c != 0.0 {
        None
    } else if ka == 1.0 && kb == 1.0 {
        Some(Code::Add2(a, b))
    } else if ka == 1.0 && kb == -1.0 {
        Some(Code::Sub2(a, b))
    } else if ka == -1.0 && kb == 1.0 {
        Some(Code::Sub2(b, a))
    } else {
        None
    }
}

impl Tape {
    /// The tape laid out for [`Program::eval`].
    pub fn program(&self) -> Program {
        let mut p = Program { outputs: self.outputs.iter().map(|&i| i as u32).collect(), ..Program::default() };
        for op in &self.ops {
            let code = match op {
                Op::Const(c) => Code::Const(*c),
                Op::Sym(s) => Code::Sym(s.0),
                Op::Add(c, ts) => pair_sum(*c, ts).unwrap_or_else(|| {
                    p.terms.extend(ts.iter().map(|&(k, i)| (k, i as u32)));
                    Code::Add { c: *c, end: p.terms.len() as u32 }
                }),
                Op::Mul(c, fs) if *c == 1.0 && fs.len() == 2 && fs.iter().all(|f| f.1 == Num::int(1)) => {
                    Code::Mul2(fs[0].0 as u32, fs[1].0 as u32)
                }
                Op::Mul(c, fs) => {
                    p.factors.extend(fs.iter().map(|&(i, k)| (i as u32, Power::of(k))));
                    Code::Mul { c: *c, end: p.factors.len() as u32 }
                }
                Op::Pow(a, b) => Code::Pow(*a as u32, *b as u32),
                Op::Fn(f, a) => Code::Fn(*f, *a as u32),
                Op::Atan2(a, b) => Code::Atan2(*a as u32, *b as u32),
            };
            p.code.push(code);
        }
        p
    }

    /// Evaluates the tape with symbol values `syms` (indexed by symbol id),
    /// using `work` as scratch, and returns the outputs in order: a
    /// one-off [`Tape::program`] and [`Program::eval`]; what evaluates a
    /// tape often keeps the program.
    pub fn eval(&self, syms: &[f64], work: &mut Vec<f64>) -> Vec<f64> {
        self.program().eval(syms, work)
    }
}

/// A sum `c + Σ k x` as every engine evaluates it: left to right from the
/// first term where `c = 0` (else from `c`), a term of coefficient 1 added,
/// of −1 subtracted, any other `+ k·x` (each exactly the `+ k·x` it
/// stands for, but for the sign of a zero sum).
pub fn sum(c: f64, terms: &[(f64, u32)], x: impl Fn(u32) -> f64) -> f64 {
    let term = |k: f64, v: f64| {
        if k == 1.0 {
            v
        } else if k == -1.0 {
            -v
        } else {
            k * v
        }
    };
    let (mut acc, rest) = match terms.split_first() {
        Some((&(k, i), rest)) if c == 0.0 => (term(k, x(i)), rest),
        _ => (c, terms),
    };
    for &(k, i) in rest {
        let v = x(i);
        acc = if k == 1.0 {
            acc + v
        } else if k == -1.0 {
            acc - v
        } else {
            acc + k * v
        };
    }
    acc
}

/// A product `c Π x^p` as every engine evaluates it: left to right from
/// the first factor where `c = 1` (else from `c`).
pub fn product(c: f64, factors: &[(u32, Power)], x: impl Fn(u32) -> f64) -> f64 {
    let (mut acc, rest) = match factors.split_first() {
        Some((&(i, p), rest)) if c == 1.0 => (p.apply(x(i)), rest),
        _ => (c, factors),
    };
    for &(i, p) in rest {
        acc *= p.apply(x(i));
    }
    acc
}

/// One instruction of a [`Program`], as [`Program::instructions`] gives it
/// to another evaluator (the JIT): what it computes, and in which order,
/// is what [`Program::eval`] computes. Operands are earlier slots.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Instr<'a> {
    /// A constant.
    Const(f64),
    /// Symbol value `syms[i]`.
    Sym(u32),
    /// `c + Σ k x` folded left to right as [`sum`] does.
    Add {
        /// The constant.
        c: f64,
        /// The terms `(k, slot)`.
        terms: &'a [(f64, u32)],
    },
    /// `c Π x^p` folded left to right as [`product`] does.
    Mul {
        /// The coefficient.
        c: f64,
        /// The factors `(slot, power)`.
        factors: &'a [(u32, Power)],
    },
    /// `x + y`.
    Add2(u32, u32),
    /// `x − y`.
    Sub2(u32, u32),
    /// `x y`.
    Mul2(u32, u32),
    /// `x.powf(y)`.
    Pow(u32, u32),
    /// `f(x)` ([`Func::apply`]).
    Fn(Func, u32),
    /// `y.atan2(x)` of slots `(y, x)`.
    Atan2(u32, u32),
}

/// An evaluator of a tape: the [`Program`] (interpreted) or its compiled
/// form (the JIT, `eom-jit`), interchangeable behind [`crate::Program`]'s
/// users (the runtime's `TapeModel`).
pub trait Evaluate: Send + Sync + std::fmt::Debug {
    /// Evaluates with symbol values `syms` (indexed by symbol id, at least
    /// [`Evaluate::symbols`] of them), writing the outputs in order into
    /// `out` ([`Evaluate::outputs`] of them); `work` is scratch (resized as
    /// needed).
    fn eval_into(&self, syms: &[f64], work: &mut Vec<f64>, out: &mut [f64]);
    /// Number of outputs.
    fn outputs(&self) -> usize;
    /// Number of symbol values read (one past the largest symbol id).
    fn symbols(&self) -> usize;
    /// The engine's name: `"interpreter"` or `"jit"`.
    fn engine(&self) -> &'static str;
}

impl Program {
    /// The instructions in evaluation order (instruction `i` writes slot
    /// `i`).
    pub fn instructions(&self) -> impl Iterator<Item = Instr<'_>> {
        let (mut t, mut f) = (0usize, 0usize);
        self.code.iter().map(move |code| match *code {
            Code::Const(c) => Instr::Const(c),
            Code::Sym(s) => Instr::Sym(s),
            Code::Add { c, end } => {
                let terms = &self.terms[t..end as usize];
                t = end as usize;
                Instr::Add { c, terms }
            }
            Code::Mul { c, end } => {
                let factors = &self.factors[f..end as usize];
                f = end as usize;
                Instr::Mul { c, factors }
            }
            Code::Add2(a, b) => Instr::Add2(a, b),
            Code::Sub2(a, b) => Instr::Sub2(a, b),
            Code::Mul2(a, b) => Instr::Mul2(a, b),
            Code::Pow(a, b) => Instr::Pow(a, b),
            Code::Fn(func, a) => Instr::Fn(func, a),
            Code::Atan2(a, b) => Instr::Atan2(a, b),
        })
    }

    /// Number of instructions (slots).
    pub fn len(&self) -> usize {
        self.code.len()
    }

    /// Whether it has no instruction.
    pub fn is_empty(&self) -> bool {
        self.code.is_empty()
    }

    /// The slot of each output, in order.
    pub fn output_slots(&self) -> &[u32] {
        &self.outputs
    }

    /// One past the largest symbol id read.
    pub fn symbol_count(&self) -> usize {
        self.code
            .iter()
            .filter_map(|c| if let Code::Sym(s) = c { Some(*s as usize + 1) } else { None })
            .max()
            .unwrap_or(0)
    }

    /// Evaluates with symbol values `syms` (indexed by symbol id), using
    /// `work` as scratch; returns the outputs in order.
    pub fn eval(&self, syms: &[f64], work: &mut Vec<f64>) -> Vec<f64> {
        let mut out = vec![0.0; self.outputs.len()];
        self.run(syms, work);
        for (o, &i) in out.iter_mut().zip(&self.outputs) {
            *o = work[i as usize];
        }
        out
    }

    /// Every slot's value into `work` (cleared first).
    fn run(&self, syms: &[f64], work: &mut Vec<f64>) {
        work.clear();
        work.reserve(self.code.len());
        let (mut t, mut f) = (0, 0);
        for code in &self.code {
            let v = match *code {
                Code::Const(c) => c,
                Code::Sym(s) => syms[s as usize],
                Code::Add { c, end } => {
                    let end = end as usize;
                    let v = sum(c, &self.terms[t..end], |i| work[i as usize]);
                    t = end;
                    v
                }
                Code::Mul { c, end } => {
                    let end = end as usize;
                    let v = product(c, &self.factors[f..end], |i| work[i as usize]);
                    f = end;
                    v
                }
                Code::Add2(a, b) => work[a as usize] + work[b as usize],
                Code::Sub2(a, b) => work[a as usize] - work[b as usize],
                Code::Mul2(a, b) => work[a as usize] * work[b as usize],
                Code::Pow(a, b) => work[a as usize].powf(work[b as usize]),
                Code::Fn(func, a) => func.apply(work[a as usize]),
                Code::Atan2(a, b) => work[a as usize].atan2(work[b as usize]),
            };
            work.push(v);
        }
    }
}

impl Evaluate for Program {
    fn eval_into(&self, syms: &[f64], work: &mut Vec<f64>, out: &mut [f64]) {
        self.run(syms, work);
        for (o, &i) in out.iter_mut().zip(&self.outputs) {
            *o = work[i as usize];
        }
    }
    fn outputs(&self) -> usize {
        self.outputs.len()
    }
    fn symbols(&self) -> usize {
        self.symbol_count()
    }
    fn engine(&self) -> &'static str {
        "interpreter"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_operand_shapes_are_the_general_arithmetic() {
        // x + y, x − y, −x + y, −x − y, x y, and the general forms beside
        // them (a constant, a coefficient, an exponent), at values where
        // every result is exact
        use crate::tape::SymId;
        let one = Num::int(1);
        let ops = vec![
            Op::Sym(SymId(0)),
            Op::Sym(SymId(1)),
            Op::Add(0.0, vec![(1.0, 0), (1.0, 1)]),
            Op::Add(0.0, vec![(1.0, 0), (-1.0, 1)]),
            Op::Add(0.0, vec![(-1.0, 0), (1.0, 1)]),
            Op::Add(0.0, vec![(-1.0, 0), (-1.0, 1)]),
            Op::Mul(1.0, vec![(0, one), (1, one)]),
            Op::Add(0.5, vec![(1.0, 0), (1.0, 1)]),
            Op::Add(0.0, vec![(3.0, 0), (1.0, 1)]),
            Op::Mul(2.0, vec![(0, one), (1, one)]),
            Op::Mul(1.0, vec![(0, Num::int(2)), (1, one)]),
            Op::Mul(1.0, vec![(2, one), (3, one)]),
        ];
        let tape = Tape { outputs: (2..ops.len()).collect(), ops };
        let p = tape.program();
        let shapes = p.code.iter().filter(|c| matches!(c, Code::Add2(..) | Code::Sub2(..) | Code::Mul2(..))).count();
        assert_eq!(shapes, 5, "{:?}", p.code);
        let (x, y) = (1.5, -0.25);
        let want =
            [x + y, x - y, y - x, -x - y, x * y, 0.5 + x + y, 3.0 * x + y, 2.0 * x * y, x * x * y, (x + y) * (x - y)];
        assert_eq!(p.eval(&[x, y], &mut Vec::new()), want);
    }

    #[test]
    fn powers_are_those_of_powf() {
        // against libm's `powf` of the exponent's value: `powi`, `sqrt` and
        // the products differ from it by a few rounding errors at most
        let ks = [Num::int(1), Num::int(2), Num::int(-1), Num::int(3), Num::int(-4), Num::rat(1, 2), Num::rat(-1, 2)];
        let more = [Num::rat(3, 2), Num::rat(-5, 2), Num::rat(1, 3), Num::float(0.37)];
        for k in ks.into_iter().chain(more) {
            for x in [0.3f64, 1.7, 12.5] {
                let (got, want) = (Power::of(k).apply(x), x.powf(k.to_f64()));
                assert!((got - want).abs() <= 8.0 * f64::EPSILON * want.abs(), "{k:?} at {x}: {got} vs {want}");
            }
        }
        // the exact cases exactly
        assert_eq!(Power::of(Num::int(1)), Power::One);
        assert_eq!(Power::of(Num::int(2)).apply(1.7), 1.7 * 1.7);
        assert_eq!(Power::of(Num::rat(1, 2)).apply(12.5), 12.5f64.sqrt());
    }
}
