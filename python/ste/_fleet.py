"""Fleets over dask.distributed: independent groups of flights (types) fitted on a cluster's workers.

The types of a fleet are independent fits, so they spread over processes and
machines without changing any result: each worker runs ``ste.fit`` on its
group and sends back the output set, and the drag-polar table is the rows of
the groups in order, the table a single ``ste_fit`` run over the manifest
writes.
"""

from __future__ import annotations

import os
from typing import Any, Dict, List, Mapping, Optional, Union

import pandas as pd

from ._result import FitResult


def _groups_of(fleet: Any) -> Dict[str, Any]:
    """A fleet as {group name: flights}: a manifest CSV (grouped by its typecode column), a mapping, or a table
    with ``typecode`` (and ``flight_id``) columns."""
    if isinstance(fleet, Mapping):
        return dict(fleet)
    if isinstance(fleet, (str, os.PathLike)):
        path = os.fspath(fleet)
        manifest = pd.read_csv(path, comment="#")
        if "file" not in manifest.columns:
            raise ValueError(f"{path}: a manifest needs a 'file' column")
        if "typecode" not in manifest.columns:
            raise ValueError(f"{path}: fit_many groups a manifest's flights by its 'typecode' column, which it lacks")
        base = os.path.dirname(os.path.abspath(path))
        groups: Dict[str, List[str]] = {}
        for _, row in manifest.iterrows():
            file = str(row["file"])
            groups.setdefault(str(row["typecode"]).upper(), []).append(
                file if os.path.isabs(file) else os.path.join(base, file))
        return dict(sorted(groups.items()))
    if isinstance(fleet, pd.DataFrame):
        if "typecode" not in fleet.columns:
            raise ValueError("fit_many groups a table's flights by its 'typecode' column, which it lacks")
        return {str(t).upper(): g for t, g in sorted(fleet.groupby("typecode"), key=lambda kv: str(kv[0]).upper())}
    raise TypeError(f"fleet: expected a manifest path, a mapping of groups or a table, got {type(fleet).__name__}")


def _fit_group(flights: Any, options: Dict[str, Any]):
    """On a worker: one group's fit, as plain data (the output set and the printed text)."""
    from . import SteError, fit  # the worker's own import of the package

    try:
        r = fit(flights, **options)
        return {"files": r.files, "report": r.report, "log": r.log, "error": None}
    except SteError as e:
        return {"files": {}, "report": "", "log": e.log,
                "error": {"type": type(e).__name__, "message": e.message, "exit_code": e.exit_code, "kind": e.kind,
                          "file": e.file, "line": e.line, "column": e.column}}


class FleetResult:
    """The fits of a fleet's groups: ``results[name]`` (a `FitResult`), ``errors[name]`` for a group whose
    fit failed, and the fleet's drag-polar table."""

    def __init__(self, results: Dict[str, FitResult], errors: Dict[str, Dict[str, Any]]):
        self.results = results
        self.errors = errors

    @property
    def drag_polar_table(self) -> pd.DataFrame:
        """One row per type of every group, in the groups' order."""
        tables = [r.drag_polar_table for r in self.results.values()]
        return pd.concat(tables, ignore_index=True) if tables else pd.DataFrame()

    def __repr__(self) -> str:
        return f"<ste.FleetResult {len(self.results)} fitted, {len(self.errors)} failed>"


def fit_many(fleet: Union[str, "os.PathLike[str]", Mapping[str, Any], pd.DataFrame], client: Optional[Any] = None,
             **options: Any) -> FleetResult:
    """Fits every group of a fleet on a ``dask.distributed`` cluster, one task per group.

    Parameters
    ----------
    fleet
        A manifest CSV (``file``, ``typecode``: grouped by type), a mapping ``{name: flights}`` (each value as
        ``ste.fit`` takes it), or a table with ``typecode`` and ``flight_id`` columns.
    client
        A ``dask.distributed.Client``; without one a ``LocalCluster`` of one single-threaded worker process per
        core (at most one per group) is started for the call and closed after it.
    **options
        ``ste.fit``'s keyword arguments, the same for every group (``map_only=True``, ``draws=500``, ...).

    Returns
    -------
    FleetResult
        Each group's `FitResult`, the groups that failed with their errors, and the drag-polar table.
    """
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError as exc:  # an optional dependency
        raise ImportError("fit_many needs dask.distributed: pip install 'dask[distributed]'") from exc
    groups = _groups_of(fleet)
    if not groups:
        raise ValueError("fit_many: the fleet has no groups")
    if "progress" in options:
        raise TypeError("fit_many: progress is not passed to the workers; watch the cluster's dashboard")
    own_cluster = None
    if client is None:
        workers = max(1, min(len(groups), os.cpu_count() or 1))
        own_cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(own_cluster)
    try:
        futures = {name: client.submit(_fit_group, flights, options, key=f"ste-fit-{name}", pure=False)
                   for name, flights in groups.items()}
        outcomes = {name: f.result() for name, f in futures.items()}
    finally:
        if own_cluster is not None:
            client.close()
            own_cluster.close()
    results: Dict[str, FitResult] = {}
    errors: Dict[str, Dict[str, Any]] = {}
    for name, o in outcomes.items():
        if o["error"]:
            errors[name] = o["error"]
        else:
            results[name] = FitResult(o["files"], o["report"], o["log"])
    return FleetResult(results, errors)
