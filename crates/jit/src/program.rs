//! A program compiled to native code: [`JitProgram`].

use crate::calls;
use crate::compile::{self, CHUNK, Imports, MAX_INDEX};
use cranelift_codegen::settings::{self, Configurable};
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{Linkage, Module};
use eom_tape::{Evaluate, Program};
use std::time::{Duration, Instant};

/// Why a program could not be compiled (the caller falls back to the
/// interpreter).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum JitError {
    /// This processor or operating system has no Cranelift back end.
    #[error("no JIT for this machine: {0}")]
    Unsupported(String),
    /// A slot or symbol index beyond what the generated code addresses.
    #[error("a program of {0} slots or symbols is too large for the JIT (at most {MAX_INDEX})")]
    TooLarge(usize),
    /// Cranelift refused the code (a defect of this crate).
    #[error("the JIT failed: {0}")]
    Codegen(String),
}

/// A chunk of compiled code: `(syms, work)`.
type ChunkFn = unsafe extern "C" fn(*const f64, *mut f64);

/// A program compiled to native code (see the crate documentation), an
/// [`Evaluate`] that gives the interpreter's results bit for bit.
pub struct JitProgram {
    chunks: Vec<ChunkFn>,
    outputs: Vec<u32>,
    slots: usize,
    symbols: usize,
    compile_time: Duration,
    /// The code's memory; taken and freed on drop.
    module: Option<JITModule>,
}

// SAFETY: after `finalize_definitions` the module's code is never written
// again; the chunks read `syms` and read and write `work`, both passed by
// the caller of `eval_into` (a shared `&self` gives no access to the module
// at all). The module itself is touched only by `Drop`, which has `&mut
// self`. So sharing and sending a `JitProgram` across threads is sound.
unsafe impl Send for JitProgram {}
// SAFETY: as for `Send`.
unsafe impl Sync for JitProgram {}

impl std::fmt::Debug for JitProgram {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("JitProgram")
            .field("chunks", &self.chunks.len())
            .field("slots", &self.slots)
            .field("outputs", &self.outputs.len())
            .field("compile_time", &self.compile_time)
            .finish()
    }
}

impl JitProgram {
    /// Compiles `program` for this machine.
    pub fn compile(program: &Program) -> Result<JitProgram, JitError> {
        let start = Instant::now();
        let symbols = program.symbol_count();
        if program.len() > MAX_INDEX || symbols > MAX_INDEX {
            return Err(JitError::TooLarge(program.len().max(symbols)));
        }
        let codegen = |e: &dyn std::fmt::Display| JitError::Codegen(e.to_string());
        let mut flags = settings::builder();
        for (k, v) in [
            ("use_colocated_libcalls", "false"),
            ("is_pic", "false"),
            ("opt_level", "speed"),
            // the verifier checks Cranelift's own invariants, at a cost:
            // debug builds (the tests) only
            ("enable_verifier", if cfg!(debug_assertions) { "true" } else { "false" }),
        ] {
            flags.set(k, v).map_err(|e| codegen(&e))?;
        }
        let isa = cranelift_native::builder()
            .map_err(|e| JitError::Unsupported(e.to_string()))?
            .finish(settings::Flags::new(flags))
            .map_err(|e| codegen(&e))?;
        let mut builder = JITBuilder::with_isa(isa, cranelift_module::default_libcall_names());
        for (name, _, address) in calls::unary() {
            builder.symbol(name, address);
        }
        builder.symbol("eom_powi", calls::eom_powi as extern "C" fn(f64, i32) -> f64 as *const u8);
        builder.symbol("eom_powf", calls::eom_powf as extern "C" fn(f64, f64) -> f64 as *const u8);
        builder.symbol("eom_atan2", calls::eom_atan2 as extern "C" fn(f64, f64) -> f64 as *const u8);
        let mut module = JITModule::new(builder);
        let result = Self::define(&mut module, program);
        let ids = match result {
            Ok(ids) => ids,
            Err(e) => {
                // SAFETY: no function of this module was handed out.
                unsafe { module.free_memory() };
                return Err(codegen(&e));
            }
        };
        let chunks = ids
            .iter()
            .map(|&id| {
                let address = module.get_finalized_function(id);
                // SAFETY: `id` was defined with `chunk_signature`, two
                // pointers and no result in the platform's C calling
                // convention: the type `ChunkFn`.
                unsafe { std::mem::transmute::<*const u8, ChunkFn>(address) }
            })
            .collect();
        Ok(JitProgram {
            chunks,
            outputs: program.output_slots().to_vec(),
            slots: program.len(),
            symbols,
            compile_time: start.elapsed(),
            module: Some(module),
        })
    }

