"""ste.fit: tables, paths and traffic objects in; the same numbers and files as ste_fit."""

import json
import pathlib

import numpy as np
import pandas as pd
import pytest

import ste
from conftest import A319, B738, B744, SHORT, run_tool

# Keys of summary.json that depend on the run, not on the fit: the command line and the clock.
RUN_KEYS = {"command", "total_seconds", "timing", "read_seconds", "preprocess_seconds"}


def strip_run_keys(value):
    """summary.json without what differs between two runs of the same fit (times, command line)."""
    if isinstance(value, dict):
        return {k: strip_run_keys(v) for k, v in value.items() if k not in RUN_KEYS and not k.endswith("_s")}
    if isinstance(value, list):
        return [strip_run_keys(v) for v in value]
    return value


def cli_fit(out: pathlib.Path, *args):
    done = run_tool("ste_fit", "--quiet", "--out", out, *args)
    assert done.returncode == 0, done.stderr
    return json.loads((out / "summary.json").read_text())


def test_dataframe_gives_the_cli_fit(tmp_path):
    """A flight read into pandas and fitted from memory is the file fitted by the tool: same MAP, steps, draws."""
    summary = cli_fit(tmp_path / "cli", B744, "--chains", 2, "--draws", 200, "--warmup", 200, "--seed", 11)
    df = pd.read_csv(B744)
    result = ste.fit(df, **SHORT)
    mine = result.summary
    # The flight's name is the table's (its callsign) rather than the file's: compare the fit, not the name.
    assert mine["map"]["cd0"] == summary["map"]["cd0"]
    assert mine["map"]["e"] == summary["map"]["e"]
    assert mine["flights"][0]["mass_kg"] == summary["flights"][0]["mass_kg"]
    assert mine["posterior"]["cd0"] == summary["posterior"]["cd0"]
    cli_draws = pd.read_csv(tmp_path / "cli" / "draws_1.csv", comment="#")
    chain1 = result.draws.query("chain == 1").drop(columns=["chain", "draw"]).reset_index(drop=True)
    pd.testing.assert_frame_equal(chain1, cli_draws)
    cli_steps = pd.read_csv(tmp_path / "cli" / "steps.csv")
    numeric = cli_steps.select_dtypes("number").columns
    pd.testing.assert_frame_equal(result.steps[numeric], cli_steps[numeric])


def test_a_path_and_its_table_give_one_fit():
    by_path = ste.fit(B744, map_only=True)
    by_table = ste.fit(pd.read_csv(B744), map_only=True)
    assert by_path.cd0 == by_table.cd0 and by_path.e == by_table.e
    assert not by_path.sampled and np.isfinite(by_path.cd0)
    assert by_path.summary["flights"][0]["name"] == B744.stem


def test_datetime_timestamps_are_read_as_the_files_text():
    """traffic's tables hold tz-aware datetimes: the fit is the one of the file's ISO text."""
    df = pd.read_csv(B744)
    as_datetimes = df.assign(timestamp=pd.to_datetime(df["timestamp"], utc=True))
    assert ste.fit(as_datetimes, map_only=True).cd0 == ste.fit(df, map_only=True).cd0


class FakeTraffic:
    """What traffic's Flight and Traffic offer the package: a .data DataFrame."""

    def __init__(self, data):
        self.data = data


