"""The API in numpy and pandas habits: warnings through warnings.warn, failures that raise,
paths alone or in lists, (n, 3) arrays, DataFrames in and out, one report type per fit."""

import json
import pathlib
import subprocess
import warnings

import numpy as np
import pytest

import gaitcal

FIXTURES = pathlib.Path(__file__).resolve().parents[2] / "fixtures"
SENSOR = str(FIXTURES / "stepup" / "sensor.json")
STAIRS = FIXTURES / "real" / "gaitmap" / "stair_up_instep.csv"
WALK = FIXTURES / "real" / "gaitmap" / "level_walk_lateral.csv"


def test_every_warning_goes_through_warnings_warn(stepup_files):
    with pytest.warns(gaitcal.GaitcalWarning, match="too little information") as seen:
        report = gaitcal.fit(stepup_files, height=0.202, bracket=(0.9, 1.0), min_converged=2, sensor=SENSOR)
    # Grouped as the CLI prints them: one line for the six trials' information warning.
    lines = [w for w in report.warnings if "too little information" in w]
    assert len(lines) == 1 and lines[0].startswith("6 trials at 1000 Hz")
    assert {str(w.message) for w in seen} == set(report.warnings)
    assert issubclass(gaitcal.GaitcalWarning, UserWarning)


def test_a_fit_with_too_few_converged_trials_raises(stepup_files):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gaitcal.GaitcalWarning)
        with pytest.raises(gaitcal.FitError, match="2 of 6 trials converged") as failed:
            gaitcal.fit(stepup_files, height=0.202, bracket=(0.9, 1.0), sensor=SENSOR)
        assert isinstance(failed.value.report, gaitcal.FitReport) and not failed.value.report.converged
        report = gaitcal.fit(stepup_files, height=0.202, bracket=(0.9, 1.0), sensor=SENSOR, strict=False)
        assert not report.converged


def test_one_path_alone_is_one_trial(stepup_files):
    one = gaitcal.fit(stepup_files[0], height=0.202, distance=0.30, sensor=SENSOR)
    also = gaitcal.fit(pathlib.Path(stepup_files[0]), height=0.202, distance=0.30, sensor=SENSOR)
    listed = gaitcal.fit([stepup_files[0]], height=0.202, distance=0.30, sensor=SENSOR)
    assert one.to_dict() == also.to_dict() == listed.to_dict()
    assert one.to_dict()["rates"][0]["n_trials"] == 1


def test_recording_arrays_are_rows_of_samples():
    rec = gaitcal.read_recording(STAIRS, format="gaitmap-left")
    assert rec.gyro.shape == (len(rec), 3) and rec.acc.shape == (len(rec), 3)
    again = gaitcal.Recording.from_arrays(rec.gyro, rec.acc, rec.rate_hz)
    np.testing.assert_array_equal(again.gyro, rec.gyro)
    # |f| at rest is gravity along each row, not across the x, y, z of three samples.
    assert np.linalg.norm(rec.acc[:200], axis=1).mean() == pytest.approx(9.76, abs=0.1)


def test_a_gaitmap_dataframe_is_a_recording():
    pd = pytest.importorskip("pandas")
    raw = pd.read_csv(STAIRS, header=[0, 1], index_col=0)
    df = raw["left_sensor"]  # gaitmap's columns: acc_x … gyr_z, gyroscope in deg/s
    rec = gaitcal.Recording.from_dataframe(df, rate_hz=204.8)
    ref = gaitcal.read_recording(STAIRS, format="gaitmap-left")
    np.testing.assert_allclose(rec.gyro, ref.gyro, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(rec.acc, ref.acc)
    a = gaitcal.reconstruct_strides(rec).vertical_m
    assert a == pytest.approx(gaitcal.reconstruct_strides(ref).vertical_m, abs=1e-9)
    with pytest.raises(gaitcal.ParameterError, match="no column 'gyr_x'"):
        gaitcal.Recording.from_dataframe(df.rename(columns={"gyr_x": "gx"}), rate_hz=204.8)
    renamed = df.rename(columns={c: c.upper() for c in df.columns})
    by_name = gaitcal.Recording.from_dataframe(renamed, 204.8, columns=["GYR_X", "GYR_Y", "GYR_Z", "ACC_X", "ACC_Y", "ACC_Z"])
    np.testing.assert_array_equal(by_name.gyro, rec.gyro)


def test_tables_come_back_as_dataframes_equal_to_the_json(stepup_files, gaitcal_cli):
    pd = pytest.importorskip("pandas")
    report = gaitcal.fit(stepup_files, height=0.202, distance=0.30, rates=[1000, 200], sensor=SENSOR)
    frame = report.trials_frame()
    assert isinstance(frame, pd.DataFrame) and len(frame) == 12
    d = report.to_dict()
    assert list(frame["sensitivity"]) == [t["sensitivity"] for r in d["rates"] for t in r["trials"]]
    assert list(frame["rate_hz"]) == [1000.0] * 6 + [200.0] * 6
    rec = gaitcal.read_recording(WALK, format="gaitmap-left", rate_hz=204.8)
    targets = FIXTURES / "real" / "gaitmap" / "level_walk_targets_left.csv"
    fit = gaitcal.fit_recording(rec, targets, axes="all")
    assert isinstance(fit, gaitcal.RecordingFitReport)
    cli = json.loads(subprocess.run(
        [gaitcal_cli, "fit", str(WALK), "--format", "gaitmap-left", "--rate", "204.8", "--targets", str(targets),
         "--axes", "all", "--json"], capture_output=True, text=True, check=True).stdout)
    assert fit.to_dict() == cli and fit.sensitivity == cli["sensitivity"]
    t = fit.targets_frame()
    assert len(t) == len(cli["targets"])
    assert list(t["dx_m"]) == [x["dx_m"] for x in cli["targets"]]
    assert list(t["target_dx_m"]) == [x["target"]["dx_m"] for x in cli["targets"]]
    stairs = gaitcal.reconstruct_strides(gaitcal.read_recording(STAIRS, format="gaitmap-left"))
    s = stairs.strides_frame()
    d = stairs.to_dict()
    assert list(s["dz_m"]) == [x["dz_m"] for x in d["strides"]]
    assert list(s["sagittal_dz_m"]) == [x["dz_m"] for x in d["sagittal"]["strides"]]
    assert s["dz_m"].sum() == pytest.approx(stairs.vertical_m)


def test_a_recording_given_as_a_trial_names_its_format():
    with pytest.raises(gaitcal.ParseError, match='format="gaitmap-left"'):
        gaitcal.read_trial(STAIRS)
