//! Bounded work on any input (issue 12): each input that once looped,
//! overflowed the stack, ran out of memory or printed a non-finite result
//! is now either derived correctly or refused with one clear error at its
//! place, naming the limit and how to raise it.

use eom_symbolic::lower::tape::eval_expr;
use eom_symbolic::mechanics::derive_text;
use eom_symbolic::mechanics::equations::Equations;

fn errors(src: &str) -> String {
    match derive_text(src) {
        Ok(_) => panic!("expected an error for {}", &src[..src.len().min(200)]),
        Err(e) => e.to_string(),
    }
}

fn derives(src: &str) -> Equations {
    derive_text(src).unwrap_or_else(|e| panic!("{e}"))
}

/// The mass matrix of a model with one velocity, at the given symbol values
/// (the others zero).
fn mass_at(eq: &Equations, values: &[(&str, f64)]) -> f64 {
    let mut syms = vec![0.0; eq.pool().symbols().len()];
    for (name, v) in values {
        let s = eq.pool().find_symbol(name).unwrap_or_else(|| panic!("no symbol {name}"));
        syms[s.0 as usize] = *v;
    }
    eval_expr(eq.pool(), eq.mass[0], &syms)
}

const HEAD: &str = "model P { parameters { m } coordinates { x } ";

#[test]
fn deep_parentheses_are_one_error_at_the_limit() {
    let src = format!("{HEAD}kinetic = {}m*der(x)^2{}; }}", "(".repeat(5000), ")".repeat(5000));
    let e = errors(&src);
    assert!(e.contains("nested deeper than 256 levels"), "{e}");
    // At the parenthesis that crosses the limit: column 45 + 256 (1-based).
    assert!(e.starts_with(&format!("1:{}:", HEAD.len() + "kinetic = ".len() + 256 + 1)), "{e}");
    assert_eq!(e.lines().count(), 1, "{e}");
}

#[test]
fn a_tower_of_unary_minus_is_one_error() {
    let src = format!("{HEAD}kinetic = {}m*der(x)^2; }}", "-".repeat(20_000));
    let e = errors(&src);
    assert!(e.contains("nested deeper than 256 levels"), "{e}");
    assert_eq!(e.lines().count(), 1, "{e}");
}

#[test]
fn a_long_chain_of_components_is_one_error() {
    let src = format!("{HEAD}let v = vec(x, 0, 0); kinetic = m*der(x)^2 + v{}; }}", ".x".repeat(10_000));
    let e = errors(&src);
    assert!(e.contains("nested deeper than 256 levels"), "{e}");
    assert_eq!(e.lines().count(), 1, "{e}");
}

/// A flat sum of 12 000 terms is one level deep, not 12 000: it derives,
/// and the mass is the closed form 2 · 12 000 · m.
#[test]
fn a_flat_sum_of_twelve_thousand_terms_derives() {
    let terms = vec!["m*der(x)^2"; 12_000].join(" + ");
    let eq = derives(&format!("{HEAD}kinetic = {terms}; }}"));
    assert_eq!(mass_at(&eq, &[("m", 0.5)]), 12_000.0);
    // And a product chain of as many factors (m·1·1·…·1 / 1 / 1 …).
    let factors = vec!["1"; 12_000].join(" * ") + &" / 1".repeat(100);
    let eq = derives(&format!("{HEAD}kinetic = m*der(x)^2*{factors}; }}"));
    assert_eq!(mass_at(&eq, &[("m", 0.5)]), 1.0);
}

/// A chain of lets, each used twice by the next, is a DAG of linear size but
/// a sum of 2ⁿ products once expanded: the pool stops at its limit, here
/// lowered by the model's `limits` item, with one error naming the limit.
#[test]
fn expansion_past_the_node_limit_is_an_error_naming_the_limit() {
    let lets: String = (1..=40).map(|i| format!("let a{i} = sin(a{}) + cos(a{});\n", i - 1, i - 1)).collect();
    let src = format!("{HEAD}limits {{ nodes: 200000 }} let a0 = x;\n{lets} kinetic = m*der(x)^2*a40; }}");
    let e = errors(&src);
    assert!(e.contains("limit of 200000 stored node entries"), "{e}");
    assert!(e.contains("limits { nodes: N }"), "{e}");
    assert_eq!(e.lines().count(), 1, "{e}");
}

