//! The variables of an exported model, under the model's own names.
//!
//! Naming (FMI's structured convention, indices as the model declares them,
//! so `psi[0,1]` is the model's `psi[0, 1]`):
//! * `time`, s: the independent variable;
//! * states: each coordinate by its name (`xn`, `e0`, `psi_z[1,2]`), then
//!   each velocity: an ordinary velocity as `der(x)` (it is the derivative
//!   of state `x`), a quasi-velocity by its name (`wx`);
//! * state derivatives that are not themselves states: `der(w)` of a
//!   quasi-velocity, `der(x,2)` of an ordinary velocity `der(x)`, and
//!   `der(e0)` of a coordinate whose rate is a kinematic expression;
//! * parameters by name (constant, `causality="parameter"`), time-varying
//!   parameters as inputs with their rates as further inputs, `der(m)` and
//!   `der(m,2)`: each follows the Taylor polynomial of the value and rates
//!   last set, from the time they were set (left alone, the mass drains
//!   at its given rate, as in `eom simulate`; driven, it is what the
//!   importer drives), in Model Exchange and Co-Simulation alike;
//! * the model's inputs by name;
//! * outputs `kinetic_energy` (J), `potential_energy` (J),
//!   `dissipation_function` (the Rayleigh function, W) and, for kinematics
//!   with singular states, `singularity_margin` (dimensionless; `cos θ`
//!   for 3-2-1 Euler angles);
//! * `eom.tolerance`: the co-simulation integrator's relative and absolute
//!   tolerance (tunable parameter).

use crate::state::Point;
use eom_fmu::description::{Description, FORMAT, Integrator, Role, Variable};
use eom_symbolic::algebra::expr::{Node, SymId};
use eom_symbolic::mechanics::equations::Equations;
use sha2::Digest;
use std::collections::HashMap;

/// An exported model: what the archive's files are written from.
#[derive(Clone, Debug)]
pub struct Exported {
    /// The binary's description (variables in `modelDescription.xml` order).
    pub desc: Description,
    /// The tape's text.
    pub tape_text: String,
    /// For each variable, the index of the variable it is the derivative
    /// of (states' derivatives).
    pub derivative_of: Vec<Option<usize>>,
    /// The derivative variable of each state, in state order.
    pub derivatives: Vec<usize>,
    /// Outputs (variable indices) with the variables they depend on.
    pub outputs: Vec<(usize, Vec<usize>)>,
    /// Dependencies of each state derivative (state order).
    pub derivative_deps: Vec<Vec<usize>>,
    /// Start time, s (the state's `t`).
    pub start_time: f64,
    /// The model's own name (`modelName`; `desc.model` is its C identifier).
    pub name: String,
}

/// The first variable name of `ex` that two variables share, as an error
/// naming both (FMI requires unique names; a model may declare a name the
/// FMU gives its own variables: `time`, `kinetic_energy`,
/// `potential_energy`, `dissipation_function`, `eom.tolerance`).
pub fn name_clash(ex: &Exported) -> Option<String> {
    let mut seen: std::collections::HashMap<&str, &str> = std::collections::HashMap::new();
    for v in &ex.desc.variables {
        if let Some(first) = seen.insert(v.name.as_str(), v.description.as_str()) {
            return Some(format!(
                "the FMU would have two variables named `{}` ({first}; {}): FMI requires unique names; rename it in the model",
                v.name, v.description
            ));
        }
    }
    None
}

/// The model's name as a C identifier, as FMI requires a model identifier
/// (it names the binary): every character but ASCII letters, digits and
/// `_` replaced by `_`, and `_` before a leading digit (`Föhn` → `F_hn`).
pub fn model_identifier(name: &str) -> String {
    let mut id: String = name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect();
    if id.is_empty() || id.starts_with(|c: char| c.is_ascii_digit()) {
        id.insert(0, '_');
    }
    id
}

/// `der(der(x))` as FMI writes it, `der(x,2)`; other names unchanged.
pub fn fmi_name(name: &str) -> String {
    let mut inner = name;
    let mut order = 0;
    while let Some(rest) = inner.strip_prefix("der(").and_then(|r| r.strip_suffix(')')) {
        inner = rest;
        order += 1;
    }
    match order {
        0 => name.to_string(),
        1 => format!("der({inner})"),
        n => format!("der({inner},{n})"),
    }
}

