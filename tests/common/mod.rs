//! Helpers shared by the integration tests.
#![allow(dead_code)]

use eom::interp::{Evaluation, Interpreter};
use eom::state::Point;
use eom_symbolic::algebra::expr::SymKind;

/// A small deterministic generator (xorshift64*), so tests need no seed
/// handling and fail reproducibly.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [a, b).
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.unit()
    }
}

/// Path of a model file of this repository.
pub fn model_path(rel: &str) -> String {
    format!("{}/{}", env!("CARGO_MANIFEST_DIR"), rel)
}

/// Derives a model file of this repository.
pub fn load(rel: &str) -> Interpreter {
    let src = std::fs::read_to_string(model_path(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"));
    Interpreter::from_text(&src).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// Derives inline model text.
pub fn load_text(src: &str) -> Interpreter {
    Interpreter::from_text(src).unwrap_or_else(|e| panic!("{e}"))
}

/// A random point: parameters positive in [0.5, 2), coordinates in
/// [-1, 1), velocities, rates and inputs in [-1, 1), time in [0, 1).
pub fn random_point(it: &Interpreter, rng: &mut Rng) -> Point {
    let p = it.eq.pool();
    let values: Vec<f64> = p
        .symbols()
        .iter()
        .map(|s| match s.kind {
            SymKind::Param(_) => rng.range(0.5, 2.0),
            SymKind::Time => rng.range(0.0, 1.0),
            _ => rng.range(-1.0, 1.0),
        })
        .collect();
    let t = values[it.eq.model.time.0 as usize];
    Point { values, t }
}

/// The value of a named symbol at a point.
pub fn val(it: &Interpreter, pt: &Point, name: &str) -> f64 {
    let s = it.eq.pool().find_symbol(name).unwrap_or_else(|| panic!("no symbol {name}"));
    pt.values[s.0 as usize]
}

/// Evaluates at a point.
pub fn eval(it: &Interpreter, pt: &Point) -> Evaluation {
    it.evaluate(&pt.values)
}

/// Asserts `|a - b| <= tol * max(1, |b|)`.
#[track_caller]
pub fn close(a: f64, b: f64, tol: f64, what: &str) {
    if a.is_infinite() && a == b {
        return;
    }
    assert!((a - b).abs() <= tol * b.abs().max(1.0), "{what}: {a} vs expected {b} (diff {:e})", a - b);
}

/// The JSON of the parameters, rates and inputs of a point, shaped like
/// the generated structs (for `serde_json::from_value`), and `q`, `w`.
pub fn struct_values(
    it: &Interpreter,
    pt: &Point,
) -> (serde_json::Value, serde_json::Value, serde_json::Value, Vec<f64>, Vec<f64>) {
    use eom::state::nest;
    let m = &it.eq.model;
    let get = |s: eom_symbolic::algebra::expr::SymId| pt.values[s.0 as usize];
    let mut params = serde_json::Map::new();
    let mut rates = serde_json::Map::new();
    for f in &m.params.families {
        let flat: Vec<f64> = (f.start..f.start + f.len()).map(|k| get(m.params.elements[k].sym)).collect();
        params.insert(f.name.clone(), nest(&flat, &f.dims));
        if let Some(order) = f.varying {
            let mut dims = f.dims.clone();
            if order > 1 {
                dims.push(order as usize);
            }
            let flat: Vec<f64> = (f.start..f.start + f.len())
                .flat_map(|k| m.param_rates[k].iter().map(|s| get(*s)).collect::<Vec<_>>())
                .collect();
            rates.insert(f.name.clone(), nest(&flat, &dims));
        }
    }
    let mut inputs = serde_json::Map::new();
    for f in &m.inputs.families {
        let flat: Vec<f64> = (f.start..f.start + f.len()).map(|k| get(m.inputs.elements[k].sym)).collect();
        inputs.insert(f.name.clone(), nest(&flat, &f.dims));
    }
    let q = m.coords.elements.iter().map(|c| get(c.sym)).collect();
    let w = m.velocities.iter().map(|v| get(v.sym)).collect();
    (params.into(), rates.into(), inputs.into(), q, w)
}

/// Scales the coordinates of each unit-norm group (quaternions) of the
/// model to unit length, as the integrators keep them.
pub fn unit_quaternions(it: &Interpreter, mut pt: Point) -> Point {
    for g in &it.eq.norm_groups {
        let syms: Vec<usize> = g.iter().map(|&i| it.eq.model.coords.elements[i].sym.0 as usize).collect();
        let n = syms.iter().map(|&s| pt.values[s] * pt.values[s]).sum::<f64>().sqrt();
        for s in syms {
            pt.values[s] /= n;
        }
    }
    pt
}

/// Direction cosines from NED to body axes for 3-2-1 Euler angles, written
/// out (Stevens & Lewis, Aircraft Control and Simulation, eq. 1.3-20).
pub fn dcm_euler(phi: f64, th: f64, psi: f64) -> nalgebra::Matrix3<f64> {
    let (sf, cf, st, ct, ss, cs) = (phi.sin(), phi.cos(), th.sin(), th.cos(), psi.sin(), psi.cos());
    nalgebra::Matrix3::new(
        ct * cs,
        ct * ss,
        -st,
        sf * st * cs - cf * ss,
        sf * st * ss + cf * cs,
        sf * ct,
        cf * st * cs + sf * ss,
        cf * st * ss - sf * cs,
        cf * ct,
    )
}

/// The same for a unit quaternion `e = (e0, e1, e2, e3)`, scalar first
/// (Stevens & Lewis eq. 1.3-33).
pub fn dcm_quat(e: &[f64]) -> nalgebra::Matrix3<f64> {
    let (e0, e1, e2, e3) = (e[0], e[1], e[2], e[3]);
    nalgebra::Matrix3::new(
        e0 * e0 + e1 * e1 - e2 * e2 - e3 * e3,
        2.0 * (e1 * e2 + e0 * e3),
        2.0 * (e1 * e3 - e0 * e2),
        2.0 * (e1 * e2 - e0 * e3),
        e0 * e0 - e1 * e1 + e2 * e2 - e3 * e3,
        2.0 * (e2 * e3 + e0 * e1),
        2.0 * (e1 * e3 + e0 * e2),
        2.0 * (e2 * e3 - e0 * e1),
        e0 * e0 - e1 * e1 - e2 * e2 + e3 * e3,
    )
}

/// The macro's code for model `M` equals the interpreter of `file` at
/// `samples` random states, entry by entry to `tol`: M, f, der(q), energies
/// and the kinematic singularity measure.
pub fn compiled_matches_interpreter<M: eom::Model<NQ, NV>, const NQ: usize, const NV: usize>(
    file: &str,
    seed: u64,
    samples: usize,
    tol: f64,
) {
    let it = load(file);
    assert_eq!((it.eq.nq(), it.eq.nv()), (NQ, NV), "{file}: sizes");
    let mut rng = Rng::new(seed);
    for _ in 0..samples {
        let pt = unit_quaternions(&it, random_point(&it, &mut rng));
        let (pj, rj, uj, q, w) = struct_values(&it, &pt);
        let p: M::Parameters = serde_json::from_value(pj).unwrap_or_else(|e| panic!("{file}: parameters: {e}"));
        let r: M::Rates = serde_json::from_value(rj).unwrap_or_else(|e| panic!("{file}: rates: {e}"));
        let u: M::Inputs = serde_json::from_value(uj).unwrap_or_else(|e| panic!("{file}: inputs: {e}"));
        let q = nalgebra::SVector::<f64, NQ>::from_column_slice(&q);
        let w = nalgebra::SVector::<f64, NV>::from_column_slice(&w);
        let d = M::dynamics(pt.t, &q, &w, &p, &r, &u);
        let (mc, fc, qc) = (d.mass, d.forces, d.rates);
        let ec = M::energy(pt.t, &q, &w, &p, &r, &u);
        let ev = eval(&it, &pt);
        for i in 0..NV {
            for j in 0..NV {
                close(mc[(i, j)], ev.mass[(i, j)], tol, &format!("{file} M[{i},{j}]"));
            }
            close(fc[i], ev.forces[i], tol, &format!("{file} f[{i}]"));
        }
        for i in 0..NQ {
            close(qc[i], ev.rates[i], tol, &format!("{file} der(q)[{i}]"));
        }
        close(ec.kinetic, ev.energy.kinetic, tol, "T");
        close(ec.potential, ev.energy.potential, tol, "U");
        close(ec.dissipation, ev.energy.dissipation, tol, "D");
        close(d.margin, ev.margin, tol, "kinematic singularity measure");
        close(M::kinematic_margin(pt.t, &q, &p, &r), ev.margin, tol, "kinematic_margin");
        // The generated factorization against the dense Cholesky of the
        // interpreter's M and f (random parameters can make M indefinite, an
        // inertia with a large product term: then both fail alike). The two
        // M agree to `tol`; the solutions to `tol` times M's condition
        // number, bounded here by 1e3 (the random parameters are within a
        // factor 4 of each other).
        let fused = M::accelerations(pt.t, &q, &w, &p, &r, &u);
        // One body for the evaluation and the factorization: the same
        // arithmetic as `dynamics`, the kinematic check and `solve_mass`,
        // so the same bits and the same error.
        let separate = eom::runtime::kinematic_check(d.margin)
            .and_then(|()| M::solve_mass(&d.mass, &d.forces).map(|a| (d.rates, a)));
        let bits = |x: &Result<(nalgebra::SVector<f64, NQ>, nalgebra::SVector<f64, NV>), eom::runtime::EvalError>| {
            x.clone().map(|(qd, a)| (qd.map(f64::to_bits), a.map(f64::to_bits)))
        };
        assert_eq!(bits(&fused), bits(&separate), "{file}: accelerations against dynamics and solve_mass");
        let generated = fused.map(|(_, a)| a);
        match eom::runtime::solve_spd(ev.mass.clone(), &ev.forces) {
            Ok(dense) => {
                let a = generated.unwrap_or_else(|e| panic!("{file}: {e}"));
                let scale = dense.norm().max(1.0);
                for i in 0..NV {
                    close(a[i] / scale, dense[i] / scale, 1e3 * tol, &format!("{file} der(w)[{i}]"));
                }
            }
            Err(e) => assert_eq!(generated.err(), Some(e), "{file}: the dense solve failed"),
        }
    }
}

/// The full equations `M der(w) − f`, one expression per velocity, with the
/// acceleration symbols `der(w)` that `truncated_equations` created (call it
/// first).
pub fn full_equations(
    eq: &mut eom_symbolic::mechanics::equations::Equations,
) -> Vec<eom_symbolic::algebra::expr::ExprId> {
    let nv = eq.nv();
    let acc_syms: Vec<_> = eq
        .model
        .velocities
        .iter()
        .map(|v| {
            let name = format!("der({})", eq.pool().symbol(v.sym).name);
            eq.pool().find_symbol(&name).unwrap_or_else(|| panic!("{name}"))
        })
        .collect();
    let acc: Vec<_> = acc_syms.iter().map(|&s| eq.model.pool.sym(s)).collect();
    (0..nv)
        .map(|r| {
            let p = &mut eq.model.pool;
            let terms: Vec<_> = (0..nv).map(|s| p.mul2(eq.mass[r * nv + s], acc[s])).collect();
            let ma = p.add(&terms);
            p.sub(ma, eq.forces[r])
        })
        .collect()
}

/// The generated factorization of model `M` (`M::solve_mass`, LDLᵀ written
/// out over `M::MASS_PATTERN`) on `trials` random symmetric positive
/// definite matrices with exactly that pattern (entries of magnitudes from
/// 10⁻³ to 10³, so the pivots span six decades, and positive definite by
/// strict diagonal dominance): the solution against nalgebra's LU with
/// partial pivoting (an independent method) to 1e-10 relative; NaN put in
/// every entry outside the pattern changes nothing (they are never read);
/// and the failures give the runtime solve's errors: a zeroed velocity
/// (singular), a negative pivot (indefinite), NaN in `M` or `f`.
pub fn generated_solve_matches_lu<M: eom::Model<NQ, NV>, const NQ: usize, const NV: usize>(seed: u64, trials: usize) {
    use eom::runtime::{EvalError, solve_planned};
    use nalgebra::{SMatrix, SVector};
    let pattern = M::MASS_PATTERN.unwrap_or_else(|| panic!("{}: no mass pattern", M::NAME));
    let mut rng = Rng::new(seed);
    let mut inside = SMatrix::<bool, NV, NV>::from_element(false);
    for &(i, j) in pattern {
        inside[(i, j)] = true;
        inside[(j, i)] = true;
    }
    for trial in 0..trials {
        let mut m = SMatrix::<f64, NV, NV>::zeros();
        let scale: Vec<f64> = (0..NV).map(|_| 10f64.powf(rng.range(-1.5, 1.5))).collect();
        for &(i, j) in pattern {
            if i != j {
                let v = rng.range(-1.0, 1.0) * scale[i] * scale[j];
                m[(i, j)] = v;
                m[(j, i)] = v;
            }
        }
        for i in 0..NV {
            let off: f64 = (0..NV).filter(|&j| j != i).map(|j| m[(i, j)].abs() / scale[j]).sum::<f64>();
            m[(i, i)] = (off + rng.range(0.1, 1.0)) * scale[i];
        }
        let f = SVector::<f64, NV>::from_fn(|_, _| rng.range(-1.0, 1.0));
        let what = format!("{} trial {trial}", M::NAME);
        let ours = M::solve_mass(&m, &f).unwrap_or_else(|e| panic!("{what}: {e}"));
        let lu = nalgebra::DMatrix::from_column_slice(NV, NV, m.as_slice())
            .lu()
            .solve(&nalgebra::DVector::from_column_slice(f.as_slice()))
            .unwrap_or_else(|| panic!("{what}: LU failed"));
        let err = (nalgebra::DVector::from_column_slice(ours.as_slice()) - &lu).norm() / lu.norm();
        assert!(err < 1e-10, "{what}: relative difference {err:e} from LU");
        let mut poisoned = m;
        for i in 0..NV {
            for j in 0..NV {
                if !inside[(i, j)] && i != j {
                    poisoned[(i, j)] = f64::NAN;
                }
            }
        }
        assert_eq!(M::solve_mass(&poisoned, &f), Ok(ours), "{what}: an entry outside the pattern was read");
        // failures: the runtime's errors, for the same inputs
        let v = trial % NV;
        let mut singular = m;
        for k in 0..NV {
            singular[(v, k)] = 0.0;
            singular[(k, v)] = 0.0;
        }
        let mut indefinite = m;
        indefinite[(v, v)] = -m[(v, v)];
        let mut nan_m = m;
        let &(a, b) = &pattern[trial % pattern.len()];
        nan_m[(a, b)] = f64::NAN;
        nan_m[(b, a)] = f64::NAN;
        let mut nan_f = f;
        nan_f[v] = f64::NAN;
        for (case, mm, ff, expected) in [
            ("singular", singular, f, EvalError::SingularMassMatrix),
            ("indefinite", indefinite, f, EvalError::SingularMassMatrix),
            ("NaN in M", nan_m, f, EvalError::NonFinite { what: "mass matrix".into() }),
            ("NaN in f", m, nan_f, EvalError::NonFinite { what: "force vector".into() }),
        ] {
            assert_eq!(M::solve_mass(&mm, &ff), Err(expected.clone()), "{what}: {case}");
            assert_eq!(solve_planned(M::elimination(), &mm, &ff), Err(expected), "{what}: {case} (runtime)");
        }
    }
}
