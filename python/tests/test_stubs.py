"""The hand-written stubs match the extension: mypy's stubtest."""

import subprocess
import sys


def test_stubtest_passes():
    r = subprocess.run([sys.executable, "-m", "mypy.stubtest", "gaitcal"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
