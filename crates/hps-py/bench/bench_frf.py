"""Frequency responses side by side, in one run: hps (the CLI's
``frf --state-space`` and the Python ``state_space_frf``) against
python-control's ``frequency_response`` and a numpy eigendecomposition
(diagonalise A once, then a rational sum per frequency), on the same
systems: the paper's truck (d = 20 mm, stochastic valves) and random stable
systems with n = 100 and 1000 states, 3 inputs x 3 outputs, 10 000
frequencies. Checks that all agree, then prints a Markdown table
(BENCHMARKS.md has the one measured last).

    python crates/hps-py/bench/bench_frf.py [--hps-bin target/release/hps] [--quick]

python-control (without slycot) solves (jwI - A) x = B at every
frequency; at n = 1000 that is timed on a subsample and scaled to 10 000
frequencies (marked "est."). The CLI's time is the whole command: process
start, JSON parsing, its own grid (the 10 000-point log grid plus points
near lightly damped poles), evaluation, verification and writing the CSV
and the SVGs.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import hps

ROOT = Path(__file__).resolve().parents[3]
FREQS = 10_000


def random_stable(n: int, inputs: int, outputs: int, seed: int):
    """The hps-frf bench's construction (crates/hps-frf/tests/common):
    uniform entries scaled so that the spectrum fills a unit disc, shifted
    to centre -1.5 (stable), B, C, D uniform in [-1, 1]."""
    rng = np.random.default_rng(seed)
    u = lambda *shape: rng.uniform(-1.0, 1.0, shape)  # noqa: E731
    a = np.sqrt(3.0 / n) * u(n, n) - 1.5 * np.eye(n)
    return a, u(n, inputs), u(outputs, n), u(outputs, inputs)


def timed(f, repeat: int = 1):
    """(best wall time in s, last result)."""
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t0)
    return best, out


def eig_frf(a, b, c, d, w):
    """numpy's approach: A = V diag(l) V^-1 once, then
    G(jw) = (C V) diag(1 / (jw - l)) (V^-1 B) + D. Returns (setup s, total s, G)."""
    t0 = time.perf_counter()
    lam, v = np.linalg.eig(a)
    cv = c @ v
    vib = np.linalg.solve(v, b.astype(complex))
    setup = time.perf_counter() - t0
    g = np.empty((c.shape[0], b.shape[1], len(w)), dtype=complex)
    for k0 in range(0, len(w), 500):
        r = 1.0 / (1j * w[k0 : k0 + 500, None] - lam[None, :])  # f x n
        g[:, :, k0 : k0 + 500] = np.einsum("pk,fk,km->pmf", cv, r, vib, optimize=True)
    g += d[:, :, None]
    return setup, time.perf_counter() - t0, g


def control_frf(a, b, c, d, w, subsample: int | None):
    import control

    sys_ = control.ss(a, b, c, d)
    idx = np.arange(len(w)) if subsample is None else np.linspace(0, len(w) - 1, subsample).astype(int)
    t, r = timed(lambda: control.frequency_response(sys_, w[idx], squeeze=False).complex)
    return t * len(w) / len(idx), idx, r


def cli_frf(hps_bin: Path, a, b, c, d, f_lo, f_hi, tmp: Path):
    path = tmp / f"ss_{a.shape[0]}.json"
    path.write_text(json.dumps(dict(A=a.tolist(), B=b.tolist(), C=c.tolist(), D=d.tolist())))
    out = tmp / f"out_{a.shape[0]}"
    cmd = [str(hps_bin), "frf", "--state-space", str(path), "--from-hz", repr(f_lo), "--to-hz", repr(f_hi),
           "--points", str(FREQS), "--out", str(out)]
    t, p = timed(lambda: subprocess.run(cmd, capture_output=True, text=True))
    if p.returncode != 0:
        raise SystemExit(f"hps frf --state-space failed: {p.stderr}")
    rows = np.loadtxt(out / "frf.csv", delimiter=",", skiprows=1)
    header = (out / "frf.csv").read_text().splitlines()[0].split(",")
    pm = c.shape[0] * b.shape[1]
    g = np.empty((c.shape[0], b.shape[1], rows.shape[0]), dtype=complex)
    for k in range(pm):
        i, j = divmod(k, b.shape[1])
        assert header[1 + 4 * k].startswith(f"G{i + 1}{j + 1}_re")
        g[i, j] = rows[:, 1 + 4 * k] + 1j * rows[:, 2 + 4 * k]
    method = p.stdout.rsplit("method ", 1)[-1].split()[0]
    return t, rows[:, 0], g, method


def rel_diff(x, ref):
    return float(np.abs(x - ref).max() / np.abs(ref).max())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--hps-bin", default=os.environ.get("HPS_BIN", str(ROOT / "target/release/hps")))
    ap.add_argument("--quick", action="store_true", help="n = 1000 left out")
    args = ap.parse_args()
    hps_bin = Path(args.hps_bin)
    import control

    truck = hps.Vehicle.from_file(ROOT / "fixtures/saglam2016.json")
    ss = truck.linearise(conductor_diameter_mm=20)
    assert not np.any(ss.E)
    systems = [("paper's truck, d = 20 mm", (ss.A, ss.B, ss.C, ss.D), (0.1, 30.0), None)]
    systems.append(("random stable, n = 100", random_stable(100, 3, 3, 1), (1e-3, 10.0), None))
    if not args.quick:
        systems.append(("random stable, n = 1000", random_stable(1000, 3, 3, 1), (1e-3, 10.0), 20))

    print(f"hps {hps.__version__}, python-control {control.__version__}, numpy {np.__version__}; "
          f"3 x 3, {FREQS} log-spaced frequencies; hps and numpy best of 3, python-control 1 run")
    lines = [
        "| system | hps CLI `frf --state-space` (whole command) | hps Python `state_space_frf` (setup) | "
        "python-control `frequency_response` | numpy eig (setup) | control / hps Python | "
        "agreement (max rel. diff.) |",
        "|---|---|---|---|---|---|---|",
    ]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for name, (a, b, c, d), (f_lo, f_hi), sub in systems:
            repeat = 3
            f = np.logspace(np.log10(f_lo), np.log10(f_hi), FREQS)
            w = 2 * np.pi * f
            t_py, g_py = timed(lambda: hps.state_space_frf(a, b, c, d, f), repeat)
            t_setup, _ = timed(lambda: hps.state_space_frf(a, b, c, d, f[:1]), repeat)
            t_ctrl, idx, g_ctrl = control_frf(a, b, c, d, w, sub)
            runs = [eig_frf(a, b, c, d, w) for _ in range(repeat)]
            t_eig_setup, t_eig = min(r[0] for r in runs), min(r[1] for r in runs)
            g_eig = runs[-1][2]
            t_cli, f_cli, g_cli, method = cli_frf(hps_bin, a, b, c, d, f_lo, f_hi, tmp)
            # Agreement: hps Python against python-control and numpy at the
            # same frequencies; the CLI (its own grid) against python-control
            # at a subsample of its frequencies.
            d_ctrl = rel_diff(g_py[:, :, idx], g_ctrl)
            d_eig = rel_diff(g_py, g_eig)
            k = np.linspace(0, len(f_cli) - 1, 50).astype(int)
            ref_cli = control.frequency_response(control.ss(a, b, c, d), 2 * np.pi * f_cli[k], squeeze=False).complex
            d_cli = rel_diff(g_cli[:, :, k], ref_cli)
            worst = max(d_ctrl, d_eig, d_cli)
            assert worst < 1e-7, (name, d_ctrl, d_eig, d_cli)
            est = " (est.)" if sub else ""
            lines.append(
                f"| {name} | {t_cli * 1e3:.0f} ms ({len(f_cli)} freq., {method}) | "
                f"{t_py * 1e3:.1f} ms ({t_setup * 1e3:.1f} ms; {g_py.method}) | "
                f"{t_ctrl * 1e3:.0f} ms{est} | {t_eig * 1e3:.0f} ms ({t_eig_setup * 1e3:.1f} ms) | "
                f"{t_ctrl / t_py:.0f}x | control {d_ctrl:.1e}, eig {d_eig:.1e}, CLI {d_cli:.1e} |"
            )
            print(lines[-1], file=sys.stderr)
        t_vfrf, _ = timed(lambda: truck.frf(np.logspace(-1, np.log10(30.0), FREQS), conductor_diameter_mm=20), 3)
    print("\n".join(lines))
    print(f"\nPython `Vehicle.frf` of the truck (d = 20 mm, {FREQS} frequencies, including its "
          f"linearisation and stochastic fixed point): {t_vfrf * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
