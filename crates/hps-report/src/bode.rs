//! Bode figure: log-log magnitude over the unwrapped phase, shared log frequency axis.

use serde::{Deserialize, Serialize};

use crate::axis::{self, Axis, Steps};
use crate::draw::{self, Curve, LegendEntry, PanelSpec};
use crate::error::{ReportError, Result};
use crate::series::{check_pair, extent, Mark};
use crate::style::series_color;
use crate::Scale;

/// The frequency response of one design for one transfer function.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BodeCurve {
    /// Legend text, e.g. `"Unconnected"` or `"d = 20 mm"`.
    pub label: String,
    /// Frequencies, positive, in the unit of [`BodeFigure::frequency_label`] (normally Hz).
    pub frequency: Vec<f64>,
    /// Magnitudes, positive, in the unit of [`BodeFigure::magnitude_label`] (e.g. N/m).
    pub magnitude: Vec<f64>,
    /// Phase in degrees, already unwrapped by the caller (this crate draws it as given).
    pub phase: Vec<f64>,
}

/// A Bode figure: several designs overlaid, one colour each, one legend.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BodeFigure {
    /// Caption shown above the plots.
    pub caption: String,
    /// Shared frequency axis label, e.g. `"Frequency [Hz]"`.
    pub frequency_label: String,
    /// Magnitude axis label, e.g. `"|G22| [N/m]"`.
    pub magnitude_label: String,
    /// Phase axis label, e.g. `"Phase [deg]"`.
    pub phase_label: String,
    /// The designs, drawn in palette order.
    pub curves: Vec<BodeCurve>,
}

impl BodeFigure {
    /// A figure with the usual labels `"Frequency [Hz]"` and `"Phase [deg]"`.
    pub fn new(caption: impl Into<String>, magnitude_label: impl Into<String>) -> Self {
        BodeFigure {
            caption: caption.into(),
            frequency_label: "Frequency [Hz]".into(),
            magnitude_label: magnitude_label.into(),
            phase_label: "Phase [deg]".into(),
            curves: Vec::new(),
        }
    }
}

/// Figure size [px].
const SIZE: (u32, u32) = (800, 720);
/// Share of the plot height given to the magnitude panel.
const MAGNITUDE_SHARE: f64 = 0.58;

/// Renders a Bode figure as an SVG document.
///
/// Errors if there are no curves, or a curve is empty, has vectors of unequal
/// length, a non-finite value, or a non-positive frequency or magnitude.
pub fn bode_svg(fig: &BodeFigure) -> Result<String> {
    if fig.curves.is_empty() {
        return Err(ReportError::NoSeries {
            what: format!("bode figure '{}'", fig.caption),
        });
    }
    for c in &fig.curves {
        let f = ("frequency", c.frequency.as_slice(), Scale::Log);
        check_pair(&c.label, f, ("magnitude", &c.magnitude, Scale::Log))?;
        check_pair(&c.label, f, ("phase", &c.phase, Scale::Linear))?;
    }
    let x = axis::resolve(
        &Axis::log(&fig.frequency_label),
        extent(fig.curves.iter().map(|c| c.frequency.as_slice())),
        Steps::Decimal,
    )?;
    let mag = axis::resolve(
        &Axis::log(&fig.magnitude_label),
        extent(fig.curves.iter().map(|c| c.magnitude.as_slice())),
        Steps::Decimal,
    )?;
    let phase = axis::resolve(
        &Axis::linear(&fig.phase_label),
        extent(fig.curves.iter().map(|c| c.phase.as_slice())),
        Steps::Degrees,
    )?;

    let color = |i| series_color(i);
    let mag_curves: Vec<Curve> = fig
        .curves
        .iter()
        .enumerate()
        .map(|(i, c)| Curve {
            points: draw::to_plot(&x, &mag, &c.frequency, &c.magnitude),
            color: color(i),
            mark: Mark::Line,
        })
        .collect();
    let phase_curves: Vec<Curve> = fig
        .curves
        .iter()
        .enumerate()
        .map(|(i, c)| Curve {
            points: draw::to_plot(&x, &phase, &c.frequency, &c.phase),
            color: color(i),
            mark: Mark::Line,
        })
        .collect();
    let entries: Vec<LegendEntry> = fig
        .curves
        .iter()
        .enumerate()
        .map(|(i, c)| LegendEntry {
            label: c.label.clone(),
            color: color(i),
            mark: Mark::Line,
        })
        .collect();
    let y_area = draw::y_area_for(&[&mag, &phase]);

    draw::render(SIZE, |root| {
        let (w, h) = (SIZE.0 as i32, SIZE.1 as i32);
        let mut top = draw::caption(root, &fig.caption)?;
        draw::legend(root, top, &entries)?;
        top += draw::legend_height(&entries, w);
        let rest = h - top - 8;
        let mag_h = (rest as f64 * MAGNITUDE_SHARE) as i32;
        let upper = draw::sub(root, (10, top), (w - 10, mag_h));
        let lower = draw::sub(root, (10, top + mag_h), (w - 10, rest - mag_h));
        let common = |y, curves, x_labels| PanelSpec {
            title: None,
            x: &x,
            y,
            x_labels,
            y_area,
            curves,
            vlines: &[],
            spots: &[],
            legend: None,
        };
        draw::panel(&upper, &common(&mag, &mag_curves, false))?;
        draw::panel(&lower, &common(&phase, &phase_curves, true))
    })
}
