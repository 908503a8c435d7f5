//! `modelDescription.xml` for FMI 3.0 and FMI 2.0 (written by hand: the
//! document is flat, and a writer crate would add nothing but escaping).

use super::{Exported, Version};
use eom_fmu::description::Role;
use std::fmt::Write;

/// Escapes text for an XML attribute.
pub fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            c => o.push(c),
        }
    }
    o
}

/// A float as XML (the shortest text that reads back exactly).
fn num(x: f64) -> String {
    format!("{x:?}")
}

struct Kind {
    causality: &'static str,
    variability: &'static str,
    initial: Option<&'static str>,
}

fn kind(role: Role) -> Kind {
    let k = |causality, variability, initial| Kind { causality, variability, initial };
    match role {
        Role::Time => k("independent", "continuous", None),
        Role::Parameter(_) => k("parameter", "fixed", Some("exact")),
        Role::Tolerance => k("parameter", "tunable", Some("exact")),
        Role::Input(_) => k("input", "continuous", None),
        Role::State(_) => k("local", "continuous", Some("exact")),
        Role::Derivative(_) => k("local", "continuous", Some("calculated")),
        Role::Kinetic | Role::Potential | Role::Dissipation | Role::Margin => {
            k("output", "continuous", Some("calculated"))
        }
    }
}

fn initial_unknowns(ex: &Exported) -> Vec<usize> {
    let mut v: Vec<usize> = ex
        .desc
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| matches!(kind(v.role).initial, Some("calculated")))
        .map(|(i, _)| i)
        .collect();
    v.sort_unstable();
    v
}

fn header(ex: &Exported) -> String {
    format!(
        "generationTool=\"eom {}\" description=\"{}: equations of motion derived by eom from its energies\" variableNamingConvention=\"structured\"",
        env!("CARGO_PKG_VERSION"),
        escape(&ex.name)
    )
}

/// The model description.
pub fn model_description(ex: &Exported, version: Version) -> String {
    match version {
        Version::Fmi3 => fmi3(ex),
        Version::Fmi2 => fmi2(ex),
    }
}

