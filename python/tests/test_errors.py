"""Failures are exceptions with the tool's message, exit code, file, line and column."""

import pandas as pd
import pytest

import ste
from conftest import B744, run_tool


def test_an_unknown_option_is_a_usage_error():
    with pytest.raises(ste.UsageError) as err:
        ste.fit(B744, no_such_option=3)
    assert err.value.exit_code == 64 and "no-such-option" in err.value.message
    assert isinstance(err.value, ValueError)


def test_a_bad_value_is_the_tools_error():
    done = run_tool("ste_fit", "--chains", "0", str(B744))
    with pytest.raises(ste.UsageError) as err:
        ste.fit(B744, chains=0)
    assert err.value.exit_code == done.returncode == 64
    assert err.value.message in done.stderr


def test_an_unknown_type_is_a_config_error():
    with pytest.raises(ste.ConfigError) as err:
        ste.fit(B744, typecode="ZZZZ", map_only=True)
    assert err.value.exit_code == 78 and "ZZZZ" in err.value.message
    with pytest.raises(LookupError):
        ste.aircraft("ZZZZ")


def test_a_missing_file_is_no_input():
    with pytest.raises(ste.NoInputError) as err:
        ste.fit("no/such/flight.csv", map_only=True)
    assert err.value.exit_code == 66 and "no/such/flight.csv" in err.value.message


def test_a_bad_table_names_its_row_and_column():
    """A table with no usable row: the DataError names the line, column and the DataFrame's row."""
    df = pd.read_csv(B744).head(40)
    df["altitude"] = "high"  # every row's altitude unreadable
    with pytest.raises(ste.DataError) as err:
        ste.fit(df, map_only=True)
    e = err.value
    assert e.exit_code == 65 and e.kind == "data"
    assert e.file == "QFA7474"  # the table's name: its callsign
    columns = list(df.columns)
    assert e.line == 2 and e.row == 0 and e.column == columns.index("altitude") + 1
    assert f"{e.file}:{e.line}:{e.column}" in e.message


def test_usable_flights_are_used_and_the_rest_counted():
    """A good flight and a broken one: the fit runs on the good one and names the other as skipped."""
    bad = pd.read_csv(B744).head(40).assign(altitude="high", callsign="BROKEN")
    result = ste.fit([B744, bad], map_only=True)
    skipped = result.summary["skipped"]
    assert len(skipped) == 1 and skipped[0]["file"] == "BROKEN" and skipped[0]["error_kind"] == "data"
    assert "skipped" in result.log


def test_flights_of_the_wrong_kind_are_a_type_error():
    with pytest.raises(TypeError, match="flights"):
        ste.fit(42)
    with pytest.raises(TypeError, match="fit_many"):
        ste.fit({"B744": B744})
    with pytest.raises(TypeError, match="result.save"):
        ste.fit(B744, out="somewhere")


def test_a_table_of_several_aircraft_needs_flight_ids():
    a = pd.read_csv(B744)
    mixed = pd.concat([a, a.assign(icao24="abcdef")], ignore_index=True)
    with pytest.raises(ste.UsageError, match="flight_id"):
        ste.fit(mixed, map_only=True)
