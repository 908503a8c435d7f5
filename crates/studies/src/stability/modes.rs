//! Eigenvalues of a plane system, and each mode's label from its
//! participation factors.
//!
//! With right eigenvectors `U` and left ones `W = U⁻¹` of `A`, the
//! participation of state `i` in mode `k` is `p_ik = u_ik w_ki` (Pérez-Arriaga,
//! Verghese & Schweppe, IEEE Trans. PAS-101, 1982): dimensionless, the same
//! whatever units the states carry, and `Σ_i p_ik = 1`. A group's share is
//! `Σ_{i∈group} |p_ik| / Σ_i |p_ik|`; the mode takes the name of the group
//! with the largest share (`rigid`, `slosh j k`, `bending b`, `actuator`,
//! `controller`) followed by the plane.
//!
//! Frequency and damping of an eigenvalue `λ`: the natural frequency
//! `f = |λ| / 2π` (Hz) and the damping ratio `ζ = −Re λ / |λ|` (so a stable
//! real root has `ζ = 1`, an unstable one `ζ = −1`); one of each complex
//! pair is kept (`Im λ ≥ 0`).

use super::eigen::decompose;
use super::plane::{Group, PlaneSystem};
use nalgebra::{Complex, DMatrix};

/// One mode.
#[derive(Clone, Debug, PartialEq)]
pub struct Mode {
    /// `group plane`, e.g. `slosh 0 0 pitch`.
    pub label: String,
    /// The eigenvalue, 1/s.
    pub eigenvalue: Complex<f64>,
    /// Natural frequency `|λ|/2π`, Hz.
    pub frequency_hz: f64,
    /// Damping ratio `−Re λ/|λ|` (NaN for λ = 0).
    pub damping: f64,
    /// Share of each group of the plane system, in its order.
    pub shares: Vec<f64>,
    /// The right eigenvector (plane state order).
    pub vector: Vec<Complex<f64>>,
    /// Residue factors of the loop transfer function: `(c u_k)(w_k b)`
    /// (set by [`eigen`] when given the loop's `b` and `c`).
    pub residue: Complex<f64>,
}

/// The modes of `a` with the groups of `groups` (see the module
/// documentation). With `lp = Some((b, c))`, each mode's residue factor of
/// `c (sI − A)⁻¹ b`.
pub fn eigen(
    a: &DMatrix<f64>,
    groups: &[Group],
    plane: &str,
    lp: Option<(&nalgebra::DVector<f64>, &nalgebra::RowDVector<f64>)>,
) -> Result<Vec<Mode>, String> {
    let (lambda, u, w) = decompose(a)?;
    let n = lambda.len();
    let mut out = Vec::new();
    for k in 0..n {
        let l = lambda[k];
        if l.im < 0.0 {
            continue;
        }
        let p: Vec<f64> = (0..n).map(|i| (u[(i, k)] * w[(k, i)]).norm()).collect();
        let total: f64 = p.iter().sum();
        let shares: Vec<f64> = groups.iter().map(|g| g.states.iter().map(|&i| p[i]).sum::<f64>() / total).collect();
        let best = (0..groups.len()).max_by(|&x, &y| shares[x].total_cmp(&shares[y])).unwrap_or(0);
        let residue = match lp {
            Some((b, c)) => {
                let cu: Complex<f64> = (0..n).map(|i| u[(i, k)] * c[i]).sum();
                let wb: Complex<f64> = (0..n).map(|i| w[(k, i)] * b[i]).sum();
                cu * wb
            }
            None => Complex::new(0.0, 0.0),
        };
        let mag = l.norm();
        out.push(Mode {
            label: format!("{} {plane}", groups.get(best).map(|g| g.name.as_str()).unwrap_or("rigid")),
            eigenvalue: l,
            frequency_hz: mag / (2.0 * std::f64::consts::PI),
            damping: if mag > 0.0 { -l.re / mag } else { f64::NAN },
            shares,
            vector: (0..n).map(|i| u[(i, k)]).collect(),
            residue,
        });
    }
    out.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    Ok(out)
}

/// The modes of a plane system: closed loop, and open loop (the broken
/// loop without the controller's integrator: the vehicle and its actuator
/// with the gimbal command held).
pub fn plane_modes(sys: &PlaneSystem) -> Result<(Vec<Mode>, Vec<Mode>), String> {
    let name = sys.plane.name();
    let closed = eigen(&sys.closed, &sys.groups, name, None)?;
    let keep: Vec<usize> = (0..sys.names.len()).filter(|&i| i != sys.controller).collect();
    let a = sys.broken.select_rows(&keep).select_columns(&keep);
    let groups: Vec<Group> = sys
        .groups
        .iter()
        .filter(|g| g.name != "controller")
        .map(|g| Group { name: g.name.clone(), states: g.states.clone() })
        .collect();
    let open = eigen(&a, &groups, name, None)?;
    Ok((closed, open))
}
