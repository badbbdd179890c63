//! A state space read from JSON for `hps frf --state-space`: hps's own
//! `linearise --json` document (its `state_space` object: `A…E` and named,
//! unit-carrying `states`, `inputs`, `outputs`), or a plain object with
//! `A, B, C, D` (row-major arrays of rows), optional `E` and optional
//! `state_names`, `input_names`, `output_names`. The shapes follow from the
//! matrices (`n` rows of `A`, `m` columns of `B`, `p` rows of `C`); every
//! error names the field, what it holds and the shape expected.

use anyhow::{bail, Context, Result};
use faer::Mat;
use hps_lti::{Signal, StateSpace};
use serde_json::{Map, Value};

/// Largest number of inputs or outputs `frf --state-space` draws (one Bode
/// figure and four CSV columns per pair).
pub const MAX_SIGNALS: usize = 10;

/// Parses the JSON `text` (from `source`, for messages) into a checked
/// state space.
pub fn parse_state_space(text: &str) -> Result<StateSpace> {
    let doc: Value = serde_json::from_str(text).context("not valid JSON")?;
    let Some(obj) = doc.as_object() else {
        bail!("expected a JSON object with A, B, C, D (or hps's linearise --json document)");
    };
    // hps's own export keeps the matrices under `state_space`.
    let (ss, prefix) = match obj.get("state_space") {
        Some(Value::Object(o)) => (o, "state_space."),
        Some(_) => bail!("state_space: expected an object with A, B, C, D"),
        None => (obj, ""),
    };
    let field = |k: &str| format!("{prefix}{k}");
    let a = matrix(ss, &field("A"), "A")?;
    let n = a.len();
    check_shape(&a, &field("A"), n, n, "n x n, n = the number of rows of A")?;
    let b = matrix(ss, &field("B"), "B")?;
    let m = b.first().map_or(0, Vec::len);
    check_shape(&b, &field("B"), n, m, "n x m, n from A")?;
    let c = matrix(ss, &field("C"), "C")?;
    let p = c.len();
    check_shape(&c, &field("C"), p, n, "p x n, n from A")?;
    let d = matrix(ss, &field("D"), "D")?;
    check_shape(&d, &field("D"), p, m, "p x m, p from C and m from B")?;
    let e = match ss.get("E") {
        None | Some(Value::Null) => None,
        Some(_) => {
            let e = matrix(ss, &field("E"), "E")?;
            check_shape(&e, &field("E"), p, m, "p x m, like D")?;
            Some(e)
        }
    };
    if n == 0 || m == 0 || p == 0 {
        bail!(
            "{}: the system has {n} states, {m} inputs and {p} outputs; expected at least one of each",
            field("A, B, C")
        );
    }
    if m > MAX_SIGNALS || p > MAX_SIGNALS {
        bail!(
            "{}: {p} outputs x {m} inputs; expected at most {MAX_SIGNALS} of each (one figure per pair)",
            field("B, C")
        );
    }
    let states = signals(ss, prefix, "states", "state_names", n, "x")?;
    let inputs = signals(ss, prefix, "inputs", "input_names", m, "u")?;
    let outputs = signals(ss, prefix, "outputs", "output_names", p, "y")?;
    let mat = |rows: &[Vec<f64>], cols: usize| Mat::from_fn(rows.len(), cols, |i, j| rows[i][j]);
    Ok(StateSpace::new(
        mat(&a, n),
        mat(&b, m),
        mat(&c, n),
        mat(&d, m),
        e.as_deref().map(|e| mat(e, m)),
        states,
        inputs,
        outputs,
    )?)
}

/// A state space from row-major matrices (the Python front end's numpy
/// arrays): `a` n x n, `b` n x m, `c` p x n, `d` and `e` (if any) p x m;
/// signals `x1…`, `u1…`, `y1…` without units. A wrong length names the
/// matrix and the shape expected; a non-finite entry its matrix and place.
#[allow(clippy::too_many_arguments)]
pub fn from_row_major(
    n: usize,
    m: usize,
    p: usize,
    a: &[f64],
    b: &[f64],
    c: &[f64],
    d: &[f64],
    e: Option<&[f64]>,
) -> Result<StateSpace> {
    let mat = |name: &str, x: &[f64], r: usize, cols: usize| -> Result<Mat<f64>> {
        if x.len() != r * cols {
            bail!(
                "{name} has {} entries; expected {r} x {cols} = {} (A n x n, B n x m, C p x n, D and E p x m)",
                x.len(),
                r * cols
            );
        }
        Ok(Mat::from_fn(r, cols, |i, j| x[i * cols + j]))
    };
    let names = |stem: &str, k: usize| -> Vec<Signal> {
        (1..=k)
            .map(|i| Signal::new(format!("{stem}{i}"), "", ""))
            .collect()
    };
    Ok(StateSpace::new(
        mat("A", a, n, n)?,
        mat("B", b, n, m)?,
        mat("C", c, p, n)?,
        mat("D", d, p, m)?,
        e.map(|e| mat("E", e, p, m)).transpose()?,
        names("x", n),
        names("u", m),
        names("y", p),
    )?)
}

