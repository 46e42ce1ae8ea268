"""The golden vectors: `fixtures/golden/make_golden.py` makes them from scipy, the Rust tests
(`crates/gaitcal/tests/golden.rs`) compare the core with them, and here the committed files are
checked to be what this scipy gives, and the Python package to reproduce them too."""

import json
import pathlib
import subprocess
import sys

import gaitcal
import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]

GOLDEN = ROOT / "fixtures" / "golden"
sys.path.insert(0, str(GOLDEN))
import make_golden  # noqa: E402


def test_the_committed_vectors_are_what_scipy_gives():
    run = subprocess.run([sys.executable, str(GOLDEN / "make_golden.py"), "--check"], capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr


def test_python_reproduces_the_butterworth_coefficients():
    for c in json.loads((GOLDEN / "butter.json").read_text())["cases"]:
        b, a = gaitcal.butter_lowpass(c["fc"], c["fs"])
        np.testing.assert_allclose(b, c["b"], rtol=1e-13, atol=0)
        np.testing.assert_allclose(a, c["a"], rtol=1e-13, atol=1e-16)


def test_python_reproduces_filtfilt_to_1e12():
    cases = json.loads((GOLDEN / "filtfilt.json").read_text())["cases"]
    assert len(cases) > 10
    for c in cases:
        x = make_golden.signal(c["seed"], c["n"], c["offset"], c["amplitude"], c["noise"], c["period"])
        y = gaitcal.filtfilt(x, c["fs"], cutoff_hz=c["fc"], padding=c["padding"])
        err = np.max(np.abs(y[c["indices"]] - np.array(c["y"]))) / c["max_abs_x"]
        assert err <= 1e-12, (c["fs"], c["fc"], c["n"], err)


@pytest.mark.parametrize("name", ["cumtrapz.json", "optimize.json"])
def test_the_other_golden_files_are_generated_and_nonempty(name):
    data = json.loads((GOLDEN / name).read_text())
    assert data["meta"]["generator"] == "fixtures/golden/make_golden.py" and data["cases"]
