"""ste.aircraft and ste.thrust against the tables and OpenAP's numbers bundled in data/."""

import importlib.metadata
import re

import numpy as np
import pandas as pd
import pytest

import ste
from conftest import ROOT


def test_version_is_the_librarys():
    cmake = (ROOT / "CMakeLists.txt").read_text()
    version = re.search(r"project\(ste VERSION ([0-9.]+)", cmake).group(1)
    assert ste.__version__ == version == importlib.metadata.version("ste")


def test_aircraft_is_the_table_row():
    table = pd.read_csv(ROOT / "data" / "aircraft.csv", comment="#")
    row = table[table["typecode"] == "A320"].iloc[0]
    a320 = ste.aircraft("a320")
    assert a320["typecode"] == "A320"
    assert a320["wing_area_m2"] == row["wing_area_m2"] and a320["mtow_kg"] == row["mtow_kg"]
    assert a320["engine"] == row["engine_default"]
    assert a320["mass_prior_lower_kg"] == a320["oew_kg"] and a320["mass_prior_upper_kg"] == a320["mtow_kg"]


def test_climb_thrust_is_openaps():
    """The maximum-climb thrust against OpenAP's Thrust.climb (data/reference/thrust_reference.csv)."""
    ref = pd.read_csv(ROOT / "data" / "reference" / "thrust_reference.csv")
    checked = 0
    for (ac, engine), rows in ref[ref["mode"] == "climb"].groupby(["ac", "engine"]):
        try:
            ste.aircraft(ac, engine)
        except LookupError:
            continue
        for dT, at in rows.groupby("dT_K"):
            got = ste.thrust(ac, at["alt_ft"], at["tas_kt"], at["roc_fpm"], dT=dT, engine=engine, atmosphere="openap")
            np.testing.assert_allclose(got, at["F_total_N"].to_numpy(), rtol=1e-9)
            checked += len(at)
    assert checked >= 50


def test_thrust_broadcasts():
    one = ste.thrust("A320", 5000, 250, 2000)
    many = ste.thrust("A320", [3000, 5000, 8000], 250, 2000)
    assert one.shape == (1,) and many.shape == (3,)
    assert many[1] == one[0]
    assert many[0] > many[1] > many[2] > 0  # thrust lapses with altitude
