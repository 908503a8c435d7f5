//! The `[dispersions]` table of a scenario: which values are drawn, from
//! which distribution, and how a draw changes the scenario.
//!
//! ```toml
//! [dispersions]
//! case = "wind"                       # the case every run flies
//!
//! [[dispersions.values]]
//! name = "main_thrust"                # the column of the draw
//! keys = ["propulsion.main.vacuum_thrust"]
//! apply = "scale"                     # value = nominal × draw
//! distribution = "normal"
//! mean = 1.0
//! sigma = 0.01
//! ```
//!
//! * `keys`: dotted scenario paths; `[i]` picks an entry of a list, `[*]`
//!   every entry; a key naming a list of numbers changes every number.
//!   All keys of one entry take the same draw: a group drawn together (the
//!   damping of every tank, say).
//! * `apply`: `add` (nominal + draw, the default), `scale` (nominal ×
//!   draw) or `replace` (the draw itself; with `choice`, any TOML value,
//!   such as a whole wind table).
//! * `distribution`:
//!   - `normal`: `mean` (default 0), `sigma` > 0;
//!   - `truncated_normal`: `mean`, `sigma`, and `low` < `high`, the bounds
//!     of the draw (absolute, in the draw's units), holding at least 2 %
//!     of the normal's probability;
//!   - `uniform`: `low` < `high`;
//!   - `choice`: `options` (a list), optional `weights` (≥ 0, not all 0;
//!     equal by default). The draw's column holds the option's index.
//!
//! Every problem of the table is reported with its key and what was
//! expected ([`check`]), before anything runs.

use eom_flight::scenario::{Scenario, ScenarioError, read_all, reference};
use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// The `[dispersions]` table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dispersions {
    /// The case every run flies (a name of `[[cases]]`).
    pub case: String,
    /// The dispersed values.
    #[serde(default)]
    pub values: Vec<Dispersion>,
}

/// How a draw changes the values its keys name.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Apply {
    /// nominal + draw.
    #[default]
    Add,
    /// nominal × draw.
    Scale,
    /// the draw.
    Replace,
}

/// The distribution's kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// Normal.
    Normal,
    /// Normal restricted to `[low, high]`.
    TruncatedNormal,
    /// Uniform on `[low, high)`.
    Uniform,
    /// One of `options`.
    Choice,
}

/// One dispersed value (or group of values drawn together).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dispersion {
    /// Column name of the draw: letters, digits and `_`.
    pub name: String,
    /// The scenario values it changes (see the module documentation).
    pub keys: Vec<String>,
    /// How the draw is applied.
    #[serde(default)]
    pub apply: Apply,
    /// The distribution.
    pub distribution: Kind,
    /// Mean of a (truncated) normal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mean: Option<f64>,
    /// Standard deviation of a (truncated) normal, > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma: Option<f64>,
    /// Lower bound (uniform, truncated normal).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub low: Option<f64>,
    /// Upper bound (uniform, truncated normal).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub high: Option<f64>,
    /// The options of a choice.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub options: Option<Vec<toml::Value>>,
    /// Relative weights of the options (default: equal).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weights: Option<Vec<f64>>,
}

