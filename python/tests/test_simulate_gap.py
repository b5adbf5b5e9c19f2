"""ste.simulate and ste.gap: the tools' runs, their sets as DataFrames and dicts."""

import json

import numpy as np
import pandas as pd
import pytest

import ste
from conftest import run_tool


def test_simulate_is_the_tools_set(tmp_path):
    done = run_tool("ste_sim", "--type", "A320", "--flights", 3, "--seed", 4, "--effect", "wind=20", "--quiet",
                    "--out", tmp_path / "cli")
    assert done.returncode == 0, done.stderr
    sim = ste.simulate("A320", flights=3, seed=4, effects={"wind": 20})
    for name in ("truth.json", "manifest.csv"):
        assert sim.files[name] == (tmp_path / "cli" / name).read_bytes()
    for file in sim.manifest["file"]:
        assert sim.files[file] == (tmp_path / "cli" / file).read_bytes()
    assert len(sim.flights) == 3 and sim.table["flight_id"].nunique() == 3
    assert sim.truth["typecode"] == "A320" and len(sim.truth["flights"]) == 3
    sim.save(tmp_path / "mine")
    assert sorted(p.name for p in (tmp_path / "mine").iterdir()) == sorted(p.name for p in (tmp_path / "cli").iterdir())


def test_a_simulated_table_fits_back_to_its_truth():
    """The simulation's table straight into ste.fit: C_D0 and the masses recovered within their uncertainty."""
    sim = ste.simulate("A320", flights=4, seed=9, cd0=0.022, e=0.80)
    fit = ste.fit(sim.table, map_only=True, thrust_calibration="none")
    map_ = fit.summary["map"]
    assert abs(map_["cd0"] - 0.022) < 4 * map_["cd0_sd"]
    true_start = {f["file"].removesuffix(".csv"): f["mass_start_kg"] for f in sim.truth["flights"]}
    for name, row in fit.masses.iterrows():
        assert abs(row["mass_kg"] - true_start[name]) < 4 * row["mass_sd_kg"] + 0.02 * true_start[name]


def test_simulate_errors():
    with pytest.raises(ste.ConfigError) as err:
        ste.simulate("ZZZZ", flights=1)
    assert err.value.exit_code == 78 and "ZZZZ" in err.value.message
    with pytest.raises(ste.UsageError):
        ste.simulate("A320", flights=0)


def test_gap_is_the_tools_diagnosis(tmp_path):
    """A set with a wind: ste.gap on its tables gives ste_gap's diagnosis of its files."""
    sim = ste.simulate("A320", flights=4, seed=21, effects={"bank": 25})
    sim.save(tmp_path / "sim")
    done = run_tool("ste_gap", "--quiet", "--effects", "bank,derate", "--out", tmp_path / "cli",
                    *sorted((tmp_path / "sim").glob("*.csv"))[:-1])  # the flights, not the manifest
    assert done.returncode == 0, done.stderr
    cli = json.loads((tmp_path / "cli" / "gap.json").read_text())
    messages = []
    mine = ste.gap(sim.table, effects=["bank", "derate"], progress=messages.append)
    d = mine.diagnosis()
    assert d["verdict"]["effects"] == cli["verdict"]["effects"]
    assert d["gap"] == cli["gap"]
    assert list(mine.candidates()["effect"]) == [c["effect"] for c in cli["candidates"]]
    assert len(mine.where()) == len(cli["where"])
    assert mine.report().startswith("#") and messages
    assert set(mine.candidates()["effect"]) == {"bank", "derate"}  # the candidates asked for, no others


def test_gap_errors():
    with pytest.raises(ste.UsageError) as err:
        ste.gap(pd.DataFrame({"timestamp": [0.0]}), effects=["no_such_effect"])
    assert "no_such_effect" in err.value.message
