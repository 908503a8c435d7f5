//! State files: the JSON of `eom eval` and `eom simulate`
//! (`docs/model-language.md`, "The `eom eval` contract").
//!
//! ```json
//! { "t": 0.0,
//!   "parameters": { "m0": 10.0, "m": [1.0, 0.5, 0.2] },
//!   "parameter_rates": { "L": 0.1, "x0": [0.0, 0.0] },
//!   "coordinates": { "x": 0.0, "psi": [0.1, 0.0, -0.1] },
//!   "velocities": { "x": 0.3, "psi": [0.0, 0.2, 0.0] },
//!   "inputs": { "F": 2.0 } }
//! ```
//!
//! Values take the shape of their family (nested arrays, row-major); a
//! parameter declared `(t, n)` with `n > 1` has its rates as an innermost
//! array `[first, second, ...]`. `t` (s) defaults to 0; a section with no
//! declared names may be left out. A missing or extra name, a wrong shape,
//! a non-finite number or a unit-norm group (a quaternion) off unit norm by
//! more than [`NORM_TOLERANCE`] is a [`StateError`] naming the key.

use eom_symbolic::algebra::expr::SymId;
use eom_symbolic::elaborate::{Family, Table};
use eom_symbolic::mechanics::equations::Equations;
use serde_json::Value;
use std::fmt;

/// A bad state file: the key (`parameters.m[1]`) and what was expected.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StateError {
    /// Path of the offending key.
    pub key: String,
    /// What is wrong.
    pub msg: String,
}

impl fmt::Display for StateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "state file: `{}`: {}", self.key, self.msg)
    }
}

impl std::error::Error for StateError {}

/// Every problem of a state file, in the order found (each a [`StateError`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StateErrors(pub Vec<StateError>);

impl fmt::Display for StateErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, e) in self.0.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for StateErrors {}

fn err(key: &str, msg: impl Into<String>) -> StateError {
    StateError { key: key.to_string(), msg: msg.into() }
}

/// The keys that a JSON text gives twice in one object, as paths
/// (`parameters.m`, `inputs`): serde_json keeps the last silently, so a
/// state file that sets a value twice would run with one of them unseen.
/// Empty for text that is not JSON (its parse error is reported elsewhere).
pub fn duplicate_keys(text: &str) -> Vec<String> {
    use serde::de::{DeserializeSeed, MapAccess, SeqAccess, Visitor};
    use std::cell::RefCell;

    struct Walk<'a> {
        path: String,
        found: &'a RefCell<Vec<String>>,
    }
    impl<'de> DeserializeSeed<'de> for Walk<'_> {
        type Value = ();
        fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
            d.deserialize_any(self)
        }
    }
    impl<'de> Visitor<'de> for Walk<'_> {
        type Value = ();
        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            f.write_str("any JSON value")
        }
        fn visit_bool<E>(self, _: bool) -> Result<(), E> {
            Ok(())
        }
        fn visit_i64<E>(self, _: i64) -> Result<(), E> {
            Ok(())
        }
        fn visit_u64<E>(self, _: u64) -> Result<(), E> {
            Ok(())
        }
        fn visit_f64<E>(self, _: f64) -> Result<(), E> {
            Ok(())
        }
        fn visit_str<E>(self, _: &str) -> Result<(), E> {
            Ok(())
        }
        fn visit_unit<E>(self) -> Result<(), E> {
            Ok(())
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut a: A) -> Result<(), A::Error> {
            let mut i = 0;
            while a.next_element_seed(Walk { path: format!("{}[{i}]", self.path), found: self.found })?.is_some() {
                i += 1;
            }
            Ok(())
        }
        fn visit_map<A: MapAccess<'de>>(self, mut a: A) -> Result<(), A::Error> {
            let mut seen = std::collections::HashSet::new();
            while let Some(k) = a.next_key::<String>()? {
                let path = if self.path.is_empty() { k.clone() } else { format!("{}.{k}", self.path) };
                if !seen.insert(k) {
                    self.found.borrow_mut().push(path.clone());
                }
                a.next_value_seed(Walk { path, found: self.found })?;
            }
            Ok(())
        }
    }
    let found = RefCell::new(Vec::new());
    let mut de = serde_json::Deserializer::from_str(text);
    match (Walk { path: String::new(), found: &found }).deserialize(&mut de) {
        Ok(()) => found.into_inner(),
        Err(_) => Vec::new(),
    }
}

