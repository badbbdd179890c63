//! The gas spring of one HP unit: a polytropic charge `P V^κ = P30 V30^κ`
//! (MODEL.md §3.3, the paper's (1)–(3)).

/// Number of terms (degree 15) of the power series of `(1 − x)^(−κ)` the
/// fast path sums.
const SERIES_TERMS: usize = 16;
/// Largest `|x| = |ΔV_g| / V30` of the series path. Its truncation error is
/// below `c_16 x^16 / (1 − 2x) ≤ 17 · 16^−16 · 8/7 ≈ 1.1e−18` relative for
/// `κ ≤ 2` (the vehicle file's range; `c_k ≤ k + 1` there).
const SERIES_X_MAX: f64 = 1.0 / 16.0;

/// Polytropic gas law of one unit's gas volume, SI. Its parameters are
/// read-only (the series is derived from them once).
#[derive(Clone, Debug)]
pub struct GasLaw {
    p30: f64,
    v30: f64,
    kappa: f64,
    /// `1 / V30`, 1/m³.
    inv_v30: f64,
    /// `c_k` of `(1 − x)^(−κ) = Σ c_k x^k`: `c_0 = 1`, `c_k = c_{k−1} (κ + k − 1) / k`.
    series: [f64; SERIES_TERMS],
}

impl GasLaw {
    pub fn new(p30: f64, v30: f64, kappa: f64) -> GasLaw {
        let mut series = [1.0; SERIES_TERMS];
        for k in 1..SERIES_TERMS {
            series[k] = series[k - 1] * (kappa + k as f64 - 1.0) / k as f64;
        }
        GasLaw {
            p30,
            v30,
            kappa,
            inv_v30: 1.0 / v30,
            series,
        }
    }

    /// Static absolute gas pressure P30, Pa.
    pub fn p30(&self) -> f64 {
        self.p30
    }

    /// Static gas volume V30, m³.
    pub fn v30(&self) -> f64 {
        self.v30
    }

    /// Polytropic index κ (1 isothermal … 1.4 adiabatic air or nitrogen).
    pub fn kappa(&self) -> f64 {
        self.kappa
    }

    /// dP3/dΔV_g at the static point, `κ P30 / V30`, Pa/m³.
    pub fn static_slope(&self) -> f64 {
        self.kappa * self.p30 / self.v30
    }

    /// Absolute gas pressure `P30 (V30 / (V30 − ΔV_g))^κ` for a gas volume
    /// reduction `dv` (m³), Pa; `None` if the gas volume is used up
    /// (`dv ≥ V30`).
    ///
    /// Within `|ΔV_g| ≤ V30/16` (the study's random-road runs stay there:
    /// at least 94 % of the gas volume is left on class A at 90 km/h) it sums
    /// the binomial series of `(1 − x)^(−κ)`, `x = ΔV_g/V30`, in Estrin's
    /// scheme: about thirty multiplications and additions in eight dependent
    /// levels instead of a logarithm and an exponential, to a few roundings
    /// (tested against closed forms). The right-hand side evaluates this for
    /// every unit at every stage. Larger strokes (the speed bump moves up to
    /// a third of V30) take `exp(κ ln(V30/(V30 − ΔV_g)))`.
    #[inline]
    pub fn pressure(&self, dv: f64) -> Option<f64> {
        let x = dv * self.inv_v30;
        if x.abs() <= SERIES_X_MAX {
            let c = &self.series;
            let x2 = x * x;
            let x4 = x2 * x2;
            let x8 = x4 * x4;
            let q0 = (c[0] + c[1] * x) + (c[2] + c[3] * x) * x2;
            let q1 = (c[4] + c[5] * x) + (c[6] + c[7] * x) * x2;
            let q2 = (c[8] + c[9] * x) + (c[10] + c[11] * x) * x2;
            let q3 = (c[12] + c[13] * x) + (c[14] + c[15] * x) * x2;
            return Some(self.p30 * ((q0 + q1 * x4) + (q2 + q3 * x4) * x8));
        }
        self.pressure_by_logarithms(dv)
    }

    /// [`GasLaw::pressure`] by `exp(κ ln(V30/(V30 − ΔV_g)))` at any `dv`.
    pub fn pressure_by_logarithms(&self, dv: f64) -> Option<f64> {
        let rem = self.v30 - dv;
        (rem > 0.0).then(|| self.p30 * (self.kappa * (self.v30 / rem).ln()).exp())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Closed forms for κ = 1, 3/2 and 2 (`1/(1−x)`, `1/((1−x)√(1−x))`,
    /// `1/(1−x)²`, each a few correctly rounded operations) on 2 001 points
    /// of the series range and just beyond it, and the logarithmic form for
    /// κ = 1.4 (the fixture's). Tolerance 6e-16 relative against the closed
    /// forms (a few roundings of the series), 2e-15 against the logarithmic
    /// form (which loses `κ |ln(1 − x)|` ulps to the exponential).
    #[test]
    fn series_matches_closed_forms() {
        type ClosedForm = (f64, fn(f64) -> f64);
        let closed: [ClosedForm; 3] = [
            (1.0, |x| 1.0 / (1.0 - x)),
            (1.5, |x| 1.0 / ((1.0 - x) * (1.0 - x).sqrt())),
            (2.0, |x| 1.0 / ((1.0 - x) * (1.0 - x))),
        ];
        let (p30, v30) = (3.2e6, 2.7e-3);
        for i in 0..=2000 {
            let x = SERIES_X_MAX * 1.1 * (i as f64 / 1000.0 - 1.0);
            let dv = x * v30;
            for (kappa, f) in closed {
                let gas = GasLaw::new(p30, v30, kappa);
                let reference = p30 * f(dv / v30);
                let got = gas.pressure(dv).unwrap();
                assert!(
                    (got / reference - 1.0).abs() <= 6e-16,
                    "κ {kappa} x {x}: {got} vs {reference}"
                );
            }
            let gas = GasLaw::new(p30, v30, 1.4);
            let (got, reference) = (
                gas.pressure(dv).unwrap(),
                gas.pressure_by_logarithms(dv).unwrap(),
            );
            assert!(
                (got / reference - 1.0).abs() <= 2e-15,
                "x {x}: {got} vs {reference}"
            );
        }
    }

    /// Limit cases: the static point is P30 exactly; a used-up gas volume is
    /// `None` on either path.
    #[test]
    fn static_point_and_bottoming_out() {
        let gas = GasLaw::new(3.2e6, 2.7e-3, 1.4);
        assert_eq!(gas.pressure(0.0), Some(3.2e6));
        assert_eq!(gas.pressure(2.7e-3), None);
        assert_eq!(gas.pressure(3.0e-3), None);
        assert!(gas.pressure(2.6e-3).unwrap() > 1e8);
    }
}
