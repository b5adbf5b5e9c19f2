"""ste: drag polars of aircraft types from ADS-B trajectories (the STE drag-polar engine).

    import ste
    result = ste.fit("climb.csv")                  # a path, a DataFrame, a traffic Flight, or a list
    result.cd0, result.e, result.k                 # posterior means
    result.masses                                  # one row per flight
    idata = result.to_arviz()                      # ArviZ InferenceData with the sampler statistics
    result.save("out")                             # the files of ste_fit --out

A fit is ``ste_fit``'s, run in this process: every option of the tool is a
keyword argument (``--thrust-calibration none`` is ``thrust_calibration="none"``,
``--map-only`` is ``map_only=True``), checked as the tool checks it, and a
failure is an exception carrying the tool's message, exit code, file, line
and column. The documentation of the options and outputs is the tool's:
docs/ste_fit.md and docs/outputs.md; this package's page is docs/python.md.
"""

from __future__ import annotations

import os
import sys
from typing import Any, Callable, Dict, List, Optional, Sequence, Union

import numpy as np
import pandas as pd

from . import _ste
from ._errors import (ConfigError, DataError, FitFailedError, Interrupted, NoInputError, SteError, UsageError,
                      error_for)
from ._inputs import collect, numeric_array
from ._fleet import FleetResult, fit_many
from ._result import FitResult, TypeResult
from ._sets import GapResult, Simulation

__version__ = _ste.version()

__all__ = [
    "fit", "fit_many", "simulate", "gap", "aircraft", "thrust", "drag_polar_table", "FitResult", "TypeResult",
    "FleetResult", "Simulation", "GapResult", "SteError", "UsageError",
    "ConfigError", "DataError", "NoInputError", "FitFailedError", "Interrupted", "__version__",
]

# Keyword arguments that are not ste_fit options.
_NOT_OPTIONS = {"out", "force", "plots", "quiet"}


def _option_args(options: Dict[str, Any]) -> List[str]:
    """Keyword arguments as ste_fit's options: name_with_underscores=value -> --name-with-underscores value."""
    args: List[str] = []
    for name, value in options.items():
        if name in _NOT_OPTIONS:
            raise TypeError(f"fit() got the option {name!r}, which the package handles itself "
                            f"(save the result with result.save(dir); progress with progress=)")
        if value is None or value is False:
            continue
        flag = "--" + name.replace("_", "-")
        if value is True:
            args.append(flag)
        elif isinstance(value, (list, tuple)):
            if name in ("phases",):
                args += [flag, ",".join(str(v) for v in value)]
            else:  # repeatable options (column=, unit=)
                for v in value:
                    args += [flag, str(v)]
        elif isinstance(value, dict):  # column={"altitude": "ALT_FT"} -> --column altitude=ALT_FT
            for k, v in value.items():
                args += [flag, f"{k}={v}"]
        else:
            args += [flag, str(value)]
    return args


def _interactive() -> bool:
    """Whether someone is watching: a terminal on stderr, or a Jupyter kernel."""
    return "ipykernel" in sys.modules or (hasattr(sys.stderr, "isatty") and sys.stderr.isatty())


def _progress_callback(progress: Union[None, bool, str, Callable[[str, float, bool], Any]]):
    """The callback given; a tqdm bar per stage for True, or for "auto" when someone is watching and tqdm is
    installed; else None."""
    if progress is None or progress is False:
        return None
    if callable(progress):
        return progress
    if progress == "auto" and not _interactive():
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None
    bars: Dict[str, Any] = {}

    def show(label: str, fraction: float, finished: bool) -> None:
        bar = bars.get(label)
        if bar is None:
            bar = bars[label] = tqdm(total=100, desc=label.replace("ste_fit ", ""), unit="%")
        bar.update(int(round(100 * fraction)) - bar.n)
        if finished:
            bar.close()

    return show


