//! Axis specifications, automatic ranges and tick placement (linear and log10).
//!
//! Internally every axis is drawn in a *plot coordinate* `u`: `u = v` on a linear
//! axis and `u = log10(v)` on a logarithmic one, so one linear pixel mapping
//! serves both and tests can compute expected pixels in closed form.

use serde::{Deserialize, Serialize};

use crate::error::{ReportError, Result};

/// How values are mapped onto an axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Scale {
    /// Equal distances for equal differences.
    Linear,
    /// Equal distances for equal ratios (base 10); all values must be positive.
    Log,
}

/// One axis of a plot: its label (with unit) and scale, optionally a fixed range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// Label with unit, e.g. `"Frequency [Hz]"`.
    pub label: String,
    /// Linear or logarithmic.
    pub scale: Scale,
    /// Fixed `(lo, hi)` in data units; `None` chooses a range that holds all data
    /// with round end points (multiples of the tick step on a linear axis,
    /// 1-2-5 values on a log axis). Data outside a fixed range is clipped.
    pub range: Option<(f64, f64)>,
}

impl Axis {
    /// A linear axis with automatic range.
    pub fn linear(label: impl Into<String>) -> Self {
        Axis {
            label: label.into(),
            scale: Scale::Linear,
            range: None,
        }
    }

    /// A logarithmic axis with automatic range.
    pub fn log(label: impl Into<String>) -> Self {
        Axis {
            label: label.into(),
            scale: Scale::Log,
            range: None,
        }
    }

    /// The same axis with a fixed range `[lo, hi]` in data units.
    pub fn with_range(mut self, lo: f64, hi: f64) -> Self {
        self.range = Some((lo, hi));
        self
    }
}

/// Which step sizes a linear axis may use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Steps {
    /// 1, 2, 2.5, 5 times a power of ten.
    Decimal,
    /// 15, 45, 90, 180, ... (for phase in degrees), small steps decimal.
    Degrees,
}

/// A tick: position in plot coordinates and its label.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Tick {
    pub u: f64,
    pub label: String,
}

/// An axis ready to draw: range and ticks in plot coordinates.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Resolved {
    pub label: String,
    pub scale: Scale,
    pub lo: f64,
    pub hi: f64,
    /// Major ticks with grid lines (some labels may be empty on crowded log axes).
    pub ticks: Vec<Tick>,
    /// Minor grid lines without labels.
    pub minor: Vec<f64>,
}

impl Resolved {
    /// Plot coordinate of a data value (the value must suit the scale).
    pub fn to_u(&self, v: f64) -> f64 {
        to_u(self.scale, v)
    }

    /// Label of the major tick at `u` (empty if there is none).
    pub fn label_at(&self, u: f64) -> String {
        let tol = 1e-9 * (self.hi - self.lo).abs();
        self.ticks
            .iter()
            .find(|t| (t.u - u).abs() <= tol)
            .map(|t| t.label.clone())
            .unwrap_or_default()
    }

    /// Longest tick label in characters (for sizing label areas).
    pub fn max_label_chars(&self) -> usize {
        self.ticks
            .iter()
            .map(|t| t.label.chars().count())
            .max()
            .unwrap_or(0)
    }
}

/// Plot coordinate of a data value on a scale.
pub(crate) fn to_u(scale: Scale, v: f64) -> f64 {
    match scale {
        Scale::Linear => v,
        Scale::Log => v.log10(),
    }
}

/// Target number of intervals between major ticks on a linear axis.
const TARGET_INTERVALS: f64 = 6.0;
/// At most this many labelled decades; beyond it every second (third, ...) one.
const MAX_LOG_LABELS: usize = 8;
/// Minor log grid lines (2..9 per decade) only up to this many decades.
const MAX_MINOR_DECADES: f64 = 5.0;

/// Resolves an axis for data spanning `data = (min, max)` (already validated for
/// the scale). `None` data (nothing drawn) falls back to `[0, 1]` or `[1, 10]`.
pub(crate) fn resolve(axis: &Axis, data: Option<(f64, f64)>, steps: Steps) -> Result<Resolved> {
    match axis.scale {
        Scale::Linear => resolve_linear(axis, data, steps),
        Scale::Log => resolve_log(axis, data),
    }
}