fn fmi3(ex: &Exported) -> String {
    let d = &ex.desc;
    let id = escape(&d.model);
    let mut s = String::new();
    let vr = |i: usize| d.variables[i].vr.to_string();
    let list = |v: &[usize]| v.iter().map(|&i| vr(i)).collect::<Vec<_>>().join(" ");
    writeln!(s, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>").unwrap();
    writeln!(
        s,
        "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"{}\" instantiationToken=\"{}\" {}>",
        escape(&ex.name),
        d.token,
        header(ex)
    )
    .unwrap();
    writeln!(s, "  <ModelExchange modelIdentifier=\"{id}\" needsCompletedIntegratorStep=\"false\" canGetAndSetFMUState=\"false\" canSerializeFMUState=\"false\"/>").unwrap();
    writeln!(s, "  <CoSimulation modelIdentifier=\"{id}\" canHandleVariableCommunicationStepSize=\"true\" hasEventMode=\"false\" canGetAndSetFMUState=\"false\" canSerializeFMUState=\"false\"/>").unwrap();
    writeln!(s, "  <LogCategories>\n    <Category name=\"logStatusError\" description=\"refused calls and numerical failures\"/>\n  </LogCategories>").unwrap();
    writeln!(s, "  <DefaultExperiment startTime=\"{}\" tolerance=\"{}\"/>", num(ex.start_time), num(d.tolerance))
        .unwrap();
    writeln!(s, "  <ModelVariables>").unwrap();
    for (i, v) in d.variables.iter().enumerate() {
        let k = kind(v.role);
        write!(
            s,
            "    <Float64 name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\" variability=\"{}\"",
            escape(&v.name),
            v.vr,
            escape(&v.description),
            k.causality,
            k.variability
        )
        .unwrap();
        if let Some(init) = k.initial {
            write!(s, " initial=\"{init}\"").unwrap();
        }
        if let Some(x) = v.start {
            write!(s, " start=\"{}\"", num(x)).unwrap();
        }
        if let Some(of) = ex.derivative_of[i] {
            write!(s, " derivative=\"{}\"", vr(of)).unwrap();
        }
        writeln!(s, "/>").unwrap();
    }
    writeln!(s, "  </ModelVariables>\n  <ModelStructure>").unwrap();
    for (i, deps) in &ex.outputs {
        writeln!(s, "    <Output valueReference=\"{}\" dependencies=\"{}\"/>", vr(*i), list(deps)).unwrap();
    }
    for (k, &i) in ex.derivatives.iter().enumerate() {
        writeln!(
            s,
            "    <ContinuousStateDerivative valueReference=\"{}\" dependencies=\"{}\"/>",
            vr(i),
            list(&ex.derivative_deps[k])
        )
        .unwrap();
    }
    for i in initial_unknowns(ex) {
        writeln!(s, "    <InitialUnknown valueReference=\"{}\"/>", vr(i)).unwrap();
    }
    writeln!(s, "  </ModelStructure>\n</fmiModelDescription>").unwrap();
    s
}

fn fmi2(ex: &Exported) -> String {
    let d = &ex.desc;
    let id = escape(&d.model);
    let mut s = String::new();
    // FMI 2.0 refers to variables by their 1-based position.
    let list = |v: &[usize]| v.iter().map(|&i| (i + 1).to_string()).collect::<Vec<_>>().join(" ");
    writeln!(s, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>").unwrap();
    writeln!(
        s,
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"{}\" guid=\"{}\" numberOfEventIndicators=\"0\" {}>",
        escape(&ex.name),
        d.token,
        header(ex)
    )
    .unwrap();
    writeln!(s, "  <ModelExchange modelIdentifier=\"{id}\" completedIntegratorStepNotNeeded=\"true\" canGetAndSetFMUstate=\"false\" canSerializeFMUstate=\"false\" providesDirectionalDerivative=\"false\"/>").unwrap();
    writeln!(s, "  <CoSimulation modelIdentifier=\"{id}\" canHandleVariableCommunicationStepSize=\"true\" canInterpolateInputs=\"false\" maxOutputDerivativeOrder=\"0\" canGetAndSetFMUstate=\"false\" canSerializeFMUstate=\"false\" providesDirectionalDerivative=\"false\"/>").unwrap();
    writeln!(s, "  <LogCategories>\n    <Category name=\"logStatusError\" description=\"refused calls and numerical failures\"/>\n  </LogCategories>").unwrap();
    writeln!(s, "  <DefaultExperiment startTime=\"{}\" tolerance=\"{}\"/>", num(ex.start_time), num(d.tolerance))
        .unwrap();
    writeln!(s, "  <ModelVariables>").unwrap();
    for (i, v) in d.variables.iter().enumerate() {
        let k = kind(v.role);
        write!(s, "    <ScalarVariable name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\" variability=\"{}\"", escape(&v.name), v.vr, escape(&v.description), k.causality, k.variability).unwrap();
        if let Some(init) = k.initial {
            write!(s, " initial=\"{init}\"").unwrap();
        }
        write!(s, "><Real").unwrap();
        if let Some(x) = v.start {
            write!(s, " start=\"{}\"", num(x)).unwrap();
        }
        if let Some(of) = ex.derivative_of[i] {
            write!(s, " derivative=\"{}\"", of + 1).unwrap();
        }
        writeln!(s, "/></ScalarVariable>").unwrap();
    }
    writeln!(s, "  </ModelVariables>\n  <ModelStructure>").unwrap();
    writeln!(s, "    <Outputs>").unwrap();
    for (i, deps) in &ex.outputs {
        writeln!(s, "      <Unknown index=\"{}\" dependencies=\"{}\"/>", i + 1, list(deps)).unwrap();
    }
    writeln!(s, "    </Outputs>\n    <Derivatives>").unwrap();
    for (k, &i) in ex.derivatives.iter().enumerate() {
        writeln!(s, "      <Unknown index=\"{}\" dependencies=\"{}\"/>", i + 1, list(&ex.derivative_deps[k])).unwrap();
    }
    writeln!(s, "    </Derivatives>\n    <InitialUnknowns>").unwrap();
    for i in initial_unknowns(ex) {
        writeln!(s, "      <Unknown index=\"{}\"/>", i + 1).unwrap();
    }
    writeln!(s, "    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>").unwrap();
    s
}
