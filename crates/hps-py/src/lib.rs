//! `hps._hps`: the native module of the Python package `hps`. Glue only:
//! every function takes the vehicle as validated JSON text and the options
//! as plain values, calls the same building functions of the `hps` library
//! as the CLI (so the numbers are the CLI's), and returns text (JSON) or
//! raw little arrays (`bytes` of native-endian f64) that the Python layer
//! (`python/hps/__init__.py`) turns into numpy arrays and Python objects.
//!
//! Errors come back as `hps.HpsError` (a `ValueError`) carrying the CLI's
//! message, its cause chain joined by `: `. No panic crosses the boundary:
//! each call runs under `catch_unwind`, and a panic is an `HpsError` too.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

use anyhow::Result;
use hps::args::{parse_flag, BandArg, BoundsMm, Designs, SpeedsKmh, ValveArg};
use hps::design::DesignArgs;
use hps::{frf_cmd, io, linearise_cmd, optimise_cmd, report_cmd, simulate_cmd, tables_cmd};
use hps_model::{Model, Vehicle};
use hps_road::{AxleInputs, RoadProfile};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyBytes;

create_exception!(
    hps,
    HpsError,
    PyValueError,
    "Bad input or a failed computation in hps; the message names the field or \
     option, the value and the unit, as the command line does."
);

/// Runs `f` without holding the GIL (other Python threads go on during a
/// long study), turning its error or its panic into an `HpsError`.
fn call<T: Send>(py: Python<'_>, f: impl FnOnce() -> Result<T> + Send) -> PyResult<T> {
    match py.detach(|| catch_unwind(AssertUnwindSafe(f))) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(HpsError::new_err(format!("{e:#}"))),
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(HpsError::new_err(format!(
                "internal error in hps (please report it): {what}"
            )))
        }
    }
}

fn vehicle(json: &str) -> Result<Vehicle> {
    io::parse_vehicle(json)
}

/// The design options as the Python layer passes them: conductor diameter
/// (mm), unconnected, conductor friction and dynamics names (the CLI's
/// design flags, `DesignArgs`).
type Design = (Option<f64>, bool, Option<String>, Option<String>);

/// The vehicle of `json` with the design options applied.
fn designed(json: &str, design: &Design) -> Result<Vehicle> {
    let (diameter_mm, unconnected, friction, dynamics) = design;
    DesignArgs::from_values(
        *diameter_mm,
        *unconnected,
        friction.as_deref(),
        dynamics.as_deref(),
    )?
    .apply(&vehicle(json)?)
}

fn f64_bytes<'py>(py: Python<'py>, values: &[f64]) -> Bound<'py, PyBytes> {
    let mut raw = Vec::with_capacity(values.len() * 8);
    for v in values {
        raw.extend_from_slice(&v.to_ne_bytes());
    }
    PyBytes::new(py, &raw)
}

/// Validates vehicle JSON; returns it in hps's canonical form.
/// `--coherence` given as text (`None`: not given), resolved for vehicle `v`
/// as the CLI resolves the flag.
fn coherence_flag(
    text: Option<&str>,
    v: &hps_model::Vehicle,
) -> anyhow::Result<Option<hps_road::Coherence>> {
    let arg = text
        .map(|c| parse_flag::<hps::args::CoherenceArg>("--coherence", c))
        .transpose()?;
    hps::args::CoherenceArg::resolve(arg.as_ref(), v)
}

#[pyfunction]
fn vehicle_from_json(py: Python<'_>, text: &str) -> PyResult<String> {
    call(py, || Ok(vehicle(text)?.to_json_string()))
}

/// Reads and validates a vehicle file; returns its canonical JSON.
#[pyfunction]
fn vehicle_from_file(py: Python<'_>, path: &str) -> PyResult<String> {
    call(py, || {
        Ok(io::read_vehicle(Path::new(path))?.to_json_string())
    })
}