/// A point of evaluation: the value of every symbol of the model, indexed
/// by symbol id.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// Symbol values (time, parameters, rates, inputs, coordinates, velocities).
    pub values: Vec<f64>,
    /// Time, s.
    pub t: f64,
}

impl Point {
    /// The state vector `(q, w)`.
    pub fn state(&self, eq: &Equations) -> Vec<f64> {
        let m = &eq.model;
        m.coords
            .elements
            .iter()
            .map(|c| c.sym)
            .chain(m.velocities.iter().map(|v| v.sym))
            .map(|s| self.values[s.0 as usize])
            .collect()
    }
}

/// Reads a state file's text against a derived model. Every problem is
/// reported: each unknown, missing or repeated key, wrong shape and
/// non-finite number, with its key.
pub fn parse_state(eq: &Equations, text: &str) -> Result<Point, StateErrors> {
    let v: Value =
        serde_json::from_str(text).map_err(|e| StateErrors(vec![err("(file)", format!("not valid JSON: {e}"))]))?;
    let Value::Object(mut top) = v else { return Err(StateErrors(vec![err("(file)", "expected a JSON object")])) };
    let mut errors: Vec<StateError> =
        duplicate_keys(text).into_iter().map(|k| err(&k, "given twice (JSON keeps only the last)")).collect();
    let m = &eq.model;
    if let Some(Value::Object(vel)) = top.get_mut("velocities") {
        errors.extend(ordinary_velocities_by_coordinate(eq, vel));
    }
    let mut values = vec![0.0; m.pool.symbols().len()];
    const KEYS: [&str; 6] = ["t", "parameters", "parameter_rates", "coordinates", "velocities", "inputs"];
    for k in top.keys() {
        if !KEYS.contains(&k.as_str()) {
            errors.push(err(k, format!("unknown key; expected one of {}", KEYS.join(", "))));
        }
    }
    let t = match top.get("t") {
        None => 0.0,
        Some(v) => number(v, "t").unwrap_or_else(|e| {
            errors.push(e);
            0.0
        }),
    };
    values[m.time.0 as usize] = t;
    let mut read = |name: &str, table: &Table, syms: &dyn Fn(usize) -> Vec<SymId>, extra: Extra<'_>| {
        section(&top, name, table, &mut values, syms, extra, &mut errors)
    };
    read("parameters", &m.params, &|k| vec![m.params.elements[k].sym], None);
    // Rates: only the time-varying families.
    let varying = Table {
        families: m.params.families.iter().filter(|f| f.varying.is_some()).cloned().collect(),
        elements: m.params.elements.clone(),
    };
    read("parameter_rates", &varying, &|k| m.param_rates[k].clone(), Some(&|f: &Family| f.varying.unwrap_or(1)));
    read("inputs", &m.inputs, &|k| vec![m.inputs.elements[k].sym], None);
    read("coordinates", &m.coords, &|k| vec![m.coords.elements[k].sym], None);
    let vel = eq.model.velocity_table();
    read("velocities", &vel, &|k| vec![m.velocities[k].sym], None);
    errors.extend(off_unit_norm(eq, &values));
    if errors.is_empty() { Ok(Point { values, t }) } else { Err(StateErrors(errors)) }
}

