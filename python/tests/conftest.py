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


@pytest.fixture(scope="session")
def cli():
    """The threepg command line of THREEPG_BIN, for the cross-checks (required with
    THREEPG_REQUIRE_SHARED=1, as .ci/run sets it; else skipped loudly)."""
    exe = os.environ.get("THREEPG_BIN")
    if not exe:
        if os.environ.get("THREEPG_REQUIRE_SHARED") == "1":
            pytest.fail("THREEPG_BIN (the threepg command line) is needed for the cross-check")
        pytest.skip("THREEPG_BIN not set: the command line cross-check is SKIPPED")
    return exe
