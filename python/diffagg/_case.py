"""Writing the dictionaries of a case (``system/*``).

New dictionaries are written from Python mappings by :func:`write_dictionary`; an existing
``decomposeParDict`` is edited with PyFoam's parser so the user's other settings survive.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from ._exceptions import ConfigError, PathLike, ReadError
from ._foamio import Entry, _atomic_write, _header, format_entries, write_field_list
from ._settings import AggregateSettings

__all__ = [
    "decomposition_settings",
    "ensure_decompose_par_dict",
    "prepare_case",
    "write_aggregate_dict",
    "write_control_dict",
    "write_decompose_par_dict",
    "write_dictionary",
    "write_fv_schemes",
    "write_fv_solution",
]

AGGREGATE_DICT = "diffusionAggregateDict"
CELL_DECOMPOSITION = "cellDecomposition"
_FOOTER = "\n// ************************************************************************* //\n"


def write_dictionary(
    path: PathLike, entries: Mapping[str, Entry], object_name: str | None = None
) -> Path:
    """Write an OpenFOAM dictionary file (ASCII, class ``dictionary``) from a mapping.

    Parameters
    ----------
    path
        The file (parent folders are created); written atomically.
    entries
        Keyword -> value, formatted by :func:`diffagg.format_entries` (nested mappings become
        sub-dictionaries, sequences lists, bools ``true``/``false``; strings are verbatim).
    object_name
        The header's ``object``; defaults to the file name.

    Returns
    -------
    pathlib.Path
        The path written.
    """
    path = Path(path)
    location = path.parent.name
    text = format_entries(entries) + _FOOTER
    header = _header("dictionary", object_name or path.name, False, location)
    _atomic_write(path, [header, text.encode()])
    return path


def write_control_dict(
    case: PathLike,
    application: str = "diffusionAggregate",
    binary: bool = True,
    write_precision: int = 17,
    **entries: Entry,
) -> Path:
    """Write ``system/controlDict``.

    The defaults suit a single-step utility: start and end at 0, ``writePrecision 17`` (needed
    for serial-versus-parallel comparisons at 1e-10 to mean anything in ASCII).

    Parameters
    ----------
    case
        The case folder.
    application
        The ``application`` entry.
    binary
        ``writeFormat binary`` (default) or ``ascii``.
    write_precision
        ``writePrecision``.
    **entries
        Further entries, or overrides (e.g. ``endTime=1``, ``deltaT=0.1``).

    Returns
    -------
    pathlib.Path
        The path written.
    """
    content: dict[str, Entry] = {
        "application": application,
        "startFrom": "startTime",
        "startTime": 0,
        "stopAt": "endTime",
        "endTime": 0,
        "deltaT": 1,
        "writeControl": "timeStep",
        "writeInterval": 1,
        "purgeWrite": 0,
        "writeFormat": "binary" if binary else "ascii",
        "writePrecision": write_precision,
        "writeCompression": "off",
        "timeFormat": "general",
        "timePrecision": 6,
        "runTimeModifiable": False,
    }
    content.update(entries)
    return write_dictionary(Path(case) / "system" / "controlDict", content)


def write_fv_schemes(
    case: PathLike, laplacian: str = "Gauss linear corrected", **entries: Entry
) -> Path:
    """Write a minimal valid ``system/fvSchemes`` (implicit Euler in time, linear Laplacian).

    Parameters
    ----------
    case
        The case folder.
    laplacian
        ``laplacianSchemes { default ... }``; the ``snGradSchemes`` default follows its
        correction (``corrected``/``uncorrected``...).
    **entries
        Overrides of whole sub-dictionaries (e.g. ``ddtSchemes={"default": "steadyState"}``).

    Returns
    -------
    pathlib.Path
        The path written.
    """
    correction = laplacian.split()[-1] if len(laplacian.split()) >= 3 else "corrected"
    content: dict[str, Entry] = {
        "ddtSchemes": {"default": "Euler"},
        "gradSchemes": {"default": "Gauss linear"},
        "divSchemes": {"default": "none"},
        "laplacianSchemes": {"default": laplacian},
        "interpolationSchemes": {"default": "linear"},
        "snGradSchemes": {"default": correction},
    }
    content.update(entries)
    return write_dictionary(Path(case) / "system" / "fvSchemes", content)


def write_fv_solution(
    case: PathLike,
    fields: str = '"(T|alpha.*|U.*|F.*)"',
    tolerance: float = 1e-12,
    **entries: Entry,
) -> Path:
    """Write a minimal valid ``system/fvSolution``: PCG/DIC for the given fields, ``SIMPLE``.

    Parameters
    ----------
    case
        The case folder.
    fields
        Key of the solver entry (a regular expression in quotes matches several fields).
    tolerance
        Absolute solver tolerance (``relTol 0``).
    **entries
        Further top-level entries or overrides.

    Returns
    -------
    pathlib.Path
        The path written.
    """
    content: dict[str, Entry] = {
        "solvers": {
            fields: {
                "solver": "PCG",
                "preconditioner": "DIC",
                "tolerance": tolerance,
                "relTol": 0,
                "maxIter": 1000,
            }
        },
        "SIMPLE": {"nNonOrthogonalCorrectors": 0},
    }
    content.update(entries)
    return write_dictionary(Path(case) / "system" / "fvSolution", content)


def prepare_case(
    case: PathLike, laplacian: str = "Gauss linear corrected", keep: bool = False
) -> Path:
    """Set up a case folder: ``0/``, ``constant/`` and the minimal ``system/`` dictionaries
    (``controlDict`` binary, ``fvSchemes`` with ``laplacian``, ``fvSolution``).

    Parameters
    ----------
    case
        The case folder (created).
    laplacian
        The ``laplacianSchemes`` default of ``fvSchemes``.
    keep
        Leave dictionaries that exist (a mesh builder in a user's case); otherwise write all
        three.

    Returns
    -------
    pathlib.Path
        The case folder.
    """
    case = Path(case)
    for folder in ("0", "constant", "system"):
        (case / folder).mkdir(parents=True, exist_ok=True)
    system = case / "system"
    if not (keep and (system / "controlDict").is_file()):
        write_control_dict(case, binary=True)
    if not (keep and (system / "fvSchemes").is_file()):
        write_fv_schemes(case, laplacian=laplacian)
    if not (keep and (system / "fvSolution").is_file()):
        write_fv_solution(case)
    return case


def write_aggregate_dict(
    case: PathLike,
    settings: AggregateSettings | None = None,
    comments: bool = False,
    folder: str = "system",
    **entries: Entry,
) -> Path:
    """Write ``<folder>/diffusionAggregateDict`` from settings or keyword arguments.

    The keys go through :class:`diffagg.AggregateSettings`: an unknown key (or ``<model>Coeffs``
    key) is refused, listing the valid ones and the nearest, before anything is written.

    Parameters
    ----------
    case
        The case folder.
    settings
        The settings (``AggregateSettings().full()`` is every key at its default); or give the
        keys as keyword arguments instead.
    comments
        Write each key's meaning and default above it (as ``diffagg init`` does).
    folder
        ``system`` (diffusionAggregate) or ``constant`` (diffusionDPMFoam).
    **entries
        Dictionary keys: nested mappings become sub-dictionaries, lists lists, bools
        ``true``/``false``.

    Examples
    --------
    >>> write_aggregate_dict(case, cloud="particles", outputs=["alpha", "U", "F"],
    ...                      bandwidth=6, smoothing="implicitEuler",
    ...                      implicitEulerCoeffs={"nSteps": 8})  # doctest: +SKIP

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    ConfigError
        On an unknown key, or both ``settings`` and keyword arguments.
    """
    path = Path(case) / folder / AGGREGATE_DICT
    if settings is None:
        settings = AggregateSettings.from_entries(entries, where=str(path))
    elif entries:
        raise ConfigError("write_aggregate_dict: give settings or keys, not both")
    header = _header("dictionary", AGGREGATE_DICT, False, folder)
    _atomic_write(path, [header, (settings.text(comments) + _FOOTER).encode()])
    return path


def _split(n: int) -> list[int]:
    """Subdomains per direction for ``n`` processors: slabs along x."""
    return [n, 1, 1]


def write_decompose_par_dict(
    case: PathLike,
    n: int,
    method: str = "simple",
    divisions: Sequence[int] | None = None,
    cell_decomposition: npt.ArrayLike | None = None,
) -> Path:
    """Write ``system/decomposeParDict``.

    Parameters
    ----------
    case
        The case folder.
    n
        ``numberOfSubdomains``.
    method
        ``simple``, ``hierarchical`` or ``manual`` (scotch/metis are not available here).
    divisions
        Subdomains per direction for ``simple``/``hierarchical``; default ``(n, 1, 1)``.
    cell_decomposition
        For ``manual``: the processor of every cell, written as the ``labelList`` file
        ``constant/cellDecomposition`` (the ``dataFile``).

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    ConfigError
        If the settings are inconsistent.
    """
    case = Path(case)
    if n < 1:
        raise ConfigError(f"numberOfSubdomains must be >= 1, got {n}")
    content: dict[str, Entry] = {"numberOfSubdomains": n, "method": method}
    if method in ("simple", "hierarchical"):
        div = list(divisions) if divisions is not None else _split(n)
        if len(div) != 3 or int(np.prod(div)) != n:
            raise ConfigError(f"{method} decomposition: divisions {div} do not multiply to {n}")
        coeffs: dict[str, Entry] = {"n": div, "delta": 0.001}
        if method == "hierarchical":
            coeffs["order"] = "xyz"
        content["coeffs"] = coeffs
    elif method == "manual":
        if cell_decomposition is None:
            raise ConfigError("manual decomposition needs cell_decomposition (cell -> processor)")
        procs = np.asarray(cell_decomposition)
        if procs.ndim != 1 or not np.issubdtype(procs.dtype, np.integer):
            raise ConfigError("cell_decomposition must be a 1-D array of processor numbers")
        if procs.size and (procs.min() < 0 or procs.max() >= n):
            raise ConfigError(
                f"cell_decomposition has processors {procs.min()}..{procs.max()}, "
                f"outside 0..{n - 1}"
            )
        write_field_list(
            case / "constant" / CELL_DECOMPOSITION, procs, "labelList", location="constant"
        )
        content["coeffs"] = {"dataFile": f'"{CELL_DECOMPOSITION}"'}
    else:
        raise ConfigError(
            f"decomposition method {method!r} is not available (use simple, hierarchical or manual)"
        )
    return write_dictionary(case / "system" / "decomposeParDict", content)


_PYFOAM_QUIET = False


def _quiet_pyfoam_parser() -> None:
    """Keep PyFoam's dictionary parser from writing its table cache into TMPDIR.

    PyFoam's ``PlyParser`` has PLY write ``PlyParser_FoamFileParser_parsetab.py`` into a
    ``PyFoam_<user>`` folder it creates in TMPDIR. The tables are rebuilt in memory instead
    (tens of ms a dictionary), so reading a case writes nothing outside it.
    """
    global _PYFOAM_QUIET
    if _PYFOAM_QUIET:
        return
    import tempfile

    from PyFoam.Basics import PlyParser

    build = PlyParser.yacc.yacc

    def yacc_in_memory(*args: Any, **kw: Any) -> Any:
        kw.update(write_tables=False, debug=False)
        return build(*args, **kw)

    PlyParser.yacc.yacc = yacc_in_memory
    PlyParser.getUserTempDir = tempfile.gettempdir  # the folder is no longer written to
    _PYFOAM_QUIET = True


def _parsed(path: Path) -> Any:
    from PyFoam.Error import PyFoamException
    from PyFoam.RunDictionary.ParsedParameterFile import ParsedParameterFile

    _quiet_pyfoam_parser()
    try:
        return ParsedParameterFile(str(path), noHeader=False)
    except (PyFoamException, OSError) as exc:
        raise ReadError(path, f"cannot parse: {exc}") from None


def _coeffs(parsed: Any, method: str) -> Any:
    for key in (f"{method}Coeffs", "coeffs"):
        if key in parsed.content:
            return parsed[key]
    return None


def decomposition_settings(case: PathLike) -> dict[str, Any]:
    """Read ``numberOfSubdomains``, ``method`` and, for ``manual``, the data file path.

    Parameters
    ----------
    case
        The case folder.

    Returns
    -------
    dict
        ``{"n": int, "method": str, "dataFile": pathlib.Path | None}``.

    Raises
    ------
    ReadError
        If ``system/decomposeParDict`` is missing or cannot be parsed.
    """
    case = Path(case)
    path = case / "system" / "decomposeParDict"
    if not path.is_file():
        raise ReadError(path, "missing")
    parsed = _parsed(path)
    try:
        n = int(parsed["numberOfSubdomains"])
        method = str(parsed["method"])
    except (KeyError, ValueError, TypeError):
        raise ReadError(path, "needs numberOfSubdomains and method") from None
    data_file = None
    if method == "manual":
        coeffs = _coeffs(parsed, method)
        if coeffs is None or "dataFile" not in coeffs:
            raise ReadError(path, "manual decomposition needs manualCoeffs { dataFile ...; }")
        name = str(coeffs["dataFile"]).strip('"')
        data_file = Path(name) if Path(name).is_absolute() else case / "constant" / name
    return {"n": n, "method": method, "dataFile": data_file}


def ensure_decompose_par_dict(case: PathLike, n: int, method: str = "simple") -> Path:
    """Make ``system/decomposeParDict`` decompose into ``n`` subdomains.

    An absent dictionary is written with ``method``. An existing one keeps its method and other
    entries; only ``numberOfSubdomains`` is set (and, for ``simple``/``hierarchical``, the
    divisions ``n`` are reset to ``(n 1 1)`` if they no longer multiply to ``n``).

    Parameters
    ----------
    case
        The case folder.
    n
        Number of subdomains.
    method
        Method for a new dictionary.

    Returns
    -------
    pathlib.Path
        The dictionary.
    """
    case = Path(case)
    path = case / "system" / "decomposeParDict"
    if not path.is_file():
        return write_decompose_par_dict(case, n, method)
    settings = decomposition_settings(case)
    if settings["n"] == n and settings["method"] != "manual":
        return path
    if settings["method"] == "manual":
        if settings["n"] != n:
            raise ConfigError(
                f"{path}: manual decomposition into {settings['n']} subdomains, "
                f"but {n} processes were asked for"
            )
        return path
    parsed = _parsed(path)
    parsed["numberOfSubdomains"] = n
    coeffs = _coeffs(parsed, settings["method"])
    if coeffs is not None and "n" in coeffs:
        try:
            ok = int(np.prod([int(v) for v in coeffs["n"]])) == n
        except (TypeError, ValueError):
            ok = False
        if not ok:
            coeffs["n"] = _split(n)
    parsed.writeFile()
    return path
