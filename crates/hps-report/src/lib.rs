//! Renders hps results to strings: SVG figures, CSV files and aligned text tables.
//!
//! The input types here are plain data (labels, vectors of `f64` in the units
//! their axis labels or column headers name); the CLI converts computed results
//! into them. This crate never needs the physical model, does no file or
//! terminal IO, and never panics on bad input: empty series, NaN or infinite
//! values and non-positive values on a logarithmic axis are [`ReportError`]s
//! that name the series.
//!
//! Figures (all drawn with plotters' SVG backend; text stays SVG `<text>`, so no
//! font is needed to render, only to view):
//! - [`bode_svg`]: magnitude (log-log) over phase for several designs;
//! - [`panel_svg`]: a rows × cols grid of panels, e.g. G11…G33;
//! - [`time_series_svg`]: stacked time histories with vertical markers;
//! - [`xy_svg`]: scatter/line plot with labelled highlighted points.
//!
//! Long histories: [`MinMaxDecimator`] keeps each pixel column's extremes.
//!
//! Tables: [`csv`] (deterministic, round-trip number format) and
//! [`aligned_text`] (right-aligned numbers to chosen significant digits).

mod axis;
mod bode;
mod decimate;
mod draw;
mod error;
mod html;
mod panel;
mod series;
mod style;
mod table;
mod time;
mod xy;

pub use axis::{Axis, Scale};
pub use bode::{bode_svg, BodeCurve, BodeFigure};
pub use decimate::{MinMaxDecimator, TIME_FIGURE_COLUMNS};
pub use error::{ReportError, Result};
pub use html::{
    display_header, escape, referenced_files, render_html, Block, KeyFact, Page, Section,
};
pub use panel::{panel_svg, Panel, PanelFigure};
pub use series::{Mark, Series};
pub use style::{series_color, PALETTE};
pub use table::{aligned_text, csv, format_csv_number, format_sig, push_csv_number, Cell, Table};
pub use time::{time_series_svg, Marker, TimeFigure, TimePanel};
pub use xy::{xy_svg, Highlight, XyFigure, XySeries};
