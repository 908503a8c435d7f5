//! A tank's outflow against time and the mass it has drained.

use num_dual::DualNum;

/// A mass flow against time, kg/s: linear between the points
/// `(times[i], flow[i])` and holding the end values beyond them (before the
/// first time, from `t = 0`, the first flow). The mass drained by time `t`
/// is its integral `m_d(t) = ∫₀ᵗ ṁ(τ) dτ`: on a segment `t_i ≤ t ≤ t_{i+1}`
/// (`h = t_{i+1} − t_i`, `τ = t − t_i`)
/// `m_d = C_i + ṁ_i τ + (ṁ_{i+1} − ṁ_i) τ²/(2h)`, with `C_0 = ṁ_0 t_0` and
/// `C_{i+1} = C_i + (ṁ_i + ṁ_{i+1}) h/2` (the trapezoids, exact for a
/// linear flow).
#[derive(Clone, Debug, PartialEq)]
pub struct Outflow {
    times: Vec<f64>,
    flow: Vec<f64>,
    /// `C_i`, kg: the mass drained by `times[i]`.
    drained: Vec<f64>,
}

/// Why a table is not an outflow.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum OutflowError {
    /// No point.
    #[error("an outflow needs at least one point")]
    Empty,
    /// `times` and `flow` differ in length.
    #[error("{times} times but {flow} flows")]
    Lengths {
        /// Times given.
        times: usize,
        /// Flows given.
        flow: usize,
    },
    /// A time is not finite, negative or not above the one before.
    #[error("times must be finite, from 0 and increasing (at index {0})")]
    Times(usize),
}

impl Outflow {
    /// A constant flow `flow`, kg/s.
    pub fn constant(flow: f64) -> Outflow {
        Outflow { times: vec![0.0], flow: vec![flow], drained: vec![0.0] }
    }

    /// A flow table: `flow[i]` kg/s at `times[i]` s (finite, not negative,
    /// increasing; at least one point). The flows' own range is the
    /// caller's to check (a tank's must not be negative).
    pub fn table(times: Vec<f64>, flow: Vec<f64>) -> Result<Outflow, OutflowError> {
        if times.is_empty() {
            return Err(OutflowError::Empty);
        }
        if times.len() != flow.len() {
            return Err(OutflowError::Lengths { times: times.len(), flow: flow.len() });
        }
        if let Some(i) =
            (0..times.len()).find(|&i| !times[i].is_finite() || times[i] < 0.0 || (i > 0 && times[i] <= times[i - 1]))
        {
            return Err(OutflowError::Times(i));
        }
        let mut drained = Vec::with_capacity(times.len());
        drained.push(flow[0] * times[0]);
        for i in 1..times.len() {
            let c = drained[i - 1] + (flow[i - 1] + flow[i]) * (times[i] - times[i - 1]) / 2.0;
            drained.push(c);
        }
        Ok(Outflow { times, flow, drained })
    }

    /// The flow at `t`, kg/s.
    pub fn rate(&self, t: f64) -> f64 {
        let (ts, fs) = (&self.times, &self.flow);
        let n = ts.len();
        if t <= ts[0] {
            return fs[0];
        }
        if t >= ts[n - 1] {
            return fs[n - 1];
        }
        let i = ts.partition_point(|&x| x <= t) - 1;
        fs[i] + (fs[i + 1] - fs[i]) * (t - ts[i]) / (ts[i + 1] - ts[i])
    }

    /// The mass drained by `t`, kg (see the type's documentation), with
    /// `t`'s derivatives carried through (the rate is [`Outflow::rate`]).
    pub fn drained<D: DualNum<Primitive = f64> + Copy>(&self, t: D) -> D {
        let (ts, fs, cs) = (&self.times, &self.flow, &self.drained);
        let n = ts.len();
        let x = t.re();
        if x <= ts[0] {
            return t * fs[0];
        }
        if x >= ts[n - 1] {
            return (t - ts[n - 1]) * fs[n - 1] + cs[n - 1];
        }
        let i = ts.partition_point(|&s| s <= x) - 1;
        let (h, tau) = (ts[i + 1] - ts[i], t - ts[i]);
        tau * tau * ((fs[i + 1] - fs[i]) / (2.0 * h)) + tau * fs[i] + cs[i]
    }

