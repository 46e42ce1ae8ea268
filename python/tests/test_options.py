"""The options classes (gaitcal.GaitOptions, RecordingSource, FitOptions, StreamOptions), each
a group of options as one object, and the keyword arguments that stand in for them: the same
results either way, the core's defaults, refusals that name the argument, and the one list of
names that each function, its stub and its refusal share."""

import ast
import pathlib
import pickle
import re

import pytest

import gaitcal
from gaitcal import _gaitcal

FIXTURES = pathlib.Path(__file__).resolve().parents[2] / "fixtures"
PYSHOE = FIXTURES / "real" / "pyshoe" / "2017-11-22-11-22-03.csv"
CLASSES = [gaitcal.GaitOptions, gaitcal.RecordingSource, gaitcal.FitOptions, gaitcal.StreamOptions]


@pytest.fixture(scope="module")
def walk():
    rec, strides = gaitcal.simulate_walk(3, strides=4)
    return rec, strides


def test_the_defaults_are_the_cores():
    """The defaults written nowhere but in the core: what a call with no option reconstructs,
    and what docs/method.md states (SHOE, the rhythm on, the paper's ramp, standard gravity)."""
    o = gaitcal.GaitOptions()
    assert (o.detector, o.drift, o.rhythm, o.tilt_correction, o.impact_step) == ("shoe", "linear", True, True, True)
    assert o.cutoff_hz is None and o.stance_dps is None and o.axes is None
    assert o.g0 == 9.80665 and o.allow_missed_stances is False
    assert gaitcal.GaitOptions.keywords == list(o.to_dict())


def test_options_and_keywords_give_the_same_strides(walk):
    rec, _ = walk
    by_keywords = gaitcal.reconstruct_strides(rec, 1.02, detector="gyro", stance_dps=40.0, impact_step=False)
    options = gaitcal.GaitOptions(detector="gyro", stance_dps=40.0, impact_step=False)
    by_object = gaitcal.reconstruct_strides(rec, 1.02, options=options)
    assert by_object.to_dict() == by_keywords.to_dict()
    # A keyword goes over the object's field; the object is not changed.
    over = gaitcal.reconstruct_strides(rec, 1.02, options=options, detector="shoe")
    assert over.to_dict() == gaitcal.reconstruct_strides(rec, 1.02, stance_dps=40.0, impact_step=False).to_dict()
    assert options.detector == "gyro"
    # And the options change the strides: a test that would pass with the options ignored fails here.
    assert by_object.to_dict()["strides"] != gaitcal.reconstruct_strides(rec, 1.02).to_dict()["strides"]


def test_a_fit_takes_the_same_object(walk):
    rec, strides = walk
    options = gaitcal.GaitOptions(axes="all", stance_dps=35.0)
    a = gaitcal.fit_recording(rec, strides, options=options).to_dict()
    b = gaitcal.fit_recording(rec, strides, axes="all", stance_dps=35.0).to_dict()
    a.pop("time_ms", None), b.pop("time_ms", None)
    assert a == b


def test_frozen_compared_by_value_replaced_and_pickled():
    o = gaitcal.GaitOptions(detector="gyro", cutoff_hz=12.0)
    assert o == gaitcal.GaitOptions(cutoff_hz=12.0, detector="gyro")
    assert o != gaitcal.GaitOptions()
    r = o.replace(cutoff_hz=None, rhythm=False)
    assert (r.cutoff_hz, r.rhythm, r.detector) == (None, False, "gyro")
    assert (o.cutoff_hz, o.rhythm) == (12.0, True)
    assert pickle.loads(pickle.dumps(o)) == o
    assert gaitcal.GaitOptions(**o.to_dict()) == o
    with pytest.raises(AttributeError):
        o.detector = "shoe"  # type: ignore[misc]
    assert "detector='gyro'" in repr(o)


def test_bad_options_are_refused_where_they_are_made():
    with pytest.raises(TypeError, match="unexpected keyword argument 'detecter'"):
        gaitcal.GaitOptions(detecter="gyro")
    with pytest.raises(gaitcal.ParameterError, match="the stance detector must be gyro or shoe"):
        gaitcal.GaitOptions(detector="sho")
    with pytest.raises(gaitcal.ParameterError, match="gravity g0"):
        gaitcal.GaitOptions(g0=1.0)
    with pytest.raises(TypeError, match="GaitOptions\\(\\) argument 'rhythm'"):
        gaitcal.GaitOptions(rhythm="yes")
    with pytest.raises(TypeError, match="argument 'options': a gaitcal.GaitOptions, not dict"):
        gaitcal.reconstruct_strides(gaitcal.simulate_walk(1, strides=2)[0], options={"detector": "gyro"})


