//! The front end: a model file's text (or the macro's tokens) to a syntax
//! tree, every mistake with its line and column.
//!
//! * [`lex`]: tokens with their positions;
//! * [`parse`]: the recursive-descent parser, with its nesting limit;
//! * [`ast`]: the syntax tree.

pub mod ast;
pub mod lex;
pub mod parse;