/// The variables, tape and structure of `eq` with start values from `point`.
pub fn exported(eq: &Equations, point: &Point, tolerance: f64, integrator: Integrator) -> Result<Exported, String> {
    let m = &eq.model;
    let pool = eq.pool();
    let (nq, nv) = (eq.nq(), eq.nv());
    let mut vars: Vec<Variable> = Vec::new();
    let push = |vars: &mut Vec<Variable>, name: String, role: Role, start: Option<f64>, description: &str| {
        let vr = vars.len() as u32;
        vars.push(Variable { name, vr, role, start, description: description.to_string() });
        vars.len() - 1
    };
    let at = |s: SymId| point.values[s.0 as usize];
    push(&mut vars, "time".into(), Role::Time, None, "time, s");
    let mut state_var = Vec::with_capacity(nq + nv);
    let coord_names: Vec<String> =
        m.coords.families.iter().flat_map(|f| (0..f.len()).map(move |k| f.element_name(k))).collect();
    for (k, c) in m.coords.elements.iter().enumerate() {
        state_var.push(push(&mut vars, coord_names[k].clone(), Role::State(k), Some(at(c.sym)), "coordinate"));
    }
    let vel_table = eq.model.velocity_table();
    let vel_names: Vec<String> =
        vel_table.families.iter().flat_map(|f| (0..f.len()).map(move |k| f.element_name(k))).collect();
    for (j, v) in m.velocities.iter().enumerate() {
        let name = match v.coord {
            Some(c) => format!("der({})", coord_names[c]),
            None => vel_names[j].clone(),
        };
        let what = if v.coord.is_some() { "velocity" } else { "quasi-velocity" };
        state_var.push(push(&mut vars, name, Role::State(nq + j), Some(at(v.sym)), what));
    }
    // Derivatives: an ordinary coordinate's is its velocity state.
    let mut derivatives = Vec::with_capacity(nq + nv);
    for (k, (name, rate)) in coord_names.iter().zip(&eq.rates).enumerate() {
        let ordinary = m.velocities.iter().position(|v| v.coord == Some(k));
        match ordinary {
            Some(j) if matches!(pool.node(*rate), Node::Sym(s) if *s == m.velocities[j].sym) => {
                derivatives.push(state_var[nq + j]);
            }
            _ => {
                let name = format!("der({name})");
                derivatives.push(push(&mut vars, name, Role::Derivative(k), None, "coordinate rate"));
            }
        }
    }
    for j in 0..nv {
        let name = fmi_name(&format!("der({})", vars[state_var[nq + j]].name));
        derivatives.push(push(&mut vars, name, Role::Derivative(nq + j), None, "acceleration"));
    }
    let mut outputs_vars = vec![
        (push(&mut vars, "kinetic_energy".into(), Role::Kinetic, None, "kinetic energy T, J"), vec![eq.kinetic]),
        (
            push(&mut vars, "potential_energy".into(), Role::Potential, None, "potential energy U, J"),
            vec![eq.potential],
        ),
        (
            push(
                &mut vars,
                "dissipation_function".into(),
                Role::Dissipation,
                None,
                "Rayleigh dissipation function D, W",
            ),
            vec![eq.dissipation],
        ),
    ];
    if !eq.margins.is_empty() {
        let i = push(
            &mut vars,
            "singularity_margin".into(),
            Role::Margin,
            None,
            "kinematic singularity measure (0 at a singular state)",
        );
        outputs_vars.push((i, eq.margins.clone()));
    }
    // Parameters, time-varying parameters with their rates, inputs.
    let param_names: Vec<String> =
        m.params.families.iter().flat_map(|f| (0..f.len()).map(move |k| f.element_name(k))).collect();
    let mut sym_var: HashMap<SymId, usize> = HashMap::new();
    for (k, p) in m.params.elements.iter().enumerate() {
        if m.param_rates[k].is_empty() {
            push(&mut vars, param_names[k].clone(), Role::Parameter(p.sym.0), Some(at(p.sym)), "parameter");
        } else {
            let i = push(
                &mut vars,
                param_names[k].clone(),
                Role::Input(p.sym.0),
                Some(at(p.sym)),
                "time-varying parameter",
            );
            sym_var.insert(p.sym, i);
            for r in &m.param_rates[k] {
                let name = fmi_name(&pool.symbol(*r).name);
                let i = push(&mut vars, name, Role::Input(r.0), Some(at(*r)), "rate of a time-varying parameter");
                sym_var.insert(*r, i);
            }
        }
    }
    let input_names: Vec<String> =
        m.inputs.families.iter().flat_map(|f| (0..f.len()).map(move |k| f.element_name(k))).collect();
    for (k, u) in m.inputs.elements.iter().enumerate() {
        let i = push(&mut vars, input_names[k].clone(), Role::Input(u.sym.0), Some(at(u.sym)), "input");
        sym_var.insert(u.sym, i);
    }
    push(
        &mut vars,
        "eom.tolerance".into(),
        Role::Tolerance,
        Some(tolerance),
        "co-simulation integrator tolerance (relative and absolute)",
    );
    // Knowns in continuous time: time, states, inputs.
    sym_var.insert(m.time, 0);
    for (k, c) in m.coords.elements.iter().enumerate() {
        sym_var.insert(c.sym, state_var[k]);
    }
    for (j, v) in m.velocities.iter().enumerate() {
        sym_var.insert(v.sym, state_var[nq + j]);
    }
    let deps = |roots: &[eom_symbolic::algebra::expr::ExprId]| -> Vec<usize> {
        let mut d: Vec<usize> = pool.symbols_in(roots).iter().filter_map(|s| sym_var.get(s).copied()).collect();
        d.sort_unstable();
        d.dedup();
        d
    };
    // der(w) = M⁻¹ f: every entry of M and f may reach every acceleration.
    let mut mf = eq.mass.clone();
    mf.extend(&eq.forces);
    let acc_deps = deps(&mf);
    let mut derivative_deps: Vec<Vec<usize>> = (0..nq).map(|k| deps(&eq.rates[k..=k])).collect();
    derivative_deps.extend((0..nv).map(|_| acc_deps.clone()));
    let outputs: Vec<(usize, Vec<usize>)> = outputs_vars.iter().map(|(i, roots)| (*i, deps(roots))).collect();
    let mut derivative_of = vec![None; vars.len()];
    for (k, &d) in derivatives.iter().enumerate() {
        derivative_of[d] = Some(state_var[k]);
    }
    let tape_text = eq.tape().to_text();
    let states: Vec<u32> =
        m.coords.elements.iter().map(|c| c.sym.0).chain(m.velocities.iter().map(|v| v.sym.0)).collect();
    let mut desc = Description {
        format: FORMAT,
        model: model_identifier(&m.name),
        token: String::new(),
        symbols: pool.symbols().len(),
        time: m.time.0,
        states,
        nq,
        norm_groups: eq.norm_groups.clone(),
        taylor: m
            .params
            .elements
            .iter()
            .zip(&m.param_rates)
            .filter(|(_, r)| !r.is_empty())
            .map(|(p, r)| std::iter::once(p.sym.0).chain(r.iter().map(|s| s.0)).collect())
            .collect(),
        variables: vars,
        tolerance,
        integrator,
    };
    let mut h = sha2::Sha256::new();
    h.update(tape_text.as_bytes());
    h.update(serde_json::to_string(&desc).map_err(|e| e.to_string())?.as_bytes());
    let hex: String = h.finalize().iter().map(|b| format!("{b:02x}")).collect();
    desc.token = format!("{{{}-{}-{}-{}-{}}}", &hex[0..8], &hex[8..12], &hex[12..16], &hex[16..20], &hex[20..32]);
    Ok(Exported {
        desc,
        tape_text,
        derivative_of,
        derivatives,
        outputs,
        derivative_deps,
        start_time: point.t,
        name: m.name.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_identifiers_are_c_identifiers() {
        assert_eq!(model_identifier("CartPole"), "CartPole");
        assert_eq!(model_identifier("Föhn"), "F_hn");
        assert_eq!(model_identifier("2stage"), "_2stage");
    }

    #[test]
    fn derivative_names_follow_fmi() {
        assert_eq!(fmi_name("der(x)"), "der(x)");
        assert_eq!(fmi_name("der(der(psi[0,1]))"), "der(psi[0,1],2)");
        assert_eq!(fmi_name("m"), "m");
    }
}
