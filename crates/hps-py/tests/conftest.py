"""Shared fixtures: the repository, the bundled vehicle and the `hps` binary.

The reference for every comparison is the command line (`hps`), run as a
subprocess on the same inputs: its JSON and CSV files are what the Python
functions must reproduce. The binary is `$HPS_BIN`, or the dev build under
`$CARGO_TARGET_DIR` (default `target/`) that `cargo test` leaves behind.
"""

import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
FIXTURE = ROOT / "fixtures" / "saglam2016.json"


def _hps_bin() -> Path:
    if os.environ.get("HPS_BIN"):
        return Path(os.environ["HPS_BIN"])
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    return target / "debug" / "hps"


@pytest.fixture(scope="session")
def hps_bin() -> Path:
    b = _hps_bin()
    if not b.is_file():
        pytest.fail(f"the hps binary {b} is missing: run `cargo build -p hps` or set HPS_BIN")
    return b


@pytest.fixture(scope="session")
def cli(hps_bin):
    """Runs `hps ARGS...` from the repository root; returns the completed process."""

    def run(*args, check=True):
        p = subprocess.run(
            [str(hps_bin), *map(str, args)],
            cwd=ROOT,
            capture_output=True,
            text=True,
        )
        if check and p.returncode != 0:
            raise AssertionError(f"hps {' '.join(map(str, args))} failed:\n{p.stderr}")
        return p

    return run


@pytest.fixture(scope="session")
def cli_json(cli):
    def run(*args):
        return json.loads(cli(*args).stdout)

    return run


@pytest.fixture(scope="session")
def vehicle():
    import hps

    return hps.Vehicle.from_file(FIXTURE)
