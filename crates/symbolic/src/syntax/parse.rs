//! The parser of the model language (see `docs/model-language.md`).
//!
//! Recursive descent over [`crate::syntax::lex`] tokens. A syntax error is recorded
//! and the parser skips to the end of the item (`;` or the block's closing
//! brace) to go on, so one run reports the syntax errors of every item.
//!
//! Precedence, loosest first: `+ -`, `* /`, unary `-`, `^` (right
//! associative, binding tighter than unary minus: `-x^2 = -(x^2)`), then
//! postfix `.x` components.
//!
//! Work is bounded: an expression nests at most [`MAX_NESTING`] levels
//! (parentheses, calls, unary signs, powers, components), so the recursion
//! of the parser and of everything that walks the syntax tree stays within
//! the stack; a chain `a + b - c ...` of any length is one level (a flat
//! [`Expr::Chain`]); and error recovery always advances.

use crate::error::{Errors, Loc};
use crate::num::Num;
use crate::syntax::ast::*;
use crate::syntax::lex::{Tok, Token, lex_text, lex_tokens};
use proc_macro2::TokenStream;

/// Parses a model file's text.
pub fn parse_text(src: &str) -> Result<Model, Errors> {
    let mut errors = Errors::default();
    let tokens = lex_text(src, &mut errors);
    Parser { t: tokens, i: 0, depth: 0, errors }.model()
}

/// Parses the tokens of an inline `eom::model! { model X { ... } }`.
pub fn parse_tokens(ts: TokenStream) -> Result<Model, Errors> {
    let mut errors = Errors::default();
    let tokens = lex_tokens(ts, &mut errors);
    Parser { t: tokens, i: 0, depth: 0, errors }.model()
}

/// Deepest nesting of an expression: parentheses, calls, indices, sums,
/// unary signs, powers and components each add a level. The bundled models
/// nest less than 20 levels; a deeper expression is an error at the token
/// that crosses the limit (split it with `let`).
pub const MAX_NESTING: usize = 256;

fn too_deep() -> String {
    format!(
        "expression nested deeper than {MAX_NESTING} levels (the limit of parentheses, calls, \
         signs, powers and components inside one another): split it with `let`"
    )
}

/// Marker: an error was recorded, recover.
struct Bail;
type P<T> = Result<T, Bail>;

struct Parser {
    t: Vec<Token>,
    i: usize,
    /// Current nesting of expressions (see [`MAX_NESTING`]).
    depth: usize,
    errors: Errors,
}

fn describe(t: &Tok) -> String {
    match t {
        Tok::Ident(s) => format!("`{s}`"),
        Tok::Number(s) => format!("number `{s}`"),
        Tok::Punct(c, _) => format!("`{c}`"),
        Tok::Open(c) | Tok::Close(c) => format!("`{c}`"),
        Tok::Eof => "end of input".to_string(),
    }
}

/// The keywords that begin a model item.
pub const KEYWORDS: [&str; 13] = [
    "small",
    "limits",
    "index",
    "parameters",
    "inputs",
    "coordinates",
    "quasi_velocities",
    "kinematics",
    "let",
    "kinetic",
    "potential",
    "dissipation",
    "forces",
];

