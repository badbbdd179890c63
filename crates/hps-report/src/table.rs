//! Tables of numbers and text, rendered as CSV or as aligned terminal text.

use crate::error::{ReportError, Result};

/// One table cell.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// A number in the unit its column header names.
    Num(f64),
    /// Free text (a design name, a status).
    Text(String),
}

impl From<f64> for Cell {
    fn from(v: f64) -> Self {
        Cell::Num(v)
    }
}

impl From<&str> for Cell {
    fn from(s: &str) -> Self {
        Cell::Text(s.to_owned())
    }
}

impl From<String> for Cell {
    fn from(s: String) -> Self {
        Cell::Text(s)
    }
}

/// A rectangular table whose headers carry units, e.g. `freq_hz`, `G22_mag_n_per_m`.
///
/// Headers are non-empty and unique and every row has one cell per header:
/// both are checked on construction, so rendering cannot fail.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    headers: Vec<String>,
    rows: Vec<Vec<Cell>>,
    /// Columns whose cells are marked on the HTML page where `|value|`
    /// exceeds the threshold (in the column's unit); CSV and text ignore it.
    highlights: Vec<(usize, f64)>,
}

impl Table {
    /// An empty table with these column headers.
    pub fn new<S: Into<String>>(headers: impl IntoIterator<Item = S>) -> Result<Self> {
        let headers: Vec<String> = headers.into_iter().map(Into::into).collect();
        if headers.is_empty() {
            return Err(ReportError::BadHeader {
                header: String::new(),
                reason: "a table needs at least one column",
            });
        }
        for (i, h) in headers.iter().enumerate() {
            if h.trim().is_empty() {
                return Err(ReportError::BadHeader {
                    header: h.clone(),
                    reason: "headers must not be blank",
                });
            }
            if headers[..i].contains(h) {
                return Err(ReportError::BadHeader {
                    header: h.clone(),
                    reason: "headers must be unique",
                });
            }
        }
        Ok(Table {
            headers,
            rows: Vec::new(),
            highlights: Vec::new(),
        })
    }

    /// Marks, on the HTML page, the cells of `column` whose magnitude exceeds
    /// `threshold` (the column's unit), e.g. a difference to the paper.
    pub fn highlight(&mut self, column: &str, threshold: f64) -> Result<()> {
        let c = self
            .headers
            .iter()
            .position(|h| h == column)
            .ok_or_else(|| ReportError::BadHeader {
                header: column.to_string(),
                reason: "no such column to highlight",
            })?;
        self.highlights.push((c, threshold));
        Ok(())
    }

    /// `(column, threshold)` of every highlight.
    pub fn highlights(&self) -> &[(usize, f64)] {
        &self.highlights
    }

    /// Appends a row; it must have one cell per column.
    pub fn push_row(&mut self, row: Vec<Cell>) -> Result<()> {
        if row.len() != self.headers.len() {
            return Err(ReportError::RowLength {
                row: self.rows.len(),
                expected: self.headers.len(),
                found: row.len(),
            });
        }
        self.rows.push(row);
        Ok(())
    }

    /// Appends a row of numbers.
    pub fn push_numbers(&mut self, row: &[f64]) -> Result<()> {
        self.push_row(row.iter().map(|&v| Cell::Num(v)).collect())
    }

    /// Column headers.
    pub fn headers(&self) -> &[String] {
        &self.headers
    }

    /// Rows, in insertion order.
    pub fn rows(&self) -> &[Vec<Cell>] {
        &self.rows
    }
}

/// Formats a number for CSV: the shortest text that parses back to the same `f64`.
///
/// Positional (`{}`) for zero and `1e-4 <= |v| < 1e15`, exponent form (`{:e}`,
/// e.g. `1.5e-7`, `2e20`) otherwise; `NaN`, `inf`, `-inf` for non-finite values.
/// The same value always gives the same bytes.
pub fn format_csv_number(v: f64) -> String {
    let mut s = String::new();
    push_csv_number(&mut s, v);
    s
}

/// Appends `v` as [`format_csv_number`] writes it (no allocation; for
/// streamed CSV rows).
pub fn push_csv_number(out: &mut String, v: f64) {
    use std::fmt::Write;
    let a = v.abs();
    if v == 0.0 || (1e-4..1e15).contains(&a) || !v.is_finite() {
        write!(out, "{v}").expect("writing to a String");
    } else {
        write!(out, "{v:e}").expect("writing to a String");
    }
}

