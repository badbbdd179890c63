//! Plausibility limits of the vehicle fields: every field outside its range
//! is rejected naming the field, and any perturbed vehicle either fails
//! cleanly or compiles to a model with a finite equilibrium (never a panic).

use hps_model::{Model, Vehicle, LIMITS};
use proptest::prelude::*;

const PAPER: &str = include_str!("../../../fixtures/saglam2016.json");

/// JSON pointers of the fixture's numeric fields.
const FIELDS: &[&str] = &[
    "/body/pitch_inertia_kg_m2",
    "/axles/1/position_m",
    "/axles/2/position_m",
    "/axles/0/static_load_kg",
    "/axles/1/static_load_kg",
    "/axles/0/unsprung_mass_kg",
    "/axles/2/tyre/stiffness_n_per_m",
    "/axles/1/tyre/damping_n_s_per_m",
    "/units/0/piston_area_m2",
    "/units/1/gas_volume_m3",
    "/units/0/gas_volume_m3",
    "/units/2/polytropic_index",
    "/units/0/valve/discharge_coefficient",
    "/units/1/valve/area_m2",
    "/units/2/valve/laminar_reynolds",
    "/units/0/floating_piston/mass_kg",
    "/units/1/floating_piston/friction/force_n",
    "/units/1/floating_piston/friction/smoothing_velocity_m_per_s",
    "/units/2/seal_friction/force_n",
    "/units/0/seal_friction/smoothing_velocity_m_per_s",
    "/units/0/stroke_limits_m/0",
    "/units/1/stroke_limits_m/1",
    "/conductors/0/diameter_m",
    "/conductors/0/length_m",
    "/conductors/0/minor_loss_coefficient",
    "/oil/density_kg_per_m3",
    "/oil/viscosity_pa_s",
    "/reference_road/band_cycles_per_m/0",
    "/reference_road/band_cycles_per_m/1",
    "/reference_road/speed_m_per_s",
];

/// `/axles/1/tyre/x` → `axles[1].tyre.x`.
fn field_path(pointer: &str) -> String {
    let mut out = String::new();
    for seg in pointer.trim_start_matches('/').split('/') {
        if seg.parse::<usize>().is_ok() {
            out.push_str(&format!("[{seg}]"));
        } else {
            if !out.is_empty() {
                out.push('.');
            }
            out.push_str(seg);
        }
    }
    out
}

/// The fixture with the field at `pointer` set to `value`.
fn perturbed(pointer: &str, value: f64) -> String {
    let mut v: serde_json::Value = serde_json::from_str(PAPER).unwrap();
    if pointer == "/conductors/0/minor_loss_coefficient" {
        v["conductors"][0]["minor_loss_coefficient"] = 1.5.into();
    }
    *v.pointer_mut(pointer).expect("field exists") = value.into();
    v.to_string()
}

fn value_of(pointer: &str) -> f64 {
    let v: serde_json::Value = serde_json::from_str(PAPER).unwrap();
    v.pointer(pointer).and_then(|x| x.as_f64()).unwrap_or(1.5)
}

/// The name an error gives the field at `path`: the band's two ends share one.
fn named(path: &str) -> &str {
    path.split_once("band_cycles_per_m[")
        .map_or(path, |(h, _)| &path[..h.len() + "band_cycles_per_m".len()])
}

/// Whether `path` (e.g. `axles[1].static_load_kg`) is outside its limit.
fn outside_limit(path: &str, value: f64) -> bool {
    let named = named(path);
    // `axles[1].x` → `axles[].x` (the element index only).
    let pattern = match named.split_once('[') {
        Some((head, rest)) if ["axles", "units", "conductors"].contains(&head) => {
            format!("{head}[]{}", &rest[rest.find(']').unwrap() + 1..])
        }
        _ => named.to_string(),
    };
    let limit = LIMITS
        .iter()
        .find(|l| l.field == pattern)
        .unwrap_or_else(|| panic!("no limit for {pattern}"));
    !(limit.lo..=limit.hi).contains(&value)
}

#[test]
fn the_paper_passes_with_margin() {
    // Every field of the fixture within a factor 2 of its value still passes
    // the limits (the paper's values are well inside).
    for p in FIELDS {
        for f in [0.5, 2.0] {
            let x = value_of(p) * f;
            let path = field_path(p);
            if path.contains("polytropic") || path.contains("discharge") {
                continue; // bounded by physics at 1-2 and 0-1
            }
            assert!(!outside_limit(&path, x), "{path} = {x}");
        }
    }
}

