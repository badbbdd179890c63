//! CSV and aligned text tables: exact (snapshot) output, determinism, validation.

use hps_report::*;

fn frf_table() -> Table {
    let mut t = Table::new(["design", "freq_hz", "G22_mag_n_per_m", "phase_deg"]).unwrap();
    t.push_row(vec![
        "Unconnected".into(),
        0.1.into(),
        1.0e6.into(),
        (-0.5).into(),
    ])
    .unwrap();
    t.push_row(vec![
        "d = 10 mm".into(),
        1.5.into(),
        2.345678e7.into(),
        (-123.456).into(),
    ])
    .unwrap();
    t.push_row(vec![
        "d, \"special\"".into(),
        20.0.into(),
        1.0e-7.into(),
        f64::NAN.into(),
    ])
    .unwrap();
    t
}

#[test]
fn csv_matches_snapshot() {
    // Numbers: shortest round-trip, positional for 1e-4 <= |v| < 1e15 (see format_csv_number).
    let want = "\
design,freq_hz,G22_mag_n_per_m,phase_deg
Unconnected,0.1,1000000,-0.5
d = 10 mm,1.5,23456780,-123.456
\"d, \"\"special\"\"\",20,1e-7,NaN
";
    assert_eq!(csv(&frf_table()), want);
}

#[test]
fn csv_is_byte_identical_on_repeat_and_header_is_exact() {
    let a = csv(&frf_table());
    let b = csv(&frf_table());
    assert_eq!(a.as_bytes(), b.as_bytes());
    assert_eq!(
        a.lines().next(),
        Some("design,freq_hz,G22_mag_n_per_m,phase_deg")
    );
}

#[test]
fn csv_numbers_parse_back_exactly() {
    let values = [
        1.0 / 3.0,
        2.0f64.sqrt() * 1e-9,
        6.02214076e23,
        -9.87654321e14,
        1e15,
    ];
    let mut t = Table::new(["v_si"]).unwrap();
    for v in values {
        t.push_numbers(&[v]).unwrap();
    }
    let text = csv(&t);
    let back: Vec<f64> = text.lines().skip(1).map(|l| l.parse().unwrap()).collect();
    assert_eq!(back, values);
}

#[test]
fn aligned_text_matches_snapshot() {
    let want = "\
design        freq_hz  G22_mag_n_per_m  phase_deg
------------  -------  ---------------  ---------
Unconnected    0.1000          1.000e6    -0.5000
d = 10 mm       1.500          2.346e7     -123.5
d, \"special\"    20.00         1.000e-7        NaN
";
    assert_eq!(aligned_text(&frf_table(), 4), want);
}

#[test]
fn aligned_text_columns_line_up() {
    let mut t = Table::new(["name", "k_n_per_m", "c_ns_per_m"]).unwrap();
    for (n, k, c) in [
        ("a", 1.0, 12345.678),
        ("longer name", 123456.0, 0.001234),
        ("mid", -7.5, 1e-9),
    ] {
        t.push_row(vec![n.into(), k.into(), c.into()]).unwrap();
    }
    let text = aligned_text(&t, 3);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 5);
    // Right-aligned numeric columns: every line ends at the same column, and
    // the k column ends where its header ends, followed by the separator.
    let width = lines[0].chars().count();
    assert!(
        lines.iter().all(|l| l.chars().count() == width),
        "ragged right edge:\n{text}"
    );
    let k_end = lines[0].find("k_n_per_m").unwrap() + "k_n_per_m".len();
    for l in &lines[2..] {
        let last = l[..k_end].chars().last().unwrap();
        assert!(
            last.is_ascii_digit() || last == '.',
            "k column misaligned in {l:?}"
        );
        assert_eq!(&l[k_end..k_end + 2], "  ", "separator missing in {l:?}");
    }
    // Left-aligned text column: names start at column 0.
    assert!(lines[2].starts_with("a ") && lines[3].starts_with("longer name"));
    assert!(
        lines[2].ends_with("1.23e4") && lines[4].ends_with("1.00e-9"),
        "{text}"
    );
}

#[test]
fn tables_refuse_bad_headers_and_ragged_rows() {
    assert!(matches!(
        Table::new(Vec::<String>::new()),
        Err(ReportError::BadHeader { .. })
    ));
    assert!(matches!(
        Table::new(["a", " "]),
        Err(ReportError::BadHeader { .. })
    ));
    let err = Table::new(["x_m", "x_m"]).unwrap_err();
    assert!(err.to_string().contains("x_m"));
    let mut t = Table::new(["x_m", "y_m"]).unwrap();
    assert_eq!(
        t.push_numbers(&[1.0]),
        Err(ReportError::RowLength {
            row: 0,
            expected: 2,
            found: 1
        })
    );
}
