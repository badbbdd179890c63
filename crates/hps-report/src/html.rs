//! A self-contained HTML report page: inline CSS, figures by relative path,
//! tables inline with a link to their CSV. It opens from the file system with
//! no server and no network.

use crate::table::{format_sig, Cell, Table};

/// One block of a section.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// A paragraph of plain text (escaped).
    Paragraph(String),
    /// A bulleted list of plain-text items.
    List(Vec<String>),
    /// An SVG (or other image) by relative path, with a caption.
    Figure { src: String, caption: String },
    /// A table rendered inline to `sig_digits` significant digits, with a
    /// link to its CSV (relative path) when given.
    Table {
        table: Table,
        caption: String,
        csv: Option<String>,
        sig_digits: usize,
    },
    /// The answer's key numbers: label, value with its unit, and a short
    /// explanation, shown as a row of cards.
    KeyFacts(Vec<KeyFact>),
    /// Figures side by side, `(src, caption)` (the summary's key figures).
    FigureRow(Vec<(String, String)>),
    /// Blocks collapsed under a one-line summary (`<details>`; printed open).
    Details { summary: String, blocks: Vec<Block> },
    /// Preformatted text (e.g. a terminal table).
    Pre(String),
    /// A highlighted remark: where hps differs from the paper, or a warning.
    Note(String),
}

/// One key number of the summary.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyFact {
    /// What it is, e.g. `"DLSC at 90 km/h"`.
    pub label: String,
    /// The value with its unit, e.g. `"5.3 %"`.
    pub value: String,
    /// One line of context, e.g. `"unconnected: 7.9 %"`.
    pub detail: String,
}

/// A titled section with an anchor id.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    pub id: String,
    pub title: String,
    pub blocks: Vec<Block>,
}

/// The whole page.
#[derive(Debug, Clone, PartialEq)]
pub struct Page {
    pub title: String,
    /// Short line under the title (tool version, inputs).
    pub subtitle: String,
    pub sections: Vec<Section>,
}

const CSS: &str = "body{font-family:system-ui,-apple-system,'Segoe UI',Roboto,'DejaVu Sans',sans-serif;\
max-width:1100px;margin:2em auto;padding:0 1em;color:#222;line-height:1.45}\
h1{font-size:1.7em;margin-bottom:.2em}h2{border-bottom:2px solid #ddd;padding-bottom:.2em;margin-top:2em}\
.sub{color:#666}nav ol{columns:2}figure{margin:1.2em 0}figure img{max-width:100%;border:1px solid #eee}\
figcaption{color:#555;font-size:.92em}table{border-collapse:collapse;margin:.6em 0;font-size:.9em}\
th,td{border:1px solid #ddd;padding:.25em .6em}td.n{text-align:right;font-variant-numeric:tabular-nums}\
th{background:#f5f5f5}caption{caption-side:top;text-align:left;color:#555;padding:.2em 0}\
td.hi{background:#ffe3d6;font-weight:600}\
.note{background:#fff6e0;border-left:4px solid #e0a000;padding:.5em .8em;margin:.8em 0}\
pre{background:#f7f7f7;padding:.6em;overflow-x:auto;font-size:.85em}\
.facts{display:grid;grid-template-columns:repeat(auto-fit,minmax(230px,1fr));gap:.8em;margin:1em 0}\
.fact{border:1px solid #cfd8e3;border-radius:6px;padding:.6em .8em;background:#f7fafd}\
.fact .v{font-size:1.6em;font-weight:600;color:#0b4f8a}.fact .l{font-weight:600}.fact .d{color:#555;font-size:.9em}\
.figrow{display:grid;grid-template-columns:repeat(auto-fit,minmax(320px,1fr));gap:1em}\
details{margin:.8em 0}summary{cursor:pointer;font-weight:600}\
@media print{body{max-width:none;margin:0;font-size:10pt}nav{display:none}a{color:inherit;text-decoration:none}\
h2{break-after:avoid}figure,table,.fact{break-inside:avoid}.figrow{display:block}\
details>summary{list-style:none}details::details-content{content-visibility:visible;display:contents}}";

/// Escapes text for HTML element content and attribute values.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