def fit(flights: Any, typecode: Optional[str] = None, model: str = "kinematic", map_only: bool = False,
        chains: int = 4, draws: int = 2000, seed: Optional[int] = None,
        progress: Union[None, bool, str, Callable[[str, float, bool], Any]] = "auto", **options: Any) -> FitResult:
    """Fits the drag polar and masses of each aircraft type in ``flights``, as ``ste_fit`` does.

    Parameters
    ----------
    flights
        A path (a trajectory CSV, a directory of them, a manifest), a pandas DataFrame in the layout of
        `traffic` and OpenSky exports (one flight, or several told apart by a ``flight_id`` column), an
        object with such a ``.data`` DataFrame (a `traffic` ``Flight`` or ``Traffic``), or a list of these.
        Tables are read by the engine's CSV reader in memory: their columns and units are a file's.
    typecode
        The ICAO type designator where the flights have no ``typecode`` column (``--type``; it also
        overrides the column).
    model
        ``"kinematic"`` (the default: the latent trajectory and a mass per flight) or ``"paper"``.
    map_only
        Stop at the MAP point (Laplace uncertainty only).
    chains, draws, seed
        The sampler's chains, kept draws per chain and random seed (the same seed, the same draws).
    progress
        ``callback(stage, fraction, finished)`` told each stage's progress; ``True`` for tqdm bars;
        ``"auto"`` (the default) for tqdm bars in a terminal or a notebook when tqdm is installed; ``None``
        for nothing.
    **options
        Any other option of ``ste_fit`` by its long name with underscores (docs/ste_fit.md):
        ``phases="climb,descent"``, ``thrust_calibration="none"``, ``warmup=500``, ``fuel_flow="total"``,
        ``column={"altitude": "ALT_FT"}``, ``unit=["altitude=m"]``, ...

    Returns
    -------
    FitResult
        The output set of ``ste_fit --out`` and each type's results.

    Raises
    ------
    UsageError, ConfigError, DataError, NoInputError, FitFailedError
        The run failed, with the tool's message, exit code, file, line and column.
    Interrupted
        Ctrl-C: sampling stopped; ``.result`` holds what exists, marked interrupted.
    """
    inputs = collect(flights)
    args = ["--model", model, "--chains", str(chains), "--draws", str(draws)]
    if typecode:
        args += ["--type", typecode]
    if map_only:
        args.append("--map-only")
    if seed is not None:
        args += ["--seed", str(seed)]
    args += _option_args(options)
    args += ["--"] + inputs.paths if inputs.paths else []
    run = _ste.run_fit(args, inputs.texts, _progress_callback(progress))
    files = run["files"]
    result = FitResult(files, run["out"], run["err"], interrupted=run["interrupted"]) if files else None
    if run["interrupted"]:
        raise Interrupted(result)
    _raise_on_failure(run, inputs.table_names)
    return result


# Exit codes of the tools and the kinds of failure they stand for (docs/reliability.md).
_KIND_OF_EXIT = {64: "usage", 65: "data", 66: "no_input", 70: "internal", 71: "resource", 73: "cant_create",
                 78: "config"}


def _raise_on_failure(run: Dict[str, Any], table_names: Sequence[str]) -> None:
    """Raises the exception of a failed run: its kind, message, file, line and column (and the DataFrame row
    of a table's line)."""
    code = run["exit_code"]
    if code == 0:
        return
    failure = run["failure"]
    if failure is None:  # a failure the run reported by message only: its last line and its exit code
        lines = [line.split(": ", 1)[-1] for line in run["err"].strip().splitlines() if line]
        failure = {"kind": _KIND_OF_EXIT.get(code, "internal"), "file": "", "line": 0, "column": 0,
                   "message": lines[-1] if lines else f"exit code {code}"}
    row = None
    if failure["file"] in table_names and failure["line"] >= 2:
        row = failure["line"] - 2  # line 1 is the header
    raise error_for(failure["kind"])(failure["message"], exit_code=code, kind=failure["kind"], file=failure["file"],
                                     line=failure["line"], column=failure["column"], row=row, log=run["err"])


def simulate(typecode: str, flights: int = 10, seed: Optional[int] = None, cd0: Optional[float] = None,
             e: Optional[float] = None, effects: Union[None, Dict[str, Any], Sequence[str]] = None,
             **options: Any) -> Simulation:
    """Simulates ADS-B climbs (or whole flights) of a type from a known drag polar, as ``ste_sim`` does.

    Parameters
    ----------
    typecode
        The ICAO type designator (built-in types: ``ste_sim --help``).
    flights, seed
        How many flights, and the random seed (flight i is the same whatever ``flights``).
    cd0, e
        The true polar (default: the type's OpenAP C_D0; e at the centre of ``ste_fit``'s prior).
    effects
        Unmodelled effects, ``{"wind": 25, "bank": "25,duration=60"}`` or ``["wind=25"]`` (``--effect``).
    **options
        Any other option of ``ste_sim`` by its long name with underscores (docs/ste_sim.md):
        ``whole_flight=True``, ``tas=True``, ``mass_range="50000,70000"``, ``no_noise=True``, ...

    Returns
    -------
    Simulation
        ``.flights`` (a DataFrame per flight), ``.table`` (all of them with a ``flight_id``), ``.truth``
        (``truth.json``), ``.save(dir)``.
    """
    args = ["--type", typecode, "--flights", str(flights), "--quiet"]
    if seed is not None:
        args += ["--seed", str(seed)]
    if cd0 is not None:
        args += ["--cd0", repr(float(cd0))]
    if e is not None:
        args += ["--e", repr(float(e))]
    specs = [f"{k}={v}" for k, v in effects.items()] if isinstance(effects, dict) else list(effects or [])
    for spec in specs:
        args += ["--effect", spec]
    args += _option_args(options)
    run = _ste.run_sim(args)
    if run["interrupted"]:
        raise KeyboardInterrupt
    _raise_on_failure(run, [])
    return Simulation(run["files"], run["err"])


