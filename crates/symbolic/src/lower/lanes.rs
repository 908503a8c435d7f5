//! Lane families: the operations of a tape that repeat one computation for
//! every member of an index family (every bob `[j, k]` of the launcher,
//! every mode), found so that generated code evaluates them side by side
//! (`eom_tape::lanes::Lanes`) instead of one after the other.
//!
//! A model's indexed declarations give the seeds: for a set `S` of index
//! variables (`{j, k}`), the elements of a family declared over all of `S`
//! (`ms[j, k]`, `Phy[j, k, i]`, `psi_z[j, k]` and its velocity) that agree
//! in their other indices form one family, its lane the position of the
//! element's `S` indices (row-major). An operation whose laned operands all
//! sit in one lane `b` has lane `b`; its shape is its kind and coefficients
//! with each operand named by its family (laned) or its slot (the same
//! value in every lane: a scalar). Operations of one shape form a family if
//! they cover every lane once; what is left over, and what depends on it,
//! is scalar again, until nothing changes. Operations mixing lanes (the
//! sums over the bobs) stay scalar and read the lanes they need.
//!
//! Each lane's operation is the scalar tape's, operand for operand, so the
//! laned evaluation gives the tape's values bit for bit. `S` is the set
//! whose families save the most arithmetic in vectors of four lanes (at
//! least [`MIN_SHARE`] of it). For the launcher (7 234 operations' worth)
//! that is its slosh modes `{k}`, three lanes, one vector a tank: 5 127 in
//! families, 3 418 saved; its bobs `{j, k}`, six lanes in two vectors,
//! would save 3 288, its tanks `{j}`, two lanes in half a vector, 2 592.

use crate::algebra::expr::SymKind;
use crate::elaborate::{Family, Model, Table};
use crate::lower::tape::{Op, Tape};
use rustc_hash::FxHashMap;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// The least share of a tape's arithmetic (its multiplications, additions
/// and function calls, [`weight`]) that lane families must save for the
/// tape to be laned (a family of `n` lanes in `⌈n/4⌉` vectors of four
/// saves `1 − ⌈n/4⌉/n` of its members' arithmetic): below it the scalar
/// tape is kept.
pub const MIN_SHARE: f64 = 0.25;

/// A tape arranged for lanes: its operations reordered so that each
/// family's members are `lanes` consecutive slots in lane order (the
/// slots in `families`: the first of each), every operation after its
/// operands.
#[derive(Clone, Debug, PartialEq)]
pub struct Laned {
    /// The reordered tape (the same operations and outputs).
    pub tape: Tape,
    /// Members of a family.
    pub lanes: usize,
    /// First slot of each family, ascending.
    pub families: Vec<usize>,
}

impl Laned {
    /// For each slot: its family (index into `families`) and lane, if any.
    pub fn member_of(&self) -> Vec<Option<(usize, usize)>> {
        let mut m = vec![None; self.tape.ops.len()];
        for (f, &s) in self.families.iter().enumerate() {
            for b in 0..self.lanes {
                m[s + b] = Some((f, b));
            }
        }
        m
    }
}

/// Arithmetic of one operation: a sum of `k` terms `k − 1` additions and
/// one multiplication a coefficient other than ±1; a product of `k`
/// factors `k − 1` multiplications (and its coefficient); a call or power
/// one.
pub fn weight(op: &Op) -> usize {
    match op {
        Op::Const(_) | Op::Sym(_) => 0,
        Op::Add(c, ts) => {
            ts.len().saturating_sub(1) + usize::from(*c != 0.0) + ts.iter().filter(|t| t.0.abs() != 1.0).count()
        }
        Op::Mul(c, fs) => fs.len().saturating_sub(1) + usize::from(c.abs() != 1.0),
        Op::Pow(..) | Op::Fn(..) | Op::Atan2(..) => 1,
    }
}

/// The tape of `model` arranged in lane families (see the module's
/// documentation), or `None` where no set of index variables gives
/// families saving [`MIN_SHARE`] of its arithmetic.
pub fn arrange(model: &Model, tape: &Tape) -> Option<Laned> {
    let total: usize = tape.ops.iter().map(weight).sum();
    let mut best: Option<(f64, usize, Vec<Vec<usize>>)> = None;
    for set in index_sets(model) {
        let Some((lanes, fams)) = families(model, tape, &set) else { continue };
        let held: usize = fams.iter().flatten().map(|&i| weight(&tape.ops[i])).sum();
        let saved = held as f64 * (1.0 - lanes.div_ceil(4) as f64 / lanes as f64);
        if best.as_ref().is_none_or(|b| saved > b.0) {
            best = Some((saved, lanes, fams));
        }
    }
    let (saved, lanes, fams) = best?;
    if saved < MIN_SHARE * total as f64 {
        return None;
    }
    order(tape, lanes, fams)
}