fn bad_range(axis: &Axis, lo: f64, hi: f64) -> ReportError {
    ReportError::InvalidRange {
        axis: axis.label.clone(),
        lo,
        hi,
    }
}

fn resolve_linear(axis: &Axis, data: Option<(f64, f64)>, steps: Steps) -> Result<Resolved> {
    let (lo, hi, step) = match axis.range {
        Some((lo, hi)) => {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(bad_range(axis, lo, hi));
            }
            (lo, hi, nice_step((hi - lo) / TARGET_INTERVALS, steps))
        }
        None => {
            let (mut a, mut b) = data.unwrap_or((0.0, 1.0));
            if a == b {
                let pad = if a == 0.0 { 1.0 } else { 0.1 * a.abs() };
                a -= pad;
                b += pad;
            }
            let step = nice_step((b - a) / TARGET_INTERVALS, steps);
            // The tolerance keeps exact multiples (0, 8) as the ends.
            let lo = (a / step + 1e-9).floor() * step;
            let hi = (b / step - 1e-9).ceil() * step;
            (lo, hi, step)
        }
    };
    let decimals = step_decimals(step);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    let ticks = (first..=last)
        .map(|i| {
            let u = i as f64 * step;
            Tick {
                u,
                label: fmt_linear(u, step, decimals),
            }
        })
        .collect();
    Ok(Resolved {
        label: axis.label.clone(),
        scale: Scale::Linear,
        lo,
        hi,
        ticks,
        minor: Vec::new(),
    })
}

fn resolve_log(axis: &Axis, data: Option<(f64, f64)>) -> Result<Resolved> {
    let (lo, hi) = match axis.range {
        Some((lo, hi)) => {
            if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi) {
                return Err(bad_range(axis, lo, hi));
            }
            (lo.log10(), hi.log10())
        }
        None => {
            let (mut a, mut b) = data.unwrap_or((1.0, 10.0));
            if a == b {
                a /= 2.0;
                // At the top of the f64 range, doubling overflows.
                b = (b * 2.0).min(f64::MAX);
            }
            (snap_125(a.log10(), false), snap_125(b.log10(), true))
        }
    };
    // A snapped end can leave the f64 range (1e308 snaps up to 2e308): the
    // decade count below must stay finite (it sized a tick vector by it).
    // The bottom likewise: halving the least subnormal gives 0 (log −∞).
    let smallest = f64::from_bits(1).log10();
    let (lo, hi) = (lo.max(smallest), hi.min(f64::MAX.log10()));
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(bad_range(axis, 10f64.powf(lo), 10f64.powf(hi)));
    }
    let first = (lo - 1e-9).ceil() as i32;
    let last = (hi + 1e-9).floor() as i32;
    let decades = (first..=last).count();
    // Decade labels need at least two decades shown; a shorter axis gets 1-2-5 labels.
    let (ticks, minor) = if decades >= 3 || (decades == 2 && hi - lo >= 2.0 - 1e-9) {
        let stride = decades.div_ceil(MAX_LOG_LABELS) as i32;
        let ticks = (first..=last)
            .map(|k| Tick {
                u: k as f64,
                label: if k.rem_euclid(stride) == 0 {
                    fmt_decade(k)
                } else {
                    String::new()
                },
            })
            .collect();
        let minor = if hi - lo <= MAX_MINOR_DECADES {
            in_range(lo, hi, &[2, 3, 4, 5, 6, 7, 8, 9])
                .into_iter()
                .map(|(m, k)| (m as f64).log10() + k as f64)
                .collect()
        } else {
            Vec::new()
        };
        (ticks, minor)
    } else {
        // Less than two decades visible: label 1-2-5 values (or every digit).
        let mut picks = in_range(lo, hi, &[1, 2, 5]);
        if picks.len() < 3 {
            picks = in_range(lo, hi, &[1, 2, 3, 4, 5, 6, 7, 8, 9]);
        }
        let ticks = picks
            .iter()
            .map(|&(m, k)| Tick {
                u: (m as f64).log10() + k as f64,
                label: fmt_mantissa_exp(m, k),
            })
            .collect();
        (ticks, Vec::new())
    };
    Ok(Resolved {
        label: axis.label.clone(),
        scale: Scale::Log,
        lo,
        hi,
        ticks,
        minor,
    })
}

