//! Straight-line programs of eom's equations, apart from the symbolic
//! engine that derives them: numbers ([`num`]), the elementary functions
//! ([`func`], sine and cosine in [`trig`]), the tape ([`tape`]: its
//! operations and text form), its layout for evaluation ([`program`]),
//! the meaning of an equations-of-motion tape's outputs ([`layout`]) and
//! four values of one operation side by side ([`lanes`]). The engine
//! (`eom-symbolic`) builds tapes and re-exports these types; the runtime
//! (`eom-runtime`: generated code, the interpreter, the FMUs) evaluates
//! tapes without linking the engine.

pub mod func;
pub mod lanes;
pub mod layout;
pub mod num;
pub mod power;
pub mod program;
pub mod tape;
pub mod trig;

pub use func::Func;
pub use num::Num;
pub use power::Power;
pub use program::{Evaluate, Instr, Program};
pub use tape::{Op, SymId, Tape};