/// A checked distribution, ready to draw from.
#[derive(Clone, Debug, PartialEq)]
pub enum Distribution1 {
    /// N(mean, σ²).
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation.
        sigma: f64,
    },
    /// N(mean, σ²) restricted to [low, high] (by rejection).
    TruncatedNormal {
        /// Mean.
        mean: f64,
        /// Standard deviation.
        sigma: f64,
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
    /// U[low, high).
    Uniform {
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
    /// Index i with probability weights[i] / Σ weights.
    Choice {
        /// Relative weights, one per option.
        weights: Vec<f64>,
    },
}

/// Φ(x), the standard normal distribution function, to the accuracy the
/// 2 % rule of [`check`] needs (Abramowitz & Stegun 26.2.17, |error| <
/// 7.5e-8).
fn normal_cdf(x: f64) -> f64 {
    let t = 1.0 / (1.0 + 0.2316419 * x.abs());
    let poly = t * (0.319381530 + t * (-0.356563782 + t * (1.781477937 + t * (-1.821255978 + t * 1.330274429))));
    let tail = (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt() * poly;
    if x >= 0.0 { 1.0 - tail } else { tail }
}

impl Distribution1 {
    /// One draw from `rng`. The truncated normal rejects draws outside its
    /// bounds; [`check`] makes sure at least 2 % are inside (at most 50
    /// tries on average).
    pub fn draw<R: rand::Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        match self {
            Distribution1::Normal { mean, sigma } => {
                let z: f64 = StandardNormal.sample(rng);
                mean + sigma * z
            }
            Distribution1::TruncatedNormal { mean, sigma, low, high } => loop {
                let z: f64 = StandardNormal.sample(rng);
                let x = mean + sigma * z;
                if (*low..=*high).contains(&x) {
                    break x;
                }
            },
            Distribution1::Uniform { low, high } => low + (high - low) * rng.random::<f64>(),
            Distribution1::Choice { weights } => {
                let total: f64 = weights.iter().sum();
                let u = rng.random::<f64>() * total;
                let mut acc = 0.0;
                for (i, w) in weights.iter().enumerate() {
                    acc += w;
                    if u < acc {
                        return i as f64;
                    }
                }
                // u rounds up to the total: the last option of non-zero weight
                weights.iter().rposition(|w| *w > 0.0).unwrap_or(0) as f64
            }
        }
    }
}

/// One segment of a key path.
#[derive(Clone, Debug, PartialEq)]
enum Segment {
    Field(String),
    Index(usize),
    All,
}

/// Parses `a.b[2].c[*]` into its segments.
fn parse_key(key: &str) -> Result<Vec<Segment>, String> {
    let mut out = Vec::new();
    for part in key.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(format!("a dotted path of names (letters, digits, `_`), found `{part}`"));
        }
        out.push(Segment::Field(name.to_string()));
        while !rest.is_empty() {
            let Some(end) = rest.find(']') else { return Err(format!("a closing `]` in `{part}`")) };
            let inside = &rest[1..end];
            out.push(if inside == "*" {
                Segment::All
            } else {
                Segment::Index(inside.parse().map_err(|_| format!("an index or `*` in `[]`, found `[{inside}]`"))?)
            });
            rest = &rest[end + 1..];
            if !rest.is_empty() && !rest.starts_with('[') {
                return Err(format!("`.` or `[` after `]` in `{part}`"));
            }
        }
    }
    Ok(out)
}

/// The values `path` names in `v`, mutably (each `[*]` fans out).
fn resolve<'a>(v: &'a mut toml::Value, path: &[Segment], out: &mut Vec<&'a mut toml::Value>) -> Result<(), String> {
    let Some((first, rest)) = path.split_first() else {
        out.push(v);
        return Ok(());
    };
    match (first, v) {
        (Segment::Field(name), toml::Value::Table(t)) => match t.get_mut(name) {
            Some(x) => resolve(x, rest, out),
            None => Err(format!("no key `{name}` there")),
        },
        (Segment::Index(i), toml::Value::Array(a)) => {
            let n = a.len();
            match a.get_mut(*i) {
                Some(x) => resolve(x, rest, out),
                None => Err(format!("index {i} of a list of {n}")),
            }
        }
        (Segment::All, toml::Value::Array(a)) => {
            for x in a.iter_mut() {
                resolve(x, rest, out)?;
            }
            Ok(())
        }
        (Segment::Field(name), _) => Err(format!("`{name}` of something that is not a table")),
        (_, _) => Err("an index into something that is not a list".into()),
    }
}

/// `nominal` changed by `draw` as `apply` says (numbers only).
fn apply_number(nominal: f64, apply: Apply, draw: f64) -> f64 {
    match apply {
        Apply::Add => nominal + draw,
        Apply::Scale => nominal * draw,
        Apply::Replace => draw,
    }
}

