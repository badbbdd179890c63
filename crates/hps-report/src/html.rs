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
    /// Preformatted text (e.g. a terminal table).
    Pre(String),
    /// A highlighted remark: where hps differs from the paper, or a warning.
    Note(String),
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
.note{background:#fff6e0;border-left:4px solid #e0a000;padding:.5em .8em;margin:.8em 0}\
pre{background:#f7f7f7;padding:.6em;overflow-x:auto;font-size:.85em}";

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
    s += "</caption><thead><tr>";
    for h in t.headers() {
        s += &format!("<th>{}</th>", escape(h));
    }
    s += "</tr></thead><tbody>";
    for row in t.rows() {
        s += "<tr>";
        for c in row {
            match c {
                Cell::Num(v) => {
                    s += &format!("<td class=\"n\">{}</td>", escape(&format_sig(*v, sig)))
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
            match b {
                Block::Paragraph(p) => s += &format!("<p>{}</p>\n", escape(p)),
                Block::List(items) => {
                    s += "<ul>";
                    for i in items {
                        s += &format!("<li>{}</li>", escape(i));
                    }
                    s += "</ul>\n";
                }
                Block::Figure { src, caption } => {
                    s += &format!(
                        "<figure><a href=\"{0}\"><img src=\"{0}\" alt=\"{1}\"></a><figcaption>{1}</figcaption></figure>\n",
                        escape(src),
                        escape(caption)
                    )
                }
                Block::Table { table, caption, csv, sig_digits } => s += &table_html(table, caption, csv.as_deref(), *sig_digits),
                Block::Pre(t) => s += &format!("<pre>{}</pre>\n", escape(t)),
                Block::Note(t) => s += &format!("<p class=\"note\">{}</p>\n", escape(t)),
            }
        }
        s += "</section>\n";
    }
    s + "</body></html>\n"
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
}