/// `hps linearise --json` of the vehicle: the JSON text.
#[pyfunction]
fn linearise(
    py: Python<'_>,
    vehicle: &str,
    design: Design,
    valve: &str,
    all_outputs: bool,
) -> PyResult<String> {
    call(py, || {
        let v = designed(vehicle, &design)?;
        linearise_cmd::Linearised::new(v, parse_flag::<ValveArg>("--valve", valve)?, all_outputs)?
            .export_json()
    })
}

/// The tyre-force FRF at `freqs_hz`: (bytes of complex128 `[output, input,
/// frequency]`, outputs, inputs, output names, input names, method, valve).
type FrfRaw<'py> = (
    Bound<'py, PyBytes>,
    usize,
    usize,
    Vec<String>,
    Vec<String>,
    String,
    String,
);

/// A response as `FrfRaw`'s parts: complex values `[output, input,
/// frequency]` as interleaved re, im, then the shape, names and method.
fn response_raw(
    r: &hps_frf::FrequencyResponse,
) -> (Vec<f64>, usize, usize, Vec<String>, Vec<String>, String) {
    let (p, m) = (r.outputs().len(), r.inputs().len());
    let mut values = Vec::with_capacity(2 * p * m * r.omega().len());
    for i in 0..p {
        for j in 0..m {
            for g in r.get(i, j) {
                values.extend([g.re, g.im]);
            }
        }
    }
    let names = |s: &[hps_lti::Signal]| s.iter().map(|x| x.name.clone()).collect::<Vec<_>>();
    (
        values,
        p,
        m,
        names(r.outputs()),
        names(r.inputs()),
        r.method().name().to_string(),
    )
}

fn grid_of(freqs_hz: Vec<f64>) -> Result<hps_frf::FrequencyGrid> {
    hps_frf::FrequencyGrid::from_hz(freqs_hz).map_err(|e| anyhow::anyhow!("freqs_hz: {e}"))
}

#[pyfunction]
fn frf<'py>(
    py: Python<'py>,
    vehicle: &str,
    freqs_hz: Vec<f64>,
    design: Design,
    valve: &str,
) -> PyResult<FrfRaw<'py>> {
    let ((values, p, m, outs, ins, method), valve) = call(py, || {
        let v = designed(vehicle, &design)?;
        let dm = frf_cmd::DesignModel::new(&v, v.name.clone(), parse_flag("--valve", valve)?)?;
        let r = dm.sweep(&grid_of(freqs_hz)?)?;
        Ok((response_raw(&r), dm.valve))
    })?;
    Ok((f64_bytes(py, &values), p, m, outs, ins, method, valve))
}

fn f64s(raw: &[u8]) -> Vec<f64> {
    raw.chunks_exact(8)
        .map(|c| f64::from_ne_bytes(c.try_into().expect("8 bytes")))
        .collect()
}

/// The FRF of a state space given as row-major native-endian f64 `bytes`
/// (`a` n x n, `b` n x m, `c` p x n, `d` and `e` p x m) at `freqs_hz`: the
/// evaluator of `hps frf --state-space`. Returns `FrfRaw` (valve empty).
#[pyfunction]
#[pyo3(signature = (n, m, p, a, b, c, d, e, freqs_hz))]
fn state_space_frf<'py>(
    py: Python<'py>,
    n: usize,
    m: usize,
    p: usize,
    a: &[u8],
    b: &[u8],
    c: &[u8],
    d: &[u8],
    e: Option<&[u8]>,
    freqs_hz: Vec<f64>,
) -> PyResult<FrfRaw<'py>> {
    let (a, b, c, d, e) = (f64s(a), f64s(b), f64s(c), f64s(d), e.map(f64s));
    let (values, p, m, outs, ins, method) = call(py, || {
        let ss = hps::ss_file::from_row_major(n, m, p, &a, &b, &c, &d, e.as_deref())?;
        let r = frf_cmd::sweep_state_space(&ss, &grid_of(freqs_hz)?)?;
        Ok(response_raw(&r))
    })?;
    Ok((
        f64_bytes(py, &values),
        p,
        m,
        outs,
        ins,
        method,
        String::new(),
    ))
}

