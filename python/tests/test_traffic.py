"""With the `traffic` library itself (where it is installed): its Flight and Traffic objects fitted as they are."""

import pandas as pd
import pytest

import ste
from conftest import A319, B738, B744

traffic_core = pytest.importorskip("traffic.core")


def test_a_traffic_flight_is_the_file():
    flight = traffic_core.Flight(pd.read_csv(B744, parse_dates=["timestamp"]))
    assert str(flight.data["timestamp"].dtype).startswith("datetime64")
    assert ste.fit(flight, map_only=True).cd0 == ste.fit(B744, map_only=True).cd0


def test_a_traffic_collection_is_fitted_by_flight_id():
    frames = [pd.read_csv(p, parse_dates=["timestamp"]) for p in (A319, B738)]
    t = traffic_core.Traffic(pd.concat(frames, ignore_index=True)).assign_id().eval()
    result = ste.fit(t, map_only=True)
    assert sorted(result.types) == ["A319", "B738"]
    names = sorted(f["name"] for r in result.types.values() for f in r.summary["flights"])
    assert names == sorted(t.data["flight_id"].unique())
