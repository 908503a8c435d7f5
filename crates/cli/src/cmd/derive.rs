//! `eom derive`: the mass matrix, forces, kinematics and energies of a
//! model file, its symbolic Jacobians, its truncated equations.

use super::{Fail, emit, load};
use eom::interp::Interpreter;
use eom_symbolic::algebra::print::{Syntax, latex_name, render};
use std::path::Path;

use std::path::PathBuf;

/// The command line of `eom derive`.
#[derive(clap::Args)]
pub struct Args {
    /// Model file (*.eom).
    pub model: PathBuf,
    /// Print LaTeX instead of text.
    #[arg(long)]
    pub latex: bool,
    /// Also print the symbolic Jacobians of der(x) = F(x, u, t).
    #[arg(long)]
    pub linearize: bool,
    /// Also print the equations truncated in these small quantities
    /// (comma-separated family names; overrides the model's `small` block).
    #[arg(long, value_delimiter = ',')]
    pub small: Option<Vec<String>>,
    /// Truncation order (default: the model's, else 1).
    #[arg(long)]
    pub order: Option<usize>,
    /// Print only the truncated equations (of --small or the model's
    /// `small` block), long ones broken into lines of about 100
    /// characters, not the full equations first.
    #[arg(long)]
    pub truncated_only: bool,
    /// Print a summary of the derivation (sizes of each part, node counts)
    /// instead of the equations. On a terminal this is the default for a
    /// derivation longer than 40 000 characters (the launcher's is 420 kB).
    #[arg(long, conflicts_with = "full")]
    pub summary: bool,
    /// Print the whole derivation, on a terminal too.
    #[arg(long)]
    pub full: bool,
}

/// Above this many characters a derivation printed to a terminal is
/// summarized unless `--full` is given (piped or redirected, it is printed
/// whole).
pub const TERMINAL_LIMIT: usize = 40_000;

/// Runs `eom derive`.
pub fn run(a: Args) -> Result<(), Fail> {
    let Args { model, latex, linearize, small, order, truncated_only, summary, full } = a;
    let model = model.as_path();
    let it = load(model)?;
    let syntax = if latex { Syntax::Latex } else { Syntax::Text };
    let declared = it.eq.model.small.clone();
    let small = small.or_else(|| declared.as_ref().map(|d| d.0.clone()));
    if truncated_only && small.is_none() {
        return Err(Fail(
            2,
            format!(
                "--truncated-only needs the small quantities: give --small, or a `small` block in {}",
                model.display()
            ),
        ));
    }
    // the truncated equations first: a bad --small or --order is reported
    // before anything is printed
    let truncated = match &small {
        Some(small) => {
            let order = order.or(declared.map(|d| d.1)).unwrap_or(1);
            if !(1..=4).contains(&order) {
                return Err(Fail(2, format!("--order must be 1 to 4, got {order}")));
            }
            Some(describe_truncated(&it, small, order, syntax)?)
        }
        None => None,
    };
    if !truncated_only {
        let listing = describe(&it, syntax);
        let text = listing.text();
        let terminal = std::io::IsTerminal::is_terminal(&std::io::stdout());
        if summary || (!full && terminal && text.len() > TERMINAL_LIMIT) {
            emit(listing.summary(model, text.len()));
        } else {
            emit(text);
        }
    }
    if linearize {
        emit(describe_jacobians(&it, syntax));
    }
    if let Some(text) = truncated {
        emit(text);
    }
    Ok(())
}

/// The listing of `eom derive`, by part: the header, then each part's
/// title, entry count and text.
struct Listing {
    header: String,
    parts: Vec<(&'static str, usize, String)>,
    footer: String,
}

impl Listing {
    /// The whole listing.
    fn text(&self) -> String {
        let mut s = self.header.clone();
        for (_, _, t) in &self.parts {
            s += t;
        }
        s + &self.footer
    }

