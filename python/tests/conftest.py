"""Shared fixtures: the repository's bundled flights and the tools built beside the package."""

import os
import pathlib
import shutil
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "data" / "examples"
B744 = EXAMPLES / "B744_7c4779_202007220528_climb.csv"
A319 = EXAMPLES / "A319_3944e4_202110071409_climb.csv"
B738 = EXAMPLES / "B738_3964e2_202110071202_climb.csv"

# A short sampled fit: enough draws for the diagnostics, seconds to run.
SHORT = dict(chains=2, draws=200, warmup=200, seed=11)


def tool(name: str) -> str:
    """A tool of the engine's build ($STE_BIN_DIR, as ctest passes it; else the PATH)."""
    bin_dir = os.environ.get("STE_BIN_DIR")
    path = os.path.join(bin_dir, name) if bin_dir else shutil.which(name)
    if not path or not os.path.exists(path):
        pytest.skip(f"{name} not found (set STE_BIN_DIR)")
    return path


def run_tool(name: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([tool(name), *map(str, args)], capture_output=True, text=True)
