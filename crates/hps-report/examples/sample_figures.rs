//! Writes one sample SVG of each figure kind (and a CSV and text table) for checking by eye.
//!
//! `cargo run -p hps-report --example sample_figures [OUT_DIR]`; OUT_DIR defaults
//! to `/tmp/hps-report-samples`. The data are made-up analytic responses, not hps results.

use std::f64::consts::PI;

use hps_report::*;

/// Magnitude and unwrapped phase [deg] of `gain * w^2 / (w^2 - (2 pi f)^2 + 2 i zeta w 2 pi f)`
/// plus a second, lighter mode, at frequency `f` [Hz].
fn response(f: f64, gain: f64, f1: f64, z1: f64) -> (f64, f64) {
    let mode = |fn_: f64, z: f64, f: f64| {
        let r = f / fn_;
        let re = 1.0 - r * r;
        let im = 2.0 * z * r;
        let den = re * re + im * im;
        (re / den, -im / den)
    };
    let (a_re, a_im) = mode(f1, z1, f);
    let (b_re, b_im) = mode(10.0, 0.08, f);
    // product of the two modes
    let re = a_re * b_re - a_im * b_im;
    let im = a_re * b_im + a_im * b_re;
    (gain * (re * re + im * im).sqrt(), im.atan2(re).to_degrees())
}

fn unwrap_deg(p: &mut [f64]) {
    for i in 1..p.len() {
        while p[i] - p[i - 1] > 180.0 {
            p[i] -= 360.0;
        }
        while p[i] - p[i - 1] < -180.0 {
            p[i] += 360.0;
        }
    }
}

const DESIGNS: [(&str, f64, f64); 4] = [
    ("Unconnected", 1.6, 0.12),
    ("d = 10 mm", 1.4, 0.25),
    ("d = 20 mm", 1.3, 0.35),
    ("d = 30 mm", 1.25, 0.45),
];

fn freqs() -> Vec<f64> {
    (0..=400)
        .map(|i| 10f64.powf(-1.0 + 3.0 * i as f64 / 400.0))
        .collect()
}

fn bode() -> BodeFigure {
    let mut fig = BodeFigure::new("G22: F_t,M per z_r,M (sample data)", "|G22| [N/m]");
    for (label, f1, z) in DESIGNS {
        let f = freqs();
        let (mag, mut ph): (Vec<f64>, Vec<f64>) =
            f.iter().map(|&f| response(f, 2e6, f1, z)).unzip();
        unwrap_deg(&mut ph);
        fig.curves.push(BodeCurve {
            label: label.into(),
            frequency: f,
            magnitude: mag,
            phase: ph,
        });
    }
    fig
}

fn panels(rows: usize, cols: usize) -> PanelFigure {
    let names = ["F", "M", "R"];
    let mut panels = Vec::new();
    for i in 0..rows {
        for j in 0..cols {
            let (a, b) = if rows == 3 { (i, j) } else { (i + 1, j + 1) };
            let gain = 10f64.powf(6.0 - (a as f64 - b as f64).abs() * 1.5);
            let series = DESIGNS
                .iter()
                .map(|&(label, f1, z)| {
                    let f = freqs();
                    let mag = f.iter().map(|&f| response(f, gain, f1, z).0).collect();
                    Series::new(label, f, mag)
                })
                .collect();
            panels.push(Panel {
                title: format!("G{}{}: F_t,{} per z_r,{}", a + 1, b + 1, names[a], names[b]),
                x: Axis::log("Frequency [Hz]"),
                y: Axis::log(format!("|G{}{}| [N/m]", a + 1, b + 1)),
                series,
            });
        }
    }
    PanelFigure {
        caption: format!("Dynamic tyre force FRFs, {rows}x{cols} (sample data)"),
        rows,
        cols,
        panels,
    }
}

