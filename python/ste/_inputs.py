"""Flights as the engine takes them: file paths, or CSV text made from tables.

A table is written to CSV text in memory and read by the engine's own reader,
so its columns, units, checks and messages are those of a file: a table in the
layout `traffic` and OpenSky export (``timestamp``, ``altitude`` [ft],
``groundspeed`` [kt], ``vertical_rate`` [ft/min], ``track`` [deg], optional
``typecode``, ``icao24``, ``tas``, ``mass``, ...) is read as the same file
would be. Nothing is written to disk.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, Iterable, List, Mapping, Sequence, Tuple

import numpy as np
import pandas as pd

from ._errors import UsageError


@dataclass
class Inputs:
    paths: List[str]                        # files, directories, manifests
    texts: List[Tuple[str, str, str]]       # (name, CSV text, typecode) per flight given as a table
    table_names: List[str]                  # the names of the tables, in order


def _is_table(obj: Any) -> bool:
    return isinstance(obj, pd.DataFrame)


def _table_of(obj: Any):
    """The DataFrame behind a table-like object: itself, or a `traffic` Flight's or Traffic's `.data`."""
    if _is_table(obj):
        return obj
    data = getattr(obj, "data", None)
    if isinstance(data, pd.DataFrame):
        return data
    return None


def _epoch_seconds(column: pd.Series) -> pd.Series:
    """Datetimes as seconds since the Unix epoch; naive ones are UTC, as in a file."""
    values = column
    if getattr(values.dt, "tz", None) is not None:
        values = values.dt.tz_convert("UTC").dt.tz_localize(None)
    # float seconds with microseconds kept: the reader takes epoch seconds as well as ISO 8601
    return (values - pd.Timestamp("1970-01-01")) / pd.Timedelta(seconds=1)


def table_to_csv(df: pd.DataFrame) -> str:
    """One flight's table as CSV text for the engine's reader (datetimes as epoch seconds)."""
    out = df.copy()
    for name in out.columns:
        if pd.api.types.is_datetime64_any_dtype(out[name]):
            out[name] = _epoch_seconds(out[name])
    return out.to_csv(index=False, na_rep="")  # floats as their shortest exact text


def _flight_name(df: pd.DataFrame, fallback: str) -> str:
    for column in ("flight_id", "callsign", "icao24"):
        if column in df.columns:
            values = df[column].dropna()
            if len(values):
                return str(values.iloc[0])
    return fallback


def collect(flights: Any) -> Inputs:
    """Sorts what ``ste.fit`` was given into paths and tables.

    ``flights`` is a path, a table (one flight, or many told apart by a
    ``flight_id`` column), an object with a ``.data`` table (a `traffic`
    ``Flight`` or ``Traffic``), or a list of any of these.
    """
    items: Sequence[Any]
    if isinstance(flights, Mapping):
        raise TypeError("flights: a mapping of groups is for ste.fit_many; ste.fit takes a path, a table or a "
                        "list of them (list(groups.values()) fits them together)")
    if isinstance(flights, (str, os.PathLike)) or _table_of(flights) is not None:
        items = [flights]
    elif isinstance(flights, Iterable):
        items = list(flights)
    else:
        raise TypeError(f"flights: expected a path, a DataFrame, a traffic Flight/Traffic or a list of them, "
                        f"got {type(flights).__name__}")
    paths: List[str] = []
    texts: List[Tuple[str, str, str]] = []
    for n, item in enumerate(items):
        if isinstance(item, (str, os.PathLike)):
            paths.append(os.fspath(item))
            continue
        df = _table_of(item)
        if df is None:
            raise TypeError(f"flights[{n}]: expected a path, a DataFrame or a traffic Flight/Traffic, "
                            f"got {type(item).__name__}")
        if "flight_id" in df.columns:
            groups = [g for _, g in df.groupby("flight_id", sort=False)]
        else:
            if "icao24" in df.columns and df["icao24"].dropna().astype(str).str.lower().nunique() > 1:
                raise UsageError(f"flights[{n}]: a table of several aircraft (icao24) without a flight_id column; "
                                 "tell its flights apart with one (traffic: Traffic.assign_id())", exit_code=64,
                                 kind="usage")
            groups = [df]
        for g in groups:
            name = _flight_name(g, f"table{len(texts) + 1}")
            texts.append((name, table_to_csv(g.drop(columns=["flight_id"], errors="ignore")), ""))
    # the engine names flights by their names; two tables of one name would share it
    seen: dict = {}
    for i, (name, text, typecode) in enumerate(texts):
        seen[name] = seen.get(name, 0) + 1
        if seen[name] > 1:
            texts[i] = (f"{name}#{seen[name]}", text, typecode)
    return Inputs(paths=paths, texts=texts, table_names=[t[0] for t in texts])


def numeric_array(values: Any) -> np.ndarray:
    """Any scalar or array-like as a 1-D float array."""
    return np.atleast_1d(np.asarray(values, dtype=float)).ravel()
