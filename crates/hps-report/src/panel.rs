//! Grid of magnitude panels (e.g. the 3×3 G11…G33 or the paper's Fig. 3 2×2).

use serde::{Deserialize, Serialize};

use crate::axis::{self, Axis, Steps};
use crate::draw::{self, Curve, LegendEntry, PanelSpec};
use crate::error::{ReportError, Result};
use crate::series::{check_series, extent, Mark, Series};
use crate::style::series_color;

/// One panel of a grid: its title, axes and the overlaid designs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Panel {
    /// Title, e.g. `"G23: F_t,M per z_r,R"`.
    pub title: String,
    /// Horizontal axis, normally `Axis::log("Frequency [Hz]")`.
    pub x: Axis,
    /// Vertical axis, e.g. `Axis::log("|G23| [N/m]")`.
    pub y: Axis,
    /// One series per design; labels and order must match every other panel.
    pub series: Vec<Series>,
}

/// A grid of panels filled row by row, with one legend for all.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PanelFigure {
    /// Caption shown above the grid.
    pub caption: String,
    /// Number of rows (at least 1).
    pub rows: usize,
    /// Number of columns (at least 1).
    pub cols: usize,
    /// At most `rows * cols` panels; unused cells stay empty.
    pub panels: Vec<Panel>,
}

/// Size of one grid cell [px].
const CELL: (i32, i32) = (420, 330);

/// Renders a panel grid as an SVG document.
///
/// Errors if the grid cannot hold the panels, a panel has no series, the
/// panels' design labels differ, or a series is invalid for its axes.
pub fn panel_svg(fig: &PanelFigure) -> Result<String> {
    let n = fig.panels.len();
    if fig.rows == 0 || fig.cols == 0 || n == 0 || n > fig.rows * fig.cols {
        return Err(ReportError::BadGrid {
            rows: fig.rows,
            cols: fig.cols,
            panels: n,
        });
    }
    let designs: Vec<String> = fig.panels[0]
        .series
        .iter()
        .map(|s| s.label.clone())
        .collect();
    let mut resolved = Vec::with_capacity(n);
    for p in &fig.panels {
        if p.series.is_empty() {
            return Err(ReportError::NoSeries {
                what: format!("panel '{}'", p.title),
            });
        }
        let found: Vec<String> = p.series.iter().map(|s| s.label.clone()).collect();
        if found != designs {
            return Err(ReportError::MismatchedDesigns {
                panel: p.title.clone(),
                expected: designs,
                found,
            });
        }
        for s in &p.series {
            check_series(
                &format!("{} / {}", p.title, s.label),
                s,
                p.x.scale,
                p.y.scale,
            )?;
        }
        let x = axis::resolve(
            &p.x,
            extent(p.series.iter().map(|s| s.x.as_slice())),
            Steps::Decimal,
        )?;
        let y = axis::resolve(
            &p.y,
            extent(p.series.iter().map(|s| s.y.as_slice())),
            Steps::Decimal,
        )?;
        let curves: Vec<Curve> = p
            .series
            .iter()
            .enumerate()
            .map(|(i, s)| Curve {
                points: draw::to_plot(&x, &y, &s.x, &s.y),
                color: series_color(i),
                mark: Mark::Line,
            })
            .collect();
        resolved.push((x, y, curves));
    }
    let entries: Vec<LegendEntry> = designs
        .iter()
        .enumerate()
        .map(|(i, label)| LegendEntry {
            label: label.clone(),
            color: series_color(i),
            mark: Mark::Line,
        })
        .collect();
    let y_area = draw::y_area_for(&resolved.iter().map(|r| &r.1).collect::<Vec<_>>());

    let w = 20 + CELL.0 * fig.cols as i32;
    let legend_h = draw::legend_height(&entries, w);
    let head = draw::CAPTION_H + legend_h;
    let h = head + CELL.1 * fig.rows as i32 + 8;
    draw::render((w as u32, h as u32), |root| {
        let top = draw::caption(root, &fig.caption)?;
        draw::legend(root, top, &entries)?;
        for (k, ((x, y, curves), p)) in resolved.iter().zip(&fig.panels).enumerate() {
            let (r, c) = ((k / fig.cols) as i32, (k % fig.cols) as i32);
            let cell = draw::sub(root, (10 + c * CELL.0, head + r * CELL.1), CELL);
            let spec = PanelSpec {
                title: Some(&p.title),
                x,
                y,
                x_labels: true,
                y_area,
                curves,
                vlines: &[],
                spots: &[],
                legend: None,
            };
            draw::panel(&cell, &spec)?;
        }
        Ok(())
    })
}