/// `(m, k)` pairs with `m * 10^k` inside `[10^lo, 10^hi]`, ascending.
fn in_range(lo: f64, hi: f64, mantissas: &[u32]) -> Vec<(u32, i32)> {
    let mut out = Vec::new();
    for k in (lo.floor() as i32)..=(hi.ceil() as i32) {
        for &m in mantissas {
            let u = (m as f64).log10() + k as f64;
            if u >= lo - 1e-9 && u <= hi + 1e-9 {
                out.push((m, k));
            }
        }
    }
    out
}

/// Rounds a log10 value outward to the nearest 1, 2 or 5 times a power of ten.
fn snap_125(u: f64, up: bool) -> f64 {
    let k = u.floor();
    let cands = [1.0f64, 2.0, 5.0, 10.0].map(|m| m.log10() + k);
    if up {
        cands
            .into_iter()
            .find(|&c| c >= u - 1e-9)
            .unwrap_or(k + 1.0)
    } else {
        cands
            .into_iter()
            .rev()
            .find(|&c| c <= u + 1e-9)
            .unwrap_or(k)
    }
}

/// Smallest allowed step not below `raw`.
fn nice_step(raw: f64, steps: Steps) -> f64 {
    if steps == Steps::Degrees {
        const DEG: [f64; 11] = [
            1.0, 2.0, 5.0, 10.0, 15.0, 45.0, 90.0, 180.0, 360.0, 720.0, 1440.0,
        ];
        if let Some(&s) = DEG.iter().find(|&&s| s >= raw) {
            return s;
        }
    }
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|&s| s >= raw * (1.0 - 1e-9))
        .unwrap_or(10.0 * p)
}

/// Decimals needed to print multiples of `step` exactly.
fn step_decimals(step: f64) -> usize {
    (0..12)
        .find(|&d| {
            let scaled = step * 10f64.powi(d);
            (scaled - scaled.round()).abs() < 1e-6 * scaled.max(1.0)
        })
        .unwrap_or(12) as usize
}

/// Tick label on a linear axis: fixed decimals, or `1.5e6` style for extreme magnitudes.
fn fmt_linear(u: f64, step: f64, decimals: usize) -> String {
    let exponent_form = !(1e-4..1e6).contains(&step);
    if u.abs() < 0.5 * step {
        // Exact zero, never "-0.00" from accumulated rounding.
        return if exponent_form {
            "0".to_owned()
        } else {
            format!("{:.decimals$}", 0.0)
        };
    }
    if exponent_form {
        return format!("{:e}", round_sig(u, 6));
    }
    format!("{u:.decimals$}")
}

/// Rounds to `sig` significant digits (to clean up accumulated step errors).
fn round_sig(v: f64, sig: i32) -> f64 {
    if v == 0.0 {
        return 0.0;
    }
    let p = 10f64.powi(sig - 1 - v.abs().log10().floor() as i32);
    (v * p).round() / p
}

/// `10` with a Unicode superscript exponent, e.g. `10⁻¹`, `10⁵`.
pub(crate) fn fmt_decade(k: i32) -> String {
    let mut s = String::from("10");
    for c in k.to_string().chars() {
        s.push(match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        });
    }
    s
}