/// Applies `draw` (a number, or for a choice the option's index) of `d` to
/// every value its keys name in `v`.
fn apply_one(v: &mut toml::Value, d: &Dispersion, draw: f64) -> Result<(), String> {
    for key in &d.keys {
        let path = parse_key(key)?;
        let mut targets = Vec::new();
        resolve(v, &path, &mut targets).map_err(|e| format!("`{key}`: {e}"))?;
        if targets.is_empty() {
            return Err(format!("`{key}`: names no value"));
        }
        for t in targets {
            let value = match (&d.options, d.apply) {
                (Some(options), Apply::Replace) => options[draw as usize].clone(),
                (Some(options), apply) => {
                    let x = options[draw as usize].as_float().or(options[draw as usize].as_integer().map(|i| i as f64));
                    let x = x.ok_or_else(|| "numeric options (apply = \"add\" or \"scale\")".to_string())?;
                    numbers(t, apply, x, key)?
                }
                (None, apply) => numbers(t, apply, draw, key)?,
            };
            *t = value;
        }
    }
    Ok(())
}

/// A number, or a list of numbers, changed by `x`.
fn numbers(t: &toml::Value, apply: Apply, x: f64, key: &str) -> Result<toml::Value, String> {
    let num = |v: &toml::Value| v.as_float().or(v.as_integer().map(|i| i as f64));
    match t {
        toml::Value::Array(a) => a
            .iter()
            .map(|e| num(e).map(|n| toml::Value::Float(apply_number(n, apply, x))))
            .collect::<Option<Vec<_>>>()
            .map(toml::Value::Array)
            .ok_or_else(|| format!("`{key}`: a number or a list of numbers")),
        _ => num(t)
            .map(|n| toml::Value::Float(apply_number(n, apply, x)))
            .ok_or_else(|| format!("`{key}`: a number or a list of numbers (found {})", t.type_str())),
    }
}

/// The scenario with every dispersion's draw applied: `draws[i]` belongs to
/// `dispersions.values[i]`. Errors name the key; the result is not
/// checked (a run checks it and fails on a bad draw).
pub fn apply(nominal: &toml::Value, ds: &Dispersions, draws: &[f64]) -> Result<Scenario, String> {
    let mut v = nominal.clone();
    for (d, x) in ds.values.iter().zip(draws) {
        apply_one(&mut v, d, *x)?;
    }
    Scenario::deserialize(v).map_err(|e| e.to_string())
}

/// The scenario as a TOML value (the base every draw is applied to).
pub fn to_value(sc: &Scenario) -> Result<toml::Value, String> {
    toml::Value::try_from(sc).map_err(|e| e.to_string())
}

impl Dispersion {
    /// A `choice` of numbers: its options as numbers (the draw is the
    /// index of one); `None` for any other draw, or a choice of other
    /// values (tables, strings).
    pub fn numeric_options(&self) -> Option<Vec<f64>> {
        if self.distribution != Kind::Choice {
            return None;
        }
        self.options.as_ref()?.iter().map(|o| o.as_float().or_else(|| o.as_integer().map(|k| k as f64))).collect()
    }

    /// The checked distribution (call [`check`] first: this assumes the
    /// parameters it asks for are there).
    pub fn distribution(&self) -> Distribution1 {
        let (mean, sigma) = (self.mean.unwrap_or(0.0), self.sigma.unwrap_or(1.0));
        let (low, high) = (self.low.unwrap_or(f64::NEG_INFINITY), self.high.unwrap_or(f64::INFINITY));
        match self.distribution {
            Kind::Normal => Distribution1::Normal { mean, sigma },
            Kind::TruncatedNormal => Distribution1::TruncatedNormal { mean, sigma, low, high },
            Kind::Uniform => Distribution1::Uniform { low, high },
            Kind::Choice => {
                let n = self.options.as_ref().map_or(0, |o| o.len());
                Distribution1::Choice { weights: self.weights.clone().unwrap_or_else(|| vec![1.0; n]) }
            }
        }
    }
}

/// Most options of a choice (a choice among wind profiles, tank fills …):
/// every option is checked by reading the scenario it gives.
pub const MAX_CHOICE_OPTIONS: usize = 1000;

/// Problems found, each with its key.
struct Problems(Vec<ScenarioError>);

impl Problems {
    fn fail(&mut self, key: String, expected: &str, found: impl std::fmt::Display) {
        self.0.push(ScenarioError::Value { key, expected: expected.to_string(), found: found.to_string() });
    }
}

