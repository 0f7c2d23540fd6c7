"""The build chain: Allwmake is incremental, uses an active OpenFOAM, and says what it needs."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _run(cmd: list[str], env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=600, check=False
    )


def _clean_env() -> dict[str, str]:
    keep = ("PATH", "HOME", "LANG", "TERM")
    path = ":".join(
        p for p in os.environ["PATH"].split(":") if "OpenFOAM" not in p and "platforms" not in p
    )
    env = {k: os.environ[k] for k in keep if k in os.environ}
    env["PATH"] = path
    return env


def test_second_allwmake_compiles_nothing() -> None:
    first = _run(["./Allwmake"], _clean_env())
    assert first.returncode == 0, first.stderr
    second = _run(["./Allwmake"], _clean_env())
    assert second.returncode == 0, second.stderr
    lines = second.stdout.splitlines()
    assert not [line for line in lines if line.strip().startswith(("c++:", "ld:", "dep:"))]
    assert (ROOT / "build" / "openfoam-env.sh").is_file()


def test_allwmake_uses_an_active_openfoam_environment() -> None:
    """A user's own OpenFOAM (WM_PROJECT_DIR set, wmake on PATH) is used as it is."""
    env = _clean_env()
    script = f". {ROOT}/build/openfoam-env.sh && ./Allwmake"
    out = _run(["bash", "-c", script], env)
    assert out.returncode == 0, out.stderr
    assert "using the active OpenFOAM v" in out.stdout


def test_allwmake_rejects_an_incomplete_installation(tmp_path: Path) -> None:
    env = _clean_env()
    env["WM_PROJECT_DIR"] = str(tmp_path)  # no etc/controlDict, no wmake
    # Without the Debian-built environment file the script must stop and say what it needs
    out = _run(
        ["bash", "-c", f"cd {tmp_path} && cp -r {ROOT}/Allwmake {ROOT}/etc . && ./Allwmake"], env
    )
    assert out.returncode != 0
    assert "not a complete OpenFOAM installation" in out.stderr


def test_setup_says_what_it_needs_without_debian(tmp_path: Path) -> None:
    """No dpkg (not Debian) and no OpenFOAM: a message naming both ways out."""
    bindir = tmp_path / "bin"
    bindir.mkdir()
    for tool in ("dirname", "bash"):
        (bindir / tool).symlink_to(subprocess.check_output(["which", tool], text=True).strip())
    out = subprocess.run(
        [str(bindir / "bash"), str(ROOT / "etc" / "setupOpenFOAM")],
        env={"PATH": str(bindir)},
        capture_output=True,
        text=True,
        check=False,
    )
    assert out.returncode != 0
    assert "not a Debian-based system" in out.stderr
    assert "WM_PROJECT_DIR" in out.stderr


def test_environment_script_gives_an_openfoam_shell() -> None:
    script = (
        f". {ROOT}/etc/bashrc && echo WM=$WM_PROJECT_DIR && command -v diffusionAggregate"
        " && command -v wmake && echo ROOT=${OMPI_ALLOW_RUN_AS_ROOT:-unset}"
    )
    out = _run(["bash", "-c", script], _clean_env())
    assert out.returncode == 0, out.stderr
    assert "WM=" + str(ROOT / "build") in out.stdout
    assert "diffusionAggregate" in out.stdout
    expected = "1" if os.geteuid() == 0 else "unset"
    assert f"ROOT={expected}" in out.stdout
