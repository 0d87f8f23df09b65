"""Shared fixtures of the cross-tool tests.

The tests run on the packaged FMUs under target/fmu (built by `cargo xtask fmus`, which
`cargo xtask test` runs first) and on the orchestrator binary of the release build.
"""
from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
FMU_DIR = REPO / "target" / "fmu"


def _fmu(name: str) -> str:
    path = FMU_DIR / f"{name}.fmu"
    if not path.exists():
        pytest.fail(f"{path} is missing: run `cargo xtask fmus` first")
    return str(path)


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return REPO


@pytest.fixture(scope="session")
def ce150_fmu() -> str:
    return _fmu("CE150")


@pytest.fixture(scope="session")
def fisc_fmu() -> str:
    return _fmu("FISC")


@pytest.fixture(scope="session")
def pid_fmu() -> str:
    return _fmu("PID")


@pytest.fixture(scope="session")
def orchestrator_bin() -> Path:
    """The orchestrator command-line tool of the release build."""
    path = REPO / "target" / "release" / "orchestrator"
    if not path.exists():
        subprocess.run(
            ["cargo", "build", "--release", "-p", "orchestrator"], cwd=REPO, check=True
        )
    return path


@pytest.fixture(scope="session")
def pythonfmu_dir() -> Path | None:
    """Folder of the pythonfmu-built third-party FMUs (set by `cargo xtask test`)."""
    value = os.environ.get("ORCHESTRATOR_TEST_PYTHONFMU_DIR")
    return Path(value) if value else None
