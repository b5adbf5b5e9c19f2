"""What a fit returns: the output set of ``ste_fit --out``, read into Python.

A run holds the files ``ste_fit`` would write, byte for byte; the per-type
results (`TypeResult`) read their ``summary.json``, ``steps.csv`` and
``draws_<chain>.csv`` into a dict and DataFrames, and `FitResult.save`
writes the set into a directory as the tool does. The keys of the summary are
documented in docs/outputs.md.
"""

from __future__ import annotations

import io
import json
import os
from functools import cached_property
from typing import Any, Dict, List, Mapping, Optional

import numpy as np
import pandas as pd

from ._sets import save_set, type_prefixes

# Stan's sampler columns and their names in ArviZ's sample_stats group.
_SAMPLE_STATS = {
    "lp__": "lp",
    "accept_stat__": "acceptance_rate",
    "stepsize__": "step_size",
    "treedepth__": "tree_depth",
    "n_leapfrog__": "n_steps",
    "divergent__": "diverging",
    "energy__": "energy",
}


def _read_stan_csv(text: bytes) -> pd.DataFrame:
    """One chain's draws file: Stan CSV, comment lines starting with '#'."""
    return pd.read_csv(io.BytesIO(text), comment="#")


class TypeResult:
    """One aircraft type's fit: its summary, steps and draws."""

    def __init__(self, typecode: str, files: Mapping[str, bytes], prefix: str):
        self.typecode = typecode
        self._files = files
        self._prefix = prefix

    def _file(self, name: str) -> Optional[bytes]:
        return self._files.get(self._prefix + name)

    @cached_property
    def summary(self) -> Dict[str, Any]:
        """``summary.json`` as a dict (keys: docs/outputs.md)."""
        return json.loads(self._file("summary.json"))

    def _estimate(self, name: str) -> float:
        post = self.summary.get("posterior")
        if post and post.get(name) and post[name].get("mean") is not None:
            return float(post[name]["mean"])
        value = self.summary.get("map", {}).get(name)
        return float("nan") if value is None else float(value)

    @property
    def sampled(self) -> bool:
        """Whether the posterior was sampled (else the numbers are the MAP point's)."""
        return bool(self.summary.get("posterior"))

    @property
    def cd0(self) -> float:
        """C_D0: the posterior mean, or the MAP point when not sampled."""
        return self._estimate("cd0")

    @property
    def e(self) -> float:
        """Oswald factor e: the posterior mean, or the MAP point when not sampled."""
        return self._estimate("e")

    @property
    def k(self) -> float:
        """Induced-drag factor k = 1/(pi A e): the posterior mean, or the MAP point."""
        return self._estimate("k")

    @property
    def masses(self) -> pd.DataFrame:
        """One row per flight (its name): mass mean and sd [kg], posterior where sampled, else MAP and Laplace."""
        rows = []
        for f in self.summary.get("flights", []):
            row = {"flight": f.get("name"), "index": f.get("index")}
            post = f.get("mass_posterior_kg")
            if post:
                row.update(mass_kg=post.get("mean"), mass_sd_kg=post.get("sd"), q05_kg=post.get("q05"),
                           q95_kg=post.get("q95"), source="posterior")
            else:
                row.update(mass_kg=f.get("mass_kg"), mass_sd_kg=f.get("mass_sd_kg"), source="map")
            row["recorded_mass_kg"] = f.get("recorded_mass_kg")
            rows.append(row)
        return pd.DataFrame(rows).set_index("flight") if rows else pd.DataFrame()

    @property
    def warnings(self) -> List[str]:
        """The fit's warnings (``summary.json`` ``warnings[]``); ``findings`` has them coded."""
        return list(self.summary.get("warnings", []))

    @property
    def findings(self) -> List[Dict[str, Any]]:
        """Coded warnings and notes: ``{code, severity, subject, values, message}``."""
        return list(self.summary.get("findings", []))

    @cached_property
    def steps(self) -> pd.DataFrame:
        """``steps.csv``: one row per time step of every flight (columns: docs/outputs.md)."""
        return pd.read_csv(io.BytesIO(self._file("steps.csv")))

    @cached_property
    def _chains(self) -> List[pd.DataFrame]:
        chains = []
        c = 1
        while (text := self._file(f"draws_{c}.csv")) is not None:
            chains.append(_read_stan_csv(text))
            c += 1
        return chains

    @property
    def draws(self) -> pd.DataFrame:
        """Every kept draw of every chain: columns ``chain``, ``draw``, the sampler's and the parameters'."""
        if not self._chains:
            return pd.DataFrame()
        frames = []
        for c, df in enumerate(self._chains, start=1):
            df = df.copy()
            df.insert(0, "draw", np.arange(len(df)))
            df.insert(0, "chain", c)
            frames.append(df)
        return pd.concat(frames, ignore_index=True)

    def to_arviz(self):
        """The draws as an ArviZ ``InferenceData``: ``posterior`` (cd0, e, k, the masses by flight, ...) and
        ``sample_stats`` (lp, acceptance_rate, step_size, tree_depth, n_steps, diverging, energy)."""
        try:
            import arviz as az
        except ImportError as exc:  # an optional dependency
            raise ImportError("to_arviz needs ArviZ: pip install arviz") from exc
        if not self._chains:
            raise ValueError(f"type {self.typecode}: no draws (a MAP-only fit)")
        n = min(len(df) for df in self._chains)
        stack = lambda column: np.stack([df[column].to_numpy()[:n] for df in self._chains])  # noqa: E731
        posterior: Dict[str, np.ndarray] = {}
        grouped: Dict[str, List[str]] = {}
        for column in self._chains[0].columns:
            if column in _SAMPLE_STATS:
                continue
            base, dot, _ = column.partition(".")
            if dot:
                grouped.setdefault(base, []).append(column)
            else:
                posterior[column] = stack(column)
        names = [f.get("name") for f in self.summary.get("flights", [])]
        dims: Dict[str, List[str]] = {}
        coords: Dict[str, Any] = {}
        for base, columns in grouped.items():
            posterior[base] = np.stack([stack(c) for c in columns], axis=-1)
            dim = "flight" if base == "mass_flight" and len(columns) == len(names) else f"{base}_dim"
            dims[base] = [dim]
            coords.setdefault(dim, names if dim == "flight" else list(range(1, len(columns) + 1)))
        stats = {name: stack(col) for col, name in _SAMPLE_STATS.items() if col in self._chains[0].columns}
        if "diverging" in stats:
            stats["diverging"] = stats["diverging"].astype(bool)
        if "tree_depth" in stats:
            stats["tree_depth"] = stats["tree_depth"].astype(int)
        if "n_steps" in stats:
            stats["n_steps"] = stats["n_steps"].astype(int)
        return az.from_dict(posterior=posterior, sample_stats=stats, coords=coords, dims=dims,
                            attrs={"inference_library": "ste", "typecode": self.typecode})

    def __repr__(self) -> str:
        how = "posterior" if self.sampled else "MAP"
        return (f"<ste.TypeResult {self.typecode}: C_D0 {self.cd0:.4f}, e {self.e:.3f}, k {self.k:.4f} ({how}), "
                f"{len(self.summary.get('flights', []))} flights, {len(self.warnings)} warnings>")