    /// Declares, defines and finalizes every chunk; their ids in order.
    fn define(module: &mut JITModule, program: &Program) -> Result<Vec<cranelift_module::FuncId>, String> {
        let imports = Imports::declare(module)?;
        let stored = compile::stored_slots(program);
        let sig = compile::chunk_signature(module);
        let mut ids = Vec::new();
        for k in 0..program.len().div_ceil(CHUNK) {
            let id = module.declare_function(&format!("chunk{k}"), Linkage::Local, &sig).map_err(|e| e.to_string())?;
            compile::define_chunk(module, &imports, program, &stored, k, id)?;
            ids.push(id);
        }
        module.finalize_definitions().map_err(|e| e.to_string())?;
        Ok(ids)
    }

    /// [`JitProgram::compile`] as the evaluator an engine hands to the
    /// runtime (`eom_runtime::TapeModel::compiled_with`).
    pub fn evaluator(program: &Program) -> Result<Box<dyn Evaluate>, JitError> {
        Self::compile(program).map(|j| Box::new(j) as Box<dyn Evaluate>)
    }

    /// How long the compilation took.
    pub fn compile_time(&self) -> Duration {
        self.compile_time
    }

    /// Number of compiled functions.
    pub fn chunks(&self) -> usize {
        self.chunks.len()
    }
}

impl Evaluate for JitProgram {
    /// Panics if `syms` holds fewer than [`Evaluate::symbols`] values or
    /// `out` fewer than [`Evaluate::outputs`] (the caller's sizes, checked
    /// here because the generated code does not check its reads).
    fn eval_into(&self, syms: &[f64], work: &mut Vec<f64>, out: &mut [f64]) {
        assert!(syms.len() >= self.symbols, "{} symbol values for a program that reads {}", syms.len(), self.symbols);
        assert!(out.len() >= self.outputs.len(), "{} outputs for a program of {}", out.len(), self.outputs.len());
        if work.len() < self.slots {
            work.resize(self.slots, 0.0);
        }
        for f in &self.chunks {
            // SAFETY: the generated code reads `syms[i]` only for the
            // symbol ids of the program (all below `self.symbols` ≤
            // `syms.len()`, checked above) and reads and writes `work[i]`
            // only for its slots (below `self.slots` ≤ `work.len()`); the
            // module that holds the code lives as long as `self`.
            unsafe { f(syms.as_ptr(), work.as_mut_ptr()) };
        }
        for (o, &i) in out.iter_mut().zip(&self.outputs) {
            *o = work[i as usize];
        }
    }
    fn outputs(&self) -> usize {
        self.outputs.len()
    }
    fn symbols(&self) -> usize {
        self.symbols
    }
    fn engine(&self) -> &'static str {
        "jit"
    }
}