    /// What each part holds and how long it is printed, without the
    /// expressions; `whole` is the length of [`Listing::text`].
    fn summary(&self, model: &Path, whole: usize) -> String {
        let mut s = self.header.clone();
        s += "a summary of the derivation (each part's entries and printed size):\n";
        for (title, n, t) in &self.parts {
            s += &format!("  {title}: {n} entries, {}\n", size(t.len()));
        }
        s += &self.footer;
        s + &format!(
            "the whole derivation is {} long: `eom derive {m} --full`, or pipe it (`eom derive {m} | less`)\n",
            size(whole),
            m = model.display()
        )
    }
}

/// A printed size in characters, kB or MB.
fn size(n: usize) -> String {
    match n {
        0..1_000 => format!("{n} characters"),
        1_000..1_000_000 => format!("{:.0} kB", n as f64 / 1e3),
        _ => format!("{:.1} MB", n as f64 / 1e6),
    }
}

/// The readable listing of `eom derive`.
fn describe(it: &Interpreter, syntax: Syntax) -> Listing {
    let eq = &it.eq;
    let m = &eq.model;
    let p = eq.pool();
    let show = |e| render(p, e, syntax);
    let (nq, nv) = (eq.nq(), eq.nv());
    let vnames: Vec<String> = m.velocities.iter().map(|v| p.symbol(v.sym).name.clone()).collect();
    let qnames: Vec<String> = m.coords.elements.iter().map(|c| c.name.clone()).collect();
    let c = eq.counts();
    if syntax == Syntax::Latex {
        let mut s = String::new();
        s += &format!("% model {}: {} coordinates, {} velocities\n\\begin{{align}}\n", m.name, nq, nv);
        for i in 0..nv {
            for j in i..nv {
                let e = eq.mass[i * nv + j];
                if !p.is_zero(e) {
                    s += &format!(
                        "M_{{{},{}}} &= {} \\\\\n",
                        latex_name(&m.velocities[i].name),
                        latex_name(&m.velocities[j].name),
                        show(e)
                    );
                }
            }
        }
        for i in 0..nv {
            s += &format!("f_{{{}}} &= {} \\\\\n", latex_name(&m.velocities[i].name), show(eq.forces[i]));
        }
        for (qn, r) in qnames.iter().zip(&eq.rates) {
            s += &format!("\\dot{{{}}} &= {} \\\\\n", latex_name(qn), show(*r));
        }
        s += &format!(
            "T &= {} \\\\\nU &= {} \\\\\nD &= {}\n\\end{{align}}\n",
            show(eq.kinetic),
            show(eq.potential),
            show(eq.dissipation)
        );
        let n = eq.mass.iter().filter(|e| !p.is_zero(**e)).count() + nv + nq + 3;
        return Listing {
            header: String::new(),
            parts: vec![("equations in LaTeX (M, f, der(q), T, U, D)", n, s)],
            footer: String::new(),
        };
    }
    let header = format!(
        "model {}: {} coordinates, {} velocities\ncoordinates q: {}\nvelocities w: {}\n\n",
        m.name,
        nq,
        nv,
        qnames.join(", "),
        vnames.join(", ")
    );
    let mut mass = String::from("mass matrix M (symmetric; non-zero entries of the upper triangle):\n");
    let mut entries = 0;
    for i in 0..nv {
        for j in i..nv {
            let e = eq.mass[i * nv + j];
            if !p.is_zero(e) {
                mass += &format!("  M[{}, {}] = {}\n", vnames[i], vnames[j], show(e));
                entries += 1;
            }
        }
    }
    let mut forces = String::from("\nforces f (M der(w) = f):\n");
    for (vn, f) in vnames.iter().zip(&eq.forces) {
        forces += &format!("  f[{vn}] = {}\n", show(*f));
    }
    let mut kinematics = String::from("\nkinematics der(q) = B w:\n");
    for (qn, r) in qnames.iter().zip(&eq.rates) {
        kinematics += &format!("  der({qn}) = {}\n", show(*r));
    }
    let energies = format!(
        "\nenergies:\n  T = {}\n  U = {}\n  D = {}\n",
        show(eq.kinetic),
        show(eq.potential),
        show(eq.dissipation)
    );
    let footer = format!(
        "\nnode counts: energies {} (tree) / {} (DAG); equations {} (tree) / {} (DAG); {} operations after CSE\n",
        c.energies.tree, c.energies.dag, c.equations.tree, c.equations.dag, c.cse_ops
    );
    Listing {
        header,
        parts: vec![
            ("mass matrix M (non-zero entries of the upper triangle)", entries, mass),
            ("forces f", nv, forces),
            ("kinematics der(q) = B w", nq, kinematics),
            ("energies T, U, D", 3, energies),
        ],
        footer,
    }
}

/// The symbolic Jacobians of `eom derive --linearize`.
fn describe_jacobians(it: &Interpreter, syntax: Syntax) -> String {
    let mut eq = it.eq.clone();
    let jac = eom_symbolic::mechanics::linearize::jacobians(&mut eq);
    let p = eq.pool();
    let show = |e| render(p, e, syntax);
    let m = &eq.model;
    let xs: Vec<String> = m
        .coords
        .elements
        .iter()
        .map(|c| c.sym)
        .chain(m.velocities.iter().map(|v| v.sym))
        .map(|s| p.symbol(s).name.clone())
        .collect();
    let us: Vec<String> = m.inputs.elements.iter().map(|e| e.name.clone()).collect();
    let (nq, nv, n, nu) = (eq.nq(), eq.nv(), jac.n, jac.nu);
    let mut s = String::from(
        "\nJacobians of der(x) = F(x, u, t), x = (q, w): rows of der(q) directly; rows of der(w) = M⁻¹ g with\n  g = ∂f/∂x_k − (∂M/∂x_k) der(w) (non-zero entries):\n",
    );
    for i in 0..nq {
        for (k, x) in xs.iter().enumerate() {
            let e = jac.rates_x[i * n + k];
            if !p.is_zero(e) {
                s += &format!("  ∂der({})/∂{x} = {}\n", m.coords.elements[i].name, show(e));
            }
        }
    }
    for i in 0..nv {
        let row = &xs[nq + i];
        for (k, x) in xs.iter().enumerate() {
            let e = jac.accel_x[i * n + k];
            if !p.is_zero(e) {
                s += &format!("  g[{row}, {x}] = {}\n", show(e));
            }
        }
        for (j, u) in us.iter().enumerate() {
            let e = jac.accel_u[i * nu + j];
            if !p.is_zero(e) {
                s += &format!("  g[{row}, {u}] = {}\n", show(e));
            }
        }
    }
    s
}

/// The truncated equations of `eom derive --small ... --order N`.
fn describe_truncated(it: &Interpreter, small: &[String], order: usize, syntax: Syntax) -> Result<String, Fail> {
    let mut eq = it.eq.clone();
    let eqs = eom_symbolic::mechanics::truncate::truncated_equations(&mut eq, small, order)
        .map_err(|e| Fail(2, e.to_string()))?;
    let p = eq.pool();
    let mut s = format!("\nequations to order {order} in {} (M der(w) − f = 0, each term once):\n", small.join(", "));
    if syntax == Syntax::Latex {
        s += "\\begin{align}\n";
    }
    for (v, e) in eq.model.velocities.iter().zip(&eqs) {
        let name = &p.symbol(v.sym).name;
        let terms = top_level_terms(&render(p, *e, syntax));
        match syntax {
            Syntax::Latex => {
                s += &format!("&{} = 0 && ({}) \\\\\n", wrap(&terms, LINE, "\\\\\n&\\quad "), latex_name(name))
            }
            Syntax::Text => s += &format!("  [{name}] {} = 0\n", wrap(&terms, LINE, "\n      ")),
        }
    }
    if syntax == Syntax::Latex {
        s += "\\end{align}\n";
    }
    Ok(s)
}

/// Width a line of truncated equations is broken at, characters.
const LINE: usize = 100;

/// An expression's text cut before each `+` or `-` between its top-level
/// terms (outside parentheses, brackets and braces); the pieces join back
/// to the text.
fn top_level_terms(text: &str) -> Vec<String> {
    let mut terms = Vec::new();
    let mut depth = 0i32;
    let mut start = 0;
    let b = text.as_bytes();
    for (i, &c) in b.iter().enumerate() {
        match c {
            b'(' | b'[' | b'{' => depth += 1,
            b')' | b']' | b'}' => depth -= 1,
            b'+' | b'-' if depth == 0 && i > start && i >= 1 && b[i - 1] == b' ' => {
                terms.push(text[start..i].to_string());
                start = i;
            }
            _ => {}
        }
    }
    terms.push(text[start..].to_string());
    terms
}

/// The terms joined into lines of about `width` characters, each further
/// line begun with `continuation`.
fn wrap(terms: &[String], width: usize, continuation: &str) -> String {
    let mut out = String::new();
    let mut line = 0;
    for t in terms {
        if line > 0 && line + t.len() > width {
            out = out.trim_end().to_string();
            out += continuation;
            line = 0;
        }
        out += t;
        line += t.len();
    }
    out
}