/// The candidate sets of index variables: every non-empty subset of those
/// the model's declarations use (at most four variables, so at most 15
/// sets), each in the order of first declaration.
fn index_sets(model: &Model) -> Vec<Vec<String>> {
    let mut names: Vec<String> = Vec::new();
    for t in [&model.params, &model.inputs, &model.coords] {
        for f in &t.families {
            for ix in &f.indices {
                if !names.contains(ix) {
                    names.push(ix.clone());
                }
            }
        }
    }
    names.truncate(4);
    (1u32..(1 << names.len()))
        .map(|mask| names.iter().enumerate().filter(|(i, _)| mask & (1 << i) != 0).map(|(_, n)| n.clone()).collect())
        .collect()
}

/// A laned symbol: its family's key (which table and family, which rate or
/// velocity, the values of its indices outside the set) and its lane.
fn symbol_lane(model: &Model, kind: SymKind, set: &[String]) -> Option<(String, usize)> {
    let at = |table: &Table, k: usize, tag: &str| -> Option<(String, usize)> {
        let e = table.elements.get(k)?;
        let fam: &Family = &table.families[e.family];
        let idx = fam.unflatten(k - fam.start);
        let mut lane = 0usize;
        for name in set {
            let d = fam.indices.iter().position(|ix| ix == name)?;
            lane = lane * fam.dims[d] + (idx[d] - fam.lows[d]) as usize;
        }
        let others: Vec<i64> = (0..idx.len()).filter(|&d| !set.contains(&fam.indices[d])).map(|d| idx[d]).collect();
        Some((format!("{tag}{}{others:?}", e.family), lane))
    };
    match kind {
        SymKind::Param(k) => at(&model.params, k, "p"),
        SymKind::ParamRate(k, order) => at(&model.params, k, &format!("r{order}.")),
        SymKind::Input(k) => at(&model.inputs, k, "u"),
        SymKind::Coord(k) => at(&model.coords, k, "q"),
        SymKind::Vel(k) => at(&model.coords, model.velocities.get(k)?.coord?, "w"),
        SymKind::Time | SymKind::Acc(_) | SymKind::Free(_) => None,
    }
}

/// The lane families of `tape` over the index variables `set`: the number
/// of lanes and each family's slots in lane order (symbol loads included),
/// or `None` if no symbol is laned.
fn families(model: &Model, tape: &Tape, set: &[String]) -> Option<(usize, Vec<Vec<usize>>)> {
    let ops = &tape.ops;
    let mut lanes = 0usize;
    let mut seed: Vec<Option<(String, usize)>> = vec![None; ops.len()];
    for (i, op) in ops.iter().enumerate() {
        if let Op::Sym(s) = op
            && let Some((key, lane)) = symbol_lane(model, model.pool.symbol(*s).kind, set)
        {
            lanes = lanes.max(lane + 1);
            seed[i] = Some((key, lane));
        }
    }
    if lanes < 2 {
        return None;
    }
    // slots that cannot be laned (their group missed a lane), grown until
    // the grouping is stable
    let mut scalar = vec![false; ops.len()];
    loop {
        let mut ids: FxHashMap<String, usize> = FxHashMap::default();
        let mut shape = vec![usize::MAX; ops.len()];
        let mut lane: Vec<Option<usize>> = vec![None; ops.len()];
        for (i, op) in ops.iter().enumerate() {
            if scalar[i] {
                continue;
            }
            let key = match op {
                Op::Sym(_) => match &seed[i] {
                    Some((k, l)) => {
                        lane[i] = Some(*l);
                        format!("s{k}")
                    }
                    None => continue,
                },
                Op::Const(_) => continue,
                _ => {
                    let operands = op.operands();
                    let mut l = None;
                    let mut mixed = false;
                    for &x in &operands {
                        match (lane[x], l) {
                            (Some(a), None) => l = Some(a),
                            (Some(a), Some(b)) if a != b => mixed = true,
                            _ => {}
                        }
                    }
                    if mixed || l.is_none() {
                        continue;
                    }
                    lane[i] = l;
                    let names: Vec<String> = operands
                        .iter()
                        .map(|&x| if lane[x].is_some() { format!("F{}", shape[x]) } else { format!("s{x}") })
                        .collect();
                    let kind = match op {
                        Op::Add(c, ts) => format!("a{c:?}{:?}", ts.iter().map(|t| t.0).collect::<Vec<_>>()),
                        Op::Mul(c, fs) => format!("m{c:?}{:?}", fs.iter().map(|t| t.1).collect::<Vec<_>>()),
                        Op::Pow(..) => "p".into(),
                        Op::Fn(f, _) => format!("f{}", f.name()),
                        Op::Atan2(..) => "t".into(),
                        Op::Const(_) | Op::Sym(_) => unreachable!(),
                    };
                    format!("{kind}({})", names.join(","))
                }
            };
            let n = ids.len();
            shape[i] = *ids.entry(key).or_insert(n);
        }
        let mut groups: Vec<Vec<usize>> = vec![Vec::new(); ids.len()];
        for i in 0..ops.len() {
            if lane[i].is_some() {
                groups[shape[i]].push(i);
            }
        }
        let mut changed = false;
        let mut out = Vec::new();
        for g in groups {
            let mut by_lane = vec![usize::MAX; lanes];
            let mut whole = g.len() == lanes;
            for &i in &g {
                let l = lane[i].unwrap_or(0);
                whole &= by_lane[l] == usize::MAX;
                by_lane[l] = i;
            }
            if whole {
                out.push(by_lane);
            } else {
                for i in g {
                    changed |= !std::mem::replace(&mut scalar[i], true);
                }
            }
        }
        if !changed {
            return Some((lanes, out));
        }
    }
}

