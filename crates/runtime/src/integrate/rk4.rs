//! Classical fourth-order Runge–Kutta with a fixed step, written for eom's
//! systems:
//!
//! ```text
//! k₁ = f(t, y),  k₂ = f(t + h/2, y + h/2 k₁),  k₃ = f(t + h/2, y + h/2 k₂),
//! k₄ = f(t + h, y + h k₃),  y ← y + h/6 (k₁ + 2k₂ + 2k₃ + k₄).
//! ```
//!
//! Step `k` ends at `t₀ + k h`, computed from `k` (no time accumulated
//! step by step), and the last step ends on `t_f` exactly: the span takes
//! `n = ⌈(t_f − t₀)/h⌉` steps, `n = round((t_f − t₀)/h)` where the ratio
//! is within 10⁻⁹ of an integer (so that a span of 10 s at 1 ms takes
//! 10 000 steps, not 10 000 and a sliver of 10⁻¹³ s), the last one shorter
//! or, by at most 10⁻⁹ h, longer. The dense output is the cubic Hermite
//! interpolant through each step's ends ([`super::dopri5::Step`]); the
//! derivative at a step's end is the next step's `k₁`, so a step costs four
//! evaluations.

use super::dopri5::{Counts, Failure, Next, Step, hermite};
use crate::system::System;

/// The steps `t₀ → t_f` at `h` take: ⌈(t_f − t₀)/h⌉, or the nearest
/// integer where the ratio is within 10⁻⁹ of it (at least one).
pub(crate) fn steps(t0: f64, tf: f64, h: f64) -> f64 {
    let ratio = (tf - t0) / h;
    let near = ratio.round();
    let n = if (ratio - near).abs() <= 1e-9 * near.max(1.0) { near } else { ratio.ceil() };
    n.max(1.0)
}

/// Integrates `sys` from `(t0, y0)` to `tf` in steps of `h` (see the module
/// documentation), handing the start and every step to `observe`, which
/// may stop the run or restart it from a projected state.
pub(crate) fn solve(
    sys: &dyn System,
    t0: f64,
    tf: f64,
    y0: &[f64],
    h: f64,
    observe: &mut dyn FnMut(&Step<'_>) -> Next,
) -> Result<Counts, Failure> {
    let n = y0.len();
    let total = steps(t0, tf, h) as u64;
    let mut counts = Counts::default();
    let eval = |t: f64, x: &[f64], dx: &mut [f64], counts: &mut Counts| {
        counts.evals += 1;
        sys.rhs(t, x, dx).map_err(|e| Failure::Eval(t, x.to_vec(), e))
    };
    let (mut y, mut y_new, mut stage) = (y0.to_vec(), vec![0.0; n], vec![0.0; n]);
    let mut k: [Vec<f64>; 4] = std::array::from_fn(|_| vec![0.0; n]);
    let mut f_new = vec![0.0; n];
    let mut cont: [Vec<f64>; 4] = std::array::from_fn(|_| vec![0.0; n]);
    eval(t0, &y, &mut k[0], &mut counts)?;
    match observe(&Step::new(t0, t0, &y, &y, &k[0], &cont)) {
        Next::Stop => return Ok(counts),
        Next::Restart(p) => {
            y.copy_from_slice(&p);
            eval(t0, &y, &mut k[0], &mut counts)?;
        }
        Next::Continue => {}
    }
    let time = |j: u64| if j >= total { tf } else { t0 + j as f64 * h };
    for j in 0..total {
        let (t, t_next) = (time(j), time(j + 1));
        let dt = t_next - t;
        let half = 0.5 * dt;
        for i in 0..n {
            stage[i] = y[i] + half * k[0][i];
        }
        eval(t + half, &stage, &mut k[1], &mut counts)?;
        for i in 0..n {
            stage[i] = y[i] + half * k[1][i];
        }
        eval(t + half, &stage, &mut k[2], &mut counts)?;
        for i in 0..n {
            stage[i] = y[i] + dt * k[2][i];
        }
        eval(t_next, &stage, &mut k[3], &mut counts)?;
        for i in 0..n {
            y_new[i] = y[i] + dt / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
        }
        eval(t_next, &y_new, &mut f_new, &mut counts)?;
        hermite(&mut cont, &y, &y_new, &k[0], &f_new, dt);
        counts.accepted += 1;
        let next = observe(&Step::new(t, t_next, &y, &y_new, &f_new, &cont));
        std::mem::swap(&mut y, &mut y_new);
        std::mem::swap(&mut k[0], &mut f_new);
        match next {
            Next::Stop => return Ok(counts),
            Next::Restart(p) => {
                y.copy_from_slice(&p);
                eval(t_next, &y, &mut k[0], &mut counts)?;
            }
            Next::Continue => {}
        }
    }
    Ok(counts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Method, Options, integrate};

    use crate::integrate::test_systems::Oscillator;

    fn final_error(h: f64) -> (f64, crate::Stats, f64) {
        let opts = Options { method: Method::Rk4 { h }, output_step: Some(0.5), ..Options::default() };
        let mut last = (0.0, 0.0);
        let stats = integrate(&Oscillator, 0.0, &[1.0, 0.0], 10.0, &opts, &mut |t, x| {
            last = (t, x[0]);
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{e}"));
        ((last.1 - 10f64.cos()).abs(), stats, last.0)
    }

    #[test]
    fn fourth_order_on_the_oscillator_with_every_step_on_its_grid() {
        let (e1, s1, t1) = final_error(0.01);
        let (e2, s2, _) = final_error(0.005);
        // the global error falls as h⁴
        let order = (e1 / e2).log2();
        assert!((order - 4.0).abs() < 0.1, "order {order} ({e1:e}, {e2:e})");
        // 10 s at 0.01 s: 1 000 steps, four evaluations each and one at the start
        assert_eq!((s1.accepted, s1.rhs_evals, s1.outputs), (1000, 4001, 21));
        assert_eq!(s2.accepted, 2000);
        assert_eq!(t1, 10.0, "the last output on t_f");
    }

    #[test]
    fn a_span_that_is_a_whole_number_of_steps_takes_no_sliver() {
        assert_eq!(steps(0.0, 10.0, 0.001), 10_000.0);
        assert_eq!(steps(0.25, 10.25, 0.001), 10_000.0);
        assert_eq!(steps(0.0, 1.0, 0.3), 4.0, "three whole steps and a shorter one");
        assert_eq!(steps(0.0, 1e-9, 1.0), 1.0, "at least one");
    }
}