impl Parser {
    fn peek(&self) -> &Tok {
        &self.t[self.i].tok
    }
    fn peek_at(&self, k: usize) -> &Tok {
        &self.t[(self.i + k).min(self.t.len() - 1)].tok
    }
    fn loc(&self) -> Loc {
        self.t[self.i].loc.clone()
    }
    fn bump(&mut self) -> Token {
        let t = self.t[self.i].clone();
        if self.i + 1 < self.t.len() {
            self.i += 1;
        }
        t
    }
    fn fail<T>(&mut self, msg: impl Into<String>) -> P<T> {
        let loc = self.loc();
        self.errors.push(&loc, msg);
        Err(Bail)
    }
    fn expected<T>(&mut self, what: &str) -> P<T> {
        let found = describe(self.peek());
        self.fail(format!("expected {what}, found {found}"))
    }
    fn is_punct(&self, c: char) -> bool {
        matches!(self.peek(), Tok::Punct(p, _) if *p == c)
    }
    fn eat_punct(&mut self, c: char) -> bool {
        if self.is_punct(c) {
            self.bump();
            true
        } else {
            false
        }
    }
    fn punct(&mut self, c: char) -> P<()> {
        if self.eat_punct(c) { Ok(()) } else { self.expected(&format!("`{c}`")) }
    }
    fn open(&mut self, c: char) -> P<Loc> {
        if *self.peek() == Tok::Open(c) { Ok(self.bump().loc) } else { self.expected(&format!("`{c}`")) }
    }
    fn close(&mut self, c: char) -> P<()> {
        if *self.peek() == Tok::Close(c) {
            self.bump();
            Ok(())
        } else {
            self.expected(&format!("`{c}`"))
        }
    }
    fn is_ident(&self, s: &str) -> bool {
        matches!(self.peek(), Tok::Ident(x) if x == s)
    }
    fn name(&mut self, what: &str) -> P<Name> {
        match self.peek().clone() {
            Tok::Ident(s) => {
                let loc = self.bump().loc;
                Ok(Name { text: s, loc })
            }
            _ => self.expected(what),
        }
    }

    /// Runs `f` one nesting level deeper, or fails at the current token
    /// beyond [`MAX_NESTING`].
    fn nested<T>(&mut self, f: impl FnOnce(&mut Parser) -> P<T>) -> P<T> {
        if self.depth >= MAX_NESTING {
            return self.fail(too_deep());
        }
        self.depth += 1;
        let r = f(self);
        self.depth -= 1;
        r
    }

    /// Skips to just after the next `;` at this nesting depth, or to (not
    /// past) the closing delimiter of the enclosing block.
    fn recover(&mut self) {
        let mut depth = 0i32;
        loop {
            match self.peek() {
                Tok::Eof => return,
                Tok::Open(_) => depth += 1,
                // A stray `)` or `]` (the rest of an expression that was
                // abandoned inside its parentheses) is skipped; only a `}`
                // closes the enclosing block.
                Tok::Close(c) if depth == 0 && *c != '}' => {}
                Tok::Close(_) => {
                    if depth == 0 {
                        return;
                    }
                    depth -= 1;
                    if depth == 0 && self.at_item_boundary_after_close() {
                        self.bump();
                        return;
                    }
                }
                Tok::Punct(';', _) if depth == 0 => {
                    self.bump();
                    return;
                }
                Tok::Ident(k) if depth == 0 && KEYWORDS.contains(&k.as_str()) && self.i > 0 => {
                    // A keyword at item level starts the next item.
                    if matches!(self.t[self.i - 1].tok, Tok::Punct(';', _) | Tok::Close('}')) {
                        return;
                    }
                }
                _ => {}
            }
            self.bump();
        }
    }

    fn at_item_boundary_after_close(&self) -> bool {
        matches!(self.peek(), Tok::Close('}'))
    }

    fn model(mut self) -> Result<Model, Errors> {
        let mut m = Model::default();
        if !self.is_ident("model") {
            let _ = self.expected::<()>("`model NAME { ... }`");
            return Err(self.errors);
        }
        self.bump();
        match self.name("the model's name") {
            Ok(n) => m.name = Some(n),
            Err(Bail) => return Err(self.errors),
        }
        if self.open('{').is_err() {
            return Err(self.errors);
        }
        while !matches!(self.peek(), Tok::Close('}') | Tok::Eof) {
            let start = self.i;
            if self.item(&mut m).is_err() {
                self.recover();
            }
            if self.i == start {
                self.bump();
            }
        }
        m.end = Some(self.loc());
        if self.close('}').is_ok() && *self.peek() != Tok::Eof {
            let _ = self.expected::<()>("end of input after the model's closing `}`");
        }
        self.errors.finish(m)
    }