fn time() -> TimeFigure {
    // 5 km/h over a bump; axle spacings 3.8 m and 1.305 m (paper Table 1).
    let v = 5.0 / 3.6;
    let entries = [0.5, 0.5 + 3.8 / v, 0.5 + (3.8 + 1.305) / v];
    let t: Vec<f64> = (0..=800).map(|i| i as f64 * 0.01).collect();
    let force = |base: f64, t0: f64, amp: f64| -> Vec<f64> {
        t.iter()
            .map(|&t| {
                let s = t - t0;
                if s < 0.0 {
                    base
                } else {
                    base + amp * (-1.2 * s).exp() * (2.0 * PI * 1.8 * s).sin()
                }
            })
            .collect()
    };
    TimeFigure {
        caption: "Axle forces, interconnected, D = 0.02 m (sample data)".into(),
        x_label: "Time [s]".into(),
        y_label: "Tyre force [kN]".into(),
        panels: vec![
            TimePanel {
                title: "Front axle".into(),
                series: vec![Series::new(
                    "Front",
                    t.clone(),
                    force(45.0, entries[0], 12.0),
                )],
            },
            TimePanel {
                title: "Intermediate & rear axles".into(),
                series: vec![
                    Series::new("Intermediate", t.clone(), force(40.0, entries[1], 9.0)),
                    Series::new("Rear", t.clone(), force(40.0, entries[2], 7.0)),
                ],
            },
        ],
        markers: vec![
            Marker {
                x: entries[0],
                label: "front on bump".into(),
            },
            Marker {
                x: entries[1],
                label: "intermediate on bump".into(),
            },
            Marker {
                x: entries[2],
                label: "rear on bump".into(),
            },
        ],
    }
}

fn pareto() -> XyFigure {
    let xs: Vec<f64> = (0..40)
        .map(|i| 0.01 + 0.3 * (i as f64 / 39.0).powi(2))
        .collect();
    let ys: Vec<f64> = xs.iter().map(|x| 0.02 + 0.004 / (x + 0.01)).collect();
    XyFigure {
        caption: "Load sharing: static vs dynamic measure (sample data)".into(),
        x: Axis::linear("Static load-sharing measure [-]"),
        y: Axis::log("Dynamic load-sharing measure [-]"),
        series: vec![
            XySeries {
                series: Series::new("Pareto front", xs.clone(), ys.clone()),
                mark: Mark::LineAndPoints,
            },
            XySeries {
                series: Series::new(
                    "Random designs",
                    vec![0.1, 0.2, 0.25, 0.05],
                    vec![0.2, 0.08, 0.1, 0.3],
                ),
                mark: Mark::Points,
            },
        ],
        highlights: vec![
            Highlight {
                label: "knee".into(),
                x: xs[12],
                y: ys[12],
            },
            Highlight {
                label: "paper d = 20 mm".into(),
                x: 0.2,
                y: 0.06,
            },
            Highlight {
                label: "unconnected".into(),
                x: 0.305,
                y: 0.035,
            },
        ],
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "/tmp/hps-report-samples".into());
    std::fs::create_dir_all(&dir)?;
    let write = |name: &str, text: String| std::fs::write(format!("{dir}/{name}"), text);
    write("bode.svg", bode_svg(&bode())?)?;
    // Legend wrapping: eight designs with long names.
    let mut many = bode();
    many.caption = "Legend wrapping check: eight designs (sample data)".into();
    for k in 0..4 {
        let mut c = many.curves[k].clone();
        c.label = format!(
            "interconnected, conductor diameter {} mm, long label",
            35 + 5 * k
        );
        c.magnitude.iter_mut().for_each(|m| *m *= 0.5);
        many.curves.push(c);
    }
    write("bode_many.svg", bode_svg(&many)?)?;
    write("panel3x3.svg", panel_svg(&panels(3, 3))?)?;
    write("panel2x2.svg", panel_svg(&panels(2, 2))?)?;
    write("time.svg", time_series_svg(&time())?)?;
    write("xy.svg", xy_svg(&pareto())?)?;
    let mut t = Table::new(["design", "freq_hz", "G22_mag_n_per_m"])?;
    for (label, f1, z) in DESIGNS {
        t.push_row(vec![
            label.into(),
            f1.into(),
            response(f1, 2e6, f1, z).0.into(),
        ])?;
    }
    write("table.csv", csv(&t))?;
    write("table.txt", aligned_text(&t, 4))?;
    println!("wrote samples to {dir}");
    Ok(())
}
