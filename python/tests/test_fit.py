"""fit on simulated trials with known truth, and equality with the CLI's JSON."""

import json
import pathlib
import subprocess

import numpy as np
import pytest

import gaitcal

RATES = [1000.0, 500.0, 200.0, 100.0]
# (true sensitivity in mV/(deg/s), first seed): not the paper's 0.68.
CASES = [(0.60, 11), (0.74, 23)]


def session(s_true, seed):
    return [gaitcal.simulate_stepup(seed + i, sensitivity=s_true, lab_seed=seed)[0] for i in range(6)]


@pytest.mark.parametrize("s_true,seed", CASES)
def test_height_ci95_covers_the_truth_at_every_rate(s_true, seed):
    # Height alone carries little information: now and then a trial's target lies at an
    # extremum of its displacement (unreachable), and the mean is over the others.
    with pytest.warns(gaitcal.GaitcalWarning):
        report = gaitcal.fit(session(s_true, seed), height=0.202, rates=RATES, min_converged=3).to_dict()
    for r in report["rates"]:
        lo, hi = r["sensitivity_ci95"]
        assert lo <= s_true <= hi, (r["rate_hz"], lo, hi)


@pytest.mark.parametrize("s_true,seed", CASES)
def test_height_plus_distance_within_1_percent_at_every_rate(s_true, seed):
    report = gaitcal.fit(session(s_true, seed), height=0.202, distance=0.30, rates=RATES)
    assert report.converged and report.rates_hz == RATES
    for r in report.to_dict()["rates"]:
        assert abs(r["sensitivity"] / s_true - 1) < 0.01, r["rate_hz"]


@pytest.mark.parametrize("s_true,seed", CASES)
def test_zero_velocity_within_2_percent(s_true, seed):
    report = gaitcal.fit(session(s_true, seed), zero_velocity=True, rates=RATES)
    for r in report.to_dict()["rates"]:
        assert abs(r["sensitivity"] / s_true - 1) < 0.02, r["rate_hz"]


def test_trials_can_be_paths_or_trials_and_carry_their_sensor(stepup_files):
    sensor = gaitcal.Sensor.read(pathlib.Path(stepup_files[0]).parent / "sensor.json")
    by_path = gaitcal.fit(stepup_files, height=0.202, distance=0.3, sensor=sensor).to_dict()
    trials = [gaitcal.read_trial(p, sensor=sensor) for p in stepup_files]
    by_trial = gaitcal.fit(trials, height=0.202, distance=0.3).to_dict()
    assert by_path == by_trial
    assert trials[0].sensor == sensor
    assert trials[0].rate_hz == pytest.approx(1000.0)
    assert trials[0].gyro.dtype == np.float64 and len(trials[0]) == len(trials[0].time_s)


def test_from_arrays_builds_the_same_trial_as_the_file(stepup_files):
    t = gaitcal.read_trial(stepup_files[0])
    u = gaitcal.Trial.from_arrays(t.gyro, t.acc_x, t.acc_z, t.rate_hz, temp_c=t.temp_c, name=t.name)
    sensor = pathlib.Path(stepup_files[0]).parent / "sensor.json"
    a = gaitcal.fit([t], height=0.202, distance=0.3, sensor=sensor).to_dict()
    b = gaitcal.fit([u], height=0.202, distance=0.3, sensor=sensor).to_dict()
    assert a == b


def test_the_report_carries_the_papers_table_2_and_per_trial_detail():
    report = gaitcal.fit(session(0.74, 23), height=0.202, strict=False).to_dict()
    assert report["schema"] == "gaitcal.fit.v1"
    rate = report["rates"][0]
    for key in ["rate_hz", "sensitivity", "sensitivity_sd", "sensitivity_ci95", "error_mean_m", "error_sd_m", "trials"]:
        assert key in rate
    for t in rate["trials"]:
        for key in ["path", "sensitivity", "error_m", "slope_m_per_unit", "converged", "warnings"]:
            assert key in t
    assert any("too little information" in w for t in rate["trials"] for w in t["warnings"])


def test_a_bracket_without_the_optimum_is_not_converged():
    trials = session(0.74, 23)[:2]
    with pytest.raises(gaitcal.FitError, match="outside the bracket") as failed:
        gaitcal.fit(trials, height=0.202, distance=0.3, bracket=(0.40, 0.50))
    assert not failed.value.report.converged
    report = gaitcal.fit(trials, height=0.202, distance=0.3, bracket=(0.40, 0.50), strict=False)
    assert not report.converged and report.sensitivity is None
    with pytest.raises(gaitcal.FitError, match="outside the bracket"):
        report.raise_for_status()