/// One unit of the new order: a scalar slot, or a family (a sine family
/// with the cosine family of the same argument, the two together).
enum Unit {
    Scalar(usize),
    Family(Vec<Vec<usize>>),
}

/// The tape reordered with each family's members together (symbol loads
/// and constants first, as in the tape), or `None` if the families cannot
/// be ordered (a family that depends on itself through another lane is
/// dissolved, and the ordering tried again).
fn order(tape: &Tape, lanes: usize, mut fams: Vec<Vec<usize>>) -> Option<Laned> {
    let ops = &tape.ops;
    for _ in 0..8 {
        // sine and cosine families of one argument family, together
        let first_arg: FxHashMap<usize, usize> = fams
            .iter()
            .enumerate()
            .filter_map(|(f, m)| match ops[m[0]] {
                Op::Fn(crate::algebra::expr::Func::Sin, a) => Some((a, f)),
                _ => None,
            })
            .collect();
        let mut partner: Vec<Option<usize>> = vec![None; fams.len()];
        for (f, m) in fams.iter().enumerate() {
            if let Op::Fn(crate::algebra::expr::Func::Cos, a) = ops[m[0]]
                && let Some(&g) = first_arg.get(&a)
                && (0..lanes).all(|b| ops[fams[g][b]].operands() == ops[m[b]].operands())
            {
                partner[g] = Some(f);
                partner[f] = Some(g);
            }
        }
        let mut units: Vec<Unit> = Vec::new();
        let mut unit_of = vec![usize::MAX; ops.len()];
        for (f, m) in fams.iter().enumerate() {
            let members = match partner[f] {
                Some(g) if g < f => continue,
                Some(g) => {
                    // sine first
                    let (s, c) =
                        if matches!(ops[m[0]], Op::Fn(crate::algebra::expr::Func::Sin, _)) { (f, g) } else { (g, f) };
                    vec![fams[s].clone(), fams[c].clone()]
                }
                None => vec![m.clone()],
            };
            for &i in members.iter().flatten() {
                unit_of[i] = units.len();
            }
            units.push(Unit::Family(members));
        }
        for (i, u) in unit_of.iter_mut().enumerate() {
            if *u == usize::MAX {
                *u = units.len();
                units.push(Unit::Scalar(i));
            }
        }
        let slots = |u: &Unit| -> Vec<usize> {
            match u {
                Unit::Scalar(i) => vec![*i],
                Unit::Family(ms) => ms.iter().flatten().copied().collect(),
            }
        };
        // Kahn's order, the earliest slot of a ready unit first
        let mut needs = vec![0usize; units.len()];
        let mut users: Vec<Vec<usize>> = vec![Vec::new(); units.len()];
        for (u, unit) in units.iter().enumerate() {
            let mut deps: Vec<usize> =
                slots(unit).iter().flat_map(|&i| ops[i].operands()).map(|x| unit_of[x]).filter(|&d| d != u).collect();
            deps.sort_unstable();
            deps.dedup();
            needs[u] = deps.len();
            for d in deps {
                users[d].push(u);
            }
        }
        let key = |u: usize| slots(&units[u]).into_iter().min().unwrap_or(0);
        let mut ready: BinaryHeap<Reverse<(usize, usize)>> =
            (0..units.len()).filter(|&u| needs[u] == 0).map(|u| Reverse((key(u), u))).collect();
        let mut order = Vec::with_capacity(ops.len());
        let mut done = vec![false; units.len()];
        while let Some(Reverse((_, u))) = ready.pop() {
            done[u] = true;
            order.extend(slots(&units[u]));
            for &v in &users[u] {
                needs[v] -= 1;
                if needs[v] == 0 {
                    ready.push(Reverse((key(v), v)));
                }
            }
        }
        if order.len() == ops.len() {
            let mut new_slot = vec![0usize; ops.len()];
            for (k, &i) in order.iter().enumerate() {
                new_slot[i] = k;
            }
            let mut families: Vec<usize> = fams.iter().map(|m| new_slot[m[0]]).collect();
            families.sort_unstable();
            return Some(Laned { tape: tape.reordered(&order), lanes, families });
        }
        // a cycle: dissolve the families left waiting
        let waiting: Vec<bool> = fams.iter().map(|m| !done[unit_of[m[0]]]).collect();
        let mut k = 0;
        fams.retain(|_| {
            k += 1;
            !waiting[k - 1]
        });
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn laned(src: &str) -> (crate::mechanics::equations::Equations, Tape, Option<Laned>) {
        let eq = crate::mechanics::derive_text(src).unwrap_or_else(|e| panic!("{e:?}"));
        let mut roots = eq.mass.clone();
        roots.extend(&eq.forces);
        roots.extend(&eq.rates);
        let tape = crate::lower::tape::compile(&eq.model.pool, &roots);
        let l = arrange(&eq.model, &tape);
        (eq, tape, l)
    }

    /// Three independent pendulums `psi[k]` of lengths `L[k]` and masses
    /// `m[k]`, under gravity `g`: every operation but the loads of `g` and
    /// the constants belongs to a family of three lanes, and the laned tape
    /// computes what the tape computes.
    #[test]
    fn independent_pendulums_are_three_lanes() {
        let src = "model P { index k in 0..3; parameters { m[k], L[k], g } coordinates { psi[k] }
            kinetic = sum(k: 1/2*m[k]*L[k]^2*der(psi[k])^2);
            potential = -sum(k: m[k]*g*L[k]*cos(psi[k])); }";
        let (eq, tape, l) = laned(src);
        let l = l.expect("laned");
        assert_eq!(l.lanes, 3);
        let member = l.member_of();
        for (i, op) in l.tape.ops.iter().enumerate() {
            if !matches!(op, Op::Const(_) | Op::Sym(_)) {
                assert!(member[i].is_some(), "scalar operation {i}: {op:?}");
            }
        }
        // each family's members in lane order share the shape of lane 0
        for &s in &l.families {
            for b in 1..l.lanes {
                assert_eq!(std::mem::discriminant(&l.tape.ops[s]), std::mem::discriminant(&l.tape.ops[s + b]));
            }
        }
        // same outputs at a state
        let n = eq.model.pool.symbols().len();
        let syms: Vec<f64> = (0..n).map(|i| 0.3 + 0.17 * i as f64).collect();
        let a = tape.eval(&syms, &mut Vec::new());
        let b = l.tape.eval(&syms, &mut Vec::new());
        assert_eq!(
            a.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            b.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        );
    }

    /// The launcher's lanes are its three slosh modes `k` (a family for
    /// each tank), not its six bobs `[j, k]` (as many vectors, fewer
    /// operations in families), its two tanks or its two bending modes.
    #[test]
    fn the_launchers_lanes_are_its_modes() {
        let file = format!("{}/../../models/launcher.eom", env!("CARGO_MANIFEST_DIR"));
        let src = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{file}: {e}"));
        let (_, _, l) = laned(&src);
        assert_eq!(l.map(|l| l.lanes), Some(3));
    }

    /// A chain couples each link to the next: the links' operations are
    /// not one computation repeated, and too little of the arithmetic
    /// forms families for the tape to be laned.
    #[test]
    fn a_chain_is_not_laned() {
        let src = "model C { index i in 0..4; parameters { m[i], l[i], g } coordinates { th[i] }
            let p[i] = sum(k in 0..i+1: vec(l[k]*sin(th[k]), -l[k]*cos(th[k]), 0));
            kinetic = sum(i: 1/2*m[i]*norm2(der(p[i])));
            potential = sum(i: m[i]*g*p[i].y); }";
        let (_, tape, l) = laned(src);
        let total: usize = tape.ops.iter().map(weight).sum();
        assert!(l.is_none(), "laned: {:?} of {total}", l.map(|l| l.families.len()));
    }
}
