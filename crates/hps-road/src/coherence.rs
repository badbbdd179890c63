//! Coherence of the left and right wheel tracks (MODEL.md §6): the
//! cross-spectrum of two parallel tracks `B` apart is `ρ(n) G_d(n)`.
//!
//! - [`Coherence::Isotropic`]: an isotropic road surface of waviness
//!   w = 2 (Robson 1979) gives `ρ(n) = 2π n B K₁(2π n B)` (K₁ the modified
//!   Bessel function of the second kind): 1 as n → 0, falling to 0.55 at
//!   n B ≈ 0.18;
//! - [`Coherence::One`]: identical tracks (`ρ ≡ 1`, the paper's single track);
//! - [`Coherence::Table`]: a measured `ρ(n)`, linear between its points and
//!   constant beyond its ends.

use num_complex::Complex64;

use crate::error::RoadError;

/// The coherence of the two tracks.
#[derive(Clone, Debug, PartialEq)]
pub enum Coherence {
    /// Isotropic surface, tracks `track_m` apart (m).
    Isotropic { track_m: f64 },
    /// Identical tracks.
    One,
    /// `(wavenumber, coherence)` points, cycles/m and [0, 1], strictly
    /// increasing in wavenumber.
    Table(Vec<(f64, f64)>),
}

fn bad(field: impl Into<String>, message: String) -> RoadError {
    RoadError::Coherence {
        field: field.into(),
        message,
    }
}

/// `x K₁(x)` for `x > 0` (1 at x = 0).
fn x_k1(x: f64) -> f64 {
    if x == 0.0 {
        return 1.0;
    }
    match complex_bessel::besselk(1.0, Complex64::new(x, 0.0)) {
        Ok(k) => x * k.re,
        // K₁ underflows beyond x ≈ 700, where x K₁(x) is 0 to f64.
        Err(_) => 0.0,
    }
}

impl Coherence {
    /// Checks the parameters: a positive finite track, a table of at least
    /// two points with finite increasing wavenumbers and coherences in [0, 1].
    ///
    /// # Errors
    /// [`RoadError::Coherence`] naming the row or field, the value and the
    /// range expected.
    pub fn validated(self) -> Result<Self, RoadError> {
        match &self {
            Coherence::Isotropic { track_m } => {
                if !(track_m.is_finite() && *track_m > 0.0) {
                    return Err(bad(
                        "track",
                        format!("{track_m} m: expected a finite track width > 0 m"),
                    ));
                }
            }
            Coherence::One => {}
            Coherence::Table(rows) => {
                if rows.len() < 2 {
                    return Err(bad(
                        "table",
                        format!(
                            "{} points: expected at least two (wavenumber, coherence) rows",
                            rows.len()
                        ),
                    ));
                }
                for (i, &(n, r)) in rows.iter().enumerate() {
                    if !(n.is_finite() && n >= 0.0) {
                        return Err(bad(
                            format!("row {}", i + 1),
                            format!("wavenumber {n}: expected a finite value >= 0 cycles/m"),
                        ));
                    }
                    if !(0.0..=1.0).contains(&r) {
                        return Err(bad(
                            format!("row {}", i + 1),
                            format!("{r}: expected a coherence in [0, 1]"),
                        ));
                    }
                    if i > 0 && n <= rows[i - 1].0 {
                        return Err(bad(
                            format!("row {}", i + 1),
                            format!(
                                "wavenumber {n} cycles/m: expected it above the previous row's {}",
                                rows[i - 1].0
                            ),
                        ));
                    }
                }
            }
        }
        Ok(self)
    }

