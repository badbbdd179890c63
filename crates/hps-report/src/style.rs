//! Shared look: colour-blind-safe palette, font sizes and text-width estimates.
//!
//! Sizes are SVG pixels. No font is embedded or measured (a fresh machine has
//! none); text widths are estimated from the character count, generously, so
//! that layout leaves room for any ordinary sans-serif face.

use plotters::style::{FontDesc, FontStyle, RGBColor, TextStyle};

/// Okabe & Ito (2008) colour-blind-safe palette, reordered so that the first
/// four (the usual number of designs) are the most distinct on white;
/// yellow, the weakest on white, comes last. Series beyond eight cycle.
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),   // blue
    RGBColor(213, 94, 0),    // vermillion
    RGBColor(0, 158, 115),   // bluish green
    RGBColor(204, 121, 167), // reddish purple
    RGBColor(230, 159, 0),   // orange
    RGBColor(86, 180, 233),  // sky blue
    RGBColor(0, 0, 0),       // black
    RGBColor(240, 228, 66),  // yellow
];

/// Colour of the `i`-th series of a figure.
pub fn series_color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

// Font sizes [px]. Values whose `x * 1.24 / 1.24 == x` in f64 (13 and 15 are
// not), so the SVG carries clean `font-size` attributes.
pub(crate) const CAPTION_PX: f64 = 18.0;
pub(crate) const TITLE_PX: f64 = 16.0;
pub(crate) const DESC_PX: f64 = 15.5;
pub(crate) const TICK_PX: f64 = 14.0;
pub(crate) const LEGEND_PX: f64 = 14.0;
pub(crate) const NOTE_PX: f64 = 12.5;

pub(crate) const GRID_MAJOR: RGBColor = RGBColor(200, 200, 200);
pub(crate) const GRID_MINOR: RGBColor = RGBColor(232, 232, 232);
pub(crate) const MARKER_LINE: RGBColor = RGBColor(110, 110, 110);
pub(crate) const TEXT: RGBColor = RGBColor(0, 0, 0);

/// Stroke width of data curves [px].
pub(crate) const LINE_WIDTH: u32 = 2;
/// Radius of scatter points [px].
pub(crate) const POINT_RADIUS: i32 = 3;
/// Tick mark length [px]; plotters keeps labels twice this far from the axis.
pub(crate) const TICK_LEN: i32 = 5;

/// A sans-serif text style whose SVG `font-size` is `px`.
///
/// The plotters SVG backend writes `font-size = size / 1.24`, hence the factor.
pub(crate) fn font(px: f64) -> TextStyle<'static> {
    TextStyle::from(FontDesc::from(("sans-serif", backend_size(px)))).color(&TEXT)
}

/// The plotters size whose `size / 1.24` is exactly `px` when one exists within a
/// few ulps, so the SVG says `font-size="14"` rather than `14.000000000000002`.
fn backend_size(px: f64) -> f64 {
    let s = px * 1.24;
    (-4i64..=4)
        .map(|d| f64::from_bits((s.to_bits() as i64 + d) as u64))
        .find(|c| c / 1.24 == px)
        .unwrap_or(s)
}

/// Bold variant of [`font`].
pub(crate) fn bold(px: f64) -> TextStyle<'static> {
    TextStyle::from(FontDesc::from((
        "sans-serif",
        backend_size(px),
        FontStyle::Bold,
    )))
    .color(&TEXT)
}

/// Generous width estimate of `text` at `px` [px] (0.6 em per character).
pub(crate) fn text_width(text: &str, px: f64) -> i32 {
    (0.6 * px * text.chars().count() as f64).ceil() as i32
}
