//! Scatter/line plot with labelled highlighted points (e.g. a Pareto front).

use serde::{Deserialize, Serialize};

use crate::axis::{self, Axis, Steps};
use crate::draw::{self, Curve, LegendEntry, PanelSpec, Spot};
use crate::error::{ReportError, Result};
use crate::series::{check_series, check_values, extent, Mark, Series};
use crate::style::series_color;

/// A series with its drawing style.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct XySeries {
    /// The data; its label goes into the legend.
    pub series: Series,
    /// Line, points or both.
    pub mark: Mark,
}

/// A point drawn as a black ring with its label beside it (e.g. "knee", "paper d = 20 mm").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Highlight {
    /// Text written next to the point.
    pub label: String,
    /// Abscissa in the unit of the x axis.
    pub x: f64,
    /// Ordinate in the unit of the y axis.
    pub y: f64,
}

/// One plot with linear or logarithmic axes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct XyFigure {
    /// Caption shown above the plot.
    pub caption: String,
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// Series in palette order.
    pub series: Vec<XySeries>,
    /// Highlighted points, drawn on top of the series.
    pub highlights: Vec<Highlight>,
}

const SIZE: (u32, u32) = (800, 600);

/// Renders an x-y figure as an SVG document.
///
/// Errors if there is neither a series nor a highlight, or any value is
/// non-finite, a series is empty or uneven, or a value is non-positive on a log axis.
pub fn xy_svg(fig: &XyFigure) -> Result<String> {
    if fig.series.is_empty() && fig.highlights.is_empty() {
        return Err(ReportError::NoSeries {
            what: format!("x-y figure '{}'", fig.caption),
        });
    }
    for s in &fig.series {
        check_series(&s.series.label, &s.series, fig.x.scale, fig.y.scale)?;
    }
    for h in &fig.highlights {
        let name = format!("highlight '{}'", h.label);
        check_values(&name, "x", &[h.x], fig.x.scale)?;
        check_values(&name, "y", &[h.y], fig.y.scale)?;
    }
    let hx: Vec<f64> = fig.highlights.iter().map(|h| h.x).collect();
    let hy: Vec<f64> = fig.highlights.iter().map(|h| h.y).collect();
    let xs = fig.series.iter().map(|s| s.series.x.as_slice());
    let ys = fig.series.iter().map(|s| s.series.y.as_slice());
    let x = axis::resolve(&fig.x, extent(xs.chain([hx.as_slice()])), Steps::Decimal)?;
    let y = axis::resolve(&fig.y, extent(ys.chain([hy.as_slice()])), Steps::Decimal)?;

    let curves: Vec<Curve> = fig
        .series
        .iter()
        .enumerate()
        .map(|(i, s)| Curve {
            points: draw::to_plot(&x, &y, &s.series.x, &s.series.y),
            color: series_color(i),
            mark: s.mark,
        })
        .collect();
    let entries: Vec<LegendEntry> = fig
        .series
        .iter()
        .enumerate()
        .map(|(i, s)| LegendEntry {
            label: s.series.label.clone(),
            color: series_color(i),
            mark: s.mark,
        })
        .collect();
    let spots: Vec<Spot> = fig
        .highlights
        .iter()
        .map(|h| Spot {
            u: x.to_u(h.x),
            v: y.to_u(h.y),
            label: h.label.clone(),
        })
        .collect();
    let y_area = draw::y_area_for(&[&y]);

    draw::render(SIZE, |root| {
        let (w, h) = (SIZE.0 as i32, SIZE.1 as i32);
        let mut top = draw::caption(root, &fig.caption)?;
        if !entries.is_empty() {
            draw::legend(root, top, &entries)?;
            top += draw::legend_height(&entries, w);
        }
        let area = draw::sub(root, (10, top), (w - 10, h - top - 8));
        let spec = PanelSpec {
            title: None,
            x: &x,
            y: &y,
            x_labels: true,
            y_area,
            curves: &curves,
            vlines: &[],
            spots: &spots,
            legend: None,
        };
        draw::panel(&area, &spec)
    })
}
