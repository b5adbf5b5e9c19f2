"""The output sets of ste_sim and ste_gap, read into Python.

Like `FitResult`, each holds the files the tool would write, byte for byte,
and `save(dir)` writes them whole or not at all.
"""

from __future__ import annotations

import io
import json
import os
import shutil
import tempfile
from functools import cached_property
from typing import Any, Dict, List, Mapping

import pandas as pd


def save_set(files: Mapping[str, bytes], directory: "os.PathLike[str] | str") -> None:
    """Writes an output set into ``directory`` whole or not at all (a staging directory beside it, then
    renames); an earlier set of ste's there is replaced, a directory holding other files is refused."""
    target = os.path.abspath(os.fspath(directory))
    if os.path.isdir(target) and os.listdir(target) and not os.path.exists(os.path.join(target, ".ste_outputs")):
        raise FileExistsError(f"{target}: holds files that are not an output set of ste's; not overwritten")
    parent = os.path.dirname(target)
    os.makedirs(parent, exist_ok=True)
    staging = tempfile.mkdtemp(prefix=".ste_staging.", dir=parent)
    try:
        for path, data in files.items():
            full = os.path.join(staging, *path.split("/"))
            os.makedirs(os.path.dirname(full), exist_ok=True)
            with open(full, "wb") as f:
                f.write(data)
        if os.path.exists(target):
            old = tempfile.mkdtemp(prefix=".ste_old.", dir=parent)
            os.rename(target, os.path.join(old, "set"))
            os.rename(staging, target)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.rename(staging, target)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise


def type_prefixes(files: Mapping[str, bytes], marker: str, type_key: str) -> Dict[str, str]:
    """Each type of an output set and the prefix of its files: one type's files stand at the top, several
    types' in a folder each (as the tools write them); ``marker`` is the per-type file (summary.json,
    gap.json) and ``type_key`` its key holding the type."""
    if marker in files:
        return {json.loads(files[marker])[type_key]: ""}
    return {p.split("/")[0]: p.split("/")[0] + "/" for p in sorted(files)
            if p.count("/") == 1 and p.endswith("/" + marker)}


class Simulation:
    """Simulated flights (``ste_sim``): one DataFrame per flight in the trajectory CSV layout, and the truth."""

    def __init__(self, files: Mapping[str, bytes], log: str):
        self.files: Dict[str, bytes] = dict(files)
        self.log = log

    @cached_property
    def truth(self) -> Dict[str, Any]:
        """``truth.json``: the true polar, masses, effects and observation model (docs/outputs.md)."""
        return json.loads(self.files["truth.json"])

    @cached_property
    def manifest(self) -> pd.DataFrame:
        """``manifest.csv``: file and typecode of each flight."""
        return pd.read_csv(io.BytesIO(self.files["manifest.csv"]))

    @cached_property
    def flights(self) -> Dict[str, pd.DataFrame]:
        """Each flight's table by its name (the file name without ``.csv``), in the manifest's order."""
        return {os.path.splitext(f)[0]: pd.read_csv(io.BytesIO(self.files[f])) for f in self.manifest["file"]}

    @property
    def table(self) -> pd.DataFrame:
        """All flights in one table with a ``flight_id`` column, as `traffic`'s ``Traffic.data`` holds them:
        what ``ste.fit`` takes."""
        return pd.concat([df.assign(flight_id=name) for name, df in self.flights.items()], ignore_index=True)

    def save(self, directory: "os.PathLike[str] | str") -> None:
        """Writes the set as ``ste_sim --out`` does (flight CSVs, manifest.csv, truth.json)."""
        save_set(self.files, directory)

    def __repr__(self) -> str:
        p = self.truth.get("polar", {})
        return (f"<ste.Simulation {self.truth.get('typecode')}: {len(self.manifest)} flights, "
                f"C_D0 {p.get('cd0')}, e {p.get('e')}>")


class GapResult:
    """The sim-to-real gap diagnosis (``ste_gap``) of one or more types."""

    def __init__(self, files: Mapping[str, bytes], report: str, log: str):
        self.files: Dict[str, bytes] = dict(files)
        self.printed = report   # what ste_gap prints
        self.log = log          # its error stream: stages, warnings, skipped files
        self._prefixes = type_prefixes(self.files, "gap.json", "typecode")

    @property
    def types(self) -> List[str]:
        return list(self._prefixes)

    def _prefix(self, typecode: "str | None") -> str:
        if typecode is None:
            if len(self._prefixes) != 1:
                raise ValueError(f"this diagnosis has {len(self._prefixes)} types ({', '.join(self._prefixes)}): "
                                 "name one")
            return next(iter(self._prefixes.values()))
        return self._prefixes[typecode]

    def diagnosis(self, typecode: "str | None" = None) -> Dict[str, Any]:
        """``gap.json`` as a dict (keys: docs/outputs.md)."""
        return json.loads(self.files[self._prefix(typecode) + "gap.json"])

    def verdict(self, typecode: "str | None" = None) -> Dict[str, Any]:
        """The verdict: ``effects`` (ranked, or ``["none"]``), ``shrink``, ``basis``, ``notes``, ..."""
        return self.diagnosis(typecode)["verdict"]

    def candidates(self, typecode: "str | None" = None) -> pd.DataFrame:
        """One row per candidate effect: score, held-out and in-sample gains, shifts of C_D0 and e, notes."""
        return pd.DataFrame(self.diagnosis(typecode).get("candidates", []))

    def where(self, typecode: "str | None" = None) -> pd.DataFrame:
        """Where the misfit lies: one row per (dimension, range), most concentrated first."""
        return pd.DataFrame(self.diagnosis(typecode).get("where", []))

    def report(self, typecode: "str | None" = None) -> str:
        """``report.md``: the diagnosis for people."""
        return self.files[self._prefix(typecode) + "report.md"].decode()

    def holdout(self, typecode: "str | None" = None) -> "Dict[str, Any] | None":
        """``holdout.json`` when the held-out check ran (``holdout=True``), else None."""
        text = self.files.get(self._prefix(typecode) + "holdout.json")
        return json.loads(text) if text is not None else None

    def save(self, directory: "os.PathLike[str] | str") -> None:
        """Writes the set as ``ste_gap --out`` does."""
        save_set(self.files, directory)

    def __repr__(self) -> str:
        parts = [f"{t}: {', '.join(self.verdict(t)['effects'])}" for t in self.types]
        return f"<ste.GapResult {'; '.join(parts)}>"
