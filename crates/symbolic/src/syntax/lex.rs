//! Tokens of the model language, from file text or from Rust tokens.
//!
//! Model files and inline `eom::model! { ... }` bodies share one parser; this
//! module turns either into the same token list. File positions are 1-based
//! line and column; inline tokens keep their compiler spans.

use crate::error::{Errors, Loc};
use proc_macro2::{Delimiter, Spacing, TokenStream, TokenTree};

/// A token.
#[derive(Clone, Debug, PartialEq)]
pub enum Tok {
    /// An identifier or keyword.
    Ident(String),
    /// A numeric literal, as written.
    Number(String),
    /// A punctuation character; `joint` if the next character follows
    /// without space (to recognize `..`).
    Punct(char, bool),
    /// An opening delimiter: `(`, `[` or `{`.
    Open(char),
    /// A closing delimiter: `)`, `]` or `}`.
    Close(char),
    /// End of input.
    Eof,
}

/// A token with its position.
#[derive(Clone, Debug)]
pub struct Token {
    /// What it is.
    pub tok: Tok,
    /// Where it is.
    pub loc: Loc,
}

/// Splits model-file text into tokens. Skips whitespace, `//` and `/* */`
/// comments; an unknown character is an error.
pub fn lex_text(src: &str, errors: &mut Errors) -> Vec<Token> {
    let chars: Vec<char> = src.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut line, mut col) = (0usize, 1u32, 1u32);
    let advance = |i: &mut usize, line: &mut u32, col: &mut u32, chars: &[char]| {
        if chars[*i] == '\n' {
            *line += 1;
            *col = 1;
        } else {
            *col += 1;
        }
        *i += 1;
    };
    while i < chars.len() {
        let c = chars[i];
        let loc = Loc::Text { line, col };
        if c.is_whitespace() {
            advance(&mut i, &mut line, &mut col, &chars);
        } else if c == '/' && chars.get(i + 1) == Some(&'/') {
            while i < chars.len() && chars[i] != '\n' {
                advance(&mut i, &mut line, &mut col, &chars);
            }
        } else if c == '/' && chars.get(i + 1) == Some(&'*') {
            while i < chars.len() && !(chars[i] == '*' && chars.get(i + 1) == Some(&'/')) {
                advance(&mut i, &mut line, &mut col, &chars);
            }
            if i >= chars.len() {
                errors.push(&loc, "unterminated block comment");
            } else {
                advance(&mut i, &mut line, &mut col, &chars);
                advance(&mut i, &mut line, &mut col, &chars);
            }
        } else if c.is_alphabetic() || c == '_' {
            let mut s = String::new();
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                s.push(chars[i]);
                advance(&mut i, &mut line, &mut col, &chars);
            }
            out.push(Token { tok: Tok::Ident(s), loc });
        } else if c.is_ascii_digit() {
            let mut s = String::new();
            let digits = |i: &mut usize, line: &mut u32, col: &mut u32, s: &mut String| {
                while *i < chars.len() && (chars[*i].is_ascii_digit() || chars[*i] == '_') {
                    s.push(chars[*i]);
                    advance(i, line, col, &chars);
                }
            };
            digits(&mut i, &mut line, &mut col, &mut s);
            if chars.get(i) == Some(&'.') && chars.get(i + 1).is_some_and(|d| d.is_ascii_digit()) {
                s.push('.');
                advance(&mut i, &mut line, &mut col, &chars);
                digits(&mut i, &mut line, &mut col, &mut s);
            }
            if matches!(chars.get(i), Some('e' | 'E')) {
                let sign = matches!(chars.get(i + 1), Some('+' | '-'));
                let d = chars.get(i + 1 + sign as usize);
                if d.is_some_and(|d| d.is_ascii_digit()) {
                    for _ in 0..=sign as usize {
                        s.push(chars[i]);
                        advance(&mut i, &mut line, &mut col, &chars);
                    }
                    digits(&mut i, &mut line, &mut col, &mut s);
                }
            }
            out.push(Token { tok: Tok::Number(s), loc });
        } else if "([{".contains(c) {
            out.push(Token { tok: Tok::Open(c), loc });
            advance(&mut i, &mut line, &mut col, &chars);
        } else if ")]}".contains(c) {
            out.push(Token { tok: Tok::Close(c), loc });
            advance(&mut i, &mut line, &mut col, &chars);
        } else if "+-*/^,;:.=<>!&|%".contains(c) {
            let joint = chars.get(i + 1).is_some_and(|n| "+-*/^,;:.=<>!&|%".contains(*n));
            out.push(Token { tok: Tok::Punct(c, joint), loc });
            advance(&mut i, &mut line, &mut col, &chars);
        } else {
            errors.push(&loc, format!("unexpected character `{c}`"));
            advance(&mut i, &mut line, &mut col, &chars);
        }
    }
    out.push(Token { tok: Tok::Eof, loc: Loc::Text { line, col } });
    out
}

