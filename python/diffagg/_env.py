"""Locating the OpenFOAM environment the toolkit's programs run in."""

from __future__ import annotations

import os
import re
from pathlib import Path

from ._exceptions import ConfigError

__all__ = ["apply_foam_environment", "env_file", "foam_environment"]

_ENV_FILE = Path("build") / "openfoam-env.sh"
_ASSIGN = re.compile(r"^\s*(?:export\s+)?([A-Za-z_][A-Za-z0-9_]*)=(.*?)\s*$")
_VAR = re.compile(r"\$(?:\{([A-Za-z_][A-Za-z0-9_]*)\}|([A-Za-z_][A-Za-z0-9_]*))")


def _valid_project_dir(value: str | None) -> bool:
    return bool(value) and (Path(value) / "etc" / "controlDict").is_file()


def env_file() -> Path:
    """Return the path of the environment file written by ``./Allwmake``.

    It is ``$DIFFAGG_ROOT/build/openfoam-env.sh`` if ``DIFFAGG_ROOT`` is set, else
    ``build/openfoam-env.sh`` in the source tree this package lives in.

    Returns
    -------
    pathlib.Path
        The path (which need not exist).
    """
    root = os.environ.get("DIFFAGG_ROOT")
    if root:
        return Path(root) / _ENV_FILE
    return Path(__file__).resolve().parents[2] / _ENV_FILE


def _parse_env_file(path: Path, base: dict[str, str]) -> dict[str, str]:
    """Parse lines ``export NAME="value"`` (``$VAR`` expanded against what is known so far)."""
    env = dict(base)

    def expand(text: str) -> str:
        return _VAR.sub(lambda m: env.get(m.group(1) or m.group(2), ""), text)

    for lineno, line in enumerate(path.read_text().splitlines(), start=1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        match = _ASSIGN.match(line)
        if match is None:
            raise ConfigError(f"{path}:{lineno}: expected 'export NAME=\"value\"', got {line!r}")
        name, raw = match.groups()
        if len(raw) >= 2 and raw[0] == raw[-1] == "'":
            value = raw[1:-1]
        elif len(raw) >= 2 and raw[0] == raw[-1] == '"':
            value = expand(re.sub(r'\\(["\\$`])', r"\1", raw[1:-1]))
        else:
            value = expand(raw)
        env[name] = value
    return env


def _prepend(env: dict[str, str], name: str, folder: Path) -> None:
    parts = [p for p in env.get(name, "").split(os.pathsep) if p]
    if str(folder) not in parts:
        env[name] = os.pathsep.join([str(folder), *parts])


def _add_project_paths(env: dict[str, str]) -> None:
    """Put the project's built utility and library first, as ``etc/bashrc`` does."""
    root = env_file().parents[1]
    platform = root / "platforms" / env.get("WM_OPTIONS", "linux64GccDPInt32Opt")
    env["FOAM_USER_APPBIN"] = str(platform / "bin")
    env["FOAM_USER_LIBBIN"] = str(platform / "lib")
    _prepend(env, "PATH", platform / "bin")
    _prepend(env, "LD_LIBRARY_PATH", platform / "lib")


def foam_environment() -> dict[str, str]:
    """Return the environment OpenFOAM programs (and ``diffusionAggregate``) must run in.

    If ``WM_PROJECT_DIR`` is set in :data:`os.environ` and points at an OpenFOAM tree (one with
    ``etc/controlDict``), that environment is used as it is. Otherwise the file written by
    ``./Allwmake`` (see :func:`env_file`) is parsed on top of :data:`os.environ`.

    When running as root, the variables Open MPI needs to allow that are added.

    Returns
    -------
    dict of str to str
        A complete environment (a copy; :data:`os.environ` is not changed).

    Raises
    ------
    ConfigError
        If no OpenFOAM environment can be found.
    """
    env = dict(os.environ)
    if not _valid_project_dir(env.get("WM_PROJECT_DIR")):
        path = env_file()
        if not path.is_file():
            raise ConfigError(
                f"no OpenFOAM environment: WM_PROJECT_DIR is not set (or has no etc/controlDict) "
                f"and {path} does not exist; run ./Allwmake in the diffagg source tree first "
                f"(or set DIFFAGG_ROOT to that tree)"
            )
        env = _parse_env_file(path, env)
        if not _valid_project_dir(env.get("WM_PROJECT_DIR")):
            raise ConfigError(
                f"{path}: WM_PROJECT_DIR={env.get('WM_PROJECT_DIR', '')!r} is not an OpenFOAM "
                f"tree (no etc/controlDict); rerun ./Allwmake"
            )
    _add_project_paths(env)
    # OpenFOAM's own scripts (and PyFoam's runners, for users who drive cases with them)
    # pick the mpirun flavour from WM_MPLIB
    env.setdefault("WM_MPLIB", "SYSTEMOPENMPI")
    env.setdefault("OMPI_MCA_rmaps_base_oversubscribe", "1")
    if getattr(os, "geteuid", lambda: -1)() == 0:
        env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
        env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    return env


def apply_foam_environment() -> dict[str, str]:
    """Update :data:`os.environ` with :func:`foam_environment` (so child processes inherit it).

    Returns
    -------
    dict of str to str
        The environment now in :data:`os.environ`.
    """
    env = foam_environment()
    os.environ.update(env)
    return env
