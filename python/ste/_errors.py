"""Exceptions of the package: one per kind of failure the engine reports.

Each carries what the command-line tools print and exit with: the message, the
file, line and column it names (0 where not applicable), the kind
(``data``, ``usage``, ``config``, ...) and the exit code ``ste_fit`` would
return. For a flight given as a DataFrame, ``row`` is the DataFrame row the
line is (0-based position), ``None`` otherwise.
"""

from __future__ import annotations

from typing import Optional


class SteError(Exception):
    """A run of the engine that failed."""

    exit_code: int
    kind: str
    file: str
    line: int
    column: int
    row: Optional[int]

    def __init__(self, message: str, *, exit_code: int, kind: str = "internal", file: str = "",
                 line: int = 0, column: int = 0, row: Optional[int] = None, log: str = ""):
        super().__init__(message)
        self.message = message
        self.exit_code = exit_code
        self.kind = kind
        self.file = file
        self.line = line
        self.column = column
        self.row = row
        self.log = log  # everything the run wrote on its error stream


class UsageError(SteError, ValueError):
    """A request the engine refuses: an unknown option, a bad value, a missing choice (exit 64)."""


class ConfigError(SteError, ValueError):
    """An unknown aircraft type or engine, invalid option values (exit 78)."""


class DataError(SteError):
    """Input data that cannot be used (exit 65): the file, line and column say where."""


class NoInputError(SteError, FileNotFoundError):
    """An input file that is missing or unreadable, or no input at all (exit 66)."""


class FitFailedError(SteError):
    """A fit that ran but did not converge, or an internal error (exit 70)."""


class Interrupted(KeyboardInterrupt):
    """Ctrl-C during a fit: sampling stopped as ``ste_fit`` stops on SIGINT.

    ``result`` holds what exists (MAP points, and the draws made so far, every
    chain cut to the shortest), marked interrupted, as ``ste_fit`` writes it.
    """

    def __init__(self, result):
        super().__init__("interrupted; the draws made so far are kept in .result, marked interrupted")
        self.result = result


_BY_KIND = {
    "usage": UsageError,
    "config": ConfigError,
    "data": DataError,
    "no_input": NoInputError,
    "internal": FitFailedError,
}


def error_for(kind: str) -> type:
    """The exception class of a failure kind."""
    return _BY_KIND.get(kind, SteError)