/// The array of rows at `key`, each entry a finite number.
fn matrix(obj: &Map<String, Value>, field: &str, key: &str) -> Result<Vec<Vec<f64>>> {
    let Some(v) = obj.get(key) else {
        bail!("{field} is missing: expected a matrix (an array of rows of numbers)");
    };
    let Some(rows) = v.as_array() else {
        bail!(
            "{field}: expected an array of rows of numbers, found {}",
            kind(v)
        );
    };
    rows.iter()
        .enumerate()
        .map(|(i, r)| {
            let Some(r) = r.as_array() else {
                bail!(
                    "{field}[{i}]: expected a row (an array of numbers), found {}",
                    kind(r)
                );
            };
            r.iter()
                .enumerate()
                .map(|(j, x)| match x.as_f64() {
                    Some(x) if x.is_finite() => Ok(x),
                    _ => bail!("{field}[{i}][{j}] = {x}: expected a finite number"),
                })
                .collect()
        })
        .collect()
}

fn check_shape(rows: &[Vec<f64>], field: &str, r: usize, c: usize, rule: &str) -> Result<()> {
    if rows.len() != r {
        bail!("{field} has {} rows; expected {r} ({rule})", rows.len());
    }
    if let Some((i, row)) = rows.iter().enumerate().find(|(_, row)| row.len() != c) {
        bail!(
            "{field}[{i}] has {} entries; expected {c} ({rule}: {r} x {c})",
            row.len()
        );
    }
    Ok(())
}

/// The signals of hps's export (`key`: objects with name, unit,
/// description), or the plain form's names (`names_key`), or `x1…xn`.
fn signals(
    obj: &Map<String, Value>,
    prefix: &str,
    key: &str,
    names_key: &str,
    len: usize,
    stem: &str,
) -> Result<Vec<Signal>> {
    let (field, list) = match (obj.get(key), obj.get(names_key)) {
        (Some(v), _) => (format!("{prefix}{key}"), v),
        (None, Some(v)) => (format!("{prefix}{names_key}"), v),
        (None, None) => {
            return Ok((1..=len)
                .map(|k| Signal::new(format!("{stem}{k}"), "", ""))
                .collect())
        }
    };
    let Some(items) = list.as_array() else {
        bail!(
            "{field}: expected an array of {len} names, found {}",
            kind(list)
        );
    };
    if items.len() != len {
        bail!(
            "{field} has {} entries; expected {len} (one per {})",
            items.len(),
            match stem {
                "x" => "row of A",
                "u" => "column of B",
                _ => "row of C",
            }
        );
    }
    items
        .iter()
        .enumerate()
        .map(|(k, it)| {
            let text = |v: Option<&Value>| v.and_then(Value::as_str).map(str::to_string);
            match it {
                Value::String(s) => Ok(Signal::new(s.clone(), "", "")),
                Value::Object(o) => match text(o.get("name")) {
                    Some(name) => Ok(Signal::new(
                        name,
                        text(o.get("unit")).unwrap_or_default(),
                        text(o.get("description")).unwrap_or_default(),
                    )),
                    None => bail!("{field}[{k}].name: expected a string"),
                },
                _ => bail!(
                    "{field}[{k}]: expected a name (a string), found {}",
                    kind(it)
                ),
            }
        })
        .collect()
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // References: the shapes of ẋ = Ax + Bu, y = Cx + Du + E u̇ (n x n,
    // n x m, p x n, p x m), read off the matrices given.
    #[test]
    fn a_plain_system_gets_default_names_and_its_shapes() {
        let ss = parse_state_space(
            r#"{"A": [[0, 1], [-4, -0.4]], "B": [[0], [1]], "C": [[1, 0]], "D": [[0]],
                "output_names": ["x"]}"#,
        )
        .unwrap();
        assert_eq!((ss.n_states(), ss.n_inputs(), ss.n_outputs()), (2, 1, 1));
        assert_eq!(ss.states()[1].name, "x2");
        assert_eq!(ss.inputs()[0].name, "u1");
        assert_eq!(ss.outputs()[0].name, "x");
        assert_eq!(ss.a()[(1, 0)], -4.0);
    }

    #[test]
    fn bad_matrices_name_the_field_and_the_expected_shape() {
        let check = |text: &str, needles: &[&str]| {
            let e = format!("{:#}", parse_state_space(text).unwrap_err());
            for n in needles {
                assert!(e.contains(n), "expected `{n}` in {e}");
            }
        };
        let ok_b = r#""B": [[0], [1]], "C": [[1, 0]], "D": [[0]]"#;
        check(
            &format!(r#"{{"A": [[0, 1], [-4]], {ok_b}}}"#),
            &["A[1] has 1 entries; expected 2", "n x n"],
        );
        check(
            r#"{"A": [[0, 1], [-4, 0]], "B": [[0], [1]], "C": [[1, 0, 0]], "D": [[0]]}"#,
            &["C[0] has 3 entries; expected 2", "p x n"],
        );
        check(
            r#"{"A": [[0, 1], [-4, 0]], "B": [[0], [1]], "C": [[1, 0]], "D": [[0, 1]]}"#,
            &["D[0] has 2 entries; expected 1", "p x m"],
        );
        check(
            &format!(r#"{{"A": [[0, "x"], [-4, 0]], {ok_b}}}"#),
            &["A[0][1] = \"x\": expected a finite number"],
        );
        check(
            r#"{"A": [[0, 1], [-4, 0]], "C": [[1, 0]], "D": [[0]]}"#,
            &["B is missing"],
        );
        check(
            &format!(r#"{{"A": [[0, 1], [-4, 0]], {ok_b}, "E": [[0], [0]]}}"#),
            &["E has 2 rows; expected 1", "like D"],
        );
        check(
            &format!(r#"{{"A": [[0, 1], [-4, 0]], {ok_b}, "state_names": ["a"]}}"#),
            &["state_names has 1 entries; expected 2"],
        );
        check(r#"{"state_space": {"A": [[1e999]]}}"#, &["not valid JSON"]);
    }
}
