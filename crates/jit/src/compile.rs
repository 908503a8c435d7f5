//! A program translated into Cranelift functions of bounded size.
//!
//! Cranelift's register allocator slows down sharply on one huge
//! straight-line function, so the instructions are cut into chunks of at
//! most [`CHUNK`] each, compiled as functions `chunk(syms, work)` called in
//! order. Inside a chunk every slot is an SSA value; a slot that a later
//! chunk or an output reads is also stored to `work[slot]`, and a slot of an
//! earlier chunk is loaded from there once, where the chunk first reads it.
//! Symbol values are loaded from `syms[id]`.
//!
//! Each instruction becomes the operations [`eom_tape::Program::eval`]
//! performs, in its order: a sum as [`eom_tape::program::sum`], a product
//! as [`eom_tape::program::product`], the powers by the classes of
//! [`eom_tape::Power`] (`x·x`, `1/x`, `√x`, `1/√x` inline; `powi`, `powf`
//! called), the functions called ([`crate::calls`]).

use crate::calls;
use cranelift_codegen::ir::{AbiParam, FuncRef, InstBuilder, MemFlagsData, Signature, UserFuncName, Value, types};
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};
use cranelift_jit::JITModule;
use cranelift_module::{FuncId, Linkage, Module};
use eom_tape::{Func, Instr, Power, Program};
use std::collections::HashMap;

/// Instructions per compiled function (measured: `cargo bench --bench jit`,
/// "compile"; larger chunks compile slower per instruction and run no
/// faster).
pub const CHUNK: usize = 2000;

/// The largest slot or symbol index the generated code addresses (its
/// byte offsets are 32-bit immediates).
pub const MAX_INDEX: usize = (i32::MAX as usize) / 8;

/// The imported functions, declared once in the module.
pub(crate) struct Imports {
    unary: Vec<(Func, FuncId)>,
    powi: FuncId,
    powf: FuncId,
    atan2: FuncId,
}

impl Imports {
    pub(crate) fn declare(module: &mut JITModule) -> Result<Imports, String> {
        let f64_sig = |n: usize, int: bool| {
            let mut s = module.make_signature();
            s.params.push(AbiParam::new(types::F64));
            for _ in 1..n {
                s.params.push(AbiParam::new(if int { types::I32 } else { types::F64 }));
            }
            s.returns.push(AbiParam::new(types::F64));
            s
        };
        let (one, powi_sig, two) = (f64_sig(1, false), f64_sig(2, true), f64_sig(2, false));
        let e = |e: cranelift_module::ModuleError| e.to_string();
        let mut unary = Vec::new();
        for (name, f, _) in calls::unary() {
            unary.push((f, module.declare_function(name, Linkage::Import, &one).map_err(e)?));
        }
        Ok(Imports {
            unary,
            powi: module.declare_function("eom_powi", Linkage::Import, &powi_sig).map_err(e)?,
            powf: module.declare_function("eom_powf", Linkage::Import, &two).map_err(e)?,
            atan2: module.declare_function("eom_atan2", Linkage::Import, &two).map_err(e)?,
        })
    }
}

/// Which slots must be stored to memory: those an output reads, or an
/// instruction of a later chunk.
pub(crate) fn stored_slots(program: &Program) -> Vec<bool> {
    let mut stored = vec![false; program.len()];
    for &o in program.output_slots() {
        stored[o as usize] = true;
    }
    for (i, instr) in program.instructions().enumerate() {
        let mut read = |s: u32| {
            if s as usize / CHUNK != i / CHUNK {
                stored[s as usize] = true;
            }
        };
        match instr {
            Instr::Const(_) | Instr::Sym(_) => {}
            Instr::Add { terms, .. } => terms.iter().for_each(|&(_, s)| read(s)),
            Instr::Mul { factors, .. } => factors.iter().for_each(|&(s, _)| read(s)),
            Instr::Add2(a, b) | Instr::Sub2(a, b) | Instr::Mul2(a, b) | Instr::Pow(a, b) | Instr::Atan2(a, b) => {
                read(a);
                read(b)
            }
            Instr::Fn(_, a) => read(a),
        }
    }
    stored
}

