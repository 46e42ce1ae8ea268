"""The hand-written stubs match the extension: mypy's stubtest."""

import subprocess
import sys


def test_stubtest_passes():
    r = subprocess.run([sys.executable, "-m", "mypy.stubtest", "gaitcal"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def test_one_list_of_names():
    """The extension registers each public name once (python/src/lib.rs); the package's
    __all__ is that list, the stub's __all__ names the same set, and the study's internal
    steps are attributes outside it."""
    import ast
    import pathlib

    import gaitcal
    from gaitcal import _gaitcal

    stub = pathlib.Path(_gaitcal.__file__).with_name("_gaitcal.pyi")
    tree = ast.parse(stub.read_text())
    stub_all = next(
        ast.literal_eval(node.value)
        for node in tree.body
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "__all__" for t in node.targets)
    )
    assert sorted(stub_all) == sorted(_gaitcal.__all__)
    assert len(set(_gaitcal.__all__)) == len(_gaitcal.__all__)
    public = _gaitcal.__all__
    assert gaitcal.__all__ == public
    assert "fit_recording" in public and "_study_rows" not in public
    assert callable(_gaitcal._study_rows)
    for name in public:
        assert getattr(gaitcal, name) is getattr(_gaitcal, name)
