"""Shared fixtures: every test gets the OpenFOAM environment built by ./Allwmake."""

from __future__ import annotations

import shutil

import pytest

import diffagg


@pytest.fixture(scope="session", autouse=True)
def foam_env() -> dict[str, str]:
    """Apply the OpenFOAM environment; fail (not skip) when the utility is not built."""
    env = diffagg.apply_foam_environment()
    if shutil.which("diffusionAggregate") is None:
        pytest.fail("diffusionAggregate is not built: run ./Allwmake first")
    return env


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    """A run that collected no tests fails (pytest's exit 5 would otherwise pass CI)."""
    if exitstatus == pytest.ExitCode.NO_TESTS_COLLECTED:
        session.exitstatus = pytest.ExitCode.TESTS_FAILED