def test_an_option_that_does_not_apply_is_refused(walk):
    """stream_strides reconstructs at S = 1, so the scaled axes do not apply; reconstruct_strides
    fits nothing, so allow_missed_stances does not either."""
    rec, _ = walk
    with pytest.raises(TypeError, match="unexpected keyword argument 'axes'"):
        gaitcal.stream_strides(PYSHOE, format="pyshoe", axes="all")
    with pytest.raises(TypeError, match="unexpected keyword argument 'allow_missed_stances'"):
        gaitcal.reconstruct_strides(rec, allow_missed_stances=True)


def _stub_keywords() -> dict:
    """Each stub function's (and staticmethod's) keyword-only names."""
    stub = pathlib.Path(_gaitcal.__file__).with_name("_gaitcal.pyi")
    out = {}
    for node in ast.parse(stub.read_text()).body:
        functions = [("", node)] if isinstance(node, ast.FunctionDef) else []
        if isinstance(node, ast.ClassDef):
            functions = [(node.name + ".", f) for f in node.body if isinstance(f, ast.FunctionDef)]
        for prefix, f in functions:
            out[prefix + f.name] = {a.arg for a in f.args.kwonlyargs}
    return out


def test_each_function_takes_the_keywords_its_stub_lists(walk, tmp_path):
    """A function taking **kwargs refuses an unknown one by listing the names it takes: the
    list must be the stub's, or the stub lies to type checkers (stubtest cannot see past
    **kwargs)."""
    rec, strides = walk
    trial, _ = gaitcal.simulate_stepup(1)
    targets = [{"start_s": 3.2, "end_s": 4.4, "dx_m": 1.2}]
    calls = {
        "reconstruct_strides": lambda **k: gaitcal.reconstruct_strides(rec, **k),
        "fit_recording": lambda **k: gaitcal.fit_recording(rec, strides, **k),
        "stream_strides": lambda **k: gaitcal.stream_strides(PYSHOE, **k),
        "stream_fit": lambda **k: gaitcal.stream_fit(PYSHOE, targets, **k),
        "fit_study": lambda **k: gaitcal.fit_study([], **k),
        "fit": lambda **k: gaitcal.fit([trial], **k),
        "track": lambda **k: gaitcal.track(trial, 0.68, **k),
        "simulate_stepup": lambda **k: gaitcal.simulate_stepup(1, **k),
        "simulate_walk": lambda **k: gaitcal.simulate_walk(1, **k),
        "Trial.from_arrays": lambda **k: gaitcal.Trial.from_arrays([1.0] * 9, [1.0] * 9, [1.0] * 9, 100.0, **k),
        "compare": lambda **k: gaitcal.compare(rec, PYSHOE, **k),
        "fit_recording_rates": lambda **k: gaitcal.fit_recording_rates(rec, strides, [200.0], **k),
        "targets_from_footfalls": lambda **k: gaitcal.targets_from_footfalls(PYSHOE, **k),
        "read_recording": lambda **k: gaitcal.read_recording(PYSHOE, **k),
        "trajectory": lambda **k: gaitcal.trajectory(rec, **k),
    }
    for cls in CLASSES:
        calls[f"{cls.__name__}.__new__"] = lambda cls=cls, **k: cls(**k)
        calls[f"{cls.__name__}.replace"] = lambda cls=cls, **k: cls().replace(**k)
    stub = _stub_keywords()
    always = {"strict"}  # fit_study's, an explicit keyword at runtime
    for name, call in calls.items():
        with pytest.raises(TypeError, match="unexpected keyword argument 'zz'") as e:
            call(zz=1)
        taken = set(re.search(r"it takes (.*)$", str(e.value)).group(1).split(", "))
        assert taken == stub[name] - (always if name == "fit_study" else set()), name


