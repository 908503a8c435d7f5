//! Mutations of an input text, in the manner of AFL's havoc stage but aware
//! of the model language's tokens: each mutation keeps most of a seed, so
//! the input gets deep into the reader before it breaks (a valid model
//! with one thing wrong), and a few mutations build the shapes that once
//! broke eom (deep nesting, long chains, huge ranges, extreme numbers, a
//! file cut off anywhere).

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// Tokens spliced into inputs besides the item keywords
/// ([`eom_symbolic::syntax::parse::KEYWORDS`]): calls and operators of the
/// language, JSON and TOML punctuation, and extreme numbers.
const DICTIONARY: &[&str] = &[
    "model",
    "der(",
    "sum(k: ",
    "sum(k in 0..3: ",
    "vec(",
    "dot(",
    "cross(",
    "norm2(",
    "mat(",
    "quat_dcm(",
    "rot_x(",
    "sqrt(",
    "atan2(",
    "sin(",
    "ln(",
    "exp(",
    ".x",
    ".y",
    "(",
    ")",
    "[",
    "]",
    "{",
    "}",
    ";",
    ",",
    ":",
    "=",
    "+",
    "-",
    "*",
    "/",
    "^",
    "..",
    "t",
    "k",
    "0",
    "1",
    "-1",
    "0.5",
    "1/0",
    "/0",
    "0^(-1)",
    "1e400",
    "-1e400",
    "1e308",
    "1e-320",
    "NaN",
    "inf",
    "9223372036854775807",
    "99999999999999999999999",
    "-9223372036854775808",
    "\"",
    "null",
    "true",
    "[]",
    "{}",
    "\"x\": 1,",
    "=[",
    "[[",
    "]]",
    "#",
    "//",
    "\n",
    " ",
    "\u{0}",
    "é",
    "$",
];

/// Extreme replacements for a number.
const NUMBERS: &[&str] = &[
    "0",
    "-0",
    "1e400",
    "-1e400",
    "1e308",
    "1e-308",
    "4.9e-324",
    "1e300",
    "9223372036854775807",
    "18446744073709551616",
    "-1",
    "0.0",
    "1e-12",
    "100000",
    "3.5",
    "-2.5e10",
    "1_000",
];

fn boundary(s: &str, mut i: usize) -> usize {
    i = i.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn span(rng: &mut ChaCha8Rng, s: &str, max: usize) -> (usize, usize) {
    if s.is_empty() {
        return (0, 0);
    }
    let a = boundary(s, rng.random_range(0..s.len()));
    let len = rng.random_range(0..=max.min(s.len() - a));
    (a, boundary(s, a + len))
}

/// Positions of number tokens (runs of digits, `.`, `e`, `_` starting with a digit).
fn numbers(s: &str) -> Vec<(usize, usize)> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit() && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_')) {
            let start = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'.' || b[i] == b'_') {
                i += 1;
            }
            out.push((start, i));
        } else {
            i += 1;
        }
    }
    out
}

/// One mutation of `s`.
pub fn once(rng: &mut ChaCha8Rng, s: &str) -> String {
    let mut s = s.to_string();
    match rng.random_range(0..10u32) {
        // Cut off anywhere.
        0 => {
            let at = boundary(&s, rng.random_range(0..=s.len()));
            s.truncate(at);
        }
        // Delete a span.
        1 => {
            let (a, b) = span(rng, &s, 64);
            s.replace_range(a..b, "");
        }
        // Duplicate a span elsewhere.
        2 => {
            let (a, b) = span(rng, &s, 200);
            let piece = s[a..b].to_string();
            let at = boundary(&s, rng.random_range(0..=s.len()));
            s.insert_str(at, &piece);
        }
        // Insert a token of the dictionary or an item keyword.
        3 | 4 => {
            let keywords = &eom_symbolic::syntax::parse::KEYWORDS;
            let k = rng.random_range(0..DICTIONARY.len() + keywords.len());
            let tok = if k < DICTIONARY.len() { DICTIONARY[k] } else { keywords[k - DICTIONARY.len()] };
            let at = boundary(&s, rng.random_range(0..=s.len()));
            s.insert_str(at, tok);
        }
        // Replace a number by an extreme one.
        5 | 6 => {
            let nums = numbers(&s);
            if !nums.is_empty() {
                let (a, b) = nums[rng.random_range(0..nums.len())];
                s.replace_range(a..b, NUMBERS[rng.random_range(0..NUMBERS.len())]);
            }
        }
        // Deep nesting: a span wrapped in many parentheses or signs.
        7 => {
            let depth = [10, 300, 3000, 20_000][rng.random_range(0..4usize)];
            let (a, b) = span(rng, &s, 40);
            let (open, close) = match rng.random_range(0..3u32) {
                0 => ("(".repeat(depth), ")".repeat(depth)),
                1 => ("-".repeat(depth), String::new()),
                _ => ("sin(".repeat(depth), ")".repeat(depth)),
            };
            s.insert_str(b, &close);
            s.insert_str(a, &open);
        }
        // A span repeated many times (long chains, many items).
        8 => {
            let times = [2, 50, 1000, 10_000][rng.random_range(0..4usize)];
            let (a, b) = span(rng, &s, 30);
            let piece = s[a..b].repeat(times);
            s.replace_range(a..b, &piece);
        }
        // Flip a byte to a random ASCII character.
        _ => {
            if !s.is_empty() {
                let (a, _) = span(rng, &s, 0);
                let end = boundary(&s, a + s[a..].chars().next().map_or(0, char::len_utf8));
                let c = char::from(rng.random_range(32..127u8));
                s.replace_range(a..end, &c.to_string());
            }
        }
    }
    s
}

/// One to four mutations of `s`, the input of one run.
pub fn input(rng: &mut ChaCha8Rng, s: &str) -> String {
    let n = rng.random_range(1..=4u32);
    let mut out = s.to_string();
    for _ in 0..n {
        out = once(rng, &out);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn mutations_are_reproducible_and_change_the_input() {
        let seed = "model A { parameters { m } coordinates { x } kinetic = 1/2*m*der(x)^2; }";
        let run = |k: u64| input(&mut ChaCha8Rng::seed_from_u64(k), seed);
        assert_eq!(run(7), run(7));
        let changed = (0..200).filter(|&k| run(k) != seed).count();
        assert!(changed > 150, "{changed} of 200 inputs differ from the seed");
    }

    #[test]
    fn numbers_are_found_as_tokens() {
        assert_eq!(numbers("x1 + 2.5e3*y - 10"), [(5, 10), (15, 17)]);
    }
}
