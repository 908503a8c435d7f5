//! Lowering: expressions to straight-line programs ready to emit.
//!
//! * [`tape`]: common-subexpression elimination into a tape;
//! * [`subsum`]: sums shared between outputs split out once;
//! * [`lanes`]: the operations a tape repeats over an index family, found
//!   for side-by-side evaluation;
//! * [`trig`]: sines and cosines of one argument paired and batched.

pub mod lanes;
pub mod subsum;
pub mod tape;
pub mod trig;
