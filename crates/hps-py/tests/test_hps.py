"""The Python package against the command line and against python-control.

Reference of each test: the `hps` binary's own JSON/CSV output for the same
inputs (the CLI is the specified behaviour; README "Commands"), or
python-control's independent frequency-response evaluation of the exported
matrices. Where Python and the CLI run the same computation the numbers
must be bit-identical (the CLI's JSON and CSV print shortest round-trip
decimals, so parsing them gives the very f64 values).
"""

import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import hps
from conftest import FIXTURE, ROOT

FIX = "fixtures/saglam2016.json"  # as the CLI is given it, from the repository root


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    data = np.array([[float(x) for x in r] for r in body])
    return {h: data[:, k] for k, h in enumerate(header)}


# ---------------------------------------------------------------- Vehicle


def test_vehicle_round_trips_and_keeps_every_value_of_the_file():
    v = hps.Vehicle.from_file(FIXTURE)
    # Reference: the file itself, parsed by Python's json. Every value it
    # gives appears unchanged at the same path of to_json().
    original = json.loads(FIXTURE.read_text())
    exported = json.loads(v.to_json())

    def walk(a, b, path):
        if isinstance(a, dict):
            for k, x in a.items():
                assert k in b, f"{path}.{k} missing from to_json()"
                walk(x, b[k], f"{path}.{k}")
        elif isinstance(a, list):
            assert len(a) == len(b), path
            for i, (x, y) in enumerate(zip(a, b)):
                walk(x, y, f"{path}[{i}]")
        else:
            assert a == b, f"{path}: {a!r} != {b!r}"

    walk(original, exported, "")
    again = hps.Vehicle.from_json(v.to_json())
    assert again.to_json() == v.to_json()
    assert v.name == original["name"]


# ---------------------------------------------------------------- linearise


@pytest.mark.parametrize(
    "kwargs, flags",
    [
        (dict(conductor_diameter_mm=20), ["--conductor-diameter-mm", "20"]),
        (dict(unconnected=True, valve="tangent"), ["--unconnected", "--valve", "tangent"]),
        (
            dict(valve="harmonic:0.1", all_outputs=True, conductor_dynamics="inertance"),
            ["--valve", "harmonic:0.1", "--all-outputs", "--conductor-dynamics", "inertance"],
        ),
    ],
)
def test_linearise_equals_the_cli_json_bit_for_bit(cli_json, kwargs, flags):
    ref = cli_json("linearise", FIX, "--json", *flags)  # reference: hps linearise --json
    ss = hps.Vehicle.from_file(FIXTURE).linearise(**kwargs)
    assert ss.json == ref
    r = ref["state_space"]
    for name in "ABCDE":
        expected = np.array(r[name], dtype=float)
        got = getattr(ss, name)
        assert got.shape == expected.shape, name
        assert np.array_equal(got, expected), name  # bit-identical
    assert ss.state_names == [s["name"] for s in r["states"]]
    assert ss.input_names == [s["name"] for s in r["inputs"]]
    assert ss.output_names == [s["name"] for s in r["outputs"]]
    # The modal table: the JSON's modes, as columns.
    assert ss.modes.rows() == ref["modes"]
    assert len(ss.modes) == len(ref["modes"])
    assert ss.modes.labels == [m["label"] for m in ref["modes"]]
    assert np.array_equal(ss.modes.frequency_hz, [m["natural_frequency_hz"] for m in ref["modes"]])
    assert np.array_equal(ss.modes.damping_ratio, [m["damping_ratio"] for m in ref["modes"]])


