"""Faults: a read-only case, a full disk, a second run, the inputs, the Python runner.

- Read-only case (a read-only bind mount) and full disk (a small tmpfs, filled to a chosen
  number of free bytes): the utility stops with an error naming the file, no half-written
  field and no temporary folder remain, and the previous results (fields and summary) are
  byte for byte what they were.
- A second run on the same time directory is idempotent (serial and parallel), and no run
  modifies an input: mesh, cloud, dictionaries, user fields, other times.
- The Python runner passes user strings as single arguments, never through a shell, and
  writes nothing outside the case (checked in a fresh working directory, HOME and TMPDIR).

The mounts need root; without it those tests are skipped. Every mount is undone.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import subprocess
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest

import diffagg

from ._hard import ALPHA, Box, F, U, aggregate_dict, random_particles, run_utility

OUTPUTS = ("0/alpha.particles", "0/U.particles", "0/F.particles")
SUMMARY = "postProcessing/diffusionAggregate/0/summary.json"


def _digest(case: Path, skip_logs: bool = True) -> dict[str, str]:
    return {
        str(f.relative_to(case)): hashlib.sha256(f.read_bytes()).hexdigest()
        for f in sorted(case.rglob("*"))
        if f.is_file() and not (skip_logs and f.name.startswith("log."))
    }


def _mount(*args: str) -> None:
    subprocess.run(["mount", *args], check=True, capture_output=True)


@contextmanager
def _mounted(*args: str, target: Path) -> Iterator[Path]:
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs or a read-only bind needs root")
    target.mkdir(parents=True, exist_ok=True)
    try:
        _mount(*args, str(target))
    except (subprocess.CalledProcessError, FileNotFoundError) as exc:
        pytest.skip(f"cannot mount here: {exc}")
    try:
        yield target
    finally:
        subprocess.run(["umount", "-l", str(target)], check=False, capture_output=True)


def _case_with_results(case: Path) -> Path:
    """A case holding the results of one run, and a changed cloud, so that a new run would
    give different fields."""
    Box((10, 10, 10), (0.01,) * 3).mesh(case)
    diffagg.write_cloud(case, **random_particles(200, 0.0, 0.01, 1e-3, seed=1))
    aggregate_dict(case)
    assert run_utility(case).returncode == 0
    diffagg.write_cloud(case, **random_particles(200, 0.0, 0.01, 1e-3, seed=2))
    return case


def _no_leftovers(case: Path) -> None:
    assert not list(case.rglob("diffusionAggregate.tmp")), "temporary folder left behind"
    assert not list(case.rglob("*.tmp")), "temporary file left behind"


# ------------------------------------------------------------------------------- read-only case
def test_read_only_case(tmp_path: Path, record) -> None:
    """On a read-only case the utility exits non-zero naming the read-only path; the previous
    results are intact and no temporary remains."""
    src = _case_with_results(tmp_path / "src" / "case").parent
    before = _digest(src / "case")
    with _mounted("--bind", str(src), target=tmp_path / "ro"):
        _mount("-o", "remount,ro,bind", str(tmp_path / "ro"))
        r = run_utility(tmp_path / "ro" / "case")
    text = (r.stdout + r.stderr).decode(errors="replace")
    record("read-only case", expectation="non-zero exit naming the read-only path; previous "
           "results byte-identical", exitCode=r.returncode)  # fmt: skip
    assert r.returncode != 0
    assert "Read-only file system" in text and "case/postProcessing" in text
    assert _digest(src / "case") == before
    _no_leftovers(src / "case")


def test_read_only_case_runner_raises_a_diffagg_error(tmp_path: Path) -> None:
    """diffagg.run_aggregate on a read-only case raises a DiffaggError (FoamError or
    WriteError) that names the case, serial and parallel."""
    src = _case_with_results(tmp_path / "src" / "case").parent
    with _mounted("--bind", str(src), target=tmp_path / "ro"):
        _mount("-o", "remount,ro,bind", str(tmp_path / "ro"))
        for nprocs in (2, 1):
            with pytest.raises(diffagg.DiffaggError, match="case"):
                diffagg.run_aggregate(tmp_path / "ro" / "case", nprocs=nprocs)


# ------------------------------------------------------------------------------------ full disk
# Free bytes left on the tmpfs. The fields are ~9 kB (alpha) and ~25 kB (U, F): 0 fails at
# the first byte, 4 kB in the middle of alpha, 16 kB after alpha is complete, in U.
_FREE = {"no space": 0, "space for half of alpha": 4096, "space for alpha, not U": 16384}


def _fill(mount: Path, free: int) -> None:
    st = os.statvfs(mount)
    with open(mount / "filler", "wb") as fh:
        fh.write(b"\0" * max(st.f_bavail * st.f_frsize - free, 0))


def _run_on_full_disk(tmp_path: Path, free: int):
    mount = tmp_path / "tmpfs"
    with _mounted("-t", "tmpfs", "-o", "size=2m", "tmpfs", target=mount):
        case = _case_with_results(mount / "case")
        before = _digest(case)
        _fill(mount, free)
        r = run_utility(case, log=tmp_path / "log.diffusionAggregate")
        (mount / "filler").unlink()
        after = _digest(case)
        readable = []
        for rel in OUTPUTS:
            try:
                diffagg.read_field(case, "0", Path(rel).name)
                readable.append(True)
            except diffagg.DiffaggError:
                readable.append(False)
        leftovers = [str(p.relative_to(case)) for p in case.rglob("*") if "tmp" in p.name]
        summary = json.loads((case / SUMMARY).read_text())
    return r, before, after, readable, leftovers, summary


@pytest.mark.parametrize("free", list(_FREE.values()), ids=list(_FREE))
def test_full_disk_fails_loudly_and_never_leaves_a_truncated_field(tmp_path, record, free) -> None:
    """A full disk stops the utility with a non-zero exit and an error naming the field
    being written; every field in place is complete and readable (never a truncated one)."""
    r, before, after, readable, leftovers, _ = _run_on_full_disk(tmp_path, free)
    text = (r.stdout + r.stderr).decode(errors="replace")
    changed = sorted(k for k in before if after.get(k) != before[k])
    record(f"full disk, {free} bytes free", exitCode=r.returncode,
           expectation="non-zero exit naming the field; no truncated field in place",
           changed=", ".join(changed) or "none", leftovers=", ".join(leftovers) or "none")  # fmt: skip
    assert r.returncode != 0
    assert "particles" in text and "FATAL" in text
    assert all(readable)


@pytest.mark.parametrize(
    "free",
    [
        pytest.param(0, id="no space"),
        pytest.param(16384, id="space for alpha, not U"),
    ],
)  # fmt: skip
def test_full_disk_leaves_previous_results_intact(tmp_path, free) -> None:
    """After a failed run on a full disk the previous alpha, U, F and summary are byte for
    byte what they were, and no temporary folder or partial file remains."""
    r, before, after, _, leftovers, _ = _run_on_full_disk(tmp_path, free)
    assert r.returncode != 0
    assert leftovers == []
    for rel in (*OUTPUTS, SUMMARY):
        assert after[rel] == before[rel], f"{rel} changed"


# ----------------------------------------------------------------------- idempotence and inputs
@pytest.mark.parametrize("nprocs", [1, 2])
def test_second_run_is_idempotent(tmp_path: Path, nprocs: int) -> None:
    """Running twice on the same time gives byte-identical fields (undecomposed and, in
    parallel, per processor) and the same summary apart from timings and peak memory."""
    case = Box((8, 8, 8), (0.008,) * 3).mesh(tmp_path / "case")
    diffagg.write_cloud(case, **random_particles(100, 0.0, 0.008, 1e-3, seed=3))
    aggregate_dict(case)
    s1 = diffagg.run_aggregate(case, nprocs=nprocs)
    first = {k: v for k, v in _digest(case).items() if k.endswith(".particles")}
    s2 = diffagg.run_aggregate(case, nprocs=nprocs)
    second = {k: v for k, v in _digest(case).items() if k.endswith(".particles")}
    assert len(first) >= 3 * (1 + (nprocs if nprocs > 1 else 0))
    assert first == second
    for measured in ("timing", "peakMemoryMB", "peakMemoryReadMB"):  # vary from run to run
        s1.pop(measured)
        s2.pop(measured)
    assert s1 == s2
    _no_leftovers(case)


@pytest.mark.parametrize("nprocs", [1, 2])
def test_inputs_never_modified(tmp_path: Path, nprocs: int) -> None:
    """Mesh, cloud, dictionaries, user fields in the time folder and another time holding a
    second cloud and fields are byte-identical after a run (the run only adds its outputs)."""
    case = Box((8, 8, 8), (0.008,) * 3).mesh(tmp_path / "case")
    p = random_particles(100, 0.0, 0.008, 1e-3, seed=4)
    diffagg.write_cloud(case, **p)
    diffagg.write_cloud(case, **random_particles(30, 0.0, 0.008, 1e-3, seed=5), time="0.5")
    C = diffagg.cell_centres(case)
    for time in ("0", "0.5"):
        diffagg.write_vol_field(case / time / "U.air", np.cos(C), dimensions=(0, 1, -1, 0, 0, 0, 0))
        diffagg.write_vol_field(case / time / "p", C[:, 0], dimensions=(0, 2, -2, 0, 0, 0, 0))
    aggregate_dict(case)
    diffagg.write_decompose_par_dict(case, 2)
    (case / "0" / "notes.txt").write_text("a user's file\n")
    before = _digest(case)
    mtimes = {p: p.stat().st_mtime_ns for p in case.rglob("*") if p.is_file()}
    diffagg.run_aggregate(case, nprocs=nprocs)
    after = _digest(case)
    assert {k: after.get(k) for k in before} == before
    assert all(
        p.stat().st_mtime_ns == t for p, t in mtimes.items() if not p.name.startswith("log.")
    )
    added = sorted(k for k in after if k not in before and not k.startswith("processor"))
    expected = {f"{t}/{f}.particles" for t in ("0", "0.5") for f in ("alpha", "U", "F")}
    assert expected <= set(added)
    assert all(k in expected or k.startswith(("postProcessing/", "log.")) for k in added), added


# ------------------------------------------------------------------------------ the Python runner
# Shell syntax OpenFOAM itself accepts in a case path (it refuses only blanks and quotes)
HOSTILE = ["c;touch PWNED", "c$(touch PWNED)", "c`touch PWNED`", "c&&touch PWNED", "c|touch PWNED"]


def _tiny_case(case: Path) -> Path:
    """A 4^3 box made by calling blockMesh directly (the runner may not cope with the name)."""
    Box((4, 4, 4), (0.004,) * 3).mesh(case.parent / "template")
    shutil.copytree(case.parent / "template", case)
    shutil.rmtree(case.parent / "template")
    diffagg.write_cloud(case, **random_particles(10, 0.0, 0.004, 1e-3, seed=6))
    aggregate_dict(case)
    return case


@pytest.mark.parametrize("name", HOSTILE)
def test_nothing_hidden_in_a_case_path_is_executed(tmp_path: Path, monkeypatch, name) -> None:
    """Whatever the runner makes of a case folder named with shell syntax (serial or 2
    ranks), the command hidden in the name never runs."""
    monkeypatch.chdir(tmp_path)
    case = _tiny_case(tmp_path / name)
    for nprocs in (1, 2):
        with contextlib.suppress(Exception):  # failing is allowed here, executing is not
            diffagg.run_aggregate(case, nprocs=nprocs)
    assert not list(tmp_path.rglob("PWNED"))


# Shell syntax without whitespace or quotes, which OpenFOAM's fileName rejects
SHELL_SYNTAX = ["c;touch_PWNED", "c$(touch_PWNED)", "c`touch_PWNED`", "c&&x|y>z*", "c\\x#!~"]


@pytest.mark.parametrize("name", SHELL_SYNTAX)
def test_case_path_with_shell_syntax_runs(tmp_path: Path, monkeypatch, name: str) -> None:
    """A case folder named with shell syntax (valid for OpenFOAM: no whitespace) runs like any
    other, serial and on 2 ranks."""
    monkeypatch.chdir(tmp_path)
    case = _tiny_case(tmp_path / name)
    for nprocs in (1, 2):
        assert diffagg.run_aggregate(case, nprocs=nprocs)["particles"]["located"] == 10


def test_runner_never_uses_a_shell(tmp_path: Path, monkeypatch) -> None:
    """Every process the runner starts (serial and mpirun) is started from an argument list,
    never through a shell."""
    case = Box((4, 4, 4), (0.004,) * 3).mesh(tmp_path / "case")
    diffagg.write_cloud(case, **random_particles(10, 0.0, 0.004, 1e-3, seed=6))
    aggregate_dict(case)
    calls: list[tuple[object, bool]] = []
    real = subprocess.Popen

    class Recording(real):  # type: ignore[misc, valid-type]
        def __init__(self, args, *a, **kw):
            calls.append((args, bool(kw.get("shell", False))))
            super().__init__(args, *a, **kw)

    monkeypatch.setattr(subprocess, "Popen", Recording)
    diffagg.run_aggregate(case, nprocs=2)
    assert calls, "the runner started no process through subprocess"
    assert not [c for c in calls if c[1] or isinstance(c[0], (str, bytes))], calls


@pytest.mark.parametrize("hostile", ["0;touch PWNED", "$(touch PWNED)", "`touch PWNED`"])
def test_time_argument_is_never_given_to_a_shell(tmp_path: Path, monkeypatch, hostile) -> None:
    """A -time value that is shell syntax reaches OpenFOAM as one argument: it is rejected or
    matches no time, a diffagg error is raised, and nothing hidden in it runs."""
    monkeypatch.chdir(tmp_path)
    case = _tiny_case(tmp_path / "case")
    for nprocs in (1, 2):
        with pytest.raises(diffagg.DiffaggError):
            diffagg.run_aggregate(case, nprocs=nprocs, time=hostile)
    assert not list(tmp_path.rglob("PWNED"))


_OUTSIDE_SCRIPT = """
import os, sys
import diffagg
case = sys.argv[1]
diffagg.run_aggregate(case)
diffagg.run_aggregate(case, nprocs=2)
diffagg.cell_volumes(case)
diffagg.read_field(case, "0", "alpha.particles")
print("DONE", flush=True)
"""


@pytest.fixture(scope="module")
def outside(tmp_path_factory) -> dict[str, list[str]]:
    """Run the runner in a fresh interpreter whose cwd, HOME and TMPDIR are empty folders
    (set before diffagg and PyFoam are imported); list what each holds afterwards."""
    base = tmp_path_factory.mktemp("outside")
    dirs = {d: base / d for d in ("cwd", "home", "tmp")}
    for d in dirs.values():
        d.mkdir()
    case = _tiny_case(base / "cases" / "case")
    package = Path(diffagg.__file__).resolve().parents[1]
    env = {**os.environ, "HOME": str(dirs["home"]), "TMPDIR": str(dirs["tmp"])}
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(package), env.get("PYTHONPATH")]))
    r = subprocess.run(
        [sys.executable, "-c", _OUTSIDE_SCRIPT, str(case)],
        cwd=dirs["cwd"], env=env, capture_output=True, timeout=300, check=False,
    )  # fmt: skip
    assert r.returncode == 0 and b"DONE" in r.stdout, (r.stdout + r.stderr).decode()[-2000:]
    listing = {
        name: sorted(str(p.relative_to(d)) for p in d.rglob("*")) for name, d in dirs.items()
    }
    listing["parent"] = sorted(p.name for p in case.parent.iterdir())
    listing["outputs"] = sorted(p.name for p in (case / "0").glob("*.particles"))
    return listing


def test_runner_writes_nothing_in_cwd_or_next_to_the_case(outside) -> None:
    """run_aggregate (serial and 2 ranks, with decomposePar and reconstructPar) and the
    geometry helpers leave the working directory and the case's parent folder as they were."""
    assert set(outside["outputs"]) == {ALPHA, U, F}
    assert outside["cwd"] == []
    assert outside["parent"] == ["case"]


def test_runner_writes_nothing_in_home(outside) -> None:
    """HOME is untouched by the runner (serial and 2 ranks) and the geometry helpers."""
    assert outside["home"] == []


def test_runner_writes_nothing_in_tmpdir(outside) -> None:
    """After run_aggregate (serial and 2 ranks) and the geometry helpers, TMPDIR is as it was
    (temporary scratch cases are removed)."""
    assert outside["tmp"] == []


def test_box_mesh_accepts_numpy_numbers(tmp_path: Path) -> None:
    """Scene builders take numpy arrays and scalars as readily as Python floats."""
    diffagg.box_mesh(tmp_path / "c", n=np.array([2, 2, 2]), lengths=np.full(3, 0.01),
                     origin=np.zeros(3))  # fmt: skip
    assert (tmp_path / "c" / "constant" / "polyMesh" / "owner").is_file()