#[test]
fn each_former_defect_value_is_rejected_naming_the_field() {
    for (p, x) in [
        ("/axles/1/static_load_kg", 1e308),
        ("/units/0/piston_area_m2", 1e308),
        ("/oil/viscosity_pa_s", 1e308),
        ("/body/pitch_inertia_kg_m2", 1e-300),
        ("/units/1/gas_volume_m3", 1e-15),
        ("/conductors/0/diameter_m", 1e300),
        ("/reference_road/speed_m_per_s", 1e308),
    ] {
        let err = Vehicle::from_json_str(&perturbed(p, x))
            .expect_err(p)
            .to_string();
        assert!(err.starts_with(&field_path(p)), "{p}: {err}");
        assert!(err.contains("expected a finite value from"), "{err}");
    }
}

#[test]
fn a_cell_limit_check_names_the_element() {
    let err = Vehicle::from_json_str(&perturbed("/axles/2/tyre/stiffness_n_per_m", 1.0))
        .unwrap_err()
        .to_string();
    assert_eq!(
        err,
        "axles[2].tyre.stiffness_n_per_m = 1: expected a finite value from 1e4 to 1e8 N/m"
    );
}

fn perturbation() -> impl Strategy<Value = (usize, f64)> {
    let edges = prop_oneof![
        Just(0.0),
        Just(-1.0),
        Just(1e-300),
        Just(1e308),
        Just(-1e308),
        Just(f64::MIN_POSITIVE),
    ];
    (
        0..FIELDS.len(),
        prop_oneof![
            3 => (-30i32..30).prop_map(|k| (true, 10f64.powi(k))),
            1 => edges.prop_map(|x| (false, x)),
        ],
    )
        .prop_map(|(i, (scale, x))| {
            let base = value_of(FIELDS[i]);
            let v = if scale {
                if base == 0.0 {
                    x
                } else {
                    base * x
                }
            } else {
                x
            };
            (i, v)
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// One perturbed field: a clean error (naming the field when it is
    /// outside its limit) or a model with a finite equilibrium.
    #[test]
    fn perturbed_vehicle_errs_cleanly_or_compiles((i, x) in perturbation()) {
        let path = field_path(FIELDS[i]);
        let text = perturbed(FIELDS[i], x);
        match Vehicle::from_json_str(&text) {
            Err(e) => {
                let msg = e.to_string();
                if outside_limit(&path, x) {
                    prop_assert!(msg.contains(named(&path)), "{path} = {x}: {msg}");
                }
            }
            Ok(v) => {
                prop_assert!(!outside_limit(&path, x), "{path} = {x} accepted");
                if let Ok(m) = Model::new(&v) {
                    prop_assert!(m.body_mass.is_finite() && m.body_mass > 0.0);
                    let zeros = vec![0.0; m.axles.len()];
                    if let Ok(w) = m.internals(&m.equilibrium(), &zeros, &zeros) {
                        prop_assert!(
                            w.strut_force.iter().all(|f| f.is_finite()),
                            "{path} = {x}: {:?}",
                            w.strut_force
                        );
                    }
                }
            }
        }
    }
}

/// Names become terminal text, CSV headers and SVG text: a control
/// character (an escape sequence, a newline) or an empty or overlong name is
/// refused naming the field and showing the value escaped; ordinary Unicode
/// is kept (found by a hostile-input sweep: an escape in the vehicle name
/// reached the terminal raw).
#[test]
fn names_with_control_characters_are_refused_naming_the_field() {
    let with = |pointer: &str, name: &str| {
        let mut v: serde_json::Value = serde_json::from_str(PAPER).unwrap();
        *v.pointer_mut(pointer).expect("field exists") = name.into();
        Vehicle::from_json_str(&v.to_string())
    };
    for (pointer, field, name, shown) in [
        ("/name", "name", "truck\u{1b}[2J", "\"truck\\u{1b}[2J\""),
        ("/axles/1/name", "axles[1].name", "M\nR", "\"M\\nR\""),
        ("/units/2/name", "units[2].name", "", "\"\""),
        (
            "/conductors/0/name",
            "conductors[0].name",
            "a\tb",
            "\"a\\tb\"",
        ),
        (
            "/groups/0/name",
            "groups[0].name",
            &"x".repeat(101),
            "xxxx\"… (101",
        ),
        (
            "/axles/0/name",
            "axles[0].name",
            "front,left",
            "\"front,left\"",
        ),
        ("/axles/2/name", "axles[2].name", "R\"", "\"R\\\"\""),
        ("/name", "name", "abc\u{202e}fed", "\"abc\\u{202e}fed\""),
    ] {
        let err = with(pointer, name).unwrap_err().to_string();
        assert!(err.contains(field), "{pointer}: {err}");
        assert!(err.contains(shown), "{pointer}: expected {shown} in {err}");
        assert!(!err.contains('\u{1b}') && !err.contains('\n'), "{err:?}");
        assert!(!err.contains('\u{202e}'), "{err:?}");
    }
    // Unicode names are names: the paper's truck named in Turkish passes,
    // and the vehicle's own name (not a CSV column) may have a comma.
    assert!(with("/name", "Üç dingilli kamyon").is_ok());
    assert!(with("/name", "truck (full vehicle, diagonal)").is_ok());
}
