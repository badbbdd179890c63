//! SVG figures at the public boundary: well-formed, labelled, correctly mapped, errors.

mod common;

use common::{axis_boxes, elements, frames, texts};
use hps_report::*;

const BLUE: &str = "#0072B2"; // first palette colour (Okabe–Ito blue)
const MARKER_GREY: &str = "#6E6E6E";

fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
        .collect()
}

/// First-order low-pass magnitude and phase [deg], a closed form to draw.
fn bode_curve(label: &str, fc: f64) -> BodeCurve {
    let f = log_grid(0.1, 100.0, 200);
    let magnitude = f
        .iter()
        .map(|f| 1e6 / (1.0 + (f / fc).powi(2)).sqrt())
        .collect();
    let phase = f.iter().map(|f| -(f / fc).atan().to_degrees()).collect();
    BodeCurve {
        label: label.into(),
        frequency: f,
        magnitude,
        phase,
    }
}

fn sample_bode() -> BodeFigure {
    let mut fig = BodeFigure::new("G22 for four designs", "|G22| [N/m]");
    for (label, fc) in [("Unconnected", 1.0), ("d = 10 mm", 2.0), ("d = 20 mm", 4.0)] {
        fig.curves.push(bode_curve(label, fc));
    }
    fig
}

fn points_fig(x: Axis, y: Axis, pts: &[(f64, f64)]) -> XyFigure {
    XyFigure {
        caption: "mapping".into(),
        x,
        y,
        series: vec![XySeries {
            series: Series::new(
                "pts",
                pts.iter().map(|p| p.0).collect(),
                pts.iter().map(|p| p.1).collect(),
            ),
            mark: Mark::Points,
        }],
        highlights: vec![],
    }
}

/// Centres of the blue scatter points.
fn blue_circles(svg: &str) -> Vec<(f64, f64)> {
    elements(svg)
        .into_iter()
        .filter(|e| e.name == "circle" && e.attr("fill") == Some(BLUE) && e.num("r") == 3.0)
        .map(|e| (e.num("cx"), e.num("cy")))
        .collect()
}

fn blue_polylines(svg: &str) -> Vec<Vec<(f64, f64)>> {
    elements(svg)
        .into_iter()
        .filter(|e| {
            e.name == "polyline" && e.attr("stroke") == Some(BLUE) && e.num("stroke-width") == 2.0
        })
        .map(|e| e.points())
        .collect()
}

/// Expected pixel of fractions `(fx, fy)` of the axis ranges in a plot area
/// `(left, top, right, bottom)`: x grows right from the left edge, y up from the bottom.
fn expected_pixel((l, t, r, b): (f64, f64, f64, f64), fx: f64, fy: f64) -> (f64, f64) {
    (l + fx * (r - l), b - fy * (b - t))
}

/// The one plot area of a single-panel figure, checked against the drawn frame.
fn plot_area(svg: &str) -> (f64, f64, f64, f64) {
    let boxes = axis_boxes(svg);
    assert_eq!(boxes.len(), 1, "{boxes:?}");
    let (x, y, w, h) = frames(svg)[0];
    assert_eq!(boxes[0], (x, y, x + w, y + h), "frame is not the plot area");
    boxes[0]
}

fn assert_close(got: (f64, f64), want: (f64, f64)) {
    assert!(
        (got.0 - want.0).abs() <= 1.0 && (got.1 - want.1).abs() <= 1.0,
        "pixel {got:?}, expected {want:?} within 1 px"
    );
}

#[test]
fn bode_is_well_formed_with_caption_units_and_legend() {
    let svg = bode_svg(&sample_bode()).unwrap();
    let t = texts(&svg);
    for want in [
        "G22 for four designs",
        "|G22| [N/m]",
        "Phase [deg]",
        "Frequency [Hz]",
        "Unconnected",
        "d = 10 mm",
        "d = 20 mm",
        "10⁻¹",
        "10²",
    ] {
        assert!(
            t.iter().any(|s| s == want),
            "missing text {want:?} in {t:?}"
        );
    }
    // Shared frequency axis: labelled once, below the phase panel only.
    assert_eq!(t.iter().filter(|s| *s == "Frequency [Hz]").count(), 1);
    assert_eq!(frames(&svg).len(), 2);
}