    /// `a · self + b · other`: linear between the union of both tables'
    /// times (where each is linear) and held beyond them, so exact.
    pub fn combine(&self, a: f64, other: &Outflow, b: f64) -> Outflow {
        let mut times: Vec<f64> = self.times.iter().chain(&other.times).copied().collect();
        times.sort_by(f64::total_cmp);
        times.dedup();
        let flow = times.iter().map(|&t| a * self.rate(t) + b * other.rate(t)).collect();
        Outflow::table(times, flow).expect("the union of two increasing tables' times is increasing")
    }

    /// The flows at the table's points, kg/s (with [`Outflow::times`]).
    pub fn flows(&self) -> &[f64] {
        &self.flow
    }

    /// The table's times, s.
    pub fn times(&self) -> &[f64] {
        &self.times
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::Dual2_64;

    #[test]
    fn drained_mass_is_the_flows_integral_with_its_rate() {
        // a ramp from 10 to 30 kg/s over 2–6 s, held either side
        let f = Outflow::table(vec![2.0, 6.0], vec![10.0, 30.0]).unwrap();
        // by hand: 20 kg by 2 s; then 10 τ + 2.5 τ²; 100 kg by 6 s; then 30 kg/s
        let by_hand = |t: f64| match t {
            t if t <= 2.0 => 10.0 * t,
            t if t <= 6.0 => 20.0 + 10.0 * (t - 2.0) + 2.5 * (t - 2.0).powi(2),
            t => 100.0 + 30.0 * (t - 6.0),
        };
        for t in [0.0, 1.0, 2.0, 3.5, 6.0, 9.0] {
            let d = f.drained(Dual2_64::from_re(t).derivative());
            assert!((d.re - by_hand(t)).abs() < 1e-12, "{t}");
            assert!((d.v1 - f.rate(t)).abs() < 1e-12, "{t}");
            // the flow's slope (at a knot either side's)
            let slope = if t > 2.0 && t < 6.0 { 5.0 } else { 0.0 };
            assert!((d.v2 - slope).abs() < 1e-12, "{t}");
        }
        assert_eq!(Outflow::constant(4.0).drained(3.0), 12.0);
    }

    #[test]
    fn combinations_are_exact_at_every_time() {
        let a = Outflow::table(vec![0.0, 10.0, 20.0], vec![5.0, 7.0, 1.0]).unwrap();
        let b = Outflow::table(vec![5.0, 15.0], vec![2.0, 0.0]).unwrap();
        let c = a.combine(0.5, &b, -2.0);
        for k in 0..=50 {
            let t = 0.5 * k as f64;
            assert!((c.rate(t) - (0.5 * a.rate(t) - 2.0 * b.rate(t))).abs() < 1e-12, "{t}");
            let d = 0.5 * a.drained(t) - 2.0 * b.drained(t);
            assert!((c.drained(t) - d).abs() < 1e-9, "{t}");
        }
    }

    #[test]
    fn bad_tables_are_refused() {
        assert_eq!(Outflow::table(vec![], vec![]), Err(OutflowError::Empty));
        assert_eq!(Outflow::table(vec![0.0], vec![1.0, 2.0]), Err(OutflowError::Lengths { times: 1, flow: 2 }));
        assert_eq!(Outflow::table(vec![0.0, 0.0], vec![1.0, 2.0]), Err(OutflowError::Times(1)));
        assert_eq!(Outflow::table(vec![-1.0], vec![1.0]), Err(OutflowError::Times(0)));
    }
}
