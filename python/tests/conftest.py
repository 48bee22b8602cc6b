"""Shared fixtures: the `sim` binary of the same build (built with cargo when missing), to check
the package against the CLI."""

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _sim_binary() -> Path:
    """`SIM_BIN`, else `sim` in the build's target folder (`CARGO_TARGET_DIR` or `target/`)."""
    if os.environ.get("SIM_BIN"):
        return Path(os.environ["SIM_BIN"])
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    return target / "debug" / "sim"


@pytest.fixture(scope="session")
def sim_bin() -> Path:
    path = _sim_binary()
    if not path.exists():
        pytest.fail(
            f"the sim binary is not at {path}: build it (cargo build -p sim) or set SIM_BIN; "
            "the package's results are checked against it"
        )
    return path


@pytest.fixture(scope="session")
def run_sim(sim_bin, tmp_path_factory):
    """Runs `sim ARGS... --out DIR` and returns DIR."""

    def run(*args: str) -> Path:
        out = tmp_path_factory.mktemp("sim")
        r = subprocess.run(
            [str(sim_bin), *args, "--out", str(out)], capture_output=True, text=True
        )
        assert r.returncode == 0, f"sim {' '.join(args)}: {r.returncode}\n{r.stderr}"
        return out

    return run
