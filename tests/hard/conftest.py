"""Hard cases: the ``record`` fixture that feeds docs/robustness.md.

Every hard-case test measures first, calls ``record(...)`` with what it measured, and only then
asserts its expectation. When ``DIFFAGG_ROBUSTNESS_JSON`` names a file, the rows of the whole
session -- with the outcome of the test that produced them (pass, FAIL, or xfail with the
known bug) -- are written there as JSON; ``cases/stress/robustness.py`` turns them into the
table of docs/robustness.md. Without the variable nothing is written.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

RECORD_ENV = "DIFFAGG_ROBUSTNESS_JSON"
_ROWS: list[dict[str, Any]] = []


def _first_paragraph(doc: str | None) -> str:
    if not doc:
        return ""
    return " ".join(doc.strip().split("\n\n")[0].split())


@pytest.fixture()
def record(request: pytest.FixtureRequest) -> Callable[..., None]:
    """``record(case, expectation=None, conservation=None, alpha_min=None, alpha_max=None,
    **extra)``: one row of the robustness table. The expectation defaults to the first
    paragraph of the test's docstring."""
    rows: list[dict[str, Any]] = []
    request.node.robustness_rows = rows

    def add(
        case: str,
        expectation: str | None = None,
        conservation: float | None = None,
        alpha_min: float | None = None,
        alpha_max: float | None = None,
        **extra: Any,
    ) -> None:
        rows.append(
            {
                "case": case,
                "expectation": expectation or _first_paragraph(request.function.__doc__),
                "conservation": None if conservation is None else float(conservation),
                "alphaMin": None if alpha_min is None else float(alpha_min),
                "alphaMax": None if alpha_max is None else float(alpha_max),
                "test": request.node.nodeid,
                "extra": {
                    k: (float(v) if isinstance(v, (int, float)) else v) for k, v in extra.items()
                },
            }
        )

    return add


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo[None]) -> Iterator[None]:
    outcome = yield
    report = outcome.get_result()
    rows = getattr(item, "robustness_rows", None)
    if rows is None:
        return
    if report.when == "call" or (report.when == "setup" and report.failed):
        if hasattr(report, "wasxfail"):
            status, reason = "xfail", report.wasxfail
        elif report.passed:
            status, reason = "pass", ""
        else:
            status, reason = (
                "FAIL",
                str(report.longrepr).splitlines()[-1] if report.longrepr else "",
            )
        for row in rows:
            row["status"], row["reason"] = status, reason
        _ROWS.extend(rows)
        item.robustness_rows = None


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    target = os.environ.get(RECORD_ENV)
    if target and _ROWS:
        path = Path(target)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(_ROWS, indent=1) + "\n")