/// The same model with the default limits derives at a small n, so the
/// limit is what stopped it above, not an error of the model.
#[test]
fn the_let_chain_derives_below_the_limit() {
    let lets: String = (1..=4).map(|i| format!("let a{i} = sin(a{}) + cos(a{});\n", i - 1, i - 1)).collect();
    let eq = derives(&format!("{HEAD}let a0 = x;\n{lets} kinetic = m*der(x)^2*a4; }}"));
    // a1 = sin x + cos x, …: by hand at x = 0.3.
    let mut a = 0.3f64;
    for _ in 0..4 {
        a = a.sin() + a.cos();
    }
    let m = mass_at(&eq, &[("m", 0.5), ("x", 0.3)]);
    assert!((m - a).abs() < 1e-12, "{m} vs {a}");
}

#[test]
fn a_chain_of_lets_deeper_than_the_elaboration_limit_is_an_error() {
    let lets: String = (1..=2000).map(|i| format!("let a{i} = a{} + 1;\n", i - 1)).collect();
    let e = errors(&format!("{HEAD}let a0 = x;\n{lets} kinetic = m*der(x)^2; potential = a2000; }}"));
    assert!(e.contains("nested deeper than 1000 levels, counting through the lets"), "{e}");
    assert_eq!(e.lines().count(), 1, "{e}");
}

/// A chain of 300 nested sines is legitimate: it derives, and the
/// recursive algorithms (derivatives, expansion, CSE) stay on the stack of
/// a test thread (2 MiB).
#[test]
fn three_hundred_nested_sines_derive() {
    let lets: String = (1..=300).map(|i| format!("let a{i} = sin(a{});\n", i - 1)).collect();
    let eq = derives(&format!("{HEAD}let a0 = x;\n{lets} kinetic = m*der(x)^2*(2 + a300); }}"));
    let mut a = 0.3f64;
    for _ in 0..300 {
        a = a.sin();
    }
    let m = mass_at(&eq, &[("m", 1.0), ("x", 0.3)]);
    assert!((m - 2.0 * (2.0 + a)).abs() < 1e-12, "{m}");
}

#[test]
fn index_ranges_beyond_the_terms_limit_are_errors() {
    for (range, size) in [("0..10000000", "10000000"), ("0..9223372036854775807", "9223372036854775807")] {
        let e = errors(&format!(
            "model P {{ index k in {range}; parameters {{ m }} coordinates {{ x }} kinetic = m*der(x)^2; }}"
        ));
        assert!(e.contains(&format!("index `k` has {size} values, more than the limit of 1000000 terms")), "{e}");
        assert!(e.starts_with("1:17:"), "{e}");
    }
    let e = errors(
        "model P { index k in -9223372036854775807..9223372036854775807; coordinates { x } kinetic = der(x)^2; }",
    );
    assert!(e.contains("18446744073709551614 values"), "{e}");
    // Raised by the model, a family of two million elements is declared.
    let src = "model P { limits { terms: 3000000 } index k in 0..2000000; parameters { m[k] } coordinates { x } \
               kinetic = m[1999999]*der(x)^2; }";
    let eq = derives(src);
    assert_eq!(eq.model.params.len(), 2_000_000);
}

#[test]
fn an_integer_too_large_for_an_index_is_an_error_not_a_wrapped_value() {
    let e = errors("model P { index k in 0..99999999999999999999999; coordinates { x } kinetic = der(x)^2; }");
    assert!(e.contains("integer `99999999999999999999999` is out of range"), "{e}");
    // As an index expression: 2^70 does not wrap to 0.
    let e = errors(
        "model P { index k in 0..3; parameters { m[k] } coordinates { x } \
         kinetic = m[1180591620717411303424]*der(x)^2; }",
    );
    assert!(e.contains("index 1180591620717411303424 is out of range"), "{e}");
    let e = errors(
        "model P { index k in 0..3; parameters { m[k] } coordinates { x } \
         kinetic = m[4611686018427387904*4]*der(x)^2; }",
    );
    assert!(e.contains("index arithmetic overflows"), "{e}");
}