def test_targets_as_a_dataframe_are_the_targets_as_dicts(walk):
    """A DataFrame with the targets file's columns is a list of targets (an empty cell, NaN, is a
    component not known), and a list's mistakes are named by the core's one rule."""
    pd = pytest.importorskip("pandas")
    rec, strides = walk
    frame = pd.DataFrame(strides)[["start_s", "end_s", "dx_m"]]
    a = gaitcal.fit_recording(rec, frame).to_dict()
    b = gaitcal.fit_recording(rec, [{k: s[k] for k in ("start_s", "end_s", "dx_m")} for s in strides]).to_dict()
    a.pop("time_ms", None), b.pop("time_ms", None)
    assert a == b
    with_gap = frame.assign(dz_m=[0.0] + [float("nan")] * (len(frame) - 1))
    targets = gaitcal.fit_recording(rec, with_gap).to_dict()["targets"]
    assert targets[0]["target"]["dz_m"] == 0.0 and targets[1]["target"]["dz_m"] is None
    with pytest.raises(gaitcal.ParameterError, match="target 0 needs start_s and end_s"):
        gaitcal.fit_recording(rec, [{"end_s": 2.0, "dx_m": 1.0}])
    with pytest.raises(gaitcal.ParameterError, match="target 1: unknown key 'dy_m'"):
        gaitcal.fit_recording(rec, [strides[0], {"start_s": 1.0, "end_s": 2.0, "dy_m": 1.0}])
    with pytest.raises(gaitcal.ParameterError, match="target 0: horizontal is \"net\" or \"path\", not 'walked'"):
        gaitcal.fit_recording(rec, [{"start_s": 1.0, "end_s": 2.0, "dx_m": 1.0, "horizontal": "walked"}])


def test_tables_keep_the_reports_order_with_the_rows_key_first(walk):
    """A DataFrame's columns are the JSON report's fields in its order (the row's key first),
    not sorted: a stride's start, end and displacement read left to right."""
    pytest.importorskip("pandas")
    rec, strides = walk
    report = gaitcal.reconstruct_strides(rec)
    frame = report.strides_frame()
    first = report.to_dict()["strides"][0]
    assert list(frame.columns[:1 + len(first)]) == ["stride", *first]
    assert list(frame.columns[-2:]) == ["sagittal_dx_m", "sagittal_dz_m"]
    targets = gaitcal.fit_recording(rec, strides).targets_frame()
    # Nested fields (the target's own) follow the flat ones, as pandas.json_normalize puts them.
    assert list(targets.columns[:4]) == ["target_index", "window_s", "strides", "dx_m"]
    assert list(targets["target_index"]) == list(range(len(strides)))
    assert targets.columns[-5] == "target_start_s"
    trials = gaitcal.fit(gaitcal.simulate_stepup(1)[0], height=0.202, strict=False).trials_frame()
    assert trials.columns[0] == "rate_hz" and list(trials.columns) != sorted(trials.columns)


def test_the_other_classes_defaults_are_the_cores():
    """What docs/formats.md and docs/method.md state: the project's schema read by its own
    header, the time column unless a rate is given, the 3-D method in ±20 % of the recorded
    rate, no whole-recording total, 2^19 samples a chunk."""
    src = gaitcal.RecordingSource()
    assert (src.format, src.map, src.header_rows, src.rate_hz) == (None, [], None, None)
    fit = gaitcal.FitOptions()
    assert (fit.method, fit.bracket, fit.total_height, fit.total_distance) == ("3d", (0.8, 1.2), None, None)
    assert gaitcal.StreamOptions().chunk_samples == 524288
    for cls in CLASSES:
        assert cls.keywords == list(cls().to_dict()), cls


@pytest.mark.parametrize(
    "cls, fields",
    [
        (gaitcal.RecordingSource, {"format": "pyshoe", "map": ["gyro_y=gyro_y:radps:-1"], "rate_hz": 200.0}),
        (gaitcal.FitOptions, {"method": "ekf", "bracket": (0.9, 1.1), "total_distance": 12.5}),
        (gaitcal.StreamOptions, {"chunk_samples": 4096}),
    ],
)
def test_each_class_is_frozen_by_value_replaced_and_pickled(cls, fields):
    o = cls(**fields)
    assert o == cls(**fields) and o != cls()
    assert pickle.loads(pickle.dumps(o)) == o
    assert cls(**o.to_dict()) == o
    for k, v in fields.items():
        assert getattr(o, k) == v, k
    key = next(iter(fields))
    assert o.replace(**{key: cls().to_dict()[key]}) == cls(**{**fields, key: cls().to_dict()[key]})
    with pytest.raises(AttributeError):
        setattr(o, key, fields[key])
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        o.nope  # noqa: B018
    assert repr(o).startswith(cls.__name__ + "(") and f"{key}=" in repr(o)


