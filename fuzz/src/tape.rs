//! The `tape` target's child: reads a mutated tape as an FMU reads its
//! resources (`Tape::from_text`), then evaluates it with the interpreter
//! and with the JIT at fixed symbol values and compares them bit for bit
//! (a differential check of the JIT). Exit 0 for a tape evaluated alike, 2
//! for a tape refused with a message, 3 for a JIT that fails or differs
//! from the interpreter.

use eom_tape::{Evaluate, Tape};

/// Runs the child on the file `path` of a tape reading `symbols` symbol
/// values; returns its exit status.
pub fn check(path: &str, symbols: &str) -> i32 {
    let Ok(n) = symbols.parse::<usize>() else {
        eprintln!("--read-tape: `{symbols}` is not a symbol count");
        return 2;
    };
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{path}: {e}");
            return 2;
        }
    };
    let tape = match Tape::from_text(&text, n) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{path}: {e}");
            return 2;
        }
    };
    let program = tape.program();
    let syms: Vec<f64> = (0..n).map(|i| 0.3 + 0.7 * ((i * 7919) % 101) as f64 / 101.0).collect();
    let mut want = vec![0.0; program.outputs()];
    program.eval_into(&syms, &mut Vec::new(), &mut want);
    let jit = match eom_jit::JitProgram::compile(&program) {
        Ok(j) => j,
        Err(eom_jit::JitError::Unsupported(_) | eom_jit::JitError::TooLarge(_)) => return 0,
        Err(e) => {
            eprintln!("JIT failed: {e}");
            return 3;
        }
    };
    let mut got = vec![0.0; jit.outputs()];
    jit.eval_into(&syms, &mut Vec::new(), &mut got);
    if let Some(k) =
        (0..want.len()).find(|&k| want[k].to_bits() != got[k].to_bits() && !(want[k].is_nan() && got[k].is_nan()))
    {
        eprintln!("JIT and interpreter differ at output {k}: {} vs {}", got[k], want[k]);
        return 3;
    }
    0
}