impl Drop for JitProgram {
    fn drop(&mut self) {
        self.chunks.clear();
        if let Some(module) = self.module.take() {
            // SAFETY: the function pointers were cleared above and none is
            // running (`drop` has `&mut self`, so no `eval_into` is).
            unsafe { module.free_memory() };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use eom_tape::{Func, Num, Op, SymId, Tape};

    fn tape_of_every_kind() -> Tape {
        let int = Num::int;
        let ops = vec![
            Op::Sym(SymId(0)),                                              // 0: x
            Op::Sym(SymId(2)),                                              // 1: y
            Op::Const(0.75),                                                // 2
            Op::Add(0.0, vec![(1.0, 0), (1.0, 1)]),                         // 3: x + y
            Op::Add(0.0, vec![(1.0, 0), (-1.0, 1)]),                        // 4: x − y
            Op::Add(0.5, vec![(3.0, 0), (-2.0, 1), (0.1, 2)]),              // 5
            Op::Mul(1.0, vec![(0, int(1)), (1, int(1))]),                   // 6: x y
            Op::Mul(-2.0, vec![(0, int(2)), (1, int(-1)), (2, int(5))]),    // 7
            Op::Mul(1.0, vec![(0, Num::rat(1, 2)), (1, Num::rat(-1, 2))]),  // 8
            Op::Mul(3.0, vec![(0, Num::rat(3, 2)), (2, Num::float(0.37))]), // 9
            Op::Mul(1.0, vec![(0, int(-4)), (1, int(7))]),                  // 10
            Op::Pow(0, 2),                                                  // 11
            Op::Fn(Func::Sin, 5),                                           // 12
            Op::Fn(Func::Cos, 6),                                           // 13
            Op::Fn(Func::Exp, 4),                                           // 14
            Op::Fn(Func::Ln, 0),                                            // 15
            Op::Fn(Func::Atan, 7),                                          // 16
            Op::Fn(Func::Tanh, 8),                                          // 17
            Op::Atan2(4, 3),                                                // 18
            Op::Fn(Func::Asin, 2),                                          // 19
            Op::Fn(Func::Acos, 2),                                          // 20
            Op::Fn(Func::Sinh, 2),                                          // 21
            Op::Fn(Func::Cosh, 2),                                          // 22
            Op::Fn(Func::Tan, 2),                                           // 23
        ];
        Tape { outputs: (3..ops.len()).rev().collect(), ops }
    }

    /// Every instruction and power class gives the interpreter's bits.
    #[test]
    fn every_instruction_gives_the_interpreters_bits() {
        let program = tape_of_every_kind().program();
        let jit = JitProgram::compile(&program).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(jit.symbols(), 3);
        for (x, y) in [(1.7, 0.3), (0.2, -2.5), (12.5, 1e-3)] {
            let syms = [x, f64::NAN, y];
            let want = program.eval(&syms, &mut Vec::new());
            let mut got = vec![0.0; jit.outputs()];
            jit.eval_into(&syms, &mut Vec::new(), &mut got);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&got), bits(&want), "at x = {x}, y = {y}");
        }
    }

    /// A program of several chunks: slots read across chunks come from
    /// memory, and the result is the interpreter's.
    #[test]
    fn chunks_pass_their_slots_on() {
        // a running sum and product over 2.5 chunks, each reading the
        // first slot and the one before
        let n = CHUNK * 5 / 2;
        let mut ops = vec![Op::Sym(SymId(0)), Op::Sym(SymId(1))];
        for i in 2..n {
            ops.push(if i % 2 == 0 {
                Op::Add(0.25, vec![(0.5, i - 1), (1.0, 0)])
            } else {
                Op::Mul(1.0, vec![(i - 1, Num::int(1)), (1, Num::int(1))])
            });
        }
        let tape = Tape { outputs: vec![n - 1, n / 2, 3], ops };
        let program = tape.program();
        let jit = JitProgram::compile(&program).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(jit.chunks(), 3);
        let syms = [0.3, 0.999];
        let mut got = [0.0; 3];
        jit.eval_into(&syms, &mut Vec::new(), &mut got);
        assert_eq!(got.to_vec(), program.eval(&syms, &mut Vec::new()));
    }

    /// Compiled programs are freed when dropped: a thousand compilations
    /// of one program in a loop, each evaluated and dropped, end with the
    /// process's resident memory within a few MiB of where the tenth left
    /// it (Linux: /proc/self/statm; elsewhere the loop alone runs).
    #[test]
    fn dropped_programs_release_their_memory() {
        let program = tape_of_every_kind().program();
        let resident = || -> Option<usize> {
            let s = std::fs::read_to_string("/proc/self/statm").ok()?;
            s.split_whitespace().nth(1)?.parse::<usize>().ok().map(|pages| pages * 4096)
        };
        let mut after_ten = None;
        for i in 0..1000 {
            let jit = JitProgram::compile(&program).unwrap_or_else(|e| panic!("{e}"));
            let mut out = vec![0.0; jit.outputs()];
            jit.eval_into(&[1.0, 0.0, 2.0], &mut Vec::new(), &mut out);
            drop(jit);
            if i == 9 {
                after_ten = resident();
            }
        }
        if let (Some(a), Some(b)) = (after_ten, resident()) {
            assert!(b < a + (8 << 20), "resident memory grew from {a} to {b} bytes over 990 compilations");
        }
    }
}
