"""Fixtures of the package's tests (`gaitcal_cli` is in the repository's root conftest.py)."""

import pathlib

import pytest

FIXTURES = pathlib.Path(__file__).resolve().parents[2] / "fixtures"


@pytest.fixture(scope="session")
def stepup_files() -> list:
    return [str(FIXTURES / "stepup" / f"trial_{i:02d}.csv") for i in range(1, 7)]