    /// A table from CSV text: a header `wavenumber_cycles_per_m,coherence`,
    /// then one pair per line (`#` comments and blank lines ignored).
    ///
    /// # Errors
    /// A wrong header, a field that is not a number, or a table that
    /// [`Coherence::validated`] refuses, naming the line.
    pub fn from_csv(text: &str) -> Result<Self, RoadError> {
        let mut rows = Vec::new();
        let mut header = false;
        for (i, raw) in text.lines().enumerate() {
            let line = raw
                .split('#')
                .next()
                .unwrap_or("")
                .trim()
                .trim_start_matches('\u{feff}');
            if line.is_empty() {
                continue;
            }
            let f: Vec<&str> = line.split(',').map(str::trim).collect();
            if !header {
                if f != ["wavenumber_cycles_per_m", "coherence"] {
                    return Err(bad(
                        format!("line {}", i + 1),
                        format!("header `{line}`: expected `wavenumber_cycles_per_m,coherence`"),
                    ));
                }
                header = true;
                continue;
            }
            let num = |s: &str| s.parse::<f64>().ok().filter(|v| v.is_finite());
            match (
                f.len(),
                f.first().and_then(|s| num(s)),
                f.get(1).and_then(|s| num(s)),
            ) {
                (2, Some(n), Some(r)) => rows.push((n, r)),
                _ => {
                    return Err(bad(
                        format!("line {}", i + 1),
                        format!(
                            "`{line}`: expected two numbers, wavenumber (cycles/m) and coherence"
                        ),
                    ))
                }
            }
        }
        Coherence::Table(rows).validated()
    }

    /// A plain description for reports ("isotropic, B = 1.9 m").
    pub fn describe(&self) -> String {
        match self {
            Coherence::Isotropic { track_m } => {
                format!("isotropic (Robson), tracks B = {track_m} m apart")
            }
            Coherence::One => "one (identical tracks)".into(),
            Coherence::Table(rows) => format!("measured table of {} points", rows.len()),
        }
    }

    /// `ρ(n)` at wavenumber `n` (cycles/m).
    pub fn at(&self, n: f64) -> f64 {
        match self {
            Coherence::Isotropic { track_m } => {
                x_k1(2.0 * std::f64::consts::PI * n * track_m).clamp(0.0, 1.0)
            }
            Coherence::One => 1.0,
            Coherence::Table(rows) => {
                let i = rows.partition_point(|r| r.0 <= n);
                if i == 0 {
                    rows[0].1
                } else if i == rows.len() {
                    rows[rows.len() - 1].1
                } else {
                    let ((n0, r0), (n1, r1)) = (rows[i - 1], rows[i]);
                    r0 + (r1 - r0) * (n - n0) / (n1 - n0)
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// MODEL.md §6's values for B = 1.8 m: 0.98, 0.80, 0.55, 0.23 at 0.01,
    /// 0.05, 0.1, 0.2 cycles/m (to their two digits), and the small-x
    /// limit `x K₁(x) = 1 + (x²/2) ln(x/2) + O(x²)`.
    #[test]
    fn isotropic_coherence_matches_the_quoted_values() {
        let c = Coherence::Isotropic { track_m: 1.8 };
        for (n, want) in [(0.01, 0.98), (0.05, 0.80), (0.1, 0.55), (0.2, 0.23)] {
            assert!((c.at(n) - want).abs() < 0.006, "{n}: {}", c.at(n));
        }
        let x: f64 = 1e-3;
        let series = 1.0 + 0.5 * x * x * ((0.5 * x).ln() + 0.5772156649 - 0.5);
        assert!((x_k1(x) - series).abs() < 1e-9, "{}", x_k1(x));
        assert_eq!(c.at(0.0), 1.0);
    }

    #[test]
    fn tables_interpolate_and_bad_ones_are_named() {
        let t = Coherence::from_csv("wavenumber_cycles_per_m,coherence\n0.01,1\n0.1,0.5\n# end\n")
            .unwrap();
        assert!((t.at(0.055) - 0.75).abs() < 1e-12 && t.at(0.0) == 1.0 && t.at(1.0) == 0.5);
        let e = Coherence::from_csv("wavenumber_cycles_per_m,coherence\n0.01,1.2\n0.1,0.5\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("row 1") && e.contains("[0, 1]"), "{e}");
        let e = Coherence::from_csv("n,rho\n").unwrap_err().to_string();
        assert!(e.contains("header"), "{e}");
        let e = Coherence::Isotropic { track_m: -1.0 }
            .validated()
            .unwrap_err()
            .to_string();
        assert!(e.contains("-1 m"), "{e}");
    }
}
