"""All-or-nothing outputs: every failure point of a run swept, serial and on 2 ranks.

A run's outputs for one time (the fields on every rank, the values sampled at the particles
inside the cloud's folder, the JSON summary) are one set. The utility's fault injection
(``DIFFAGG_FAULT=fail:N[:rank]`` fails its N-th file-system step as a full disk would,
``kill:N[:rank]`` sends SIGKILL before it) is swept over every step of a run that replaces
the results of an earlier one. After each injected fault:

- the exit status is non-zero;
- failing: the case is byte for byte the old set, and no staging folder is left;
- killed: the case is the old set or the new set; where the run was killed after its commit
  point (COMMIT or ROLLBACK left), diffagg's readers refuse the case until
  ``diffusionAggregate -recover`` finishes it, after which it is the old or the new set and no
  staging folder is left;
- nothing else anywhere changed (the input cloud's folder holds only its files and the sampled
  outputs), and nothing named ``*.tmp`` or ``*.partial`` is left.

Also here: a full disk swept page by page (a small tmpfs), and read-only folders of each kind
(postProcessing, the time folder, the cloud's folder, a processor's time folder).
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import subprocess
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

import diffagg
from diffagg._runner import command_line

from ._hard import ALPHA, Box, aggregate_dict, random_particles

SAMPLED = f"0/lagrangian/particles/{ALPHA}@p"
SUMMARY = "postProcessing/diffusionAggregate/0/summary.json"
STAGE = "postProcessing/diffusionAggregate/.transaction-0"
# Summary entries that differ between two runs of the same input
_VOLATILE = {"timing", "peakMemoryMB", "peakMemoryReadMB"}


def _env(fault: str | None = None) -> dict[str, str]:
    env = dict(os.environ)
    env.update(diffagg.apply_foam_environment())
    env.pop("DIFFAGG_FAULT", None)
    if fault:
        env["DIFFAGG_FAULT"] = fault
    return env


def _run(case: Path, nprocs: int, fault: str | None = None, *args: str):
    argv = command_line("diffusionAggregate", ["-case", str(case), *args], nprocs)
    return subprocess.run(argv, capture_output=True, env=_env(fault), timeout=120, check=False)


def _state(case: Path) -> dict[str, str]:
    """Every file of the case but logs and the staging folder; the summary without the
    entries that change from run to run."""
    out = {}
    for f in sorted(case.rglob("*")):
        rel = str(f.relative_to(case))
        if not f.is_file() or f.name.startswith("log.") or rel.startswith(STAGE):
            continue
        data = f.read_bytes()
        if rel == SUMMARY:
            summary = {k: v for k, v in json.loads(data).items() if k not in _VOLATILE}
            data = json.dumps(summary, sort_keys=True).encode()
        out[rel] = hashlib.sha256(data).hexdigest()
    return out


def _leftovers(case: Path) -> list[str]:
    return [
        str(p.relative_to(case))
        for p in case.rglob("*")
        if p.name.endswith((".tmp", ".partial")) or p.name == "diffusionAggregate.tmp"
    ]


def _steps(result: subprocess.CompletedProcess[bytes], rank: int) -> int:
    """The steps rank ``rank`` counted ("[r] " before a parallel rank's lines)."""
    found = {
        int(r or 0): int(n)
        for r, n in re.findall(
            rb"^(?:\[(\d+)\] )?fault injection: (\d+) steps", result.stdout, re.MULTILINE
        )
    }
    assert rank in found, "the utility did not report its steps"
    return found[rank]


class Scene:
    """A case holding the results of a first run (the old set), whose cloud has since
    changed, with the new set a clean run gives; copied afresh for each injected fault."""

    def __init__(self, root: Path, nprocs: int) -> None:
        self.nprocs = nprocs
        self.base = root / "base"
        Box((8, 8, 8), (0.01,) * 3).mesh(self.base)
        diffagg.write_cloud(self.base, **random_particles(150, 0.0, 0.01, 1e-3, seed=1))
        aggregate_dict(self.base, interpolation={"fields": [ALPHA], "scheme": "cell"})
        if nprocs > 1:
            diffagg.ensure_decompose_par_dict(self.base, nprocs, "simple")
            diffagg.run_application(self.base, "decomposePar", ["-force"])
        assert _run(self.base, nprocs).returncode == 0
        diffagg.write_cloud(self.base, **random_particles(150, 0.0, 0.01, 1e-3, seed=2))
        self.old = _state(self.base)
        done = self.copy(root / "new")
        self.total = {}
        for rank in range(nprocs):
            probe = self.copy(root / f"probe{rank}")
            r = _run(probe, nprocs, f"fail:100000:{rank}")
            assert r.returncode == 0, r.stdout.decode(errors="replace")[-2000:]
            self.total[rank] = _steps(r, rank)
        assert _run(done, nprocs).returncode == 0
        self.new = _state(done)
        changed = {k for k in self.new if self.old.get(k) != self.new[k]}
        assert SUMMARY in changed and SAMPLED in changed and any(ALPHA in k for k in changed)

    def copy(self, dst: Path) -> Path:
        if dst.exists():
            shutil.rmtree(dst)
        shutil.copytree(self.base, dst, symlinks=True)
        return dst


@pytest.fixture(scope="module", params=[1, 2], ids=["serial", "2 ranks"])
def scene(request, tmp_path_factory) -> Scene:
    return Scene(tmp_path_factory.mktemp(f"transaction{request.param}"), request.param)


def _check_failed(scene: Scene, case: Path, r, label: str) -> None:
    assert r.returncode != 0, f"{label}: exit 0"
    state = _state(case)
    if (case / STAGE).exists():
        # Only a failure after publishing (removing the staging folder) leaves it
        assert state == scene.new, f"{label}: staging folder left with a mixed set"
        assert _run(case, 1, None, "-recover").returncode == 0
        assert not (case / STAGE).exists()
    else:
        assert state == scene.old, f"{label}: the failed run changed the results"
    assert _leftovers(case) == [], label


def _check_killed(scene: Scene, case: Path, r, label: str) -> str:
    assert r.returncode != 0, f"{label}: exit 0"
    committed = any((case / STAGE / m).exists() for m in ("COMMIT", "ROLLBACK"))
    if committed:
        with pytest.raises(diffagg.ReadError, match="half-published"):
            diffagg.read_field(case, "0", ALPHA)
        with pytest.raises(diffagg.ReadError, match="half-published"):
            diffagg.read_summary(case, "0")
    else:
        assert _state(case) in (scene.old, scene.new), f"{label}: a mixed set"
    rec = _run(case, 1, None, "-recover")
    assert rec.returncode == 0, rec.stdout.decode(errors="replace")[-2000:]
    state = _state(case)
    assert state in (scene.old, scene.new), f"{label}: a mixed set after -recover"
    assert not (case / STAGE).exists(), label
    assert _leftovers(case) == [], label
    return "new" if state == scene.new else "old"


@pytest.mark.parametrize("kind", ["fail", "kill"])
def test_every_failure_point_leaves_the_old_or_the_new_set(scene, kind, tmp_path, record) -> None:
    """Every step of every rank, failed or killed: the old set or the new one, never a mix
    (on 2 ranks the failures are swept on rank 1, whose failure the master must clean up)."""
    outcomes = {"old": 0, "new": 0}
    n_runs = 0
    for rank, total in scene.total.items():
        if kind == "fail" and scene.nprocs > 1 and rank == 0:
            continue  # the master's failure paths are the serial run's, swept above
        for n in range(1, total + 1):
            label = f"{kind}:{n}:{rank} of {total} steps"
            case = scene.copy(tmp_path / "case")
            r = _run(case, scene.nprocs, f"{kind}:{n}:{rank}")
            n_runs += 1
            if kind == "fail":
                _check_failed(scene, case, r, label)
                outcomes["new" if _state(case) == scene.new else "old"] += 1
            else:
                outcomes[_check_killed(scene, case, r, label)] += 1
    record(
        f"every {kind} point swept, {scene.nprocs} rank(s)",
        expectation="non-zero exit; the old set or the new set, never a mix; nothing left",
        runs=n_runs,
        steps=" + ".join(str(t) for t in scene.total.values()),
        oldSet=outcomes["old"],
        newSet=outcomes["new"],
    )
    assert outcomes["old"] > 0 and (kind == "fail" or outcomes["new"] > 0)


def test_an_interrupted_run_is_finished_by_the_next_run(scene, tmp_path) -> None:
    """Killed after its commit point, a run's outputs are published by the next run itself
    (not only by -recover), which then writes its own."""
    for n in range(scene.total[0], 0, -1):  # the commit point is near the end
        case = scene.copy(tmp_path / "case")
        _run(case, scene.nprocs, f"kill:{n}:0")
        if (case / STAGE / "COMMIT").exists():
            r = _run(case, scene.nprocs)
            assert r.returncode == 0
            assert b"published the outputs of an interrupted run" in r.stdout
            assert _state(case) == scene.new and not (case / STAGE).exists()
            return
    pytest.fail("no kill point left a committed transaction")


# ------------------------------------------------------------------------ mounts: disk, read-only
@contextmanager
def _mounted(*args: str, target: Path) -> Iterator[Path]:
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs or a read-only bind needs root")
    target.mkdir(parents=True, exist_ok=True)
    try:
        subprocess.run(["mount", *args, str(target)], check=True, capture_output=True)
    except (subprocess.CalledProcessError, FileNotFoundError) as exc:
        pytest.skip(f"cannot mount here: {exc}")
    try:
        yield target
    finally:
        subprocess.run(["umount", "-l", str(target)], check=False, capture_output=True)


def test_full_disk_swept_page_by_page(tmp_path, record) -> None:
    """A 2 MiB tmpfs with 0, 1, 2, ... pages free: each run fails with the old set in place or
    succeeds with the complete new set; never exit 0 with a partial or empty file."""
    scene = Scene(tmp_path / "scene", 1)
    page = 4096
    out_bytes = sum((scene.base / k).stat().st_size for k in scene.old if "0/" in k)
    results = {"failed, old set": 0, "succeeded, new set": 0}
    mount = tmp_path / "tmpfs"
    with _mounted("-t", "tmpfs", "-o", "size=2m", "tmpfs", target=mount):
        for free in range(0, 2 * out_bytes + 4 * page, page):
            case = scene.copy(mount / "case")
            st = os.statvfs(mount)
            with open(mount / "filler", "wb") as fh:
                fh.write(b"\0" * max(st.f_bavail * st.f_frsize - free, 0))
            r = _run(case, 1)
            (mount / "filler").unlink()
            state = _state(case)
            assert _leftovers(case) == [] and not (case / STAGE).exists(), f"{free} B free"
            if r.returncode == 0:
                assert state == scene.new, f"{free} B free: exit 0 without the new set"
                results["succeeded, new set"] += 1
            else:
                assert state == scene.old, f"{free} B free: failed with a changed set"
                results["failed, old set"] += 1
            shutil.rmtree(case)
    record(
        "full disk swept page by page",
        expectation="fails with the old set, or exits 0 with the new set; nothing left",
        **results,
    )
    assert results["failed, old set"] > 0 and results["succeeded, new set"] > 0


@pytest.mark.parametrize(
    ("nprocs", "folder"),
    [
        (1, "postProcessing"),
        (1, "0"),
        (1, "0/lagrangian/particles"),
        (2, "postProcessing"),
        (2, "processor1/0"),
    ],
)  # fmt: skip
def test_read_only_folder(tmp_path, nprocs, folder, record) -> None:
    """A read-only folder of each kind the outputs go to: non-zero exit naming it, the old
    set byte for byte, no staging folder or temporary left."""
    scene = Scene(tmp_path / "scene", nprocs)
    case = scene.copy(tmp_path / "case")
    target = case / folder
    with _mounted("--bind", str(target), target=target):
        subprocess.run(
            ["mount", "-o", "remount,ro,bind", str(target)], check=True, capture_output=True
        )
        r = _run(case, nprocs)
    text = (r.stdout + r.stderr).decode(errors="replace")
    record(
        f"read-only {folder}, {nprocs} rank(s)",
        expectation="non-zero exit naming the folder; old set byte-identical",
        exitCode=r.returncode,
    )
    assert r.returncode != 0
    assert "Read-only file system" in text
    assert _state(case) == scene.old
    assert not (case / STAGE).exists() and _leftovers(case) == []