fn table_html(t: &Table, caption: &str, csv: Option<&str>, sig: usize) -> String {
    let mut s = String::from("<table>");
    s += &format!("<caption>{}", escape(caption));
    if let Some(href) = csv {
        s += &format!(" (<a href=\"{}\">CSV</a>)", escape(href));
    }
    for &(c, threshold) in t.highlights() {
        s += &format!(
            "; {} beyond ±{} highlighted",
            escape(&display_header(&t.headers()[c])),
            threshold
        );
    }
    s += "</caption><thead><tr>";
    for h in t.headers() {
        s += &format!("<th>{}</th>", escape(&display_header(h)));
    }
    s += "</tr></thead><tbody>";
    for row in t.rows() {
        s += "<tr>";
        for (j, c) in row.iter().enumerate() {
            match c {
                Cell::Num(v) => {
                    let hi = t
                        .highlights()
                        .iter()
                        .any(|&(col, th)| col == j && v.abs() > th);
                    s += &format!(
                        "<td class=\"n{}\">{}</td>",
                        if hi { " hi" } else { "" },
                        escape(&format_sig(*v, sig))
                    )
                }
                Cell::Text(x) => s += &format!("<td>{}</td>", escape(x)),
            }
        }
        s += "</tr>";
    }
    s + "</tbody></table>\n"
}