#[test]
fn bode_panels_share_the_frequency_axis_and_curves_span_it() {
    let svg = bode_svg(&sample_bode()).unwrap();
    let f = frames(&svg);
    let (mag, phase) = (f[0], f[1]);
    assert_eq!(
        (mag.0, mag.2),
        (phase.0, phase.2),
        "frames not aligned: {f:?}"
    );
    assert!(
        mag.1 + mag.3 <= phase.1,
        "magnitude panel must sit above phase"
    );
    // Data 0.1..100 Hz gives exactly that range: the curves touch both sides.
    let boxes = axis_boxes(&svg);
    assert_eq!(boxes.len(), 1, "only the phase panel has an x axis line");
    let (left, _, right, _) = boxes[0];
    let lines = blue_polylines(&svg);
    assert_eq!(lines.len(), 2, "one magnitude and one phase polyline");
    for line in &lines {
        assert_close(line[0], (left, line[0].1));
        assert_close(*line.last().unwrap(), (right, line.last().unwrap().1));
        assert!(line.windows(2).all(|w| w[1].0 >= w[0].0), "x not monotone");
        // Both magnitude and phase of a low-pass fall: pixel y never decreases.
        assert!(line.windows(2).all(|w| w[1].1 >= w[0].1), "y not monotone");
    }
}

#[test]
fn linear_point_maps_to_closed_form_pixel() {
    let fig = points_fig(
        Axis::linear("x [m]").with_range(0.0, 10.0),
        Axis::linear("y [N]").with_range(0.0, 100.0),
        &[(2.5, 75.0), (10.0, 0.0), (0.0, 100.0)],
    );
    let svg = xy_svg(&fig).unwrap();
    let frame = plot_area(&svg);
    let c = blue_circles(&svg);
    assert_eq!(c.len(), 3);
    assert_close(c[0], expected_pixel(frame, 0.25, 0.75));
    assert_close(c[1], expected_pixel(frame, 1.0, 0.0));
    assert_close(c[2], expected_pixel(frame, 0.0, 1.0));
}

#[test]
fn log_point_maps_to_closed_form_pixel() {
    // log10: 10 is 1/3 of the way from 1 to 1000; 1 is halfway from 0.1 to 10.
    let fig = points_fig(
        Axis::log("f [Hz]").with_range(1.0, 1000.0),
        Axis::log("|G| [N/m]").with_range(0.1, 10.0),
        &[(10.0, 1.0), (500.0, 0.2)],
    );
    let svg = xy_svg(&fig).unwrap();
    let frame = plot_area(&svg);
    let c = blue_circles(&svg);
    assert_close(c[0], expected_pixel(frame, 1.0 / 3.0, 0.5));
    let fx = 500f64.log10() / 3.0;
    let fy = (0.2f64.log10() + 1.0) / 2.0;
    assert_close(c[1], expected_pixel(frame, fx, fy));
    assert!(texts(&svg).iter().any(|s| s == "10³"));
}

#[test]
fn lines_outside_a_fixed_range_are_clipped_to_the_frame() {
    let mut fig = points_fig(
        Axis::linear("x [m]").with_range(0.0, 1.0),
        Axis::linear("y [N]").with_range(0.0, 1.0),
        &[(-1.0, 0.5), (0.5, 0.5), (2.0, 3.0)],
    );
    fig.series[0].mark = Mark::Line;
    let svg = xy_svg(&fig).unwrap();
    let (x, y, w, h) = frames(&svg)[0];
    let lines = blue_polylines(&svg);
    assert!(!lines.is_empty());
    for &(px, py) in lines.iter().flatten() {
        assert!(px >= x - 1.0 && px <= x + w + 1.0 && py >= y - 1.0 && py <= y + h + 1.0);
    }
}

#[test]
fn xy_highlights_are_labelled() {
    let mut fig = points_fig(
        Axis::linear("J_s [-]"),
        Axis::log("J_d [-]"),
        &[(0.1, 0.2), (0.3, 0.05)],
    );
    fig.highlights = vec![
        Highlight {
            label: "knee".into(),
            x: 0.2,
            y: 0.1,
        },
        Highlight {
            label: "paper d = 20 mm".into(),
            x: 0.25,
            y: 0.08,
        },
    ];
    let svg = xy_svg(&fig).unwrap();
    let t = texts(&svg);
    for want in [
        "knee",
        "paper d = 20 mm",
        "J_s [-]",
        "J_d [-]",
        "pts",
        "mapping",
    ] {
        assert!(t.iter().any(|s| s == want), "missing {want:?}");
    }
}

fn panel(title: &str, designs: &[&str]) -> Panel {
    let f = log_grid(0.1, 30.0, 50);
    Panel {
        title: title.into(),
        x: Axis::log("Frequency [Hz]"),
        y: Axis::log(format!("|{}| [N/m]", &title[..3])),
        series: designs
            .iter()
            .enumerate()
            .map(|(i, d)| {
                Series::new(
                    *d,
                    f.clone(),
                    f.iter().map(|f| (i + 1) as f64 * 1e5 / (1.0 + f)).collect(),
                )
            })
            .collect(),
    }
}

const FIG3_DESIGNS: [&str; 4] = ["Unconnected", "d = 10 mm", "d = 20 mm", "d = 30 mm"];