/// Renders the table as CSV (RFC 4180 quoting, `\n` line ends, header line first).
///
/// Numbers use [`format_csv_number`]; text containing a comma, quote or line
/// break is quoted, with quotes doubled.
pub fn csv(table: &Table) -> String {
    let mut out = String::new();
    let line = |out: &mut String, cells: &mut dyn Iterator<Item = String>| {
        let fields: Vec<String> = cells.collect();
        out.push_str(&fields.join(","));
        out.push('\n');
    };
    line(&mut out, &mut table.headers.iter().map(|h| csv_field(h)));
    for row in &table.rows {
        line(
            &mut out,
            &mut row.iter().map(|c| match c {
                Cell::Num(v) => format_csv_number(*v),
                Cell::Text(s) => csv_field(s),
            }),
        );
    }
    out
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

/// Formats a number to `sig` significant digits (clamped to 1..=17), like C's
/// `%#.*g`: positional when the decimal exponent is in `-4..sig`, else
/// `1.23e5` style; trailing zeros are kept so a column reads evenly.
pub fn format_sig(v: f64, sig: usize) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".to_owned();
    }
    let sig = sig.clamp(1, 17);
    let sci = format!("{:.*e}", sig - 1, v);
    let (mantissa, exp) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    if (-4..sig as i32).contains(&exp) {
        let decimals = (sig as i32 - 1 - exp).max(0) as usize;
        format!("{v:.decimals$}")
    } else {
        format!("{mantissa}e{exp}")
    }
}

/// Renders the table for a terminal: columns separated by two spaces, a dashed
/// rule under the headers, numbers to `sig_digits` significant digits
/// ([`format_sig`]) and right-aligned, text left-aligned. A column holding only
/// numbers has its header right-aligned too. Widths count characters.
pub fn aligned_text(table: &Table, sig_digits: usize) -> String {
    let cells: Vec<Vec<String>> = table
        .rows
        .iter()
        .map(|row| {
            row.iter()
                .map(|c| match c {
                    Cell::Num(v) => format_sig(*v, sig_digits),
                    Cell::Text(s) => s.replace(['\n', '\r'], " "),
                })
                .collect()
        })
        .collect();
    let ncol = table.headers.len();
    let numeric: Vec<bool> = (0..ncol)
        .map(|j| table.rows.iter().all(|r| matches!(r[j], Cell::Num(_))))
        .collect();
    let width: Vec<usize> = (0..ncol)
        .map(|j| {
            std::iter::once(&table.headers[j])
                .chain(cells.iter().map(|r| &r[j]))
                .map(|s| s.chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    let pad = |s: &str, j: usize, right: bool| {
        let fill = " ".repeat(width[j] - s.chars().count());
        if right {
            format!("{fill}{s}")
        } else {
            format!("{s}{fill}")
        }
    };
    let mut out = String::new();
    let mut push_line = |fields: Vec<String>| {
        out.push_str(fields.join("  ").trim_end());
        out.push('\n');
    };
    push_line(
        (0..ncol)
            .map(|j| pad(&table.headers[j], j, numeric[j]))
            .collect(),
    );
    push_line((0..ncol).map(|j| "-".repeat(width[j])).collect());
    for (row, texts) in table.rows.iter().zip(&cells) {
        push_line(
            (0..ncol)
                .map(|j| pad(&texts[j], j, matches!(row[j], Cell::Num(_))))
                .collect(),
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sig_digits_switch_to_exponent_like_printf_g() {
        // Expected strings are C printf("%#.4g") of the same values.
        let cases = [
            (1234.5678, "1235."),
            (0.000123456, "0.0001235"),
            (1.0e-5, "1.000e-5"),
            (123456.0, "1.235e5"),
            (9.99996, "10.00"),
            (-2.5, "-2.500"),
        ];
        for (v, want) in cases {
            let want = want.trim_end_matches('.');
            assert_eq!(format_sig(v, 4), want, "value {v}");
        }
    }

    #[test]
    fn csv_numbers_round_trip() {
        for v in [
            0.1,
            1.0 / 3.0,
            6.02214076e23,
            -1.5e-7,
            12345.678,
            1e15,
            9.999e14,
        ] {
            let s = format_csv_number(v);
            assert_eq!(s.parse::<f64>().unwrap(), v, "{s}");
        }
        assert_eq!(format_csv_number(2e20), "2e20");
        assert_eq!(format_csv_number(0.25), "0.25");
    }
}
