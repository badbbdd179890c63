"""A Monte Carlo sweep of the tandem's dynamic load sharing (DLSC) with
dask.distributed: conductor diameter x road seed x a scatter of the oil's
viscosity, each cell one nonlinear time-domain run on a seeded ISO 8608
road (and its spectral DLSC), as ``hps table3`` computes it.

    # a LocalCluster on this machine (one worker process per core)
    python crates/hps-py/examples/dask_sweep.py
    # the same sweep on a running cluster: give its scheduler's address
    python crates/hps-py/examples/dask_sweep.py --scheduler tcp://10.0.0.5:8786

Every worker needs the ``hps`` package (``pip install ./crates/hps-py``) and
``dask[distributed]``; the vehicle travels as JSON text and this file's
functions with the tasks (by value, or uploaded with ``Client.upload_file``
when the file is imported), so nothing else has to be on the workers. The cells are
independent and deterministic (each run is seeded), so the numbers equal a
serial run of the same sweep exactly (``run_serial``; the test
``crates/hps-py/tests/test_dask_sweep.py`` checks it).
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys
from typing import Any, Dict, List, Sequence, Tuple

import hps

#: One cell: (conductor diameter in mm, road seed, oil-viscosity factor).
Cell = Tuple[float, int, float]


def scattered(vehicle_json: str, viscosity_factor: float) -> str:
    """The vehicle with its oil viscosity (Pa s) scaled by ``viscosity_factor``
    (checked by hps when the cell runs: the factor must keep it in range)."""
    v = json.loads(vehicle_json)
    v["oil"]["viscosity_pa_s"] *= viscosity_factor
    return json.dumps(v)


def dlsc_cell(
    vehicle_json: str, cell: Cell, speed_kmh: float, distance_m: float, road_class: str
) -> Dict[str, Any]:
    """One cell of the sweep: spectral and time-domain DLSC (percent) of the
    vehicle's first axle group at ``speed_kmh`` (km/h) over ``distance_m``
    (m) of a class ``road_class`` road with the cell's seed. Pure: the same
    arguments give the same numbers on any machine."""
    d_mm, seed, factor = cell
    v = hps.Vehicle.from_json(scattered(vehicle_json, factor))
    t3 = v.table3(
        designs=[d_mm],
        road_class=road_class,
        speeds_kmh=[speed_kmh],
        seed=seed,
        distance_m=distance_m,
    )
    c = t3["cells"][0]
    return {
        "conductor_diameter_mm": d_mm,
        "seed": seed,
        "viscosity_factor": factor,
        "group": c["group"],
        "spectral_dlsc_percent": c["spectral_dlsc_percent"],
        "time_domain_dlsc_percent": c["time_domain_dlsc_percent"],
        "max_reynolds": c["max_reynolds"],
    }


def cells(diameters_mm: Sequence[float], seeds: Sequence[int], viscosity_factors: Sequence[float]) -> List[Cell]:
    """Every combination, diameter-major."""
    return [(float(d), int(s), float(f)) for d, s, f in itertools.product(diameters_mm, seeds, viscosity_factors)]


def run_serial(vehicle_json: str, sweep: Sequence[Cell], **kw: Any) -> List[Dict[str, Any]]:
    """The sweep in this process, one cell after the other (the reference)."""
    return [dlsc_cell(vehicle_json, c, **kw) for c in sweep]


def run_dask(client: Any, vehicle_json: str, sweep: Sequence[Cell], **kw: Any) -> List[Dict[str, Any]]:
    """The sweep on the cluster of ``client`` (a ``distributed.Client``), one
    task per cell, results in the order of ``sweep``."""
    # Run as a script, this file's functions travel by value (dask pickles
    # `__main__` with cloudpickle); imported as a module, the workers need
    # the module itself: upload it to them.
    if dlsc_cell.__module__ != "__main__":
        client.upload_file(sys.modules[dlsc_cell.__module__].__file__)
    vehicle = client.scatter(vehicle_json, broadcast=True)
    futures = [client.submit(dlsc_cell, vehicle, c, pure=True, **kw) for c in sweep]
    return client.gather(futures)


def summary(results: Sequence[Dict[str, Any]]) -> str:
    """Mean and spread of the time-domain DLSC per diameter, as text."""
    import numpy as np

    lines = ["diameter_mm  cells  td_dlsc_mean_%  td_dlsc_std_%  spectral_mean_%"]
    for d in sorted({r["conductor_diameter_mm"] for r in results}):
        rs = [r for r in results if r["conductor_diameter_mm"] == d]
        td = np.array([r["time_domain_dlsc_percent"] for r in rs])
        sp = np.array([r["spectral_dlsc_percent"] for r in rs])
        lines.append(f"{d:11.1f}  {len(rs):5d}  {td.mean():14.3f}  {td.std(ddof=0):13.3f}  {sp.mean():15.3f}")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--vehicle", default="fixtures/saglam2016.json")
    ap.add_argument("--scheduler", help="address of a running dask scheduler (default: a LocalCluster)")
    ap.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes")
    ap.add_argument("--diameters-mm", type=float, nargs="+", default=[10, 15, 20, 25, 30])
    ap.add_argument("--seeds", type=int, nargs="+", default=list(range(1, 9)))
    ap.add_argument("--viscosity-factors", type=float, nargs="+", default=[0.8, 1.0, 1.25])
    ap.add_argument("--speed-kmh", type=float, default=80.0)
    ap.add_argument("--distance-m", type=float, default=1000.0)
    ap.add_argument("--road-class", default="A")
    args = ap.parse_args()

    from distributed import Client, LocalCluster

    vehicle_json = hps.Vehicle.from_file(args.vehicle).to_json()
    sweep = cells(args.diameters_mm, args.seeds, args.viscosity_factors)
    kw = dict(speed_kmh=args.speed_kmh, distance_m=args.distance_m, road_class=args.road_class)
    if args.scheduler:
        client = Client(args.scheduler)
    else:
        client = Client(LocalCluster(n_workers=args.workers, threads_per_worker=1, dashboard_address=None))
    with client:
        results = run_dask(client, vehicle_json, sweep, **kw)
    print(f"{len(sweep)} cells at {args.speed_kmh} km/h, class {args.road_class}, {args.distance_m} m")
    print(summary(results))


if __name__ == "__main__":
    main()
