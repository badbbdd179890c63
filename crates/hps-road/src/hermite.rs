//! Cubic Hermite interpolation on one interval: the single piece of code both tabulated profiles use.

/// Value and derivative at `θ ∈ [0, 1]` of the cubic on `[x0, x0 + h]` with
/// values `z0, z1` and derivatives `s0, s1` at its ends (h in m, `inv_h = 1/h`
/// in 1/m, slopes in m/m).
///
/// Evaluated in the power form `z0 + θ (a1 + θ (a2 + θ a3))` of the Hermite
/// cubic (`a1 = h s0`, `a2 = 3Δ − 2 a1 − h s1`, `a3 = a1 + h s1 − 2Δ`,
/// `Δ = z1 − z0`), which needs no division and has a shorter chain of
/// dependent operations than the basis-function form: the road is evaluated
/// for every axle at every right-hand-side evaluation.
#[inline]
pub(crate) fn hermite(
    theta: f64,
    h: f64,
    inv_h: f64,
    z0: f64,
    s0: f64,
    z1: f64,
    s1: f64,
) -> (f64, f64) {
    let t = theta;
    let delta = z1 - z0;
    let a1 = h * s0;
    let b1 = h * s1;
    let a2 = 3.0 * delta - 2.0 * a1 - b1;
    let a3 = a1 + b1 - 2.0 * delta;
    let z = z0 + t * (a1 + t * (a2 + t * a3));
    let dz = (a1 + t * (2.0 * a2 + 3.0 * t * a3)) * inv_h;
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
            let (z, s) = hermite(th, h, 1.0 / h, p(x0), dp(x0), p(x0 + h), dp(x0 + h));
            assert!((z - p(x)).abs() < 1e-13 && (s - dp(x)).abs() < 1e-13);
        }
    }
}