def test_modal_table_columns_match_the_eigenvalues_and_print_as_a_table(vehicle):
    modes = vehicle.linearise(conductor_diameter_mm=20).modes
    assert isinstance(modes, hps.ModalTable)
    # Reference: the definitions f_n = |lambda| / (2 pi), zeta = -Re(lambda) / |lambda|
    # applied to the table's own eigenvalues (independent of hps's columns).
    lam = modes.eigenvalue
    np.testing.assert_allclose(modes.frequency_hz, np.abs(lam) / (2 * np.pi), rtol=1e-12)
    np.testing.assert_allclose(modes.damping_ratio, -lam.real / np.abs(lam), rtol=1e-12, atol=1e-15)
    text = repr(modes)
    lines = text.splitlines()
    assert lines[0].split() == ["mode", "frequency_hz", "damping_ratio"]
    assert len(lines) == len(modes) + 1
    for line, label, f in zip(lines[1:], modes.labels, modes.frequency_hz):
        assert line.startswith(label)
        assert abs(float(line.split()[-2]) - f) <= 5e-5  # printed to 4 decimals


# ---------------------------------------------------------------- optimise


@pytest.mark.parametrize(
    "kwargs, flags",
    [
        (dict(speeds_kmh=[80]), ["--speeds-kmh", "80"]),
        (
            dict(speeds_kmh=[70, 90], pareto=3, schedule=True, band_cycles_per_m=(0.01, 0.4)),
            ["--speeds-kmh", "70,90", "--pareto", "3", "--schedule", "--band", "0.01,0.4"],
        ),
        (
            dict(weight=0.3, speeds_kmh=[60], bounds_mm=(8, 30), worst=True, conductor_friction="all-regime"),
            ["--weight", "0.3", "--speeds-kmh", "60", "--bounds-mm", "8,30", "--worst", "--conductor-friction", "all-regime"],
        ),
    ],
)
def test_optimise_equals_the_cli_json(cli_json, tmp_path, vehicle, kwargs, flags):
    # Reference: hps optimise --json with the same flags (the same library
    # function, so the same numbers: the JSON's shortest round-trip decimals).
    ref = cli_json("optimise", FIX, "--json", "--out", str(tmp_path / "opt"), *flags)
    got = vehicle.optimise(**kwargs)
    assert got == ref
    assert (got["front"] is None) == ("pareto" not in kwargs)
    assert (got["schedule"] is None) == ("schedule" not in kwargs)


def test_optimise_takes_the_coherence_as_the_cli(cli_json, tmp_path, vehicle):
    full_fix = "fixtures/saglam2016-full.json"
    flags = ["--speeds-kmh", "80", "--bounds-mm", "15,25", "--coherence", "one"]
    ref = cli_json("optimise", full_fix, "--json", "--out", str(tmp_path / "opt"), *flags)
    full = hps.Vehicle.from_file(ROOT / full_fix)
    got = full.optimise(speeds_kmh=[80], bounds_mm=(15, 25), coherence="one")
    assert got == ref  # reference: hps optimise --coherence one --json
    # Limit case (MODEL.md 6): on identical tracks the full vehicle's
    # conductors are sized as the half vehicle's, to 10 um.
    half = vehicle.optimise(speeds_kmh=[80], bounds_mm=(15, 25))
    assert abs(got["weighted"]["x"][0] - half["weighted"]["x"][0]) <= 1e-5
    with pytest.raises(hps.HpsError, match="coherence"):
        vehicle.optimise(speeds_kmh=[80], coherence="isotropic")


def test_to_control_matches_python_controls_own_frequency_response(vehicle):
    control = pytest.importorskip("control")
    ss = vehicle.linearise(conductor_diameter_mm=20)
    assert not np.any(ss.E)  # the fixture's tyres are undamped (E = 0)
    sys_ = ss.to_control()
    assert list(sys_.state_labels) == ss.state_names
    assert list(sys_.input_labels) == ss.input_names
    assert list(sys_.output_labels) == ss.output_names
    f = np.logspace(-1, np.log10(30.0), 200)
    # Reference: python-control's evaluation of the same (A, B, C, D).
    ref = control.frequency_response(sys_, 2 * np.pi * f, squeeze=False).complex
    got = vehicle.frf(f, conductor_diameter_mm=20)
    assert got.shape == ref.shape == (3, 3, len(f))
    # Two methods (hps: modal/Hessenberg; python-control: its own solve) on a
    # matrix with condition ~1e6: agree to 1e-9 of the largest gain.
    scale = np.abs(ref).max()
    assert np.abs(got - ref).max() <= 1e-9 * scale


