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
///
/// The shortest digits come from `zmij` (2–3 times faster than `std`'s
/// float formatting in the physical range, which the streamed CSV of a long
/// road run spent about a quarter of its instructions in); they are laid out
/// here as `{}` and `{:e}` lay them out (test
/// `csv_numbers_are_the_bytes_std_writes`). The one difference: where the
/// binary value lies exactly halfway between two shortest texts (values with
/// few mantissa bits, e.g. `1.3783950805664062`, exactly an `f32`), `std`
/// rounds the last digit half up and zmij half to even; both texts are
/// shortest and parse back to the same `f64`.
pub fn push_csv_number(out: &mut String, v: f64) {
    if v == 0.0 || !v.is_finite() {
        use std::fmt::Write;
        write!(out, "{v}").expect("writing to a String");
        return;
    }
    let mut buffer = zmij::Buffer::new();
    let text = buffer.format_finite(v);
    let a = v.abs();
    if (1e-4..1e15).contains(&a) {
        // zmij writes this range positionally too, integers with ".0".
        out.push_str(text.strip_suffix(".0").unwrap_or(text));
        return;
    }
    if !(1e-5..1e16).contains(&a) {
        // zmij writes these as std's `{:e}` does, but with `e+` for a
        // positive exponent.
        match text.split_once("e+") {
            Some((mantissa, exponent)) => {
                out.push_str(mantissa);
                out.push('e');
                out.push_str(exponent);
            }
            None => out.push_str(text),
        }
        return;
    }
    // Exponent form d[.ddd]e<k>, no sign for k ≥ 0, of what zmij writes
    // positionally (1e-5 ≤ |v| < 1e-4 and 1e15 ≤ |v| < 1e16).
    let (negative, digits, point) = decimal_digits(text.as_bytes());
    let mut line = [0u8; 48];
    let mut n = 0;
    let mut put = |b: u8| {
        line[n] = b;
        n += 1;
    };
    if negative {
        put(b'-');
    }
    put(digits[0]);
    if digits.len() > 1 {
        put(b'.');
        digits[1..].iter().for_each(|&d| put(d));
    }
    put(b'e');
    let k = point - 1;
    if k < 0 {
        put(b'-');
    }
    let k = k.unsigned_abs();
    for div in [100, 10, 1] {
        if k >= div || div == 1 {
            put(b'0' + (k / div % 10) as u8);
        }
    }
    out.push_str(std::str::from_utf8(&line[..n]).expect("ASCII digits"));
}

/// The sign, significant digits (no leading or trailing zeros, at least one)
/// and decimal point position of a finite non-zero number as `zmij` writes it
/// (`0.00005`, `1000000000000000.0`, `1e-7`, `1.5e+16`): the value is
/// `0.d1d2… × 10^point`.
fn decimal_digits(text: &[u8]) -> (bool, Digits, i32) {
    let negative = text[0] == b'-';
    let mut digits = Digits::default();
    let mut point = 0i32;
    let mut before_point = true;
    let mut i = usize::from(negative);
    while i < text.len() {
        match text[i] {
            b'.' => before_point = false,
            b'e' => break,
            d => {
                if d == b'0' && digits.len == 0 {
                    // A leading zero: after the point it moves the point left.
                    if !before_point {
                        point -= 1;
                    }
                } else {
                    digits.bytes[digits.len] = d;
                    digits.len += 1;
                    if before_point {
                        point += 1;
                    }
                }
            }
        }
        i += 1;
    }
    // The exponent, if any, moves the point.
    if i < text.len() {
        let exponent = std::str::from_utf8(&text[i + 1..])
            .ok()
            .and_then(|e| e.parse::<i32>().ok())
            .expect("zmij writes an integer exponent");
        point += exponent;
    }
    while digits.len > 1 && digits.bytes[digits.len - 1] == b'0' {
        digits.len -= 1;
    }
    (negative, digits, point)
}

