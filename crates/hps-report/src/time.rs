//! Stacked time histories (tyre forces in the style of the paper's Figs. 4–7).

use serde::{Deserialize, Serialize};

use crate::axis::{self, Axis, Steps};
use crate::draw::{self, Curve, LegendEntry, PanelSpec, VLine};
use crate::error::{ReportError, Result};
use crate::series::{check_series, check_values, extent, Mark, Series};
use crate::style::series_color;
use crate::Scale;

/// One panel of a time figure, e.g. the front axle, or intermediate & rear.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimePanel {
    /// Title, e.g. `"Front axle"`.
    pub title: String,
    /// The histories drawn in this panel, each with its own legend entry.
    pub series: Vec<Series>,
}

/// A labelled vertical line across all panels, e.g. an axle's bump entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Marker {
    /// Position in the unit of [`TimeFigure::x_label`] (normally s).
    pub x: f64,
    /// Short text written along the line in the top panel.
    pub label: String,
}

/// Panels stacked top to bottom over one shared time range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimeFigure {
    /// Caption shown above the panels.
    pub caption: String,
    /// Time axis label, e.g. `"Time [s]"`.
    pub x_label: String,
    /// Value axis label of every panel, e.g. `"Tyre force [kN]"`.
    pub y_label: String,
    /// The panels, top first. Series colours run on across panels.
    pub panels: Vec<TimePanel>,
    /// Vertical markers; those outside the time range are not drawn.
    pub markers: Vec<Marker>,
}

const WIDTH: i32 = 800;
const PANEL_H: i32 = 290;

/// Renders a time figure as an SVG document.
///
/// Errors if there is no panel, a panel has no series, a series is empty,
/// uneven or non-finite, or a marker position is not finite.
pub fn time_series_svg(fig: &TimeFigure) -> Result<String> {
    if fig.panels.is_empty() {
        return Err(ReportError::NoSeries {
            what: format!("time figure '{}'", fig.caption),
        });
    }
    for p in &fig.panels {
        if p.series.is_empty() {
            return Err(ReportError::NoSeries {
                what: format!("panel '{}'", p.title),
            });
        }
        for s in &p.series {
            check_series(
                &format!("{} / {}", p.title, s.label),
                s,
                Scale::Linear,
                Scale::Linear,
            )?;
        }
    }
    for m in &fig.markers {
        check_values(&format!("marker '{}'", m.label), "x", &[m.x], Scale::Linear)?;
    }
    let all = || fig.panels.iter().flat_map(|p| &p.series);
    let x = axis::resolve(
        &Axis::linear(&fig.x_label),
        extent(all().map(|s| s.x.as_slice())),
        Steps::Decimal,
    )?;
    let mut panels = Vec::new();
    let mut index = 0;
    for p in &fig.panels {
        let y = axis::resolve(
            &Axis::linear(&fig.y_label),
            extent(p.series.iter().map(|s| s.y.as_slice())),
            Steps::Decimal,
        )?;
        let mut curves = Vec::new();
        let mut entries = Vec::new();
        for s in &p.series {
            let color = series_color(index);
            index += 1;
            curves.push(Curve {
                points: draw::to_plot(&x, &y, &s.x, &s.y),
                color,
                mark: Mark::Line,
            });
            entries.push(LegendEntry {
                label: s.label.clone(),
                color,
                mark: Mark::Line,
            });
        }
        panels.push((y, curves, entries));
    }
    let y_area = draw::y_area_for(&panels.iter().map(|p| &p.0).collect::<Vec<_>>());
    let labelled: Vec<VLine> = fig
        .markers
        .iter()
        .map(|m| VLine {
            u: m.x,
            label: Some(m.label.clone()),
        })
        .collect();
    let plain: Vec<VLine> = fig
        .markers
        .iter()
        .map(|m| VLine {
            u: m.x,
            label: None,
        })
        .collect();

    let head = draw::CAPTION_H;
    let heights: Vec<i32> = panels
        .iter()
        .map(|p| PANEL_H + draw::legend_height(&p.2, WIDTH - 20))
        .collect();
    let h = head + heights.iter().sum::<i32>() + 8;
    draw::render((WIDTH as u32, h as u32), |root| {
        draw::caption(root, &fig.caption)?;
        let mut top = head;
        for (k, ((y, curves, entries), p)) in panels.iter().zip(&fig.panels).enumerate() {
            let area = draw::sub(root, (10, top), (WIDTH - 20, heights[k]));
            let spec = PanelSpec {
                title: Some(&p.title),
                x: &x,
                y,
                x_labels: true,
                y_area,
                curves,
                vlines: if k == 0 { &labelled } else { &plain },
                spots: &[],
                legend: Some(entries),
            };
            draw::panel(&area, &spec)?;
            top += heights[k];
        }
        Ok(())
    })
}
