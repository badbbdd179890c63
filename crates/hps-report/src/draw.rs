//! Drawing primitives shared by all figures: one framed panel, legends, captions.

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::axis::Resolved;
use crate::error::Result;
use crate::series::Mark;
use crate::style::{self, font, text_width};

/// The drawing area type of every figure.
pub(crate) type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// A curve in plot coordinates (`u = log10(v)` on log axes).
pub(crate) struct Curve {
    pub points: Vec<(f64, f64)>,
    pub color: RGBColor,
    pub mark: Mark,
}

/// A vertical marker line at plot coordinate `u`, optionally labelled.
pub(crate) struct VLine {
    pub u: f64,
    pub label: Option<String>,
}

/// A highlighted, labelled point in plot coordinates.
pub(crate) struct Spot {
    pub u: f64,
    pub v: f64,
    pub label: String,
}

/// One legend entry.
pub(crate) struct LegendEntry {
    pub label: String,
    pub color: RGBColor,
    pub mark: Mark,
}

/// Everything one framed panel shows.
pub(crate) struct PanelSpec<'a> {
    pub title: Option<&'a str>,
    pub x: &'a Resolved,
    pub y: &'a Resolved,
    /// False for the upper panel of a shared-x stack: no x tick labels, no x label.
    pub x_labels: bool,
    /// Width of the y label area [px]; equal across panels that must line up.
    pub y_area: i32,
    pub curves: &'a [Curve],
    pub vlines: &'a [VLine],
    pub spots: &'a [Spot],
    /// A legend strip between title and plot (for per-panel legends).
    pub legend: Option<&'a [LegendEntry]>,
}

/// Space right of the plot so the last x tick label is not clipped [px].
pub(crate) const RIGHT_MARGIN: i32 = 28;
/// Height of the x label area: tick labels plus axis label [px].
pub(crate) const X_AREA: i32 = 52;
/// Space below each panel, so its x label clears the next panel's title [px].
const PANEL_GAP: i32 = 14;
/// Height of one row of marker labels [px].
const MARKER_ROW: i32 = style::NOTE_PX as i32 + 5;
const SWATCH: i32 = 30;
const LEGEND_GAP: i32 = 26;
const LEGEND_ROW: i32 = (style::LEGEND_PX as i32) + 10;

/// Width of the y label area that fits the tick labels of all `axes` and the axis label.
pub(crate) fn y_area_for(axes: &[&Resolved]) -> i32 {
    let chars = axes.iter().map(|a| a.max_label_chars()).max().unwrap_or(1);
    let labels = (0.6 * style::TICK_PX * chars as f64).ceil() as i32;
    (style::DESC_PX as i32 + 8) + labels + 2 * style::TICK_LEN + 6
}

/// Renders an SVG document of `size` [px] by running `body` on its white root area.
pub(crate) fn render(size: (u32, u32), body: impl FnOnce(&Area) -> Result<()>) -> Result<String> {
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, size).into_drawing_area();
        root.fill(&WHITE)?;
        body(&root)?;
        root.present()?;
    }
    Ok(buf)
}

/// The sub-area of `root` with top-left corner `(x, y)` and size `(w, h)` [px].
pub(crate) fn sub<'a>(root: &Area<'a>, (x, y): (i32, i32), (w, h): (i32, i32)) -> Area<'a> {
    root.clone()
        .shrink((x, y), (w.max(1) as u32, h.max(1) as u32))
}

/// Converts data points to plot coordinates of the two axes.
pub(crate) fn to_plot(x: &Resolved, y: &Resolved, xs: &[f64], ys: &[f64]) -> Vec<(f64, f64)> {
    xs.iter()
        .zip(ys)
        .map(|(&a, &b)| (x.to_u(a), y.to_u(b)))
        .collect()
}

/// Height taken by a figure caption [px].
pub(crate) const CAPTION_H: i32 = style::CAPTION_PX as i32 + 18;

/// Draws the figure caption centred at the top; returns the height it took [px].
pub(crate) fn caption(root: &Area, text: &str) -> Result<i32> {
    let (w, _) = root.dim_in_pixel();
    let style = style::bold(style::CAPTION_PX).pos(Pos::new(HPos::Center, VPos::Top));
    root.draw(&Text::new(text.to_owned(), (w as i32 / 2, 10), style))?;
    Ok(CAPTION_H)
}