/// A chunk's slots while it is built: its own as SSA values, the earlier
/// chunks' loaded from `work` where first read.
struct Slots {
    start: usize,
    local: Vec<Option<Value>>,
    loaded: HashMap<u32, Value>,
    work: Value,
    flags: MemFlagsData,
}

impl Slots {
    fn get(&mut self, b: &mut FunctionBuilder, s: u32) -> Value {
        if (s as usize) >= self.start {
            return self.local[s as usize - self.start].expect("operands are earlier slots");
        }
        let (work, flags) = (self.work, self.flags);
        *self.loaded.entry(s).or_insert_with(|| b.ins().load(types::F64, flags, work, (s as i32) * 8))
    }
}

/// The signature of a chunk: `(syms: *const f64, work: *mut f64)`.
pub(crate) fn chunk_signature(module: &JITModule) -> Signature {
    let ptr = module.target_config().pointer_type();
    let mut s = module.make_signature();
    s.params.push(AbiParam::new(ptr));
    s.params.push(AbiParam::new(ptr));
    s
}

/// Defines chunk number `k` (instructions `k·CHUNK ..`) of `program` in
/// `module` as function `id`.
pub(crate) fn define_chunk(
    module: &mut JITModule,
    imports: &Imports,
    program: &Program,
    stored: &[bool],
    k: usize,
    id: FuncId,
) -> Result<(), String> {
    let mut ctx = module.make_context();
    ctx.func.signature = chunk_signature(module);
    ctx.func.name = UserFuncName::user(0, id.as_u32());
    let mut fctx = FunctionBuilderContext::new();
    {
        let mut b = FunctionBuilder::new(&mut ctx.func, &mut fctx);
        let block = b.create_block();
        b.append_block_params_for_function_params(block);
        b.switch_to_block(block);
        let (syms, work) = (b.block_params(block)[0], b.block_params(block)[1]);
        // aligned, non-trapping accesses (the caller's buffers)
        let flags = MemFlagsData::trusted();
        let mut refs = |b: &mut FunctionBuilder, id: FuncId| module.declare_func_in_func(id, b.func);
        let unary: Vec<(Func, FuncRef)> = imports.unary.iter().map(|&(f, id)| (f, refs(&mut b, id))).collect();
        let (powi, powf, atan2) = (refs(&mut b, imports.powi), refs(&mut b, imports.powf), refs(&mut b, imports.atan2));
        let start = k * CHUNK;
        let end = (start + CHUNK).min(program.len());
        let mut slots = Slots { start, local: vec![None; end - start], loaded: HashMap::new(), work, flags };
        let get = |b: &mut FunctionBuilder, slots: &mut Slots, s: u32| slots.get(b, s);
        let call1 = |b: &mut FunctionBuilder, f: FuncRef, x: Value| {
            let c = b.ins().call(f, &[x]);
            b.inst_results(c)[0]
        };
        let call2 = |b: &mut FunctionBuilder, f: FuncRef, x: Value, y: Value| {
            let c = b.ins().call(f, &[x, y]);
            b.inst_results(c)[0]
        };
        let power = |b: &mut FunctionBuilder, x: Value, p: Power| -> Value {
            match p {
                Power::One => x,
                Power::Square => b.ins().fmul(x, x),
                Power::Inverse => {
                    let one = b.ins().f64const(1.0);
                    b.ins().fdiv(one, x)
                }
                Power::Int(n) => {
                    let n = b.ins().iconst(types::I32, i64::from(n));
                    call2(b, powi, x, n)
                }
                Power::Sqrt => b.ins().sqrt(x),
                Power::InverseSqrt => {
                    let (one, r) = (b.ins().f64const(1.0), b.ins().sqrt(x));
                    b.ins().fdiv(one, r)
                }
                Power::HalfInt(n) => {
                    let (r, n) = (b.ins().sqrt(x), b.ins().iconst(types::I32, i64::from(n)));
                    call2(b, powi, r, n)
                }
                Power::Real(k) => {
                    let k = b.ins().f64const(k);
                    call2(b, powf, x, k)
                }
            }
        };
        for (i, instr) in program.instructions().enumerate().skip(start).take(end - start) {
            let v = match instr {
                Instr::Const(c) => b.ins().f64const(c),
                Instr::Sym(s) => b.ins().load(types::F64, flags, syms, (s as i32) * 8),
                // as eom_tape::program::sum: from the first term where
                // c = 0, ±1 coefficients added and subtracted
                Instr::Add { c, terms } => {
                    let (mut acc, rest) = match terms.split_first() {
                        Some((&(kf, s), rest)) if c == 0.0 => {
                            let x = get(&mut b, &mut slots, s);
                            let t = if kf == 1.0 {
                                x
                            } else if kf == -1.0 {
                                b.ins().fneg(x)
                            } else {
                                let kv = b.ins().f64const(kf);
                                b.ins().fmul(kv, x)
                            };
                            (t, rest)
                        }
                        _ => (b.ins().f64const(c), terms),
                    };
                    for &(kf, s) in rest {
                        let x = get(&mut b, &mut slots, s);
                        acc = if kf == 1.0 {
                            b.ins().fadd(acc, x)
                        } else if kf == -1.0 {
                            b.ins().fsub(acc, x)
                        } else {
                            let kv = b.ins().f64const(kf);
                            let t = b.ins().fmul(kv, x);
                            b.ins().fadd(acc, t)
                        };
                    }
                    acc
                }
                // as eom_tape::program::product: from the first factor
                // where c = 1
                Instr::Mul { c, factors } => {
                    let (mut acc, rest) = match factors.split_first() {
                        Some((&(s, p), rest)) if c == 1.0 => {
                            let x = get(&mut b, &mut slots, s);
                            (power(&mut b, x, p), rest)
                        }
                        _ => (b.ins().f64const(c), factors),
                    };
                    for &(s, p) in rest {
                        let x = get(&mut b, &mut slots, s);
                        let y = power(&mut b, x, p);
                        acc = b.ins().fmul(acc, y);
                    }
                    acc
                }
                Instr::Add2(x, y) => {
                    let (x, y) = (get(&mut b, &mut slots, x), get(&mut b, &mut slots, y));
                    b.ins().fadd(x, y)
                }
                Instr::Sub2(x, y) => {
                    let (x, y) = (get(&mut b, &mut slots, x), get(&mut b, &mut slots, y));
                    b.ins().fsub(x, y)
                }
                Instr::Mul2(x, y) => {
                    let (x, y) = (get(&mut b, &mut slots, x), get(&mut b, &mut slots, y));
                    b.ins().fmul(x, y)
                }
                Instr::Pow(x, y) => {
                    let (x, y) = (get(&mut b, &mut slots, x), get(&mut b, &mut slots, y));
                    call2(&mut b, powf, x, y)
                }
                Instr::Fn(f, x) => {
                    let x = get(&mut b, &mut slots, x);
                    let r = unary.iter().find(|(g, _)| *g == f).map(|(_, r)| *r).expect("every function is imported");
                    call1(&mut b, r, x)
                }
                Instr::Atan2(y, x) => {
                    let (y, x) = (get(&mut b, &mut slots, y), get(&mut b, &mut slots, x));
                    call2(&mut b, atan2, y, x)
                }
            };
            slots.local[i - start] = Some(v);
            if stored[i] {
                b.ins().store(flags, v, work, (i as i32) * 8);
            }
        }
        b.ins().return_(&[]);
        b.seal_all_blocks();
        b.finalize(module.target_config());
    }
    module.define_function(id, &mut ctx).map_err(|e| format!("{e:?}"))?;
    module.clear_context(&mut ctx);
    Ok(())
}
