"""The lab calibrations on the shipped lab fixtures recover the simulated sensor (truth.json)."""

import pathlib
import json

import numpy as np
import pytest

import gaitcal

FIXTURES = pathlib.Path(__file__).resolve().parents[2] / "fixtures"

LAB = FIXTURES / "lab"
TRUTH = json.loads((LAB / "truth.json").read_text())["sensor"]


def column(path, name):
    data = np.genfromtxt(path, delimiter=",", names=True)
    return data[name]


def test_calibrate_accel_recovers_offset_and_sensitivity():
    for i, axis in enumerate("xz"):
        c = gaitcal.calibrate_accel(column(LAB / f"accel_{axis}_up.csv", f"acc_{axis}_mV"),
                                    column(LAB / f"accel_{axis}_down.csv", f"acc_{axis}_mV"))
        assert abs(c["offset"] - TRUTH["accel_offset_mv"][i]) < 1.0
        assert abs(c["sensitivity_per_g"] / TRUTH["accel_sensitivity_mv_per_g"][i] - 1) < 0.003
        assert c["unit"] == "mV"


def test_calibrate_gyro_recovers_the_sensitivity():
    path = LAB / "gyro_turn_90.csv"
    t = column(path, "time_s")
    c = gaitcal.calibrate_gyro(column(path, "gyro_mV"), 1.0 / (t[1] - t[0]), 90.0)
    assert abs(c["sensitivity_per_dps"] / TRUTH["gyro_sensitivity_mv_per_dps"] - 1) < 0.005
    assert abs(c["offset"] - TRUTH["gyro_offset_mv"]) < 0.5


def test_fit_temperature_recovers_beta1_within_its_standard_error():
    path = LAB / "temperature.csv"
    f = gaitcal.fit_temperature(column(path, "temp_C"), column(path, "gyro_mV"))
    assert abs(f["beta1_per_c"] - TRUTH["gyro_temp_coeff_mv_per_c"]) < 3 * f["beta1_se_per_c"]
    assert f["n"] == 2341 and 21.9 < f["t_min_c"] < 22.1 and 23.9 < f["t_max_c"] < 24.1


def test_ferraris_calibration_of_the_imucal_session(gaitcal_cli, tmp_path):
    import subprocess

    real = pathlib.Path(__file__).resolve().parents[2] / "fixtures" / "real" / "imucal"
    session, sections = real / "ferraris_session.csv", real / "ferraris_sections.json"
    r = gaitcal.calibrate_ferraris(session, sections, rate_hz=102.4)
    assert r["pose_error_pct"] < 0.5 and all(abs(a + 360) < 1 for a in r["turn_angles_deg"])
    out = tmp_path / "imu.json"
    cli = subprocess.run([gaitcal_cli, "calibrate", "ferraris", str(session), "--rate", "102.4", "--sections",
                          str(sections), "--sensor", str(out), "--json"], capture_output=True, text=True, check=True)
    assert json.loads(cli.stdout) == r and json.loads(out.read_text()) == r["calibration"]
    rec = gaitcal.read_recording(session, format="imucal", rate_hz=102.4)
    by_file, by_dict = rec.calibrated(out), rec.calibrated(r["calibration"])
    np.testing.assert_array_equal(by_file.acc, by_dict.acc)
    x_up = json.loads(sections.read_text())["x_p"]
    f = by_file.acc[x_up["start"]:x_up["end"]].mean(axis=0)
    assert abs(f[0] / 9.80665 - 1) < 0.005 and abs(f[1]) < 0.05 and abs(f[2]) < 0.05
    with pytest.raises(gaitcal.ParseError, match="gaitcal.imu6.v1"):
        rec.calibrated(real.parents[1] / "stepup" / "sensor.json")