/// The significant digits of an `f64`'s shortest text: at most 17, or a
/// positional integer part of up to 17 digits (zmij's `1e15 ≤ |v| < 1e16`).
#[derive(Default)]
struct Digits {
    bytes: [u8; 24],
    len: usize,
}

impl std::ops::Deref for Digits {
    type Target = [u8];
    fn deref(&self) -> &[u8] {
        &self.bytes[..self.len]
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

    /// Reference: `std`'s own `{}` / `{:e}` of the same value, the format the
    /// CSV had before zmij, over a million random bit patterns (every
    /// exponent), random values in the physical range of a history, values
    /// with few mantissa bits (dyadic fractions, `f32`s widened, where ties
    /// are common), every power of ten's neighbours and the edges of the
    /// positional and exponent ranges. The bytes are the same except at an
    /// exact tie, which is checked exactly: the value's full decimal
    /// expansion (`{:.1100e}`, exact for every `f64`) is our text's digits
    /// followed by a 5, our last digit even and std's one more.
    #[test]
    fn csv_numbers_are_the_bytes_std_writes() {
        fn std_text(v: f64) -> String {
            let a = v.abs();
            if v == 0.0 || (1e-4..1e15).contains(&a) || !v.is_finite() {
                format!("{v}")
            } else {
                format!("{v:e}")
            }
        }
        /// Significant digits of a decimal text (sign, point, exponent and
        /// leading or trailing zeros dropped).
        fn significant(text: &str) -> String {
            let mantissa = text.split(['e', 'E']).next().unwrap_or("");
            let digits: String = mantissa.chars().filter(char::is_ascii_digit).collect();
            digits
                .trim_start_matches('0')
                .trim_end_matches('0')
                .to_string()
        }
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut values = vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            1e-4,
            0.99999e-4,
            1e-5,
            0.99999e-5,
            1e15,
            9.99999e14,
            1e16,
            9.99999e15,
            1e22,
            1e23,
            5e-324,
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
            0.1,
            0.3,
            123456789012345.6,
            1.3783950805664062,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for k in -320..=308 {
            let p = format!("1e{k}").parse::<f64>().expect("a power of ten");
            for d in -3i64..=3 {
                values.push(f64::from_bits((p.to_bits() as i64 + d) as u64));
            }
        }
        for _ in 0..1_000_000 {
            values.push(f64::from_bits(next()));
            // Uniform mantissa, exponent over 1e-12 .. 1e8 (strokes to Pa).
            let u = (next() >> 11) as f64 / (1u64 << 53) as f64;
            let e = (next() % 20) as i32 - 12;
            values.push((u - 0.5) * 10f64.powi(e));
        }
        for _ in 0..200_000 {
            values.push(f32::from_bits(next() as u32) as f64);
            let k = [10, 12, 16, 20, 24][(next() % 5) as usize];
            let e = (next() % 60) as i32 - 30;
            values.push((next() >> 40) as f64 / 2f64.powi(k) * 10f64.powi(e / 10));
        }
        let mut out = String::new();
        let mut ties = 0;
        for v in values {
            out.clear();
            push_csv_number(&mut out, v);
            let reference = std_text(v);
            if out == reference {
                continue;
            }
            let (ours, theirs) = (significant(&out), significant(&reference));
            let exact = significant(&format!("{v:.1100e}"));
            let (last, stem) = (ours.as_bytes()[ours.len() - 1], &ours[..ours.len() - 1]);
            assert!(
                v.is_finite()
                    && out.parse::<f64>() == Ok(v)
                    && exact == format!("{ours}5")
                    && last % 2 == 0
                    && theirs == format!("{stem}{}", (last + 1) as char),
                "bits {:#x}: {out} against std's {reference} (exact {exact})",
                v.to_bits()
            );
            ties += 1;
        }
        // Ties are values with few mantissa bits: 4372 of these 2.4 million
        // at the time of writing, nearly all among the f32s and dyadic
        // fractions.
        assert!(ties > 0 && ties < 100_000, "{ties} ties");
    }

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