fn fig3() -> PanelFigure {
    PanelFigure {
        caption: "Fig. 3: Dynamic tyre force FRFs".into(),
        rows: 2,
        cols: 2,
        panels: [
            "G22: F_t,M per z_r,M",
            "G23: F_t,M per z_r,R",
            "G32: F_t,R per z_r,M",
            "G33: F_t,R per z_r,R",
        ]
        .iter()
        .map(|t| panel(t, &FIG3_DESIGNS))
        .collect(),
    }
}

#[test]
fn panel_grid_has_titles_units_and_one_legend() {
    let svg = panel_svg(&fig3()).unwrap();
    let t = texts(&svg);
    for want in [
        "Fig. 3: Dynamic tyre force FRFs",
        "G23: F_t,M per z_r,R",
        "|G33| [N/m]",
    ] {
        assert!(t.iter().any(|s| s == want), "missing {want:?}");
    }
    for d in FIG3_DESIGNS {
        assert_eq!(
            t.iter().filter(|s| *s == d).count(),
            1,
            "legend entry {d:?} once"
        );
    }
    assert_eq!(t.iter().filter(|s| *s == "Frequency [Hz]").count(), 4);
    // 2x2 grid: two distinct columns and two distinct rows of frames.
    let f = frames(&svg);
    assert_eq!(f.len(), 4);
    assert_eq!(f[0].1, f[1].1);
    assert_eq!(f[0].0, f[2].0);
    assert!(f[2].1 > f[0].1 + f[0].3 && f[1].0 > f[0].0 + f[0].2);
}

#[test]
fn three_by_three_grid_renders_all_nine_panels() {
    let titles: Vec<String> = (1..=3)
        .flat_map(|i| (1..=3).map(move |j| format!("G{i}{j}: sample")))
        .collect();
    let fig = PanelFigure {
        caption: "G11…G33".into(),
        rows: 3,
        cols: 3,
        panels: titles
            .iter()
            .map(|t| panel(t, &FIG3_DESIGNS[..2]))
            .collect(),
    };
    let svg = panel_svg(&fig).unwrap();
    assert_eq!(frames(&svg).len(), 9);
    assert!(texts(&svg).iter().any(|s| s == "G33: sample"));
}

fn time_fig() -> TimeFigure {
    let t: Vec<f64> = (0..=80).map(|i| i as f64 * 0.1).collect();
    let f = |base: f64| t.iter().map(|t| base + (3.0 * t).sin()).collect::<Vec<_>>();
    TimeFigure {
        caption: "Fig. 5: Axle forces, D = 0.02 m".into(),
        x_label: "Time [s]".into(),
        y_label: "Tyre force [kN]".into(),
        panels: vec![
            TimePanel {
                title: "Front".into(),
                series: vec![Series::new("Front", t.clone(), f(45.0))],
            },
            TimePanel {
                title: "Intermediate & rear".into(),
                series: vec![
                    Series::new("Intermediate", t.clone(), f(40.0)),
                    Series::new("Rear", t.clone(), f(38.0)),
                ],
            },
        ],
        markers: vec![
            Marker {
                x: 2.0,
                label: "intermediate axle on bump".into(),
            },
            Marker {
                x: 20.0,
                label: "outside".into(),
            },
        ],
    }
}

#[test]
fn time_figure_stacks_panels_with_markers_at_the_right_time() {
    let svg = time_series_svg(&time_fig()).unwrap();
    let t = texts(&svg);
    for want in [
        "Fig. 5: Axle forces, D = 0.02 m",
        "Front",
        "Intermediate & rear",
        "Intermediate",
        "Rear",
        "Time [s]",
        "Tyre force [kN]",
        "intermediate axle on bump",
    ] {
        assert!(t.iter().any(|s| s == want), "missing {want:?} in {t:?}");
    }
    assert!(
        !t.iter().any(|s| s == "outside"),
        "marker outside the time range drawn"
    );
    let f = axis_boxes(&svg);
    assert_eq!(f.len(), 2);
    assert!(f[1].1 > f[0].3, "second panel below the first");
    assert_eq!((f[0].0, f[0].2), (f[1].0, f[1].2), "time axes not aligned");
    // Data span 0..8 s exactly, so t = 2 s is a quarter of the width in both panels.
    let markers: Vec<_> = elements(&svg)
        .into_iter()
        .filter(|e| e.name == "polyline" && e.attr("stroke") == Some(MARKER_GREY))
        .map(|e| e.points())
        .collect();
    assert_eq!(markers.len(), 2);
    for (m, area) in markers.iter().zip(&f) {
        assert_close(m[0], expected_pixel(*area, 0.25, 0.0));
        assert_close(m[1], expected_pixel(*area, 0.25, 1.0));
    }
}