    fn item(&mut self, m: &mut Model) -> P<()> {
        let kw = match self.peek().clone() {
            Tok::Ident(k) => k,
            _ => {
                return self.expected("a model item (`parameters`, `coordinates`, `let`, `kinetic`, ...)");
            }
        };
        let loc = self.loc();
        match kw.as_str() {
            "index" => {
                self.bump();
                let name = self.name("an index name")?;
                if !self.is_ident("in") {
                    return self.expected("`in`");
                }
                self.bump();
                let lo = self.integer()?;
                if !(self.eat_punct('.') && self.eat_punct('.')) {
                    return self.expected("`..` of an index range (`index k in 0..3;`)");
                }
                let hi = self.integer()?;
                self.punct(';')?;
                if hi < lo {
                    self.errors.push(&name.loc, format!("index `{}` has a reversed range {lo}..{hi}", name.text));
                }
                m.indices.push(Index { name, lo, hi });
            }
            "parameters" => {
                self.bump();
                m.parameters.extend(self.decls(true)?);
            }
            "inputs" => {
                self.bump();
                m.inputs.extend(self.decls(false)?);
            }
            "coordinates" => {
                self.bump();
                m.coordinates.extend(self.decls(false)?);
            }
            "quasi_velocities" => {
                self.bump();
                let d = self.decls(false)?;
                if m.quasi_velocities.is_some() {
                    self.errors.push(&loc, "duplicate declaration: `quasi_velocities` block given twice");
                }
                m.quasi_velocities = Some((loc, d));
            }
            "kinematics" => {
                self.bump();
                let k = self.kinematics()?;
                if m.kinematics.is_some() {
                    self.errors.push(&loc, "duplicate declaration: `kinematics` block given twice");
                }
                m.kinematics = Some((loc, k));
            }
            "let" => {
                self.bump();
                let name = self.name("a name after `let`")?;
                let indices = if *self.peek() == Tok::Open('[') { self.index_names()? } else { vec![] };
                self.punct('=')?;
                let value = self.expr()?;
                self.punct(';')?;
                m.lets.push(Let { name, indices, value });
            }
            "kinetic" | "potential" | "dissipation" => {
                self.bump();
                self.punct('=')?;
                let e = self.expr()?;
                self.punct(';')?;
                let slot = match kw.as_str() {
                    "kinetic" => &mut m.kinetic,
                    "potential" => &mut m.potential,
                    _ => &mut m.dissipation,
                };
                if slot.is_some() {
                    self.errors.push(&loc, format!("duplicate declaration: `{kw}` given twice"));
                }
                *slot = Some((loc, e));
            }
            "forces" => {
                self.bump();
                m.forces_loc.get_or_insert(loc);
                self.open('{')?;
                while *self.peek() != Tok::Close('}') {
                    let target = self.name("a coordinate or quasi-velocity name")?;
                    let indices = if *self.peek() == Tok::Open('[') { self.index_exprs()? } else { vec![] };
                    self.punct(':')?;
                    let value = self.expr()?;
                    m.forces.push(Force { target, indices, value });
                    if !self.eat_punct(',') && !self.eat_punct(';') {
                        break;
                    }
                }
                self.close('}')?;
            }
            "small" => {
                self.bump();
                let mut order = 1usize;
                if *self.peek() == Tok::Open('(') {
                    self.bump();
                    let n = self.integer()?;
                    if !(1..=4).contains(&n) {
                        return self.fail(format!("the truncation order must be 1 to 4, found {n}"));
                    }
                    order = n as usize;
                    self.close(')')?;
                }
                self.open('{')?;
                let mut names = Vec::new();
                while *self.peek() != Tok::Close('}') {
                    names.push(self.name("a name of a coordinate, quasi-velocity, parameter or input")?);
                    if !self.eat_punct(',') {
                        break;
                    }
                }
                self.close('}')?;
                if m.small.is_some() {
                    self.errors.push(&loc, "duplicate declaration: `small` block given twice");
                }
                m.small = Some((loc, order, names));
            }
            "limits" => {
                self.bump();
                self.open('{')?;
                let mut entries = Vec::new();
                while *self.peek() != Tok::Close('}') {
                    let name = self.name("`nodes`, `depth`, `terms` or `coordinates`")?;
                    if !["nodes", "depth", "terms", "coordinates"].contains(&name.text.as_str()) {
                        self.errors.push(
                            &name.loc,
                            format!(
                                "unknown limit `{}`: expected `nodes`, `depth`, `terms` or `coordinates`",
                                name.text
                            ),
                        );
                    }
                    self.punct(':')?;
                    let at = self.loc();
                    let v = self.integer()?;
                    if v <= 0 {
                        self.errors.push(&at, format!("a limit must be a positive integer, found {v}"));
                    }
                    entries.push((name, v.max(0) as u64, at));
                    if !self.eat_punct(',') {
                        break;
                    }
                }
                self.close('}')?;
                if m.limits.is_some() {
                    self.errors.push(&loc, "duplicate declaration: `limits` block given twice");
                }
                m.limits = Some((loc, entries));
            }
            _ => {
                return self.fail(format!(
                    "unknown item `{kw}`: expected one of `index`, `parameters`, `inputs`, `coordinates`, \
                     `quasi_velocities`, `kinematics`, `let`, `kinetic`, `potential`, `dissipation`, `forces`, \
                     `small`, `limits`"
                ));
            }
        }
        Ok(())
    }

