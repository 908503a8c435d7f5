//! The front end: a model file's text (or the macro's tokens) to a syntax
//! tree, every mistake with its line and column.
//!
//! * [`lex`]: tokens with their positions;
//! * [`parse`]: the recursive-descent parser, with its nesting limit;
//! * [`ast`]: the syntax tree;
//! * [`resize`]: new sizes for its index ranges.

pub mod ast;
pub mod lex;
pub mod parse;
pub mod resize;