# ---------------------------------------------------------------- state-space FRF


MSD = dict(m=2.0, c=1.5, k=200.0)  # kg, N s/m, N/m


def _msd():
    m, c, k = MSD["m"], MSD["c"], MSD["k"]
    A = np.array([[0.0, 1.0], [-k / m, -c / m]])
    return A, np.array([[0.0], [1.0 / m]]), np.array([[1.0, 0.0]]), np.array([[0.0]])


def test_state_space_frf_matches_the_mass_spring_damper_closed_form():
    A, B, C, D = _msd()
    f = np.logspace(-1, 2, 500)
    w = 2 * np.pi * f
    g = hps.state_space_frf(A, B, C, D, f)
    # Reference: G(jw) = 1 / (k - m w^2 + j c w), the closed form.
    ref = 1.0 / (MSD["k"] - MSD["m"] * w**2 + 1j * MSD["c"] * w)
    assert g.shape == (1, 1, len(f))
    np.testing.assert_allclose(g[0, 0], ref, rtol=1e-10, atol=0)
    # A derivative feedthrough adds jw E (y = C x + D u + E du/dt).
    g_e = hps.state_space_frf(A, B, C, D, f, E=np.array([[0.5]]))
    np.testing.assert_allclose(g_e[0, 0], ref + 0.5j * w, rtol=1e-10, atol=0)


def test_state_space_frf_equals_the_cli_state_space_csv(cli, tmp_path):
    A, B, C, D = _msd()
    path = tmp_path / "msd.json"
    path.write_text(json.dumps(dict(A=A.tolist(), B=B.tolist(), C=C.tolist(), D=D.tolist())))
    cli("frf", "--state-space", str(path), "--out", str(tmp_path / "out"))
    ref = read_csv(tmp_path / "out" / "frf.csv")  # reference: hps frf --state-space
    g = hps.state_space_frf(A, B, C, D, ref["freq_hz"])
    # The same evaluator; the frequencies go through Hz and back (1 ulp of w),
    # so equal to 1e-12 rather than bit for bit.
    np.testing.assert_allclose(g[0, 0].real, ref["G11_re"], rtol=0, atol=1e-12 * np.abs(g).max())
    np.testing.assert_allclose(g[0, 0].imag, ref["G11_im"], rtol=0, atol=1e-12 * np.abs(g).max())


def test_a_state_spaces_frf_equals_the_vehicles(vehicle):
    # Reference: Vehicle.frf (the exact model of the design; with the paper's
    # quasi-steady conductors the same state space as linearise's).
    f = np.logspace(-1, np.log10(30.0), 300)
    ss = vehicle.linearise(conductor_diameter_mm=20)
    got = ss.frf(f)
    ref = vehicle.frf(f, conductor_diameter_mm=20)
    assert got.output_names == ref.output_names and got.input_names == ref.input_names
    assert np.abs(got - ref).max() <= 1e-9 * np.abs(ref).max()


@pytest.mark.parametrize(
    "mats, needle",
    [
        (lambda A, B, C, D: (A, B, np.ones((1, 3)), D), "C has 3 entries; expected 1 x 2"),
        (lambda A, B, C, D: (A, B, C, np.array([[np.nan]])), "matrix D has a non-finite entry at (0, 0)"),
        (lambda A, B, C, D: (A, B.ravel(), C, D), "B: expected a 2-D matrix"),
    ],
)
def test_bad_state_space_matrices_raise_hps_error_naming_the_matrix(mats, needle):
    with pytest.raises(hps.HpsError) as e:
        hps.state_space_frf(*mats(*_msd()), [1.0, 2.0])
    assert needle in str(e.value)