#[test]
fn same_figure_gives_byte_identical_svg() {
    assert_eq!(
        bode_svg(&sample_bode()).unwrap(),
        bode_svg(&sample_bode()).unwrap()
    );
    assert_eq!(
        time_series_svg(&time_fig()).unwrap(),
        time_series_svg(&time_fig()).unwrap()
    );
}

#[test]
fn text_is_escaped_so_the_svg_stays_well_formed() {
    let mut fig = sample_bode();
    fig.caption = "a < b & \"c\"".into();
    let svg = bode_svg(&fig).unwrap();
    assert!(texts(&svg).iter().any(|s| s == "a < b & \"c\""));
}

/// Runs `render` and checks the error's variant and that its message names `needle`.
fn check_err(result: Result<String>, matches: fn(&ReportError) -> bool, needle: &str) {
    let err = result.expect_err("expected an error");
    assert!(matches(&err), "unexpected variant {err:?}");
    assert!(
        err.to_string().contains(needle),
        "message {err} should name {needle:?}"
    );
}

#[test]
fn invalid_series_are_errors_that_name_the_series() {
    let mut empty = sample_bode();
    empty.curves[1] = BodeCurve {
        label: "d = 10 mm".into(),
        frequency: vec![],
        magnitude: vec![],
        phase: vec![],
    };
    check_err(
        bode_svg(&empty),
        |e| matches!(e, ReportError::EmptySeries { .. }),
        "d = 10 mm",
    );

    let mut nan = sample_bode();
    nan.curves[2].phase[7] = f64::NAN;
    check_err(
        bode_svg(&nan),
        |e| {
            matches!(
                e,
                ReportError::NonFinite {
                    axis: "phase",
                    index: 7,
                    ..
                }
            )
        },
        "d = 20 mm",
    );

    let mut zero = sample_bode();
    zero.curves[0].magnitude[3] = 0.0;
    check_err(
        bode_svg(&zero),
        |e| {
            matches!(
                e,
                ReportError::NonPositiveOnLog {
                    axis: "magnitude",
                    index: 3,
                    ..
                }
            )
        },
        "Unconnected",
    );

    let mut short = sample_bode();
    short.curves[0].phase.pop();
    check_err(
        bode_svg(&short),
        |e| matches!(e, ReportError::LengthMismatch { .. }),
        "Unconnected",
    );

    let none = BodeFigure::new("nothing", "|G| [N/m]");
    check_err(
        bode_svg(&none),
        |e| matches!(e, ReportError::NoSeries { .. }),
        "nothing",
    );

    let neg = points_fig(
        Axis::linear("x"),
        Axis::log("y"),
        &[(1.0, 2.0), (2.0, -1.0)],
    );
    check_err(
        xy_svg(&neg),
        |e| {
            matches!(
                e,
                ReportError::NonPositiveOnLog {
                    axis: "y",
                    index: 1,
                    ..
                }
            )
        },
        "pts",
    );

    let mut inf = time_fig();
    inf.panels[1].series[1].y[0] = f64::INFINITY;
    check_err(
        time_series_svg(&inf),
        |e| matches!(e, ReportError::NonFinite { .. }),
        "Intermediate & rear / Rear",
    );

    let mut bad_marker = time_fig();
    bad_marker.markers[0].x = f64::NAN;
    check_err(
        time_series_svg(&bad_marker),
        |e| matches!(e, ReportError::NonFinite { .. }),
        "intermediate axle",
    );

    let mut log_panel = fig3();
    log_panel.panels[2].series[3].x[0] = -0.1;
    check_err(
        panel_svg(&log_panel),
        |e| matches!(e, ReportError::NonPositiveOnLog { .. }),
        "G32: F_t,R per z_r,M / d = 30 mm",
    );
}

#[test]
fn invalid_figures_are_errors() {
    let mut grid = fig3();
    grid.rows = 1;
    check_err(
        panel_svg(&grid),
        |e| matches!(e, ReportError::BadGrid { panels: 4, .. }),
        "1x2",
    );

    let mut designs = fig3();
    designs.panels[3].series.swap(0, 1);
    check_err(
        panel_svg(&designs),
        |e| matches!(e, ReportError::MismatchedDesigns { .. }),
        "G33",
    );

    let mut range = points_fig(
        Axis::log("f [Hz]").with_range(0.0, 10.0),
        Axis::linear("y"),
        &[(1.0, 1.0)],
    );
    check_err(
        xy_svg(&range),
        |e| matches!(e, ReportError::InvalidRange { .. }),
        "f [Hz]",
    );
    range.x = Axis::linear("t [s]").with_range(5.0, 5.0);
    check_err(
        xy_svg(&range),
        |e| matches!(e, ReportError::InvalidRange { .. }),
        "t [s]",
    );
}
