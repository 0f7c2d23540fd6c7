"""Exception classes of :mod:`diffagg`.

Every message names the file (or program) concerned and says what is wrong with it.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Union

__all__ = ["ConfigError", "DiffaggError", "FoamError", "ReadError", "WriteError"]

PathLike = Union[str, "os.PathLike[str]"]


class DiffaggError(Exception):
    """Base class of all errors raised by :mod:`diffagg`."""


class ReadError(DiffaggError):
    """A file could not be read or does not have the expected content.

    Parameters
    ----------
    path
        The file that was being read.
    message
        What is wrong with it.
    """

    def __init__(self, path: PathLike, message: str) -> None:
        self.path = Path(path)
        self.message = message
        super().__init__(f"{self.path}: {message}")


class WriteError(DiffaggError):
    """A file could not be written, or the data given cannot be written to it.

    Parameters
    ----------
    path
        The file that was being written.
    message
        What is wrong.
    """

    def __init__(self, path: PathLike, message: str) -> None:
        self.path = Path(path)
        self.message = message
        super().__init__(f"{self.path}: {message}")


class ConfigError(DiffaggError):
    """Invalid input: particle data, case settings or the OpenFOAM environment."""


class FoamError(DiffaggError):
    """An OpenFOAM program failed.

    Parameters
    ----------
    app
        The program (e.g. ``"blockMesh"``).
    logfile
        Its log file, or ``None`` if it could not be started.
    fatal_text
        The ``FOAM FATAL ERROR`` / ``FOAM FATAL IO ERROR`` block from the log (or the tail of the
        log, or another explanation, if there is no such block).
    returncode
        The exit status of the program, if it ran.
    """

    def __init__(
        self,
        app: str,
        logfile: PathLike | None,
        fatal_text: str,
        returncode: int | None = None,
    ) -> None:
        self.app = app
        self.logfile = Path(logfile) if logfile is not None else None
        self.fatal_text = fatal_text.strip()
        self.returncode = returncode
        where = f" (log: {self.logfile})" if self.logfile is not None else ""
        status = f" with exit status {returncode}" if returncode is not None else ""
        super().__init__(f"{app} failed{status}{where}:\n{self.fatal_text}")