/// Renders the page as one HTML document.
pub fn render_html(page: &Page) -> String {
    let mut s = String::from("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">");
    s += &format!(
        "<title>{}</title><style>{CSS}</style></head><body>\n",
        escape(&page.title)
    );
    s += &format!(
        "<h1>{}</h1><p class=\"sub\">{}</p>\n<nav><ol>",
        escape(&page.title),
        escape(&page.subtitle)
    );
    for sec in &page.sections {
        s += &format!(
            "<li><a href=\"#{}\">{}</a></li>",
            escape(&sec.id),
            escape(&sec.title)
        );
    }
    s += "</ol></nav>\n";
    for sec in &page.sections {
        s += &format!(
            "<section id=\"{}\"><h2>{}</h2>\n",
            escape(&sec.id),
            escape(&sec.title)
        );
        for b in &sec.blocks {
            block_html(&mut s, b);
        }
        s += "</section>\n";
    }
    s + "</body></html>\n"
}

/// Appends one block's HTML.
fn block_html(s: &mut String, b: &Block) {
    match b {
        Block::Paragraph(p) => *s += &format!("<p>{}</p>\n", escape(p)),
        Block::List(items) => {
            *s += "<ul>";
            for i in items {
                *s += &format!("<li>{}</li>", escape(i));
            }
            *s += "</ul>\n";
        }
        Block::Figure { src, caption } => *s += &figure_html(src, caption),
        Block::Table {
            table,
            caption,
            csv,
            sig_digits,
        } => *s += &table_html(table, caption, csv.as_deref(), *sig_digits),
        Block::KeyFacts(facts) => {
            *s += "<div class=\"facts\">";
            for f in facts {
                *s += &format!(
                    "<div class=\"fact\"><div class=\"l\">{}</div><div class=\"v\">{}</div><div class=\"d\">{}</div></div>",
                    escape(&f.label),
                    escape(&f.value),
                    escape(&f.detail)
                );
            }
            *s += "</div>\n";
        }
        Block::FigureRow(figs) => {
            *s += "<div class=\"figrow\">";
            for (src, caption) in figs {
                *s += &figure_html(src, caption);
            }
            *s += "</div>\n";
        }
        Block::Details { summary, blocks } => {
            *s += &format!("<details><summary>{}</summary>\n", escape(summary));
            for b in blocks {
                block_html(s, b);
            }
            *s += "</details>\n";
        }
        Block::Pre(t) => *s += &format!("<pre>{}</pre>\n", escape(t)),
        Block::Note(t) => *s += &format!("<p class=\"note\">{}</p>\n", escape(t)),
    }
}

fn figure_html(src: &str, caption: &str) -> String {
    format!(
        "<figure><a href=\"{0}\"><img src=\"{0}\" alt=\"{1}\"></a><figcaption>{1}</figcaption></figure>\n",
        escape(src),
        escape(caption)
    )
}

/// A machine-friendly column name as a page shows it: words spaced and the
/// unit suffix in brackets (`speed_kmh` → `speed [km/h]`, `peak_kn` →
/// `peak [kN]`, `dlsc_percent` → `dlsc [%]`). A name without a known unit
/// suffix only loses its underscores.
pub fn display_header(h: &str) -> String {
    // Longest suffixes first.
    const UNITS: &[(&str, &str)] = &[
        ("_kn_per_m", "kN/m"),
        ("_n_per_m", "N/m"),
        ("_m3_per_s", "m³/s"),
        ("_percent_points", "percentage points"),
        ("_percent", "%"),
        ("_deg", "°"),
        ("_kmh", "km/h"),
        ("_kn", "kN"),
        ("_mpa", "MPa"),
        ("_pa", "Pa"),
        ("_mm", "mm"),
        ("_hz", "Hz"),
        ("_kg", "kg"),
        ("_l", "L"),
        ("_m", "m"),
        ("_s", "s"),
        ("_n", "N"),
    ];
    // A difference of two percentages is in percentage points.
    if let Some(stem) = h
        .strip_suffix("_percent")
        .filter(|s| s.contains("_minus_") || s.starts_with("difference"))
    {
        return format!("{} [percentage points]", stem.replace('_', " "));
    }
    for (suffix, unit) in UNITS {
        if let Some(stem) = h.strip_suffix(suffix).filter(|s| !s.is_empty()) {
            return format!("{} [{unit}]", stem.replace('_', " "));
        }
    }
    h.replace('_', " ")
}

/// Every `src` and `href` target in a rendered page that is a relative file
/// path (not an in-page anchor), in order of appearance.
pub fn referenced_files(html: &str) -> Vec<String> {
    let mut out = Vec::new();
    for attr in ["src=\"", "href=\""] {
        let mut rest = html;
        while let Some(i) = rest.find(attr) {
            rest = &rest[i + attr.len()..];
            if let Some(j) = rest.find('"') {
                let target = &rest[..j];
                if !target.starts_with('#') && !target.contains("://") {
                    out.push(target.replace("&amp;", "&"));
                }
                rest = &rest[j..];
            }
        }
    }
    out.sort();
    out.dedup();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_escaped_sections_and_lists_their_files() {
        let mut t = Table::new(["design", "peak_kn"]).unwrap();
        t.push_row(vec![Cell::Text("d = 10 mm".into()), Cell::Num(62.27)])
            .unwrap();
        let page = Page {
            title: "A <b> study".into(),
            subtitle: "v0".into(),
            sections: vec![Section {
                id: "bump".into(),
                title: "Bump & peaks".into(),
                blocks: vec![
                    Block::Figure {
                        src: "bump/fig.svg".into(),
                        caption: "Figure".into(),
                    },
                    Block::Table {
                        table: t,
                        caption: "Peaks".into(),
                        csv: Some("tables/peaks.csv".into()),
                        sig_digits: 4,
                    },
                    Block::Note("paper: 64.6 kN".into()),
                ],
            }],
        };
        let html = render_html(&page);
        assert!(html.contains("<title>A &lt;b&gt; study</title>"));
        assert!(html.contains("Bump &amp; peaks"));
        assert!(html.contains("<td class=\"n\">62.27</td>"));
        assert_eq!(
            referenced_files(&html),
            vec!["bump/fig.svg".to_string(), "tables/peaks.csv".to_string()]
        );
    }

    /// Reference: the unit suffixes hps's CSV columns use, written out.
    #[test]
    fn column_names_show_their_units() {
        for (csv, shown) in [
            ("speed_kmh", "speed [km/h]"),
            ("peak_kn", "peak [kN]"),
            ("spectral_dlsc_percent", "spectral dlsc [%]"),
            ("gain_percent_points", "gain [percentage points]"),
            (
                "spectral_minus_paper_percent",
                "spectral minus paper [percentage points]",
            ),
            ("gas_stiffness_kn_per_m", "gas stiffness [kN/m]"),
            ("G22_mag_n_per_m", "G22 mag [N/m]"),
            ("peak_time_s", "peak time [s]"),
            ("natural_frequency_hz", "natural frequency [Hz]"),
            ("max_reynolds", "max reynolds"),
            ("design", "design"),
        ] {
            assert_eq!(display_header(csv), shown);
        }
    }

    #[test]
    fn highlighted_cells_details_and_key_facts_render() {
        let mut t = Table::new(["design", "difference_kn"]).unwrap();
        for (d, v) in [("a", 1.0), ("b", -3.5), ("c", 2.0)] {
            t.push_row(vec![Cell::Text(d.into()), Cell::Num(v)])
                .unwrap();
        }
        t.highlight("difference_kn", 2.0).unwrap();
        assert!(t.highlight("nope", 1.0).is_err());
        let page = Page {
            title: "t".into(),
            subtitle: String::new(),
            sections: vec![Section {
                id: "s".into(),
                title: "S".into(),
                blocks: vec![
                    Block::KeyFacts(vec![KeyFact {
                        label: "DLSC".into(),
                        value: "5.3 %".into(),
                        detail: "at 90 km/h".into(),
                    }]),
                    Block::Details {
                        summary: "Parameters".into(),
                        blocks: vec![Block::Table {
                            table: t,
                            caption: "Peaks".into(),
                            csv: None,
                            sig_digits: 3,
                        }],
                    },
                ],
            }],
        };
        let html = render_html(&page);
        // Only |−3.5| > 2 is marked (2.0 is not beyond the threshold).
        assert_eq!(html.matches("class=\"n hi\"").count(), 1);
        assert!(html.contains("<td class=\"n hi\">-3.50</td>"), "{html}");
        assert!(html.contains("difference [kN] beyond ±2 highlighted"));
        assert!(html.contains("<details><summary>Parameters</summary>"));
        assert!(html.contains("<div class=\"v\">5.3 %</div>"));
    }
}