# ---------------------------------------------------------------- frf


@pytest.mark.parametrize("design, kwargs", [("20", dict(conductor_diameter_mm=20)), ("unconnected", dict(unconnected=True))])
def test_frf_equals_the_cli_csv(cli, tmp_path, design, kwargs):
    cli("frf", FIX, "--designs", design, "--points", "60", "--out", tmp_path)
    stem = "d20mm" if design == "20" else "unconnected"
    ref = read_csv(tmp_path / f"frf_{stem}.csv")  # reference: hps frf's CSV
    f = ref["freq_hz"]
    g = hps.Vehicle.from_file(FIXTURE).frf(f, **kwargs)
    assert g.shape == (3, 3, len(f))
    axles = [a["name"] for a in json.loads(FIXTURE.read_text())["axles"]]
    assert g.output_names == [f"F_t_{a}" for a in axles]
    assert g.input_names == [f"z_r_{a}" for a in axles]
    for i in range(3):
        for j in range(3):
            name = f"G{i + 1}{j + 1}"
            # Same computation, but the CLI's grid is in rad/s and its CSV
            # prints Hz: 2*pi*f may differ from the CLI's omega by an ulp, so
            # 1e-12 relative to the largest gain, not bit-identical.
            scale = np.abs(ref[f"{name}_mag_n_per_m"]).max()
            assert np.abs(g[i, j].real - ref[f"{name}_re_n_per_m"]).max() <= 1e-12 * scale
            assert np.abs(g[i, j].imag - ref[f"{name}_im_n_per_m"]).max() <= 1e-12 * scale


# ---------------------------------------------------------------- simulate


def test_simulate_bump_equals_the_cli_csv_bit_for_bit(cli, tmp_path, vehicle):
    cli("simulate", "bump", FIX, "--conductor-diameter-mm", "20", "--speed-kmh", "8", "--out", tmp_path)
    ref = read_csv(tmp_path / "bump.csv")  # reference: hps simulate bump's CSV
    got = vehicle.simulate_bump(speed_kmh=8, conductor_diameter_mm=20)
    assert list(got) == list(ref)
    assert list(got)[:3] == ["time_s", "z_r_F_m", "F_t_F_n"]
    for k in ref:
        assert np.array_equal(got[k], ref[k]), k


def test_simulate_road_equals_the_cli_csv_bit_for_bit(cli, tmp_path, vehicle):
    cli(
        "simulate", "road", FIX, "--unconnected", "--class", "B", "--speed-kmh", "60",
        "--seed", "7", "--distance-m", "200", "--band-cycles-per-m", "0.02,0.4",
        "--sample-rate-hz", "100", "--out", tmp_path,
    )
    ref = read_csv(tmp_path / "road.csv")  # reference: hps simulate road's CSV
    got = vehicle.simulate_road(
        60, road_class="B", seed=7, distance_m=200, band_cycles_per_m=(0.02, 0.4),
        unconnected=True, sample_rate_hz=100,
    )
    assert list(got) == list(ref)
    for k in ref:
        assert np.array_equal(got[k], ref[k]), k


def test_the_full_vehicles_one_sided_bump_and_two_track_road_equal_the_cli(cli, tmp_path, vehicle):
    full_fix = "fixtures/saglam2016-full.json"
    full = hps.Vehicle.from_file(ROOT / full_fix)
    cli("simulate", "bump", full_fix, "--side", "left", "--out", tmp_path / "b")
    ref = read_csv(tmp_path / "b" / "bump.csv")  # reference: hps simulate bump --side left
    got = full.simulate_bump(side="left")
    assert list(got) == list(ref)
    for k in ref:
        assert np.array_equal(got[k], ref[k]), k
    # Limit case: the right wheels' road stays flat, the left ones reach 0.1 m.
    assert np.max(np.abs(got["z_r_MR_m"])) == 0.0 and abs(np.max(got["z_r_ML_m"]) - 0.1) < 1e-3
    cli("simulate", "road", full_fix, "--speed-kmh", "60", "--distance-m", "100", "--coherence", "one",
        "--out", tmp_path / "r")
    ref = read_csv(tmp_path / "r" / "road.csv")
    got = full.simulate_road(60, distance_m=100, coherence="one")
    for k in ref:
        assert np.array_equal(got[k], ref[k]), k
    # Identical tracks: left and right road heights are equal.
    assert np.array_equal(got["z_r_ML_m"], got["z_r_MR_m"])
    with pytest.raises(hps.HpsError, match="half vehicle"):
        vehicle.simulate_bump(side="left")
    with pytest.raises(hps.HpsError, match="--side"):
        full.simulate_bump(side="middle")