/// Turns Rust tokens (the body of an inline `eom::model!`) into tokens.
pub fn lex_tokens(ts: TokenStream, errors: &mut Errors) -> Vec<Token> {
    let mut out = Vec::new();
    let mut last = proc_macro2::Span::call_site();
    walk(ts, &mut out, errors, &mut last);
    out.push(Token { tok: Tok::Eof, loc: Loc::Span(last) });
    out
}

fn walk(ts: TokenStream, out: &mut Vec<Token>, errors: &mut Errors, last: &mut proc_macro2::Span) {
    for tt in ts {
        match tt {
            TokenTree::Group(g) => {
                let (open, close) = match g.delimiter() {
                    Delimiter::Parenthesis => ('(', ')'),
                    Delimiter::Bracket => ('[', ']'),
                    Delimiter::Brace => ('{', '}'),
                    Delimiter::None => {
                        walk(g.stream(), out, errors, last);
                        continue;
                    }
                };
                out.push(Token { tok: Tok::Open(open), loc: Loc::Span(g.span_open()) });
                walk(g.stream(), out, errors, last);
                out.push(Token { tok: Tok::Close(close), loc: Loc::Span(g.span_close()) });
                *last = g.span_close();
            }
            TokenTree::Ident(id) => {
                *last = id.span();
                let s = id.to_string();
                let s = s.strip_prefix("r#").map(str::to_string).unwrap_or(s);
                out.push(Token { tok: Tok::Ident(s), loc: Loc::Span(id.span()) });
            }
            TokenTree::Punct(p) => {
                *last = p.span();
                out.push(Token {
                    tok: Tok::Punct(p.as_char(), p.spacing() == Spacing::Joint),
                    loc: Loc::Span(p.span()),
                });
            }
            TokenTree::Literal(l) => {
                *last = l.span();
                let s = l.to_string();
                if s.starts_with(|c: char| c.is_ascii_digit()) {
                    out.push(Token { tok: Tok::Number(s), loc: Loc::Span(l.span()) });
                } else {
                    errors.push(&Loc::Span(l.span()), format!("expected a number, found `{s}`"));
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_and_ranges() {
        let mut e = Errors::default();
        let t = lex_text("index k in 0..3; // c\n  x = 1e-3;", &mut e);
        assert!(e.is_empty());
        let kinds: Vec<Tok> = t.iter().map(|t| t.tok.clone()).collect();
        assert_eq!(kinds[3], Tok::Number("0".into()));
        assert_eq!(kinds[4], Tok::Punct('.', true));
        assert_eq!(kinds[6], Tok::Number("3".into()));
        assert_eq!(kinds[10], Tok::Number("1e-3".into()));
        match t[8].loc {
            Loc::Text { line, col } => assert_eq!((line, col), (2, 3)),
            _ => unreachable!("text positions"),
        }
    }

    #[test]
    fn bad_character_is_reported_with_position() {
        let mut e = Errors::default();
        lex_text("a\n b $ c", &mut e);
        assert_eq!(e.0.len(), 1);
        assert_eq!(e.to_string(), "2:4: unexpected character `$`");
    }
}