def test_a_source_reads_as_its_keywords_do():
    by_object = gaitcal.read_recording(PYSHOE, source=gaitcal.RecordingSource(format="pyshoe", rate_hz=200.0))
    by_keywords = gaitcal.read_recording(PYSHOE, format="pyshoe", rate_hz=200.0)
    assert (by_object.gyro == by_keywords.gyro).all() and by_object.rate_hz == by_keywords.rate_hz == 200.0
    # A field given goes over the object's: the rate from the time column again.
    over = gaitcal.read_recording(PYSHOE, source=gaitcal.RecordingSource(format="pyshoe", rate_hz=200.0), rate_hz=None)
    assert over.rate_hz != 200.0
    # And the source is read: without the format, the project's schema misses PyShoe's columns.
    with pytest.raises(gaitcal.ParseError, match="missing column"):
        gaitcal.read_recording(PYSHOE, source=gaitcal.RecordingSource())
    streamed = gaitcal.stream_strides(
        PYSHOE, source=gaitcal.RecordingSource(format="pyshoe"), stream_options=gaitcal.StreamOptions(chunk_samples=2000)
    )
    assert streamed == gaitcal.stream_strides(PYSHOE, format="pyshoe", chunk_samples=2000)


def test_fit_options_fit_as_their_keywords_do(walk):
    rec, strides = walk

    def fitted(**k):
        d = gaitcal.fit_recording(rec, strides, **k).to_dict()
        d.pop("time_ms", None)
        return d

    options = gaitcal.FitOptions(method="2d", bracket=(0.9, 1.1))
    assert fitted(fit_options=options) == fitted(method="2d", bracket=(0.9, 1.1))
    assert fitted(fit_options=options)["method"] == "2d" and fitted()["method"] == "3d"
    assert fitted(fit_options=options, method="3d") == fitted(bracket=(0.9, 1.1))
    # The whole-recording total is one more target, the distance summed over the strides.
    with pytest.warns(gaitcal.GaitcalWarning, match="spans exactly the strides"):
        last = fitted(fit_options=gaitcal.FitOptions(total_distance=4.0))["targets"][-1]
    assert (last["target"]["dx_m"], last["target"]["horizontal"], last["strides"]) == (4.0, "path", len(strides))


def test_the_classes_refuse_what_the_core_refuses(walk):
    with pytest.raises(gaitcal.ParameterError, match="0 < lo < hi"):
        gaitcal.FitOptions(bracket=(1.2, 0.8))
    with pytest.raises(gaitcal.ParameterError, match="within"):
        gaitcal.FitOptions(bracket=(0.01, 1.2))
    with pytest.raises(gaitcal.ParameterError, match="the method must be"):
        gaitcal.FitOptions(method="4d")
    with pytest.raises(gaitcal.ParameterError, match="finite"):
        gaitcal.FitOptions(total_height=float("nan"))
    with pytest.raises(gaitcal.ParameterError, match="too small: give at least 1024 \\(chunk_samples=\\)"):
        gaitcal.StreamOptions(chunk_samples=100)
    with pytest.raises(gaitcal.ParameterError, match="unknown format 'nope'"):
        gaitcal.RecordingSource(format="nope")
    with pytest.raises(gaitcal.ParameterError):
        gaitcal.RecordingSource(map=["gyro_x"])
    with pytest.raises(TypeError, match="argument 'source': a gaitcal.RecordingSource, not dict"):
        gaitcal.read_recording(PYSHOE, source={"format": "pyshoe"})
    with pytest.raises(TypeError, match="argument 'fit_options': a gaitcal.FitOptions, not GaitOptions"):
        gaitcal.fit_recording(walk[0], walk[1], fit_options=gaitcal.GaitOptions())
    # A total does not apply to a recording read in chunks, nor to a study (its rows have theirs).
    targets = [{"start_s": 3.2, "end_s": 4.4, "dx_m": 1.2}]
    with pytest.raises(TypeError, match="unexpected keyword argument 'total_height'"):
        gaitcal.stream_fit(PYSHOE, targets, format="pyshoe", total_height=0.2)
    with pytest.raises(gaitcal.ParameterError, match="read in chunks is fitted over targets"):
        gaitcal.stream_fit(PYSHOE, targets, format="pyshoe", fit_options=gaitcal.FitOptions(total_height=0.2))
    with pytest.raises(gaitcal.ParameterError, match="a study's totals are its rows'"):
        gaitcal.fit_study([{"recording": str(PYSHOE), "format": "pyshoe", "total_distance_m": 20.0}],
                          fit_options=gaitcal.FitOptions(total_distance=20.0))