    fn integer(&mut self) -> P<i64> {
        let neg = self.eat_punct('-');
        match self.peek().clone() {
            Tok::Number(s) => match s.replace('_', "").parse::<i64>() {
                Ok(v) => {
                    self.bump();
                    Ok(if neg { -v } else { v })
                }
                Err(_) if s.chars().all(|c| c.is_ascii_digit() || c == '_') => {
                    self.fail(format!("integer `{s}` is out of range (at most {})", i64::MAX))
                }
                Err(_) => self.fail(format!("expected an integer, found `{s}`")),
            },
            _ => self.expected("an integer"),
        }
    }

    fn index_names(&mut self) -> P<Vec<Name>> {
        self.open('[')?;
        let mut v = vec![self.name("an index name")?];
        while self.eat_punct(',') {
            v.push(self.name("an index name")?);
        }
        self.close(']')?;
        Ok(v)
    }

    fn index_exprs(&mut self) -> P<Vec<Expr>> {
        self.open('[')?;
        let mut v = vec![self.expr()?];
        while self.eat_punct(',') {
            v.push(self.expr()?);
        }
        self.close(']')?;
        Ok(v)
    }

    fn decls(&mut self, params: bool) -> P<Vec<Decl>> {
        self.open('{')?;
        let mut out = Vec::new();
        while *self.peek() != Tok::Close('}') {
            let name = self.name("a name")?;
            let indices = if *self.peek() == Tok::Open('[') { self.index_names()? } else { vec![] };
            let mut varying = None;
            if *self.peek() == Tok::Open('(') {
                if !params {
                    return self.fail("only parameters can be time-varying: `(t)` is not allowed here");
                }
                self.bump();
                if !self.is_ident("t") {
                    return self.expected("`t` (a time-varying parameter is declared `L(t)` or `L(t, 2)`)");
                }
                self.bump();
                let mut order = 1u8;
                if self.eat_punct(',') {
                    let n = self.integer()?;
                    if !(1..=4).contains(&n) {
                        return self.fail(format!("the declared rate order must be 1 to 4, found {n}"));
                    }
                    order = n as u8;
                }
                self.close(')')?;
                varying = Some(order);
            }
            out.push(Decl { name, indices, varying });
            if !self.eat_punct(',') {
                break;
            }
        }
        self.close('}')?;
        Ok(out)
    }

    fn kinematics(&mut self) -> P<Vec<Kinematic>> {
        self.open('{')?;
        let mut out = Vec::new();
        while !matches!(self.peek(), Tok::Close('}') | Tok::Eof) {
            let start = self.i;
            match self.kinematic() {
                Ok(k) => out.push(k),
                Err(Bail) => {
                    self.recover();
                    if self.i == start {
                        self.bump();
                    }
                }
            }
        }
        self.close('}')?;
        Ok(out)
    }

