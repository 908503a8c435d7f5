//! The tape compiler: a tape's evaluation ([`eom_tape::Program`]) compiled to
//! native code by Cranelift when a model is loaded, for every model the
//! macro did not compile: `eom eval` and `eom simulate`, the binary inside
//! every FMU, the `--model` flights.
//!
//! * [`compile`]: the translation, instruction by instruction, of a
//!   program into Cranelift functions of bounded size (chunks), each
//!   reading the symbol values and the slots of earlier chunks from memory
//!   and writing the slots that later chunks or the outputs read;
//! * [`calls`]: the functions the generated code calls (sine, cosine, the
//!   other elementary functions and the powers), the interpreter's own, so
//!   that both give the same bits;
//! * [`JitProgram`] ([`program`]): the compiled code, its evaluation (an
//!   [`eom_tape::Evaluate`], interchangeable with the interpreter) and its
//!   memory, released when it is dropped.
//!
//! The generated code evaluates each instruction as [`eom_tape::Program::eval`]
//! does, in the same order with the same operations (Cranelift fuses no
//! multiplication into an addition), so the two agree to the last bit: a
//! test checks it on every bundled model's tape.

pub mod calls;
pub mod compile;
pub mod program;

pub use program::{JitError, JitProgram};