# ---------------------------------------------------------------- tables


def test_table2_equals_the_cli_json(cli, tmp_path, vehicle):
    out = tmp_path / "t2.json"
    cli("table2", FIX, "--designs", "30,unconnected", "--json", out)
    ref = json.loads(out.read_text())  # reference: hps table2 --json
    assert vehicle.table2(designs=[30, "unconnected"]) == ref


def test_table3_equals_the_cli_json(cli, tmp_path, vehicle):
    spectral = tmp_path / "t3s.json"
    cli("table3", FIX, "--designs", "10,unconnected", "--speeds-kmh", "60,90", "--spectral-only", "--json", spectral)
    ref = json.loads(spectral.read_text())  # reference: hps table3 --json
    assert vehicle.table3(designs=[10, "unconnected"], speeds_kmh=[60, 90], spectral_only=True) == ref

    timed = tmp_path / "t3t.json"
    cli("table3", FIX, "--designs", "20", "--speeds-kmh", "80", "--distance-m", "150", "--seed", "5", "--json", timed)
    ref = json.loads(timed.read_text())
    got = vehicle.table3(designs="20", speeds_kmh=[80], distance_m=150, seed=5)
    assert got == ref
    assert got["cells"][0]["time_domain_dlsc_percent"] is not None

    # The full vehicle on identical tracks: the half vehicle's spectral DLSC
    # (the special case of MODEL.md 6), to 1e-9.
    full = hps.Vehicle.from_file(ROOT / "fixtures" / "saglam2016-full.json")
    t = full.table3(designs="20", speeds_kmh=[90], spectral_only=True, coherence="one")
    h = vehicle.table3(designs="20", speeds_kmh=[90], spectral_only=True)
    a, b = t["cells"][0]["spectral_dlsc_percent"], h["cells"][0]["spectral_dlsc_percent"]
    assert abs(a - b) <= 1e-9 * b
    with pytest.raises(hps.HpsError, match="coherence"):
        vehicle.table3(designs="20", speeds_kmh=[90], spectral_only=True, coherence="isotropic")


# ---------------------------------------------------------------- report


def test_report_writes_the_cli_report_byte_for_byte(cli, tmp_path):
    a, b = tmp_path / "cli", tmp_path / "py"
    cli("report", FIX, "--out", a, "--spectral-only")  # reference: hps report
    n = hps.report(FIX, b, spectral_only=True)  # FIX relative: run from the root
    files_a = sorted(p.relative_to(a) for p in a.rglob("*") if p.is_file())
    files_b = sorted(p.relative_to(b) for p in b.rglob("*") if p.is_file())
    assert files_a == files_b
    assert n == len(files_a)
    for rel in files_a:
        assert (a / rel).read_bytes() == (b / rel).read_bytes(), rel


def test_report_options_follow_the_vehicles_layout_as_the_cli(cli, tmp_path):
    full = "fixtures/saglam2016-full.json"
    # --compare is for a full-layout vehicle; --spectral-only for a half one.
    for args, kwargs, needle in [
        ((FIX, "--compare", full), dict(vehicle=FIX, compare=full), "--compare applies"),
        ((full, "--spectral-only"), dict(vehicle=full, spectral_only=True), "apply to a half-layout"),
    ]:
        err = _cli_error(cli, "report", *args, "--out", tmp_path / "cli")
        assert needle in err
        with pytest.raises(hps.HpsError, match=needle):
            hps.report(out=tmp_path / "py", **kwargs)
        assert not (tmp_path / "py").exists() and not (tmp_path / "cli").exists()


