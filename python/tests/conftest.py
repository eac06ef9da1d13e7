"""Fixtures of the threepg Python tests: the r3PG reference data beside the project
(THREEPG_SHARED, default ../shared), the command line (THREEPG_BIN) for cross-checks."""

import json
import os
import pathlib
import warnings

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def shared_dir():
    d = pathlib.Path(os.environ.get("THREEPG_SHARED", ROOT.parent / "shared"))
    if (d / "reference").is_dir():
        return d
    message = f"r3PG reference data not found at {d} (set THREEPG_SHARED): reference tests SKIPPED"
    if os.environ.get("THREEPG_REQUIRE_SHARED") == "1":
        pytest.fail(message)
    warnings.warn(message)
    pytest.skip(message)


@pytest.fixture(scope="session")
def shared():
    return shared_dir()


def cases(shared):
    return sorted(p for p in (shared / "reference").iterdir() if (p / "case.json").is_file())


def case_json(case):
    return json.loads((case / "case.json").read_text())