/// Runs the vehicle with its design over the inputs `setup` builds (and
/// their end time); returns the CSV's column names and the rows as
/// row-major f64 bytes.
fn simulated<'py, R: RoadProfile>(
    py: Python<'py>,
    vehicle: &str,
    design: &Design,
    rtol: f64,
    sample_rate_hz: f64,
    setup: impl FnOnce(&Model) -> Result<(AxleInputs<R>, f64)> + Send,
) -> PyResult<(Vec<String>, Bound<'py, PyBytes>)> {
    let h = call(py, || {
        let model = Model::new(&designed(vehicle, design)?)?;
        let s = simulate_cmd::sim_settings(rtol, sample_rate_hz)?;
        let (inputs, t_end) = setup(&model)?;
        simulate_cmd::run_history(&model, &inputs, t_end, &s)
    })?;
    Ok((h.headers, f64_bytes(py, &h.values)))
}

/// `hps simulate bump`'s histories: (columns, row-major f64 bytes).
#[pyfunction]
fn simulate_bump<'py>(
    py: Python<'py>,
    vehicle: &str,
    design: Design,
    rtol: f64,
    sample_rate_hz: f64,
    speed_kmh: f64,
    height_m: f64,
    length_m: f64,
    side: &str,
) -> PyResult<(Vec<String>, Bound<'py, PyBytes>)> {
    simulated(py, vehicle, &design, rtol, sample_rate_hz, |model| {
        simulate_cmd::bump_inputs(
            model,
            speed_kmh,
            height_m,
            length_m,
            parse_flag("--side", side)?,
        )
    })
}

/// `hps simulate road`'s histories on a synthetic ISO 8608 road.
#[pyfunction]
fn simulate_road<'py>(
    py: Python<'py>,
    vehicle: &str,
    design: Design,
    rtol: f64,
    sample_rate_hz: f64,
    speed_kmh: f64,
    class: &str,
    band: &str,
    seed: u64,
    distance_m: f64,
    coherence: Option<&str>,
) -> PyResult<(Vec<String>, Bound<'py, PyBytes>)> {
    simulated(py, vehicle, &design, rtol, sample_rate_hz, |model| {
        let spec = hps_road::RandomRoadSpec {
            class: parse_flag("--class", class)?,
            band: parse_flag::<BandArg>("--band-cycles-per-m", band)?.0,
            length: distance_m,
            seed,
        };
        let coherence = coherence_flag(coherence, &model.vehicle)?;
        simulate_cmd::road_inputs(model, &spec, speed_kmh, coherence.as_ref())
    })
}

/// `hps table2 --json`: the JSON text.
#[pyfunction]
fn table2(py: Python<'_>, vehicle: &str, designs: &str, design: Design) -> PyResult<String> {
    call(py, || {
        let v = designed(vehicle, &design)?;
        let t = hps_study::table2(
            &v,
            &parse_flag::<Designs>("--designs", designs)?.0,
            &Default::default(),
        )?;
        io::json_text(&t)
    })
}

/// `hps table3 --json`: the JSON text.
#[pyfunction]
fn table3(
    py: Python<'_>,
    vehicle: &str,
    designs: &str,
    design: Design,
    class: &str,
    band: &str,
    speeds_kmh: &str,
    seed: u64,
    distance_m: f64,
    spectral_only: bool,
    coherence: Option<&str>,
) -> PyResult<String> {
    call(py, || {
        let v = designed(vehicle, &design)?;
        let settings = tables_cmd::table3_settings(
            parse_flag("--class", class)?,
            parse_flag::<BandArg>("--band", band)?.0,
            &parse_flag::<SpeedsKmh>("--speeds-kmh", speeds_kmh)?.0,
            seed,
            distance_m,
            spectral_only,
            coherence_flag(coherence, &v)?,
        )?;
        let t = hps_study::table3(
            &v,
            &parse_flag::<Designs>("--designs", designs)?.0,
            &settings,
        )?;
        io::json_text(&t)
    })
}