def test_flight_id_tables_and_traffic_objects():
    """A table of several flights (flight_id) or a Traffic-like object: one flight per id, fitted jointly."""
    a, b = pd.read_csv(A319), pd.read_csv(B744)
    a_only = a.assign(flight_id="first")
    # the same climb a day later by another aircraft: another flight (not a duplicate of the first)
    later = a.assign(flight_id="second", icao24="abcdef",
                     timestamp=pd.to_datetime(a["timestamp"]) + pd.Timedelta(days=1))
    both = pd.concat([a_only.assign(timestamp=pd.to_datetime(a["timestamp"])), later], ignore_index=True)
    result = ste.fit(FakeTraffic(both), map_only=True)
    names = [f["name"] for f in result.summary["flights"]]
    assert names == ["first", "second"]
    # two types in one call: one result per type, and the table has a row each
    two = ste.fit([a_only, b], map_only=True)
    assert sorted(two.types) == ["A319", "B744"]
    table = ste.drag_polar_table(two)
    assert sorted(table["typecode"]) == ["A319", "B744"]
    with pytest.raises(AttributeError, match="2 types"):
        two.cd0
    assert two["B744"].cd0 == ste.fit(b, map_only=True).cd0


def test_options_are_the_tools(tmp_path):
    """Keyword arguments are ste_fit's options: the same run as the command line."""
    summary = cli_fit(tmp_path / "cli", B738, "--map-only", "--thrust-calibration", "none", "--cd0-prior-sd", "0.01")
    result = ste.fit(B738, map_only=True, thrust_calibration="none", cd0_prior_sd=0.01)
    assert result.summary["thrust_calibration"]["source"] == "none"
    assert result.cd0 == summary["map"]["cd0"]
    assert result.summary["model_options"]["cd0_prior"]["sd"] == 0.01


def test_save_writes_the_tools_set(tmp_path):
    summary = cli_fit(tmp_path / "cli", B744, "--map-only")
    result = ste.fit(B744, map_only=True)
    result.save(tmp_path / "mine")
    cli_files = sorted(p.relative_to(tmp_path / "cli").as_posix() for p in (tmp_path / "cli").rglob("*") if p.is_file())
    my_files = sorted(p.relative_to(tmp_path / "mine").as_posix() for p in (tmp_path / "mine").rglob("*") if p.is_file())
    assert my_files == cli_files
    saved = json.loads((tmp_path / "mine" / "summary.json").read_text())
    assert strip_run_keys(saved) == strip_run_keys(summary)
    # saved again over itself (a set of ste's): replaced; a foreign directory is refused
    result.save(tmp_path / "mine")
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    with pytest.raises(FileExistsError):
        result.save(foreign)
    assert (foreign / "notes.txt").read_text() == "mine"
    # what the tool reads back: a later ste_fit run into the saved set is not refused
    again = run_tool("ste_fit", "--quiet", "--map-only", "--out", tmp_path / "mine", B744)
    assert again.returncode == 0, again.stderr


def test_masses_and_warnings():
    result = ste.fit([B744, A319], map_only=True)
    for typecode, t in result.types.items():
        masses = t.masses
        assert len(masses) == len(t.summary["flights"]) == 1
        spec = ste.aircraft(typecode)
        assert spec["oew_kg"] <= masses["mass_kg"].iloc[0] <= spec["mtow_kg"]
        assert masses["source"].iloc[0] == "map"
        assert t.warnings == t.summary["warnings"]
        assert [f["message"] for f in t.findings] == t.warnings


def test_progress_callback_sees_each_stage():
    seen = []
    ste.fit(B744, progress=lambda label, fraction, finished: seen.append((label, fraction, finished)), **SHORT)
    labels = [label for label, _, _ in seen]
    assert "ste_fit MAP" in labels and "ste_fit B744 sampling" in labels
    sampling = [(f, done) for label, f, done in seen if label == "ste_fit B744 sampling"]
    fractions = [f for f, _ in sampling]
    assert fractions == sorted(fractions) and 0 <= fractions[0] < 0.5
    assert sampling[-1] == (1.0, True)


def test_progress_true_draws_tqdm_bars(capsys):
    pytest.importorskip("tqdm")
    ste.fit(B744, progress=True, **SHORT)
    err = capsys.readouterr().err
    assert "B744 sampling" in err and "100%" in err
    # "auto" draws nothing when nobody watches (pytest's captured stderr is no terminal)
    ste.fit(B744, map_only=True)
    assert "MAP" not in capsys.readouterr().err
