//! Cubic Hermite interpolation on one interval: the single piece of code both tabulated profiles use.

/// Value and derivative at `θ ∈ [0, 1]` of the cubic on `[x0, x0 + h]` with
/// values `z0, z1` and derivatives `s0, s1` at its ends (h in m, slopes in m/m).
#[inline]
pub(crate) fn hermite(theta: f64, h: f64, z0: f64, s0: f64, z1: f64, s1: f64) -> (f64, f64) {
    let t = theta;
    let t2 = t * t;
    let t3 = t2 * t;
    let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
    let h10 = t3 - 2.0 * t2 + t;
    let h01 = -2.0 * t3 + 3.0 * t2;
    let h11 = t3 - t2;
    let z = h00 * z0 + h10 * h * s0 + h01 * z1 + h11 * h * s1;
    let dz = (6.0 * t2 - 6.0 * t) * (z0 - z1) / h
        + (3.0 * t2 - 4.0 * t + 1.0) * s0
        + (3.0 * t2 - 2.0 * t) * s1;
    (z, dz)
}

#[cfg(test)]
mod tests {
    use super::hermite;

    /// A cubic is reproduced exactly (Hermite interpolation is exact for
    /// polynomials of degree ≤ 3): p(x) = 1 − 2x + 0.5x² + 0.25x³ on [1, 3].
    #[test]
    fn reproduces_a_cubic() {
        let p = |x: f64| 1.0 - 2.0 * x + 0.5 * x * x + 0.25 * x * x * x;
        let dp = |x: f64| -2.0 + x + 0.75 * x * x;
        let (x0, h) = (1.0, 2.0);
        for k in 0..=10 {
            let th = k as f64 / 10.0;
            let x = x0 + th * h;
            let (z, s) = hermite(th, h, p(x0), dp(x0), p(x0 + h), dp(x0 + h));
            assert!((z - p(x)).abs() < 1e-13 && (s - dp(x)).abs() < 1e-13);
        }
    }
}