/// An ordinary velocity keyed `der(x)` (as `eom simulate`'s columns, `eom
/// derive` and an FMU's variables name it) renamed to `x`, its key in a
/// state file; an error where both are given.
fn ordinary_velocities_by_coordinate(eq: &Equations, vel: &mut serde_json::Map<String, Value>) -> Vec<StateError> {
    let coords: Vec<&str> = eq.model.coords.families.iter().map(|f| f.name.as_str()).collect();
    let ordinary: Vec<String> = eq
        .model
        .velocity_table()
        .families
        .iter()
        .filter(|f| coords.contains(&f.name.as_str()))
        .map(|f| f.name.clone())
        .collect();
    let mut errors = Vec::new();
    for name in ordinary {
        let spelled = format!("der({name})");
        if let Some(v) = vel.remove(&spelled) {
            if vel.contains_key(&name) {
                errors.push(err(&format!("velocities.{spelled}"), format!("given twice, as `{name}` and `{spelled}`")));
            } else {
                vel.insert(name, v);
            }
        }
    }
    errors
}

/// Largest departure from 1 of the norm of a unit-norm group of
/// coordinates (an attitude quaternion) that a state file may have. Within
/// it the group is taken as given and normalized where it is evaluated, as
/// the integrators do (a quaternion typed to four digits, `0.7071`, is
/// 2·10⁻⁵ off); beyond it the state is an error, since normalizing it
/// would change the attitude the file states.
pub const NORM_TOLERANCE: f64 = 1e-3;

/// The unit-norm groups of `values`' coordinates whose norm is more than
/// [`NORM_TOLERANCE`] from 1, each an error at the group's first element.
fn off_unit_norm(eq: &Equations, values: &[f64]) -> Vec<StateError> {
    let m = &eq.model;
    let name = |k: usize| {
        m.coords
            .families
            .iter()
            .find(|f| (f.start..f.start + f.len()).contains(&k))
            .map_or_else(|| format!("#{k}"), |f| f.element_name(k - f.start))
    };
    let mut errors = Vec::new();
    for group in &eq.norm_groups {
        let norm = group.iter().map(|&k| values[m.coords.elements[k].sym.0 as usize].powi(2)).sum::<f64>().sqrt();
        if norm.is_finite() && (norm - 1.0).abs() > NORM_TOLERANCE {
            let names: Vec<String> = group.iter().map(|&k| name(k)).collect();
            errors.push(err(
                &format!("coordinates.{}", names[0]),
                format!(
                    "the unit-norm group ({}) has norm {norm}; expected 1 within {NORM_TOLERANCE} (divide each by the norm)",
                    names.join(", ")
                ),
            ));
        }
    }
    errors
}

/// A state file's JSON for `point` (the inverse of [`parse_state`]): every
/// section the model declares, values in the shape of their families.
pub fn to_json(eq: &Equations, point: &Point) -> Value {
    let m = &eq.model;
    let at = |s: SymId| point.values[s.0 as usize];
    let section = |table: &Table, value: &dyn Fn(usize) -> Value| -> Value {
        let mut o = serde_json::Map::new();
        for f in &table.families {
            let flat: Vec<Value> = (f.start..f.start + f.len()).map(value).collect();
            o.insert(f.name.clone(), nest_values(&flat, &f.dims));
        }
        Value::Object(o)
    };
    let mut top = serde_json::Map::new();
    top.insert("t".into(), serde_json::json!(point.t));
    let mut put = |key: &str, v: Value| {
        if v.as_object().is_some_and(|o| !o.is_empty()) {
            top.insert(key.into(), v);
        }
    };
    put("parameters", section(&m.params, &|k| serde_json::json!(at(m.params.elements[k].sym))));
    let varying = Table {
        families: m.params.families.iter().filter(|f| f.varying.is_some()).cloned().collect(),
        elements: m.params.elements.clone(),
    };
    put(
        "parameter_rates",
        section(&varying, &|k| match m.param_rates[k].as_slice() {
            [one] => serde_json::json!(at(*one)),
            many => Value::Array(many.iter().map(|r| serde_json::json!(at(*r))).collect()),
        }),
    );
    put("coordinates", section(&m.coords, &|k| serde_json::json!(at(m.coords.elements[k].sym))));
    let vel = eq.model.velocity_table();
    put("velocities", section(&vel, &|k| serde_json::json!(at(m.velocities[k].sym))));
    put("inputs", section(&m.inputs, &|k| serde_json::json!(at(m.inputs.elements[k].sym))));
    Value::Object(top)
}