/// Reads the `[dispersions]` table a scenario carries (`None` without
/// one): every unknown, missing and mistyped key at once, then, if they
/// all read, every value ([`check`]).
pub fn read(sc: &Scenario) -> Result<Option<Dispersions>, Vec<ScenarioError>> {
    let Some(table) = &sc.dispersions else { return Ok(None) };
    let ds = read_keys(table.clone())?;
    let errors = check(sc, &ds);
    if errors.is_empty() { Ok(Some(ds)) } else { Err(errors) }
}

/// The table's keys read into [`Dispersions`], every key error at once
/// (repaired from the built-in scenario's table, as the scenario's own).
fn read_keys(table: toml::Value) -> Result<Dispersions, Vec<ScenarioError>> {
    let reference = reference().get("dispersions").cloned().unwrap_or(toml::Value::Boolean(false));
    read_all(table, &reference, "dispersions")
}

/// Reads a scenario and its `[dispersions]`: every problem of both at
/// once ([`Scenario::from_toml`], [`read`]), at most
/// [`MAX_KEY_ERRORS`](eom_flight::scenario::MAX_KEY_ERRORS) key errors in
/// all. The dispersions' values are checked once the rest of the scenario
/// reads (their draws are tried on it).
///
/// Flown with `model` when given ([`Scenario::from_toml_with`]).
pub fn read_scenario(
    text: &str,
    model: Option<&eom_flight::model::LauncherModel>,
) -> Result<(Scenario, Option<Dispersions>), Vec<ScenarioError>> {
    match Scenario::from_toml_with(text, model) {
        Ok(sc) => {
            let ds = read(&sc)?;
            Ok((sc, ds))
        }
        Err(mut errors) => {
            // the dispersions' key errors too, though their values cannot
            // be tried on a scenario that does not read
            let table = text.parse::<toml::Table>().ok().and_then(|mut t| t.remove("dispersions"));
            if let Some(Err(more)) = table.map(read_keys) {
                errors.extend(more);
                errors.truncate(eom_flight::scenario::MAX_KEY_ERRORS);
            }
            Err(errors)
        }
    }
}

/// Checks `[dispersions]` against the scenario `sc` (which holds it): the
/// case exists, names are unique column names, every key names numbers
/// (or, for `replace`, values an option can stand for), the parameters fit
/// the distribution, and draws at the distribution's centre and ends (every
/// option of a choice) give a scenario that reads. All problems are
/// returned.
pub fn check(sc: &Scenario, ds: &Dispersions) -> Vec<ScenarioError> {
    let mut p = Problems(Vec::new());
    if !sc.cases.iter().any(|c| c.name == ds.case) {
        let names: Vec<&str> = sc.cases.iter().map(|c| c.name.as_str()).collect();
        p.fail(
            "dispersions.case".into(),
            &format!("a case of [[cases]] ({})", names.join(", ")),
            format!("{:?}", ds.case),
        );
    }
    let mut base = match to_value(sc) {
        Ok(v) => v,
        Err(e) => {
            p.fail("dispersions".into(), "a scenario that converts to TOML", e);
            return p.0;
        }
    };
    // The probes read the scenario without its dispersions (a draw never
    // changes them): each probe then costs one scenario, not one scenario
    // plus every option of every choice (quadratic in the options, found by
    // the fuzzer: 10 000 options took 48 s).
    if let Some(t) = base.as_table_mut() {
        t.remove("dispersions");
    }
    for (i, d) in ds.values.iter().enumerate() {
        let before = p.0.len();
        check_one(&mut p, i, d, &ds.values[..i]);
        if p.0.len() == before {
            check_keys(&mut p, i, d, &base);
        }
    }
    p.0
}

