"""gaitcal.fit_study on the eight shared PyShoe trials: the same report as the CLI, the in-use
S saved and applied, failed rows, and the Dask path on a LocalCluster."""

import json
import os
import pathlib
import shutil
import subprocess
import warnings

import numpy as np
import pytest

import gaitcal

ROOT = pathlib.Path(__file__).resolve().parents[2]
PYSHOE = ROOT / "fixtures" / "real" / "pyshoe"
STUDY = PYSHOE / "study.csv"
CLI = os.environ.get("GAITCAL_CLI", str(ROOT / "target" / "debug" / "gaitcal"))


def quiet(f, *a, **k):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gaitcal.GaitcalWarning)
        return f(*a, **k)


def flat(x, prefix=""):
    if isinstance(x, dict):
        for k, v in x.items():
            yield from flat(v, f"{prefix}/{k}")
    elif isinstance(x, list):
        for i, v in enumerate(x):
            yield from flat(v, f"{prefix}/{i}")
    else:
        yield prefix, x


def assert_same_report(a, b):
    a, b = dict(flat(a)), dict(flat(b))
    assert a.keys() == b.keys()
    for k in a:
        if isinstance(a[k], float) and isinstance(b[k], float):
            assert abs(a[k] - b[k]) <= 1e-12, (k, a[k], b[k])
        else:
            assert a[k] == b[k], (k, a[k], b[k])


@pytest.fixture(scope="module")
def report():
    return quiet(gaitcal.fit_study, STUDY)


def test_the_study_is_the_clis_to_1e_12(report):
    if not pathlib.Path(CLI).exists():
        pytest.skip("the CLI is not built")
    out = subprocess.run([CLI, "fit", "--study", str(STUDY), "--json"], capture_output=True, text=True, check=True)
    cli = json.loads(out.stdout)
    mine = report.to_dict()
    # The CLI names the study as given; so does Python.
    assert mine["study"] == str(STUDY) == cli["study"]
    assert_same_report(mine, cli)


def test_the_mean_s_and_its_interval_are_the_papers_over_recordings(report):
    from scipy import stats

    d = report.to_dict()["rates"][0]
    s = np.array([r["sensitivity"] for r in d["recordings"]])
    se = np.array([r["sensitivity_se"] for r in d["recordings"]])
    m, sd = s.mean(), s.std(ddof=1)
    h = stats.t.ppf(0.975, len(s) - 1) * sd / np.sqrt(len(s))
    assert report.sensitivity == pytest.approx(m, abs=1e-12)
    assert report.sensitivity_ci95 == pytest.approx((m - h, m + h), abs=1e-9)
    w = 1 / se**2
    sw = (w * s).sum() / w.sum()
    q = (w * (s - sw) ** 2).sum()
    weighted = d["study"]["weighted"]
    assert weighted["sensitivity"] == pytest.approx(sw, abs=1e-12)
    assert weighted["i2_pct"] == pytest.approx(100 * (q - (len(s) - 1)) / q, abs=1e-9)
    frame = report.to_dataframe()
    assert len(frame) == 8 and list(frame["recording"])[0] == "2017-11-22-11-22-03.csv"
    assert np.allclose(frame["errors_leave_one_out_sensitivity"], [(s.sum() - x) / 7 for x in s], atol=1e-12)


def test_rows_as_dicts_give_the_same_study(report):
    rows = [
        {"recording": PYSHOE / f"{p.stem}.csv", "format": "pyshoe", "targets": PYSHOE / f"{p.stem}_targets.csv",
         "group": p.stem[:10]}
        for p in sorted(PYSHOE.glob("2017-*[0-9].csv"))
    ]
    mine = quiet(gaitcal.fit_study, rows).to_dict()
    assert mine["study"] == "rows"
    a = report.to_dict()["rates"][0]["study"]
    b = mine["rates"][0]["study"]
    assert_same_report(a, b)
    with pytest.raises(gaitcal.ParameterError, match="unknown key 'target'"):
        gaitcal.fit_study([{"recording": "a.csv", "target": "b.csv"}])
    with pytest.raises(TypeError, match="unexpected keyword argument 'axis'"):
        gaitcal.fit_study(STUDY, axis="all")


def test_the_saved_s_reconstructs_as_given_by_hand_and_checks_another_day(report, tmp_path):
    imu = tmp_path / "imu.json"
    saved = report.write_sensor(imu)
    assert saved["schema"] == "gaitcal.imu6.v2" and saved["in_use"]["sensitivity"] == report.sensitivity
    rec = gaitcal.read_recording(PYSHOE / "2017-11-27-11-13-10.csv", format="pyshoe")
    a = quiet(gaitcal.reconstruct_strides, rec, sensor=imu).to_dict()
    b = quiet(gaitcal.reconstruct_strides, rec, report.sensitivity, axes="pitch").to_dict()
    assert a["sensitivity"] == b["sensitivity"] and "study.csv" in a["sensitivity_source"]
    assert [s["dx_m"] for s in a["strides"]] == [s["dx_m"] for s in b["strides"]]
    with pytest.raises(gaitcal.ParameterError, match="give one of them"):
        gaitcal.reconstruct_strides(rec, 0.9, sensor=imu)
    fit = quiet(gaitcal.fit_recording, rec, PYSHOE / "2017-11-27-11-13-10_targets.csv", sensor=imu).to_dict()
    assert fit["in_use"]["sensitivity"] == report.sensitivity
    assert fit["in_use"]["rms_error_m"] < fit["in_use"]["rms_error_at_one_m"]
    # Read another way (no sign flips), the columns are not the study's.
    other = gaitcal.read_recording(PYSHOE / "2017-11-27-11-13-10.csv", map=[
        "time=timestamp_s:s", "gyro_x=gyro_x:radps", "gyro_y=gyro_y:radps", "gyro_z=gyro_z:radps",
        "acc_x=acc_x:mps2", "acc_y=acc_y:mps2", "acc_z=acc_z:mps2"])
    with pytest.raises(gaitcal.ParameterError, match="other columns"):
        gaitcal.reconstruct_strides(other, sensor=imu)


def test_a_failed_row_stands_alone_and_strict_raises(tmp_path):
    for name in ["2017-11-22-11-22-03", "2017-11-22-11-26-46"]:
        for suffix in [".csv", "_targets.csv"]:
            shutil.copy(PYSHOE / f"{name}{suffix}", tmp_path / f"{name}{suffix}")
    study = tmp_path / "study.csv"
    study.write_text(
        "recording,format,targets\n"
        "2017-11-22-11-22-03.csv,pyshoe,2017-11-22-11-22-03_targets.csv\n"
        "missing.csv,pyshoe,2017-11-22-11-22-03_targets.csv\n"
        "2017-11-22-11-26-46.csv,pyshoe,2017-11-22-11-26-46_targets.csv\n"
    )
    with pytest.raises(gaitcal.FitError, match="2 of 3 recordings converged") as e:
        quiet(gaitcal.fit_study, study)
    rows = e.value.report.to_dict()["rates"][0]["recordings"]
    assert "missing.csv" in rows[1]["error"] and rows[0]["converged"] and rows[2]["converged"]
    r = quiet(gaitcal.fit_study, study, min_converged=2)
    assert r.converged and r.to_dict()["rates"][0]["study"]["failed"] == 1


def test_the_dask_study_is_the_same_report(report):
    pytest.importorskip("pandas")
    distributed = pytest.importorskip("distributed")
    import gaitcal.dask

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        with distributed.Client(c) as client:
            theirs = quiet(gaitcal.dask.fit_study, STUDY, client=client)
    assert_same_report(report.to_dict(), theirs.to_dict())
