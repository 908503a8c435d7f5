//! Piecewise-linear tables: the aerodynamic coefficients against Mach (and
//! angle of attack), the wind against altitude, the pitch-rate programme
//! against time.

use nalgebra::RealField;

/// Where `x` falls among `n` increasing keys `key(0) < key(1) < …`: `(i, s)`
/// such that the interpolated value is `(1 − s) y_i + s y_{i+1}`; outside the
/// keys the end value holds (`s = 0` at index 0 or `n − 1`). `n ≥ 1`.
/// Generic in the scalar so that dual numbers carry `∂s/∂x` through.
pub fn locate<T: RealField + Copy>(n: usize, key: impl Fn(usize) -> f64, x: T) -> (usize, T) {
    let k = |i: usize| -> T { nalgebra::convert(key(i)) };
    // i = the number of keys ≤ x, by bisection
    let (mut i, mut hi) = (0, n);
    while i < hi {
        let mid = (i + hi) / 2;
        if k(mid) <= x { i = mid + 1 } else { hi = mid }
    }
    if i == 0 {
        (0, T::zero())
    } else if i == n {
        (n - 1, T::zero())
    } else {
        let (a, b) = (k(i - 1), k(i));
        (i - 1, (x - a) / (b - a))
    }
}

/// `ys` interpolated linearly at `x` in the increasing `xs`, constant beyond
/// its ends.
pub fn interp<T: RealField + Copy>(xs: &[f64], ys: &[f64], x: T) -> T {
    let (i, s) = locate(xs.len(), |k| xs[k], x);
    let y = |k: usize| -> T { nalgebra::convert(ys[k]) };
    if i + 1 < ys.len() { y(i) + s * (y(i + 1) - y(i)) } else { y(i) }
}

/// `table[i][j]` (rows at the increasing `xs`, columns at the increasing
/// `ys`) interpolated bilinearly at `(x, y)`, constant beyond the ends in
/// each direction: `(1 − s)(1 − r) z_ij + s (1 − r) z_i+1,j + (1 − s) r
/// z_i,j+1 + s r z_i+1,j+1` with `(i, s)`, `(j, r)` from [`locate`].
pub fn interp2<T: RealField + Copy>(xs: &[f64], ys: &[f64], table: &[Vec<f64>], x: T, y: T) -> T {
    let (i, s) = locate(xs.len(), |k| xs[k], x);
    let row = |k: usize| -> T { interp(ys, &table[k], y) };
    if i + 1 < xs.len() { row(i) + s * (row(i + 1) - row(i)) } else { row(i) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_by_hand() {
        let (xs, ys) = ([0.0, 1.0], [0.0, 2.0, 4.0]);
        let z = vec![vec![1.0, 3.0, 5.0], vec![2.0, 6.0, 4.0]];
        // at x = 0.25, y = 1: rows 2 and 4, 0.75·2 + 0.25·4
        assert_eq!(interp2(&xs, &ys, &z, 0.25, 1.0), 2.5);
        assert_eq!(interp2(&xs, &ys, &z, 1.0, 3.0), 5.0);
        assert_eq!(interp2(&xs, &ys, &z, -1.0, 9.0), 5.0);
        assert_eq!(interp2(&xs, &ys, &z, 0.5, 0.0), 1.5);
    }

    #[test]
    fn inside_on_and_beyond_the_keys() {
        let (xs, ys) = ([0.0, 1.0, 3.0], [10.0, 20.0, 0.0]);
        assert_eq!(interp(&xs, &ys, -1.0), 10.0);
        assert_eq!(interp(&xs, &ys, 0.5), 15.0);
        assert_eq!(interp(&xs, &ys, 1.0), 20.0);
        assert_eq!(interp(&xs, &ys, 2.0), 10.0);
        assert_eq!(interp(&xs, &ys, 9.0), 0.0);
        assert_eq!(interp(&[2.0], &[7.0], 0.0), 7.0);
    }
}