/// Legend rows: indices of entries per row, wrapped to fit `width` [px].
fn legend_rows(entries: &[LegendEntry], width: i32) -> Vec<Vec<usize>> {
    let mut rows: Vec<Vec<usize>> = Vec::new();
    let mut used = 0;
    for (i, e) in entries.iter().enumerate() {
        let w = entry_width(e);
        match rows.last_mut() {
            Some(row) if used + w <= width => {
                row.push(i);
                used += w;
            }
            _ => {
                rows.push(vec![i]);
                used = w;
            }
        }
    }
    rows
}

fn entry_width(e: &LegendEntry) -> i32 {
    SWATCH + 8 + text_width(&e.label, style::LEGEND_PX) + LEGEND_GAP
}

/// Height a legend needs when laid out in `width` [px].
pub(crate) fn legend_height(entries: &[LegendEntry], width: i32) -> i32 {
    let rows = legend_rows(entries, width - 20).len() as i32;
    rows * LEGEND_ROW + 6
}

/// Draws a legend into the strip of `area` starting at `top`, entries centred in rows.
pub(crate) fn legend(area: &Area, top: i32, entries: &[LegendEntry]) -> Result<()> {
    let (w, _) = area.dim_in_pixel();
    let w = w as i32;
    for (r, row) in legend_rows(entries, w - 20).iter().enumerate() {
        let row_w: i32 = row.iter().map(|&i| entry_width(&entries[i])).sum::<i32>() - LEGEND_GAP;
        let mut x = (w - row_w) / 2;
        let yc = top + r as i32 * LEGEND_ROW + LEGEND_ROW / 2;
        for &i in row {
            let e = &entries[i];
            if e.mark != Mark::Points {
                area.draw(&PathElement::new(
                    vec![(x, yc), (x + SWATCH, yc)],
                    e.color.stroke_width(style::LINE_WIDTH + 1),
                ))?;
            }
            if e.mark != Mark::Line {
                area.draw(&Circle::new(
                    (x + SWATCH / 2, yc),
                    style::POINT_RADIUS + 1,
                    e.color.filled(),
                ))?;
            }
            let text = font(style::LEGEND_PX).pos(Pos::new(HPos::Left, VPos::Center));
            area.draw(&Text::new(e.label.clone(), (x + SWATCH + 8, yc), text))?;
            x += entry_width(e);
        }
    }
    Ok(())
}