/// `m * 10^k` written out exactly, e.g. `(2, -1)` → `0.2`, `(5, 2)` → `500`.
fn fmt_mantissa_exp(m: u32, k: i32) -> String {
    if !(-6..=6).contains(&k) {
        return format!("{m}e{k}");
    }
    if k >= 0 {
        format!("{m}{}", "0".repeat(k as usize))
    } else {
        format!("0.{}{m}", "0".repeat((-k - 1) as usize))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(r: &Resolved) -> Vec<&str> {
        r.ticks.iter().map(|t| t.label.as_str()).collect()
    }

    /// Limit cases: data at the ends of the f64 range (a constant 1e308, a
    /// constant least subnormal) give a finite axis of at most the f64 range's
    /// 633 decades (the top once snapped to 2e308 = inf and sized the tick
    /// vector by it: an abort).
    #[test]
    fn log_axes_at_the_ends_of_the_f64_range_stay_finite() {
        let tiny = f64::from_bits(1);
        for data in [
            (1e308, 1e308),
            (f64::MAX, f64::MAX),
            (tiny, tiny),
            (tiny, f64::MAX),
        ] {
            let r = resolve(&Axis::log("|G|"), Some(data), Steps::Decimal).unwrap();
            assert!(
                r.lo.is_finite() && r.hi.is_finite() && r.lo < r.hi,
                "{data:?}"
            );
            assert!(r.ticks.len() <= 634, "{data:?}: {} ticks", r.ticks.len());
        }
    }

    #[test]
    fn linear_auto_range_rounds_to_step() {
        let r = resolve(&Axis::linear("F [kN]"), Some((21.3, 48.7)), Steps::Decimal).unwrap();
        assert_eq!((r.lo, r.hi), (20.0, 50.0));
        assert_eq!(labels(&r), ["20", "25", "30", "35", "40", "45", "50"]);
    }

    #[test]
    fn linear_small_steps_print_decimals_without_float_noise() {
        let r = resolve(&Axis::linear("x"), Some((0.0, 0.3)), Steps::Decimal).unwrap();
        assert_eq!(
            labels(&r),
            ["0.00", "0.05", "0.10", "0.15", "0.20", "0.25", "0.30"]
        );
    }

    #[test]
    fn linear_auto_range_keeps_exact_multiples_as_ends() {
        // Regression: 0..8 s once became -2..10 s.
        let r = resolve(&Axis::linear("t [s]"), Some((0.0, 8.0)), Steps::Decimal).unwrap();
        assert_eq!((r.lo, r.hi), (0.0, 8.0));
    }

    #[test]
    fn degrees_use_multiples_of_45() {
        let r = resolve(
            &Axis::linear("phase [deg]"),
            Some((-170.0, 5.0)),
            Steps::Degrees,
        )
        .unwrap();
        assert_eq!(labels(&r), ["-180", "-135", "-90", "-45", "0", "45"]);
    }

    #[test]
    fn log_auto_range_snaps_to_125_and_labels_decades() {
        let r = resolve(&Axis::log("f [Hz]"), Some((0.1, 20.0)), Steps::Decimal).unwrap();
        assert!((r.lo + 1.0).abs() < 1e-12 && (r.hi - 20f64.log10()).abs() < 1e-12);
        assert_eq!(labels(&r), ["10⁻¹", "10⁰", "10¹"]);
        assert_eq!(r.minor.len(), 8 + 8 + 1); // 0.2..0.9, 2..9, then 20
    }

    #[test]
    fn log_many_decades_thin_labels() {
        let r = resolve(&Axis::log("|G|"), Some((1e-3, 1e12)), Steps::Decimal).unwrap();
        assert_eq!(r.ticks.len(), 16);
        let shown: Vec<_> = labels(&r).into_iter().filter(|l| !l.is_empty()).collect();
        assert_eq!(
            shown,
            ["10⁻²", "10⁰", "10²", "10⁴", "10⁶", "10⁸", "10¹⁰", "10¹²"]
        );
        assert!(shown.len() <= MAX_LOG_LABELS);
        assert!(r.minor.is_empty());
    }

    #[test]
    fn log_within_one_decade_labels_plain_numbers() {
        let r = resolve(&Axis::log("x").with_range(0.15, 0.9), None, Steps::Decimal).unwrap();
        assert_eq!(
            labels(&r),
            ["0.2", "0.3", "0.4", "0.5", "0.6", "0.7", "0.8", "0.9"]
        );
        let r = resolve(&Axis::log("x"), Some((3.0, 70.0)), Steps::Decimal).unwrap();
        assert_eq!(labels(&r), ["2", "5", "10", "20", "50", "100"]);
    }

    #[test]
    fn invalid_ranges_are_refused() {
        for axis in [
            Axis::linear("a").with_range(1.0, 1.0),
            Axis::linear("a").with_range(f64::NAN, 1.0),
            Axis::log("a").with_range(0.0, 1.0),
            Axis::log("a").with_range(10.0, 1.0),
        ] {
            assert!(matches!(
                resolve(&axis, None, Steps::Decimal),
                Err(ReportError::InvalidRange { .. })
            ));
        }
    }

    #[test]
    fn decade_superscripts() {
        assert_eq!(fmt_decade(-12), "10⁻¹²");
        assert_eq!(fmt_mantissa_exp(5, -3), "0.005");
        assert_eq!(fmt_mantissa_exp(2, 3), "2000");
    }
}
