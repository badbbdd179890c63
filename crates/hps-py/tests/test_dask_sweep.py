"""The dask example (crates/hps-py/examples/dask_sweep.py) on a LocalCluster
of worker processes: its numbers equal a serial run of the same sweep, and
an unscattered cell equals the CLI's `hps table3 --json`."""

import importlib.util
import json
import sys

import pytest

from conftest import ROOT

distributed = pytest.importorskip(
    "distributed",
    reason="dask.distributed is not installed (pip install 'dask[distributed]'); the dask example is not tested",
)

FIX = "fixtures/saglam2016.json"


def _example():
    path = ROOT / "crates" / "hps-py" / "examples" / "dask_sweep.py"
    spec = importlib.util.spec_from_file_location("dask_sweep", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules["dask_sweep"] = mod
    spec.loader.exec_module(mod)
    return mod


def test_the_dask_sweep_equals_a_serial_run_and_the_cli(cli, tmp_path, vehicle):
    ex = _example()
    sweep = ex.cells([15, 25], [1, 2], [0.8, 1.0])
    kw = dict(speed_kmh=80.0, distance_m=300.0, road_class="A")
    # Reference: the same cells one after the other in this process.
    serial = ex.run_serial(vehicle.to_json(), sweep, **kw)
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    # Connected by the scheduler's address, as to a real cluster.
    with cluster, distributed.Client(cluster.scheduler_address) as client:
        parallel = ex.run_dask(client, vehicle.to_json(), sweep, **kw)
    assert len(parallel) == len(sweep) == 8
    # Bit-identical: every cell is the same deterministic computation.
    assert parallel == serial
    # The viscosity scatter changes the result (the sweep is not degenerate).
    by = {(r["conductor_diameter_mm"], r["seed"], r["viscosity_factor"]): r for r in parallel}
    assert by[(15.0, 1, 0.8)]["time_domain_dlsc_percent"] != by[(15.0, 1, 1.0)]["time_domain_dlsc_percent"]
    # An unscattered cell is `hps table3 --json` for that design and seed.
    out = tmp_path / "t3.json"
    cli("table3", FIX, "--designs", "25", "--speeds-kmh", "80", "--seed", "2", "--distance-m", "300", "--json", out)
    ref = json.loads(out.read_text())["cells"][0]
    got = by[(25.0, 2, 1.0)]
    assert got["time_domain_dlsc_percent"] == ref["time_domain_dlsc_percent"]
    assert got["spectral_dlsc_percent"] == ref["spectral_dlsc_percent"]