/// Draws one framed panel filling `area`.
pub(crate) fn panel(area: &Area, p: &PanelSpec) -> Result<()> {
    let (w, _) = area.dim_in_pixel();
    let mut top = 4;
    if let Some(title) = p.title {
        let style = style::bold(style::TITLE_PX).pos(Pos::new(HPos::Center, VPos::Top));
        // Centre the title over the plot, not over plot plus label area.
        let cx = p.y_area + (w as i32 - p.y_area - RIGHT_MARGIN) / 2;
        area.draw(&Text::new(title.to_owned(), (cx, top + 2), style))?;
        top += style::TITLE_PX as i32 + 8;
    }
    if let Some(entries) = p.legend {
        legend(area, top, entries)?;
        top += legend_height(entries, w as i32);
    }
    let vlines: Vec<&VLine> = p
        .vlines
        .iter()
        .filter(|m| m.u >= p.x.lo && m.u <= p.x.hi)
        .collect();
    let plot_w = w as i32 - p.y_area - RIGHT_MARGIN - 1;
    let label_rows = marker_rows(&vlines, p.x, plot_w);
    let strip_rows = label_rows
        .iter()
        .zip(&vlines)
        .filter(|(_, m)| m.label.is_some())
        .map(|((r, _), _)| r + 1)
        .max()
        .unwrap_or(0);
    top += strip_rows as i32 * MARKER_ROW;

    let x_keys: Vec<f64> = p.x.ticks.iter().map(|t| t.u).collect();
    let y_keys: Vec<f64> = p.y.ticks.iter().map(|t| t.u).collect();
    let mut chart = ChartBuilder::on(area)
        .margin_top(top + 6)
        .margin_right(RIGHT_MARGIN)
        .margin_bottom(PANEL_GAP)
        .x_label_area_size(if p.x_labels { X_AREA } else { 0 })
        .y_label_area_size(p.y_area)
        .build_cartesian_2d(
            Keyed {
                lo: p.x.lo,
                hi: p.x.hi,
                major: x_keys,
                minor: p.x.minor.clone(),
            },
            Keyed {
                lo: p.y.lo,
                hi: p.y.hi,
                major: y_keys,
                minor: p.y.minor.clone(),
            },
        )?;

    let x_fmt = |u: &f64| p.x.label_at(*u);
    let y_fmt = |u: &f64| p.y.label_at(*u);
    let mut mesh = chart.configure_mesh();
    mesh.x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style(font(style::TICK_PX))
        .axis_desc_style(font(style::DESC_PX))
        .bold_line_style(style::GRID_MAJOR.stroke_width(1))
        .light_line_style(style::GRID_MINOR.stroke_width(1))
        .axis_style(style::TEXT.stroke_width(1))
        .set_all_tick_mark_size(style::TICK_LEN)
        .y_desc(p.y.label.clone());
    if p.x_labels {
        mesh.x_desc(p.x.label.clone());
    }
    mesh.draw()?;

    let plot = chart.plotting_area();
    let (y0, y1) = (p.y.lo, p.y.hi);
    for m in &vlines {
        plot.draw(&PathElement::new(
            vec![(m.u, y0), (m.u, y1)],
            style::MARKER_LINE.stroke_width(1),
        ))?;
    }
    // Marker labels sit in the strip above the frame, staggered, never over data.
    for (m, (row, h)) in vlines.iter().zip(&label_rows) {
        if let Some(label) = &m.label {
            let style = font(style::NOTE_PX)
                .color(&style::MARKER_LINE)
                .pos(Pos::new(*h, VPos::Bottom));
            let dy = -4 - *row as i32 * MARKER_ROW;
            plot.draw(&(EmptyElement::at((m.u, y1)) + Text::new(label.clone(), (0, dy), style)))?;
        }
    }

    for c in p.curves {
        if c.mark != Mark::Points {
            for piece in clip_polyline(&c.points, (p.x.lo, p.x.hi), (y0, y1)) {
                plot.draw(&PathElement::new(
                    piece,
                    c.color.stroke_width(style::LINE_WIDTH),
                ))?;
            }
        }
        if c.mark != Mark::Line {
            for &(u, v) in c.points.iter().filter(|&&(u, v)| inside((u, v), p)) {
                plot.draw(&Circle::new((u, v), style::POINT_RADIUS, c.color.filled()))?;
            }
        }
    }

    for s in p.spots.iter().filter(|s| inside((s.u, s.v), p)) {
        // Keep labels inside the plot: flip left near the right edge, down near the top.
        let fx = (s.u - p.x.lo) / (p.x.hi - p.x.lo);
        let fy = (s.v - y0) / (y1 - y0);
        let (h, dx) = if fx > 0.7 {
            (HPos::Right, -9)
        } else {
            (HPos::Left, 9)
        };
        let (v, dy) = if fy > 0.88 {
            (VPos::Top, 7)
        } else {
            (VPos::Bottom, -7)
        };
        let text = font(style::NOTE_PX).pos(Pos::new(h, v));
        plot.draw(
            &(EmptyElement::at((s.u, s.v))
                + Circle::new((0, 0), 6, style::TEXT.stroke_width(2))
                + Circle::new((0, 0), 2, style::TEXT.filled())
                + Text::new(s.label.clone(), (dx, dy), text)),
        )?;
    }

    // Frame last, so curves at the limits do not hide it.
    plot.draw(&Rectangle::new(
        [(p.x.lo, y0), (p.x.hi, y1)],
        style::TEXT.stroke_width(1),
    ))?;
    Ok(())
}

/// For each marker: the label row (0 nearest the frame) and the text anchor.
///
/// Labels are centred on their line unless that would leave the plot, and go
/// one row up whenever they would touch a label already placed in a row.
fn marker_rows(vlines: &[&VLine], x: &Resolved, plot_w: i32) -> Vec<(usize, HPos)> {
    let mut order: Vec<usize> = (0..vlines.len()).collect();
    order.sort_by(|&a, &b| vlines[a].u.total_cmp(&vlines[b].u));
    let mut row_end: Vec<i32> = Vec::new();
    let mut out = vec![(0, HPos::Center); vlines.len()];
    for i in order {
        let Some(label) = &vlines[i].label else {
            continue;
        };
        let px = (f64::from(plot_w) * (vlines[i].u - x.lo) / (x.hi - x.lo)).round() as i32;
        let tw = text_width(label, style::NOTE_PX);
        let (h, left) = if px - tw / 2 < 0 {
            (HPos::Left, px)
        } else if px + tw / 2 > plot_w {
            (HPos::Right, px - tw)
        } else {
            (HPos::Center, px - tw / 2)
        };
        let row = match row_end.iter().position(|&end| end + 8 <= left) {
            Some(r) => r,
            None => {
                row_end.push(i32::MIN);
                row_end.len() - 1
            }
        };
        row_end[row] = left + tw;
        out[i] = (row, h);
    }
    out
}