/// The name and parameters of `values[i]` (`earlier`: the entries before it).
fn check_one(p: &mut Problems, i: usize, d: &Dispersion, earlier: &[Dispersion]) {
    let k = |f: &str| format!("dispersions.values[{i}].{f}");
    let column = !d.name.is_empty()
        && d.name.len() <= 64
        && d.name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !crate::dispersion::metrics::reserved(&d.name);
    if !column {
        p.fail(k("name"), "a column name of 1 to 64 letters, digits or `_`, not a metric's", format!("{:?}", d.name));
    }
    if earlier.iter().any(|o| o.name == d.name) {
        p.fail(k("name"), "a name not used by an earlier dispersion", format!("{:?}", d.name));
    }
    if d.keys.is_empty() {
        p.fail(k("keys"), "at least one scenario key", "[]");
    }
    for (f, v) in [("mean", d.mean), ("sigma", d.sigma), ("low", d.low), ("high", d.high)] {
        if let Some(x) = v
            && !x.is_finite()
        {
            p.fail(k(f), "a finite number", x);
        }
    }
    let kind = format!("{:?}", d.distribution).to_lowercase();
    let allowed: &[&str] = match d.distribution {
        Kind::Normal => &["mean", "sigma"],
        Kind::TruncatedNormal => &["mean", "sigma", "low", "high"],
        Kind::Uniform => &["low", "high"],
        Kind::Choice => &["options", "weights"],
    };
    let given = [
        ("mean", d.mean.is_some()),
        ("sigma", d.sigma.is_some()),
        ("low", d.low.is_some()),
        ("high", d.high.is_some()),
        ("options", d.options.is_some()),
        ("weights", d.weights.is_some()),
    ];
    for (f, g) in given {
        if g && !allowed.contains(&f) {
            p.fail(k(f), &format!("no `{f}` for distribution {kind} (it takes {})", allowed.join(", ")), "a value");
        }
    }
    let mut need = |f: &str, v: Option<f64>| {
        if v.is_none() {
            p.fail(k(f), &format!("a value (distribution {kind})"), "none");
        }
    };
    match d.distribution {
        Kind::Normal => need("sigma", d.sigma),
        Kind::TruncatedNormal => {
            need("sigma", d.sigma);
            need("low", d.low);
            need("high", d.high);
        }
        Kind::Uniform => {
            need("low", d.low);
            need("high", d.high);
        }
        Kind::Choice => {}
    }
    if let Some(s) = d.sigma
        && s <= 0.0
    {
        p.fail(k("sigma"), "a positive number", s);
    }
    if let (Some(lo), Some(hi)) = (d.low, d.high)
        && lo.is_finite()
        && hi.is_finite()
    {
        if lo >= hi {
            p.fail(k("high"), &format!("a bound above low = {lo}"), hi);
        } else if let (Kind::TruncatedNormal, Some(s)) = (d.distribution, d.sigma)
            && s > 0.0
        {
            let m = d.mean.unwrap_or(0.0);
            let mass = normal_cdf((hi - m) / s) - normal_cdf((lo - m) / s);
            if mass < 0.02 {
                p.fail(
                    k("low"),
                    "bounds holding at least 2 % of the normal's probability",
                    format!("[{lo}, {hi}], which hold {mass:.2e} of it"),
                );
            }
        }
    }
    if d.distribution == Kind::Choice {
        match &d.options {
            None => p.fail(k("options"), "a list of options (distribution choice)", "none"),
            Some(o) if o.is_empty() => p.fail(k("options"), "at least one option", "[]"),
            Some(o) if o.len() > MAX_CHOICE_OPTIONS => {
                p.fail(k("options"), &format!("at most {MAX_CHOICE_OPTIONS} options"), format!("{} options", o.len()))
            }
            Some(o) => {
                if let Some(w) = &d.weights {
                    if w.len() != o.len() {
                        p.fail(k("weights"), &format!("{} weights, one per option", o.len()), w.len());
                    } else if w.iter().any(|x| !(x.is_finite() && *x >= 0.0)) || w.iter().sum::<f64>() <= 0.0 {
                        p.fail(k("weights"), "finite weights ≥ 0, not all 0", format!("{w:?}"));
                    } else if !w.iter().sum::<f64>().is_finite() {
                        // each finite, their sum past f64: every draw's
                        // probability w / Σw would be 0
                        p.fail(k("weights"), "weights whose sum is finite (scale them down)", format!("{w:?}"));
                    }
                }
            }
        }
    }
}

