"""pytest fixtures shared by python/tests (the package) and tests/ (across the interfaces)."""

import os
import pathlib
import shutil
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parent


@pytest.fixture(scope="session")
def gaitcal_cli() -> str:
    """Path to the `gaitcal` binary: $GAITCAL_CLI, or built here with cargo."""
    path = os.environ.get("GAITCAL_CLI")
    if path:
        return path
    cargo = shutil.which("cargo")
    assert cargo, "cargo is needed to build the gaitcal CLI (or set GAITCAL_CLI)"
    subprocess.run([cargo, "build", "--quiet", "-p", "gaitcal-cli"], cwd=ROOT, check=True)
    return str(ROOT / "target" / "debug" / "gaitcal")