# ---------------------------------------------------------------- errors


def _cli_error(cli, *args):
    p = cli(*args, check=False)
    assert p.returncode != 0
    return p.stderr


def test_a_negative_static_load_names_field_value_and_unit_as_the_cli(cli, tmp_path):
    doc = json.loads(FIXTURE.read_text())
    doc["axles"][0]["static_load_kg"] = -3500.0
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc, indent=2))
    with pytest.raises(hps.HpsError) as e:
        hps.Vehicle.from_json(bad.read_text())
    msg = str(e.value)
    assert "axles[0].static_load_kg" in msg and "-3500" in msg and "kg" in msg
    # Reference: the CLI's message for the same file ("caused by: ..." line).
    stderr = _cli_error(cli, "linearise", bad)
    cause = [l.strip() for l in stderr.splitlines() if "caused by:" in l][-1]
    assert cause.removeprefix("caused by: ") in msg
    # from_file says which file, as the CLI does.
    with pytest.raises(hps.HpsError, match=r"invalid vehicle file .*bad\.json"):
        hps.Vehicle.from_file(bad)
    assert isinstance(e.value, ValueError)


@pytest.mark.parametrize(
    "call, flags, needle",
    [
        (lambda v: v.linearise(valve="harmonic:99"), ["--valve", "harmonic:99"], "invalid value 'harmonic:99' for '--valve"),
        (lambda v: v.linearise(valve="harmonic:99"), ["--valve", "harmonic:99"], "harmonic = 99: expected a number from 0 to 10 m/s"),
        (lambda v: v.linearise(valve="wobbly"), ["--valve", "wobbly"], "invalid value 'wobbly' for '--valve"),
        (lambda v: v.optimise(weight=1.5), None, "--weight = 1.5: expected a number from 0 to 1"),
        (lambda v: v.optimise(weight=0.5, pareto=5), None, "--weight cannot be used with --pareto"),
        (lambda v: v.optimise(bounds_mm=(40, 5)), None, "expected lo,hi with 0 < lo < hi, in mm"),
        (lambda v: v.table3(road_class="Q"), None, "invalid value 'Q' for '--class'"),
        (lambda v: v.linearise(conductor_diameter_mm=500), None, "--conductor-diameter-mm = 500: expected a number from 0.1 to 200 mm"),
        (lambda v: v.linearise(conductor_friction="turbulent"), None, "--conductor-friction `turbulent`: expected one of laminar, all-regime"),
        (lambda v: v.table3(designs=[20, 20.0000000001]), None, "repeats"),
        (lambda v: v.simulate_bump(height_m=2.0), None, "--height-m = 2: expected a number from 0.001 to 0.5 m"),
        (lambda v: v.frf([5.0, 1.0]), None, "freqs_hz"),
    ],
)
def test_bad_options_raise_hps_error_with_the_cli_message(cli, vehicle, call, flags, needle):
    with pytest.raises(hps.HpsError) as e:
        call(vehicle)
    assert needle in str(e.value)
    if flags is not None:
        # The same message as the CLI's for the same flag value.
        assert needle in _cli_error(cli, "linearise", FIX, *flags)


def test_a_panic_becomes_hps_error_and_the_interpreter_lives_on():
    # In a child interpreter, so that a crash would show as its exit status.
    code = (
        "import hps, hps._hps as n\n"
        "try:\n    n._panic_for_test()\n"
        "except hps.HpsError as e:\n    print('caught:', e)\n"
        "print('alive')\n"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "caught: internal error in hps" in p.stdout
    assert "deliberate panic" in p.stdout
    assert p.stdout.strip().endswith("alive")