/// Every key of `values[i]` takes draws at the centre and the ends of its
/// distribution (each option of a choice).
fn check_keys(p: &mut Problems, i: usize, d: &Dispersion, base: &toml::Value) {
    let probes: Vec<f64> = match d.distribution() {
        Distribution1::Normal { mean, sigma } => vec![mean, mean - 3.0 * sigma, mean + 3.0 * sigma],
        Distribution1::TruncatedNormal { low, high, .. } | Distribution1::Uniform { low, high } => vec![low, high],
        Distribution1::Choice { weights } => (0..weights.len()).map(|x| x as f64).collect(),
    };
    for (ki, key) in d.keys.iter().enumerate() {
        let at = format!("dispersions.values[{i}].keys[{ki}]");
        if let Err(e) = parse_key(key) {
            p.fail(at, &e, format!("{key:?}"));
            continue;
        }
        let one = Dispersion { keys: vec![key.clone()], ..d.clone() };
        for x in &probes {
            let mut v = base.clone();
            let r = apply_one(&mut v, &one, *x).and_then(|_| Scenario::deserialize(v).map_err(|e| e.to_string()));
            if let Err(e) = r {
                let what = if d.apply == Apply::Replace && d.options.is_some() {
                    format!("option {x} to replace a value of the same shape")
                } else {
                    "a scenario key naming a number or a list of numbers".to_string()
                };
                p.fail(at, &what, format!("{key:?}: {e}"));
                break;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_parse_into_fields_indices_and_wildcards() {
        assert_eq!(
            parse_key("vehicle.tanks[1].damping_ratio").unwrap(),
            vec![
                Segment::Field("vehicle".into()),
                Segment::Field("tanks".into()),
                Segment::Index(1),
                Segment::Field("damping_ratio".into())
            ]
        );
        assert_eq!(parse_key("wind.profile[*].east").unwrap()[2], Segment::All);
        for bad in ["", "a..b", "a[1", "a[x]", "a[1]b", "a-b"] {
            assert!(parse_key(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn standard_normal_cdf_matches_the_table() {
        // Abramowitz & Stegun, Table 26.1
        for (x, p) in [(0.0, 0.5), (1.0, 0.8413447461), (2.0, 0.9772498681), (-3.0, 0.0013498980)] {
            assert!((normal_cdf(x) - p).abs() < 1e-7, "Φ({x})");
        }
    }

    #[test]
    fn choice_follows_its_weights_exactly_at_the_ends() {
        struct Fixed(u64);
        impl rand::TryRng for Fixed {
            type Error = std::convert::Infallible;
            fn try_next_u32(&mut self) -> Result<u32, Self::Error> {
                Ok(self.0 as u32)
            }
            fn try_next_u64(&mut self) -> Result<u64, Self::Error> {
                Ok(self.0)
            }
            fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Self::Error> {
                dst.fill(0);
                Ok(())
            }
        }
        let d = Distribution1::Choice { weights: vec![1.0, 0.0, 3.0] };
        // u = 0: the first option; u → 1: the last of non-zero weight
        assert_eq!(d.draw(&mut Fixed(0)), 0.0);
        assert_eq!(d.draw(&mut Fixed(u64::MAX)), 2.0);
    }

    /// Found by the fuzzer (issue 12): a choice of 10 000 options took 48 s
    /// to check (every probe read the scenario with all the options). Past
    /// the limit it is an error naming the key; at the limit it checks.
    #[test]
    fn a_choice_has_at_most_the_option_limit() {
        let with = |n: usize| {
            let options: Vec<String> = (0..n).map(|k| format!("{}.0", 850 + k)).collect();
            eom_flight::PAPER_SCENARIO
                .replace("options = [850.0, 3000.0, 6000.0, 9000.0]", &format!("options = [{}]", options.join(", ")))
        };
        let errors = read_scenario(&with(MAX_CHOICE_OPTIONS + 1), None).err().unwrap_or_default();
        let text = errors.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("\n");
        assert!(text.contains(".options`: expected at most 1000 options, found 1001 options"), "{text}");
        let (_, ds) = read_scenario(&with(MAX_CHOICE_OPTIONS), None).unwrap_or_else(|e| panic!("{e:?}"));
        let n = ds.map(|d| d.values.iter().filter_map(|v| v.options.as_ref().map(Vec::len)).max());
        assert_eq!(n, Some(Some(MAX_CHOICE_OPTIONS)));
    }
}