class FitResult:
    """A fit of one or more types: the output set of ``ste_fit --out`` and each type's results.

    With one type the type's attributes (``cd0``, ``e``, ``k``, ``masses``, ``summary``, ``steps``,
    ``draws``, ``warnings``, ``to_arviz``) are the result's own.
    """

    def __init__(self, files: Mapping[str, bytes], report: str, log: str, interrupted: bool = False):
        self.files: Dict[str, bytes] = dict(files)
        self.report = report          # what ste_fit prints: the human summary of each type
        self.log = log                # what it writes on its error stream: warnings, skipped files
        self.interrupted = interrupted
        self.types: Dict[str, TypeResult] = {
            t: TypeResult(t, self.files, prefix) for t, prefix in type_prefixes(self.files, "summary.json", "type").items()}

    def _only(self) -> TypeResult:
        if len(self.types) != 1:
            raise AttributeError(f"this fit has {len(self.types)} types ({', '.join(self.types)}): "
                                 "use result.types[typecode]")
        return next(iter(self.types.values()))

    def __getitem__(self, typecode: str) -> TypeResult:
        return self.types[typecode]

    summary = property(lambda self: self._only().summary, doc="The type's summary.json (one type).")
    cd0 = property(lambda self: self._only().cd0, doc="C_D0 (one type).")
    e = property(lambda self: self._only().e, doc="Oswald factor e (one type).")
    k = property(lambda self: self._only().k, doc="k = 1/(pi A e) (one type).")
    masses = property(lambda self: self._only().masses, doc="Masses per flight (one type).")
    warnings = property(lambda self: self._only().warnings, doc="Warnings (one type).")
    findings = property(lambda self: self._only().findings, doc="Coded findings (one type).")
    steps = property(lambda self: self._only().steps, doc="steps.csv (one type).")
    draws = property(lambda self: self._only().draws, doc="The draws of all chains (one type).")
    sampled = property(lambda self: self._only().sampled, doc="Whether the posterior was sampled (one type).")

    def to_arviz(self):
        """The draws as ArviZ ``InferenceData`` (one type; else ``result.types[t].to_arviz()``)."""
        return self._only().to_arviz()

    @property
    def drag_polar_table(self) -> pd.DataFrame:
        """``drag_polar_table.csv``: one row per type (C_D0, k, e with sds, flights, source, warning)."""
        text = self.files.get("drag_polar_table.csv")
        return pd.read_csv(io.BytesIO(text)) if text is not None else pd.DataFrame()

    def save(self, directory: "os.PathLike[str] | str") -> None:
        """Writes the set into ``directory`` as ``ste_fit --out`` does: whole or not at all.

        The files go into a staging directory beside it and are moved into place at the end, so a failure
        leaves ``directory`` as it was; an earlier set there is replaced. A directory holding files that
        are not an output set of ste's is refused (``FileExistsError``).
        """
        save_set(self.files, directory)

    def __repr__(self) -> str:
        inner = "; ".join(repr(t) for t in self.types.values())
        return f"<ste.FitResult {inner}{' (interrupted)' if self.interrupted else ''}>"