#[test]
fn nested_sums_reusing_an_index_stop_at_the_terms_limit() {
    let e = errors(
        "model P { index k in 0..50; parameters { m } coordinates { x } \
         kinetic = m*der(x)^2*(1 + sum(k: sum(k: sum(k: sum(k: sum(k: x^2)))))); }",
    );
    assert!(e.contains("expands the model past the limit of 1000000 terms"), "{e}");
    assert!(e.contains("limits { terms: N }"), "{e}");
    assert_eq!(e.lines().count(), 1, "{e}");
}

#[test]
fn overflowing_constants_are_errors() {
    let e = errors(&format!("{HEAD}kinetic = 1e400*m*der(x)^2; }}"));
    assert!(e.contains("1:56: `1e400` overflows the range of f64"), "{e}");
    // Folding: 1e300 · 1e300 overflows as the constants meet.
    let e = errors(&format!("{HEAD}kinetic = 1e300*1e300*m*der(x)^2; }}"));
    assert!(e.contains("overflows the range of f64"), "{e}");
}

#[test]
fn division_by_zero_is_an_error_at_its_operator() {
    let e = errors(&format!("{HEAD}kinetic = m/0*der(x)^2; }}"));
    assert_eq!(e, format!("1:{}: division by zero", HEAD.len() + "kinetic = m".len() + 1));
    let e = errors(&format!("{HEAD}kinetic = m/(x - x)*der(x)^2; }}"));
    assert!(e.contains("division by zero"), "{e}");
    let e = errors(&format!("{HEAD}kinetic = m*0^(-1)*der(x)^2; }}"));
    assert!(e.contains("division by zero: a negative power of zero"), "{e}");
    // Zero only once expanded, inside the derivation.
    let e = errors(&format!("{HEAD}potential = 1/((x + m)^2 - x^2 - 2*x*m - m^2); kinetic = m*der(x)^2; }}"));
    assert!(e.contains("division by zero"), "{e}");
}

#[test]
fn bad_limits_are_errors() {
    let e = errors(&format!("{HEAD}limits {{ nodes: 0, speed: 3 }} kinetic = m*der(x)^2; }}"));
    assert!(e.contains("a limit must be a positive integer, found 0"), "{e}");
    assert!(e.contains("unknown limit `speed`"), "{e}");
}

/// A slosh cart with ten thousand pendulums derived for 4.6 minutes and
/// then aborted on a 0.8 GB allocation (the round-three fuzz campaign);
/// past the coordinates limit it is refused at the index that sizes it,
/// before anything is elaborated.
#[test]
fn more_coordinates_than_the_limit_are_refused_at_their_index() {
    let cart = |n: usize, limits: &str| {
        format!(
            "model C {{ {limits}\nindex k in 0..{n};\nparameters {{ m0, g, m[k], L[k] }}\ncoordinates {{ x, psi[k] }}\n\
             let bob[k] = vec(x + L[k]*sin(psi[k]), -L[k]*cos(psi[k]), 0);\n\
             kinetic = 1/2*m0*der(x)^2 + sum(k: 1/2*m[k]*norm2(der(bob[k])));\n\
             potential = sum(k: m[k]*g*bob[k].y); }}"
        )
    };
    let e = errors(&cart(10_000, ""));
    assert!(e.starts_with("2:7: the model declares 10001 coordinates (index `k` sizes `psi`)"), "{e}");
    assert!(e.contains("more than the limit of 1000") && e.contains("limits { coordinates: N }"), "{e}");
    assert_eq!(e.lines().count(), 1, "one error, nothing elaborated after it: {e}");
    // at the limit it derives, and the model may raise it
    assert_eq!(derives(&cart(999, "")).nv(), 1000);
    assert!(errors(&cart(1000, "")).contains("1001 coordinates"));
    assert_eq!(derives(&cart(1000, "limits { coordinates: 1001 }")).nv(), 1001);
    // quasi-velocities are counted alike
    let quasi = "model Q { index k in 0..1500; coordinates { x[k] } quasi_velocities { w[k] } \
                 kinematics { der(x[k]) = w[k]; } kinetic = sum(k: 1/2*w[k]^2); }";
    let e = errors(quasi);
    assert!(e.contains("1500 coordinates"), "{e}");
}