/// `hps optimise --json`: the JSON text. The options are the CLI's flags
/// (`weight` and `pareto` exclude each other; neither: weight 0.5), with
/// the same range checks and the same library function.
#[pyfunction]
fn optimise(
    py: Python<'_>,
    vehicle: &str,
    friction: Option<&str>,
    dynamics: Option<&str>,
    weight: Option<f64>,
    pareto: Option<usize>,
    schedule: bool,
    class: &str,
    band: &str,
    speeds_kmh: &str,
    bounds_mm: &str,
    worst: bool,
    no_reynolds_limit: bool,
    coherence: Option<&str>,
) -> PyResult<String> {
    call(py, || {
        use hps::design::{in_range, lim};
        if weight.is_some() && pareto.is_some() {
            anyhow::bail!("--weight cannot be used with --pareto");
        }
        if let Some(w) = weight {
            in_range("--weight", w, lim::WEIGHT)?;
        }
        if let Some(n) = pareto {
            let (lo, hi, unit) = lim::PARETO;
            if !(lo..=hi).contains(&n) {
                anyhow::bail!("--pareto = {n}: expected a number from {lo} to {hi} {unit}");
            }
        }
        let law = hps::design::ConductorLawArgs::from_names(friction, dynamics)?;
        let v = law.apply(&self::vehicle(vehicle)?);
        let s = optimise_cmd::settings(
            parse_flag("--class", class)?,
            parse_flag::<BandArg>("--band", band)?.0,
            &parse_flag::<SpeedsKmh>("--speeds-kmh", speeds_kmh)?.0,
            parse_flag::<BoundsMm>("--bounds-mm", bounds_mm)?.0,
            worst,
            !no_reynolds_limit && optimise_cmd::laminar(&v),
            coherence_flag(coherence, &v)?,
        );
        let drivers = optimise_cmd::Drivers::from_flags(weight, pareto, schedule);
        io::json_text(&optimise_cmd::compute(&v, &s, drivers, &|_| {})?)
    })
}

/// `hps report`: writes the folder `out` (replaced as a whole, as the CLI
/// does); returns the number of files.
#[pyfunction]
fn report(
    py: Python<'_>,
    vehicle: &str,
    source: &str,
    out: &str,
    spectral_only: bool,
    friction: Option<&str>,
    dynamics: Option<&str>,
    designs: Option<&str>,
    compare: Option<&str>,
) -> PyResult<usize> {
    call(py, || {
        let out = Path::new(out);
        io::check_folder_target(out)?;
        let law = hps::design::ConductorLawArgs::from_names(friction, dynamics)?;
        let bar = hps::progress::Bar::new(0, 2);
        let designs = designs
            .map(|d| parse_flag::<Designs>("--designs", d))
            .transpose()?;
        let compare = compare
            .map(|p| io::read_vehicle(Path::new(p)).map(|v| (v, p)))
            .transpose()?;
        let built = report_cmd::build_study(
            &self::vehicle(vehicle)?,
            source,
            compare.as_ref().map(|(v, p)| (v, *p)),
            spectral_only,
            law,
            designs.as_ref().map(|d| d.0.as_slice()),
            &bar,
        );
        bar.finish();
        report_cmd::write(out, built?)
    })
}

/// Raises a Rust panic inside `call` (tests only: shows that a panic
/// arrives as `HpsError` and the interpreter lives on).
#[pyfunction]
fn _panic_for_test(py: Python<'_>) -> PyResult<()> {
    call(py, || -> Result<()> {
        panic!("deliberate panic for the test")
    })
}

#[pymodule]
fn _hps(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("HpsError", m.py().get_type::<HpsError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(vehicle_from_json, m)?)?;
    m.add_function(wrap_pyfunction!(vehicle_from_file, m)?)?;
    m.add_function(wrap_pyfunction!(linearise, m)?)?;
    m.add_function(wrap_pyfunction!(frf, m)?)?;
    m.add_function(wrap_pyfunction!(state_space_frf, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_bump, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_road, m)?)?;
    m.add_function(wrap_pyfunction!(table2, m)?)?;
    m.add_function(wrap_pyfunction!(table3, m)?)?;
    m.add_function(wrap_pyfunction!(optimise, m)?)?;
    m.add_function(wrap_pyfunction!(report, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_test, m)?)?;
    Ok(())
}