/// A linear plot-coordinate axis with our own major (labelled) and minor grid points.
///
/// plotters' `WithKeyPoints` over `f64` loses the default label formatter, so
/// this small `Ranged` takes its place.
struct Keyed {
    lo: f64,
    hi: f64,
    major: Vec<f64>,
    minor: Vec<f64>,
}

impl Ranged for Keyed {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    /// Linear map of `[lo, hi]` onto the pixel interval `limit`, rounded to nearest.
    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let t = (v - self.lo) / (self.hi - self.lo);
        limit.0 + (f64::from(limit.1 - limit.0) * t).round() as i32
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.minor.clone()
        } else {
            self.major.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

fn inside((u, v): (f64, f64), p: &PanelSpec) -> bool {
    let tol_x = 1e-9 * (p.x.hi - p.x.lo);
    let tol_y = 1e-9 * (p.y.hi - p.y.lo);
    u >= p.x.lo - tol_x && u <= p.x.hi + tol_x && v >= p.y.lo - tol_y && v <= p.y.hi + tol_y
}

/// Splits a polyline into the pieces inside the box `[x0, x1] x [y0, y1]`
/// (Liang–Barsky per segment), since plotters draws outside the plot area.
pub(crate) fn clip_polyline(
    pts: &[(f64, f64)],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    let inside = |(x, y): (f64, f64)| x >= x0 && x <= x1 && y >= y0 && y <= y1;
    if pts.len() == 1 && inside(pts[0]) {
        return vec![pts.to_vec()];
    }
    for seg in pts.windows(2) {
        let (a, b) = (seg[0], seg[1]);
        let Some((t0, t1)) = clip_segment(a, b, (x0, x1), (y0, y1)) else {
            if !current.is_empty() {
                out.push(std::mem::take(&mut current));
            }
            continue;
        };
        // Exact end points where the segment is not cut, so nothing moves needlessly.
        let at = |t: f64| match t {
            0.0 => a,
            1.0 => b,
            _ => (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)),
        };
        if current.is_empty() || t0 > 0.0 {
            if !current.is_empty() {
                out.push(std::mem::take(&mut current));
            }
            current.push(at(t0));
        }
        current.push(at(t1));
        if t1 < 1.0 {
            out.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        out.push(current);
    }
    out
}

/// Parameter interval `[t0, t1]` of segment `a → b` inside the box, if any.
fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Option<(f64, f64)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let mut t0: f64 = 0.0;
    let mut t1: f64 = 1.0;
    for (p, q) in [
        (-dx, a.0 - x0),
        (dx, x1 - a.0),
        (-dy, a.1 - y0),
        (dy, y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then_some((t0, t1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_keeps_inside_and_cuts_at_the_box() {
        let pts = [(-1.0, 0.5), (0.5, 0.5), (2.0, 0.5), (2.0, 2.0), (0.5, 0.8)];
        let pieces = clip_polyline(&pts, (0.0, 1.0), (0.0, 1.0));
        assert_eq!(pieces.len(), 2);
        assert_eq!(pieces[0], vec![(0.0, 0.5), (0.5, 0.5), (1.0, 0.5)]);
        // (2, 2) -> (0.5, 0.8) enters through the top edge y = 1 at x = 0.75.
        assert_eq!(pieces[1].len(), 2);
        assert_eq!(pieces[1][1], (0.5, 0.8));
        assert!((pieces[1][0].0 - 0.75).abs() < 1e-12 && (pieces[1][0].1 - 1.0).abs() < 1e-12);
    }

    #[test]
    fn clipping_an_inside_polyline_changes_nothing() {
        let pts = [(0.1, 0.1), (0.2, 0.9), (0.9, 0.3)];
        assert_eq!(
            clip_polyline(&pts, (0.0, 1.0), (0.0, 1.0)),
            vec![pts.to_vec()]
        );
    }
}
