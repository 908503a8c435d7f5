//! Errors of model files, each with its position, collected so that one run
//! reports every mistake of a file it can find (in the manner of serde's
//! `Ctxt`).

use std::fmt;

/// Where an error points.
#[derive(Clone, Debug)]
pub enum Loc {
    /// Nowhere in particular (the model as a whole).
    None,
    /// A position in a model file: 1-based line and column (in characters).
    Text {
        /// Line, from 1.
        line: u32,
        /// Column, from 1.
        col: u32,
    },
    /// A token of an inline `eom::model! { ... }`.
    Span(proc_macro2::Span),
}

impl Loc {
    /// The span for the compiler, if the position came from tokens.
    pub fn span(&self) -> Option<proc_macro2::Span> {
        match self {
            Loc::Span(s) => Some(*s),
            _ => None,
        }
    }
}

/// One error: where, and what is wrong.
#[derive(Clone, Debug)]
pub struct Error {
    /// Position of the offending token.
    pub loc: Loc,
    /// What is wrong, and where it helps, what was expected.
    pub msg: String,
}

impl Error {
    /// A new error.
    pub fn new(loc: &Loc, msg: impl Into<String>) -> Error {
        Error { loc: loc.clone(), msg: msg.into() }
    }

    /// Formats the error with a file name: `file:line:col: message`.
    pub fn with_file(&self, file: &str) -> String {
        match &self.loc {
            Loc::Text { line, col } => format!("{file}:{line}:{col}: {}", self.msg),
            _ => format!("{file}: {}", self.msg),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.loc {
            Loc::Text { line, col } => write!(f, "{line}:{col}: {}", self.msg),
            _ => write!(f, "{}", self.msg),
        }
    }
}

impl std::error::Error for Error {}

/// All errors found in one model, in the order they were found.
#[derive(Clone, Debug, Default)]
pub struct Errors(pub Vec<Error>);

impl Errors {
    /// Records an error (not again when it repeats the last one: the same
    /// message at the same place).
    pub fn push(&mut self, loc: &Loc, msg: impl Into<String>) {
        let e = Error::new(loc, msg);
        let same_place = |a: &Loc, b: &Loc| match (a, b) {
            (Loc::Text { line, col }, Loc::Text { line: l2, col: c2 }) => line == l2 && col == c2,
            (Loc::None, Loc::None) => true,
            _ => false,
        };
        if self.0.last().is_some_and(|l| l.msg == e.msg && same_place(&l.loc, &e.loc)) {
            return;
        }
        self.0.push(e);
    }

    /// True if nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// `Ok(v)` if no error was recorded, else the errors.
    pub fn finish<T>(self, v: T) -> Result<T, Errors> {
        if self.0.is_empty() { Ok(v) } else { Err(self) }
    }

    /// Formats every error with a file name, one per line.
    pub fn with_file(&self, file: &str) -> String {
        self.0.iter().map(|e| e.with_file(file)).collect::<Vec<_>>().join("\n")
    }
}

impl From<Error> for Errors {
    fn from(e: Error) -> Errors {
        Errors(vec![e])
    }
}

impl fmt::Display for Errors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, e) in self.0.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for Errors {}