    fn kinematic(&mut self) -> P<Kinematic> {
        if !self.is_ident("der") {
            return self.expected("`der(coordinate) = ...;`");
        }
        let loc = self.bump().loc;
        self.open('(')?;
        let lhs = self.expr()?;
        self.close(')')?;
        self.punct('=')?;
        let rhs = self.expr()?;
        self.punct(';')?;
        Ok(Kinematic { lhs, loc, rhs })
    }

    /// expr := term (('+' | '-') term)*, one level deeper than its context.
    fn expr(&mut self) -> P<Expr> {
        self.nested(|p| p.chain(&[('+', BinOp::Add), ('-', BinOp::Sub)], Parser::product))
    }

    /// term := unary (('*' | '/') unary)*
    fn product(&mut self) -> P<Expr> {
        self.chain(&[('*', BinOp::Mul), ('/', BinOp::Div)], Parser::unary)
    }

    /// `operand (op operand)*` for the operators `ops`, as a flat chain.
    fn chain(&mut self, ops: &[(char, BinOp)], operand: fn(&mut Parser) -> P<Expr>) -> P<Expr> {
        let first = operand(self)?;
        let mut rest = Vec::new();
        loop {
            let op = match self.peek() {
                Tok::Punct(c, _) => ops.iter().find(|(o, _)| o == c).map(|&(_, op)| op),
                _ => None,
            };
            let Some(op) = op else { break };
            let loc = self.bump().loc;
            rest.push((op, loc, operand(self)?));
        }
        Ok(if rest.is_empty() { first } else { Expr::Chain(Box::new(first), rest) })
    }

    fn unary(&mut self) -> P<Expr> {
        if self.is_punct('-') {
            let loc = self.bump().loc;
            let e = self.nested(Parser::unary)?;
            return Ok(Expr::Neg(Box::new(e), loc));
        }
        if self.is_punct('+') {
            self.bump();
            return self.nested(Parser::unary);
        }
        self.power()
    }

    fn power(&mut self) -> P<Expr> {
        let base = self.postfix()?;
        if self.is_punct('^') {
            let loc = self.bump().loc;
            let exp = self.nested(Parser::unary)?; // right-associative; allows x^-1
            return Ok(Expr::Pow(Box::new(base), Box::new(exp), loc));
        }
        Ok(base)
    }

    fn postfix(&mut self) -> P<Expr> {
        let mut e = self.primary()?;
        let mut levels = 0;
        while self.is_punct('.') && !matches!(self.peek_at(1), Tok::Punct('.', _)) {
            levels += 1;
            if self.depth + levels > MAX_NESTING {
                return self.fail(too_deep());
            }
            self.bump();
            let f = self.name("a component name (`x`, `y` or `z`)")?;
            e = Expr::Field(Box::new(e), f);
        }
        Ok(e)
    }

    fn sum_var(&mut self) -> P<SumVar> {
        let name = self.name("an index name")?;
        if !self.is_ident("in") {
            return Ok(SumVar { name, range: None });
        }
        self.bump();
        let lo = self.expr()?;
        self.punct('.')?;
        self.punct('.')?;
        let hi = self.expr()?;
        Ok(SumVar { name, range: Some((lo, hi)) })
    }