def gap(flights: Any, typecode: Optional[str] = None, effects: Optional[Sequence[str]] = None,
        seed: Optional[int] = None, progress: Union[None, bool, Callable[[str], Any]] = None,
        **options: Any) -> GapResult:
    """Diagnoses the sim-to-real gap of the kinematic model on ``flights``, as ``ste_gap`` does: how far they
    are from flights simulated from the fitted model, where the misfit lies, which candidate effect explains it
    and how far the gap shrinks once it is added (docs/gap.md).

    Parameters
    ----------
    flights
        As for `fit`: paths, DataFrames, `traffic` objects, or a list of them.
    typecode
        The type where the flights have no ``typecode`` column (``--type``).
    effects
        The candidate effects to try (default: all; names as ``ste_gap --help`` lists them).
    seed
        The seed of the reference simulation.
    progress
        ``callback(message)`` told each stage, or ``True`` to print them.
    **options
        Any other option of ``ste_gap`` by its long name with underscores (docs/ste_gap.md):
        ``holdout=True``, ``thrust_calibration="none"``, ``folds=5``, ...

    A Ctrl-C during the diagnosis is raised as ``KeyboardInterrupt`` once the diagnosis has finished: unlike a
    fit's sampling, it has no point to stop at.
    """
    inputs = collect(flights)
    args = ["--quiet"] if progress is None or progress is False else []
    if typecode:
        args += ["--type", typecode]
    if effects:
        args += ["--effects", ",".join(effects)]
    if seed is not None:
        args += ["--seed", str(seed)]
    args += _option_args(options)
    args += ["--"] + inputs.paths if inputs.paths else []
    callback = print if progress is True else (progress or None)
    run = _ste.run_gap(args, inputs.texts, callback)
    if run["interrupted"]:
        raise KeyboardInterrupt
    _raise_on_failure(run, inputs.table_names)
    return GapResult(run["files"], run["out"], run["err"])


def aircraft(typecode: str, engine: str = "default") -> Dict[str, Any]:
    """One type of the engine's aircraft table: wing, masses, engine, OpenAP's polar (``engine``:
    ``"default"``, ``"max-thrust"`` or an engine name of data/engines.csv). Unknown: ``LookupError``."""
    return _ste.aircraft(typecode.upper(), engine)


def thrust(typecode: str, altitude_ft: Any, tas_kt: Any, vertical_rate_fpm: Any = 0.0, dT: float = 0.0,
           engine: str = "default", atmosphere: str = "isa") -> np.ndarray:
    """The maximum-climb thrust of all engines [N] of a type (Bartel & Young as OpenAP evaluates it, without
    the thrust calibration): at pressure altitude [ft], true airspeed [kt], vertical rate [ft/min], ISA + dT [K].
    The arguments broadcast against each other. ``atmosphere="isa"`` is the engine's; ``"openap"`` is
    OpenAP 2.6.2's (a rounded density exponent; dT shifts sea-level pressure), to compare with its numbers."""
    h, v, roc = np.broadcast_arrays(numeric_array(altitude_ft), numeric_array(tas_kt), numeric_array(vertical_rate_fpm))
    values = _ste.climb_thrust(typecode.upper(), engine, v.tolist(), h.tolist(), roc.tolist(), float(dT), atmosphere)
    return np.asarray(values).reshape(h.shape)


def drag_polar_table(results: Union[FitResult, FleetResult, Sequence[FitResult]]) -> pd.DataFrame:
    """The drag-polar table (``drag_polar_table.csv``) of one fit, a fleet or several fits, one row per type:
    C_D0, k, e with their sds, the flights, the source (posterior or MAP) and the warning."""
    if isinstance(results, FleetResult):
        return results.drag_polar_table
    if isinstance(results, FitResult):
        results = [results]
    tables = [r.drag_polar_table for r in results]
    return pd.concat(tables, ignore_index=True) if tables else pd.DataFrame()