fn nest_values(flat: &[Value], dims: &[usize]) -> Value {
    match dims.split_first() {
        None => flat[0].clone(),
        Some((&n, rest)) => {
            let per: usize = rest.iter().product();
            Value::Array((0..n).map(|i| nest_values(&flat[i * per..(i + 1) * per], rest)).collect())
        }
    }
}

fn number(v: &Value, key: &str) -> Result<f64, StateError> {
    match v.as_f64() {
        Some(x) if x.is_finite() => Ok(x),
        Some(_) => Err(err(key, "expected a finite number")),
        None => Err(err(key, format!("expected a number, found {}", kind(v)))),
    }
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

type Extra<'a> = Option<&'a dyn Fn(&Family) -> u8>;

/// Reads one section (`parameters`, ...) into `values`, recording every
/// problem in `errors`.
fn section(
    top: &serde_json::Map<String, Value>,
    name: &str,
    table: &Table,
    values: &mut [f64],
    syms: &dyn Fn(usize) -> Vec<SymId>,
    extra: Extra<'_>,
    errors: &mut Vec<StateError>,
) {
    let obj = match top.get(name) {
        None if table.families.is_empty() => return,
        None => return errors.push(err(name, format!("missing; expected values for {}", list(table)))),
        Some(Value::Object(o)) => o,
        Some(v) => return errors.push(err(name, format!("expected an object, found {}", kind(v)))),
    };
    for k in obj.keys() {
        if !table.families.iter().any(|f| &f.name == k) {
            let expected = if table.families.is_empty() { "none are declared".to_string() } else { list(table) };
            errors.push(err(&format!("{name}.{k}"), format!("not declared in the model; expected {expected}")));
        }
    }
    for f in &table.families {
        let key = format!("{name}.{}", f.name);
        let Some(v) = obj.get(&f.name) else {
            errors.push(err(&key, "missing"));
            continue;
        };
        let order = extra.map(|e| e(f) as usize).filter(|&o| o > 1);
        let mut dims = f.dims.clone();
        if let Some(o) = order {
            dims.push(o);
        }
        let mut flat = Vec::new();
        let before = errors.len();
        read_shape(v, &dims, &key, &mut flat, errors);
        if errors.len() > before {
            continue;
        }
        let per = order.unwrap_or(1);
        for k in 0..f.len() {
            let s = syms(f.start + k);
            for (j, sym) in s.iter().enumerate().take(per) {
                values[sym.0 as usize] = flat[k * per + j];
            }
        }
    }
}

fn list(t: &Table) -> String {
    t.families
        .iter()
        .map(|f| if f.dims.is_empty() { format!("`{}`", f.name) } else { format!("`{}` {:?}", f.name, f.dims) })
        .collect::<Vec<_>>()
        .join(", ")
}

/// Reads a value of shape `dims` (nested arrays) into `out`, recording
/// every wrong shape or number in `errors`.
fn read_shape(v: &Value, dims: &[usize], key: &str, out: &mut Vec<f64>, errors: &mut Vec<StateError>) {
    match dims.split_first() {
        None => match number(v, key) {
            Ok(x) => out.push(x),
            Err(e) => errors.push(e),
        },
        Some((&n, rest)) => match v {
            Value::Array(a) if a.len() == n => {
                for (i, x) in a.iter().enumerate() {
                    read_shape(x, rest, &format!("{key}[{i}]"), out, errors);
                }
            }
            Value::Array(a) => errors.push(err(key, format!("expected an array of {n} elements, found {}", a.len()))),
            other => errors.push(err(key, format!("expected an array of {n} elements, found {}", kind(other)))),
        },
    }
}

/// Nests a flat list in the shape of a family (for output).
pub fn nest(flat: &[f64], dims: &[usize]) -> Value {
    let values: Vec<Value> = flat.iter().map(|v| serde_json::json!(v)).collect();
    nest_values(&values, dims)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_written_state_reads_back_the_same() {
        // families, a time-varying parameter with two rates, inputs
        let src = "model R { index k in 0..2; parameters { m, L(t, 2), c[k] } inputs { F }
            coordinates { x, th[k] } kinetic = 1/2*m*der(x)^2 + sum(k: 1/2*m*L^2*der(th[k])^2);
            dissipation = sum(k: 1/2*c[k]*der(th[k])^2); forces { x: F } }";
        let eq = eom_symbolic::mechanics::derive_text(src).unwrap_or_else(|e| panic!("{e:?}"));
        let text = r#"{ "t": 1.5, "parameters": {"m": 2.0, "L": 0.7, "c": [0.1, 0.2]},
            "parameter_rates": {"L": [0.01, -0.002]}, "inputs": {"F": 3.0},
            "coordinates": {"x": 1.0, "th": [0.1, -0.2]}, "velocities": {"x": 0.5, "th": [0.0, 0.3]} }"#;
        let p = parse_state(&eq, text).unwrap_or_else(|e| panic!("{e}"));
        let written = to_json(&eq, &p);
        let back = parse_state(&eq, &written.to_string()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(back, p);
        assert_eq!(written["parameter_rates"]["L"], serde_json::json!([0.01, -0.002]));
        assert_eq!(written["velocities"]["th"], serde_json::json!([0.0, 0.3]));
    }

    /// Every problem of a file is reported, each with its key (issue 12:
    /// only the first one was).
    #[test]
    fn every_problem_of_a_state_file_is_reported() {
        let src = "model R { index k in 0..2; parameters { m, c[k] } coordinates { x, th[k] }
            kinetic = 1/2*m*der(x)^2 + sum(k: 1/2*m*der(th[k])^2); dissipation = sum(k: c[k]*der(th[k])^2); }";
        let eq = eom_symbolic::mechanics::derive_text(src).unwrap_or_else(|e| panic!("{e:?}"));
        let text = r#"{ "t": "soon", "parameters": {"c": [0.1], "mass": 1},
            "coordinates": {"x": 1.0, "th": [0.1, null]}, "extra": 3 }"#;
        let e = parse_state(&eq, text).err().unwrap_or_else(|| panic!("accepted"));
        let keys: Vec<&str> = e.0.iter().map(|e| e.key.as_str()).collect();
        assert_eq!(
            keys,
            ["extra", "t", "parameters.mass", "parameters.m", "parameters.c", "coordinates.th[1]", "velocities"],
            "{e}"
        );
    }

    /// An ordinary velocity may be keyed as the flat outputs name it.
    #[test]
    fn an_ordinary_velocity_keyed_der_x_is_the_velocity_x() {
        let src = "model R { index k in 0..2; parameters { m } coordinates { x, th[k] }
            kinetic = 1/2*m*der(x)^2 + sum(k: 1/2*m*der(th[k])^2); }";
        let eq = eom_symbolic::mechanics::derive_text(src).unwrap_or_else(|e| panic!("{e:?}"));
        let by = |vel: &str| {
            parse_state(
                &eq,
                &format!(
                    r#"{{"parameters": {{"m": 1}}, "coordinates": {{"x": 0, "th": [0, 0]}}, "velocities": {vel}}}"#
                ),
            )
        };
        let plain = by(r#"{"x": 0.5, "th": [0.1, 0.2]}"#).unwrap_or_else(|e| panic!("{e}"));
        let spelled = by(r#"{"der(x)": 0.5, "der(th)": [0.1, 0.2]}"#).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(plain, spelled);
        let e = by(r#"{"x": 0.5, "der(x)": 0.5, "th": [0.1, 0.2]}"#).err().map(|e| e.to_string()).unwrap_or_default();
        assert_eq!(e, "state file: `velocities.der(x)`: given twice, as `x` and `der(x)`");
    }

    /// A quaternion 10 % off unit norm was normalized without a word; one
    /// typed to four digits is within the tolerance.
    #[test]
    // 0.7071 is the point: the four digits a user types for 1/√2
    #[allow(clippy::approx_constant)]
    fn a_quaternion_off_unit_norm_is_an_error_naming_it() {
        let src =
            std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/examples/rigid_body_quat.eom"))
                .unwrap_or_default();
        let eq = eom_symbolic::mechanics::derive_text(&src).unwrap_or_else(|e| panic!("{e:?}"));
        assert_eq!(eq.norm_groups.len(), 1);
        let state = |e0: f64, e2: f64| {
            format!(
                r#"{{ "parameters": {{ "m": 100.0, "Ixx": 10.0, "Iyy": 20.0, "Izz": 25.0, "Ixz": 1.0, "g": 9.81 }},
                "coordinates": {{ "xn": 0.0, "yn": 0.0, "zn": -100.0, "e0": {e0}, "e1": 0.0, "e2": {e2}, "e3": 0.0 }},
                "velocities": {{ "u": 50.0, "v": 0.0, "w": 1.0, "p": 0.0, "q": 0.01, "r": 0.0 }},
                "inputs": {{ "Fx": 0.0, "Fy": 0.0, "Fz": 0.0, "Mx": 0.0, "My": 0.0, "Mz": 0.0 }} }}"#
            )
        };
        // 0.7071² · 2 = 0.99998: typed to four digits
        assert!(parse_state(&eq, &state(0.7071, 0.7071)).is_ok());
        // 10 % long
        let e = parse_state(&eq, &state(0.7071 * 1.1, 0.7071 * 1.1)).err().unwrap_or_else(|| panic!("accepted"));
        assert_eq!(e.0.len(), 1);
        assert_eq!(e.0[0].key, "coordinates.e0");
        assert!(e.0[0].msg.contains("(e0, e1, e2, e3) has norm 1.09998"), "{}", e.0[0].msg);
        // just past the tolerance, on either side
        let r = (1.0 + 1.5 * NORM_TOLERANCE) / 2f64.sqrt();
        assert!(parse_state(&eq, &state(r, r)).is_err());
        let r = (1.0 - 1.5 * NORM_TOLERANCE) / 2f64.sqrt();
        assert!(parse_state(&eq, &state(r, r)).is_err());
    }

    #[test]
    fn keys_given_twice_are_errors() {
        let text = r#"{"t": 0, "parameters": {"m": 1, "m": 2, "c": [{"a": 1, "a": 1}]}, "t": 1}"#;
        assert_eq!(duplicate_keys(text), ["parameters.m", "parameters.c[0].a", "t"]);
        assert!(duplicate_keys(r#"{"a": {"b": 1}, "b": {"b": 2}}"#).is_empty());
        let src = "model R { parameters { m } coordinates { x } kinetic = 1/2*m*der(x)^2; }";
        let eq = eom_symbolic::mechanics::derive_text(src).unwrap_or_else(|e| panic!("{e:?}"));
        let text = r#"{"parameters": {"m": 1, "m": 2}, "coordinates": {"x": 0}, "velocities": {"x": 0}}"#;
        let e = parse_state(&eq, text).err().map(|e| e.to_string()).unwrap_or_default();
        assert_eq!(e, "state file: `parameters.m`: given twice (JSON keeps only the last)");
    }
}