    fn primary(&mut self) -> P<Expr> {
        match self.peek().clone() {
            Tok::Number(s) => {
                let loc = self.bump().loc;
                match Num::parse_literal(&s) {
                    Some(Num::Float(x)) if !x.is_finite() => {
                        self.errors.push(&loc, format!("`{s}` overflows the range of f64 (about ±1.8e308)"));
                        Err(Bail)
                    }
                    Some(n) => Ok(Expr::Num(n, loc)),
                    None => {
                        self.errors.push(&loc, format!("`{s}` is not a decimal number"));
                        Err(Bail)
                    }
                }
            }
            Tok::Ident(s) => {
                let loc = self.bump().loc;
                let name = Name { text: s.clone(), loc };
                match self.peek() {
                    Tok::Open('(') if s == "sum" => {
                        self.bump();
                        let mut vars = vec![self.sum_var()?];
                        while self.eat_punct(',') {
                            vars.push(self.sum_var()?);
                        }
                        if !self.eat_punct(':') {
                            return self.expected("`:` after the summation indices (`sum(k: ...)`)");
                        }
                        let body = self.expr()?;
                        self.close(')')?;
                        Ok(Expr::Sum(name, vars, Box::new(body)))
                    }
                    Tok::Open('(') => {
                        self.bump();
                        let mut args = Vec::new();
                        if *self.peek() != Tok::Close(')') {
                            args.push(self.expr()?);
                            while self.eat_punct(',') {
                                args.push(self.expr()?);
                            }
                        }
                        self.close(')')?;
                        Ok(Expr::Call(name, args))
                    }
                    Tok::Open('[') => {
                        let idx = self.index_exprs()?;
                        Ok(Expr::Var(name, idx))
                    }
                    _ => Ok(Expr::Var(name, vec![])),
                }
            }
            Tok::Open('(') => {
                self.bump();
                let e = self.expr()?;
                self.close(')')?;
                Ok(e)
            }
            _ => self.expected("an expression"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_slosh_cart() {
        let src = "model SloshCart {
            index k in 0..3;
            parameters { m0, g, m[k], L[k], h[k], c[k], x0(t, 2) }
            inputs { F }
            coordinates { x, psi[k] }
            let bob[k] = vec(x + L[k]*sin(psi[k]), h[k] - L[k]*cos(psi[k]), 0);
            kinetic     = 1/2*m0*der(x)^2 + sum(k: 1/2*m[k]*norm2(der(bob[k])));
            potential   = sum(k: m[k]*g*bob[k].y);
            dissipation = sum(k: 1/2*c[k]*der(psi[k])^2);
            forces { x: F }
        }";
        let m = parse_text(src).map_err(|e| e.to_string()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(m.indices[0].hi, 3);
        assert_eq!(m.parameters.len(), 7);
        assert_eq!(m.parameters[6].varying, Some(2));
        assert_eq!(m.lets.len(), 1);
        assert!(m.kinetic.is_some() && m.potential.is_some() && m.dissipation.is_some());
        assert_eq!(m.forces.len(), 1);
    }

    #[test]
    fn unary_minus_binds_looser_than_power() {
        let m = parse_text("model A { coordinates { x } kinetic = -x^2; }").ok().unwrap_or_default();
        match m.kinetic.map(|k| k.1) {
            Some(Expr::Neg(inner, _)) => assert!(matches!(*inner, Expr::Pow(..))),
            other => panic!("unexpected {other:?}"),
        }
    }

    #[test]
    fn reports_errors_of_several_items() {
        let e = parse_text("model A {\n  coordinates { x }\n  kinetic = 1/2*;\n  potential = x +* 2;\n}").err();
        let e = e.map(|e| e.to_string()).unwrap_or_default();
        assert!(e.contains("3:17: expected an expression, found `;`"), "{e}");
        assert!(e.contains("4:18: expected an expression, found `*`"), "{e}");
    }

    /// A file cut off inside a `kinematics` block (issue 12: the parser
    /// looped at the end of input, adding an error each pass, until memory
    /// ran out) ends with one error per problem, at the end of input.
    #[test]
    fn a_file_cut_off_in_kinematics_ends_with_a_bounded_error() {
        for src in
            ["model X { kinematics {", "model X { kinematics { der(x) = ", "model X { kinematics { der(x) = y; der("]
        {
            let e = parse_text(src).err().map(|e| e.to_string()).unwrap_or_default();
            assert!(e.contains("end of input"), "{src}: {e}");
            assert!(e.lines().count() <= 3, "{src}: {e}");
        }
    }
}
