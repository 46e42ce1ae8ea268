"""The real recordings of fixtures/real from Python: gaitmap stairs and level walk, imucal turns."""

import json
import pathlib

import numpy as np
import pytest

import gaitcal

FIXTURES = pathlib.Path(__file__).resolve().parents[2] / "fixtures"

REAL = FIXTURES / "real"
STAIRS = REAL / "gaitmap" / "stair_up_instep.csv"
WALK = REAL / "gaitmap" / "level_walk_lateral.csv"


def test_left_foot_climb_both_velocity_error_models_and_both_methods_reported():
    rec = gaitcal.read_recording(STAIRS, format="gaitmap-left")
    assert rec.gyro.shape == (len(rec), 3) and rec.rate_hz == pytest.approx(204.8)
    r = gaitcal.reconstruct_strides(rec, rise_m=0.145, risers=29).to_dict()
    assert r["schema"] == "gaitcal.stairs.v1" and r["velocity_error"] == "ramp+impact"
    assert abs(r["error"]["vertical_pct"]) < 3.0  # +0.1 % (docs/accuracy.md)
    ramp = gaitcal.reconstruct_strides(rec, rise_m=0.145, risers=29, impact_step=False).to_dict()
    assert ramp["velocity_error"] == "ramp" and abs(ramp["error"]["vertical_pct"]) < 3.0
    assert r["sagittal"]["vertical_m"] == ramp["sagittal"]["vertical_m"] > 0  # 2-D keeps the ramp
    assert r["gravity"]["warning"] is None


def test_level_walk_stride_lengths_within_3_cm_of_motion_capture():
    walk = gaitcal.read_recording(WALK, format="gaitmap-right", rate_hz=204.8)
    targets = REAL / "gaitmap" / "level_walk_targets_right.csv"
    at_1 = gaitcal.fit_recording(walk, targets, axes="all", bracket=(1 - 1e-9, 1 + 1e-9), strict=False).to_dict()
    assert at_1["velocity_error"] == "ramp+impact" and at_1["error_dx_mae_m"] <= 0.03
    ramp = gaitcal.fit_recording(walk, targets, axes="all", bracket=(1 - 1e-9, 1 + 1e-9), impact_step=False, strict=False).to_dict()
    assert ramp["error_dx_mae_m"] > 0.04


def test_a_generic_map_reads_the_same_recording():
    spec = [f"time=#0:s"] + [f"{q}_{a}=left_sensor/{g}_{a}:{u}" for q, g, u in [("gyro", "gyr", "dps"), ("acc", "acc", "mps2")] for a in "xyz"]
    by_map = gaitcal.read_recording(STAIRS, format="six-axis", map=spec, header_rows=2)
    preset = gaitcal.read_recording(STAIRS, format="gaitmap-left")
    np.testing.assert_array_equal(by_map.gyro, preset.gyro)
    flipped = gaitcal.read_recording(STAIRS, format="gaitmap-left", map=["gyro_y=left_sensor/gyr_y:dps:-1"])
    np.testing.assert_array_equal(flipped.gyro[:, 1], -preset.gyro[:, 1])


def test_right_foot_gravity_warning_and_correction():
    rec = gaitcal.read_recording(STAIRS, format="gaitmap-right")
    plain = gaitcal.reconstruct_strides(rec, rise_m=0.145, risers=29).to_dict()
    assert plain["gravity"]["warning"] and plain["gravity"]["error_pct"] < -1.0
    corrected = gaitcal.reconstruct_strides(rec, rise_m=0.145, risers=29, correct_accel=True).to_dict()
    assert corrected["accel_correction"]["model"] == "offset"
    assert abs(corrected["error"]["vertical_pct"]) < abs(plain["error"]["vertical_pct"])
    assert abs(corrected["gravity"]["error_pct"]) < 0.5


def test_known_gyroscope_scale_is_recovered_from_the_total_rise_and_from_mocap_strides():
    rec = gaitcal.read_recording(STAIRS, format="gaitmap-left")
    s0 = gaitcal.fit_recording(rec, total_height=4.205, axes="all", bracket=(0.7, 1.4)).sensitivity
    s1 = gaitcal.fit_recording(rec.with_gyro_scaled(0.93), total_height=4.205, axes="all", bracket=(0.7, 1.4)).sensitivity
    assert abs(s1 / s0 / 0.93 - 1) < 0.01
    walk = gaitcal.read_recording(WALK, format="gaitmap-left", rate_hz=204.8)
    targets = REAL / "gaitmap" / "level_walk_targets_left.csv"
    w0 = gaitcal.fit_recording(walk, targets, axes="all", bracket=(0.7, 1.4)).to_dict()
    w1 = gaitcal.fit_recording(walk.with_gyro_scaled(1.06), targets, axes="all", bracket=(0.7, 1.4)).to_dict()
    assert w0["converged"] and abs(w1["sensitivity"] / w0["sensitivity"] / 1.06 - 1) < 0.01
    as_dicts = [{"start_s": t["target"]["start_s"], "end_s": t["target"]["end_s"], "dx_m": t["target"]["dx_m"]} for t in w0["targets"]]
    assert gaitcal.fit_recording(walk, as_dicts, axes="all", bracket=(0.7, 1.4)).sensitivity == w0["sensitivity"]


def test_imucal_turns():
    rec = gaitcal.read_recording(REAL / "imucal" / "ferraris_session.csv", format="imucal", rate_hz=102.4)
    sections = json.loads((REAL / "imucal" / "ferraris_sections.json").read_text())
    still = [(v["start"], v["end"]) for k, v in sections.items() if not k.endswith("_rot")]
    for axis, name in enumerate(["x_rot", "y_rot", "z_rot"]):
        turn = (sections[name]["start"], sections[name]["end"])
        c = gaitcal.calibrate_gyro(np.degrees(rec.gyro[:, axis]), 102.4, -360.0, unit="dps", window=turn, still=still)
        assert 0.95 < c["sensitivity_per_dps"] < 1.05
        assert c["angle_at_nominal_deg"] == pytest.approx([-370.0, -353.7, -359.4][axis], abs=0.2)


def test_an_imu_turned_on_the_foot_says_its_pitch_axis_is_not_y():
    rec = gaitcal.read_recording(STAIRS, format="gaitmap-left")
    quarter = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # y -> x
    turned = gaitcal.Recording.from_arrays(rec.gyro @ quarter.T, rec.acc @ quarter.T, rec.rate_hz)
    with pytest.warns(gaitcal.GaitcalWarning, match="turns most about its x axis"):
        fit = gaitcal.fit_recording(turned, total_height=4.205, strict=False)
    assert any('axes="all"' in w for w in fit.warnings)
    # The 3-D climb does not depend on the mounting: scaling all three axes finds the same S.
    whole = gaitcal.fit_recording(rec, total_height=4.205, axes="all")
    assert gaitcal.fit_recording(turned, total_height=4.205, axes="all").sensitivity == pytest.approx(
        whole.sensitivity, abs=1e-9
    )


def test_an_accelerometer_in_g_read_as_m_per_s2_is_named_in_the_error():
    rec = gaitcal.read_recording(FIXTURES / "real" / "pyshoe" / "2017-11-22-11-22-03.csv", format="pyshoe")
    in_g = gaitcal.Recording.from_arrays(rec.gyro, rec.acc / 9.80665, rec.rate_hz)
    with pytest.raises(gaitcal.SegmentationError, match=r"found 0 stances.*averages 1\.3[0-9]+ m/s².*acc_x=COLUMN:g"):
        gaitcal.reconstruct_strides(in_g)
    # In m/s², a foot that never stops turning has no stance either, and the unit is not blamed.
    spinning = gaitcal.Recording.from_arrays(np.full_like(rec.gyro, 3.5), rec.acc, rec.rate_hz)
    with pytest.raises(gaitcal.SegmentationError, match="found 0 stances") as no_hint:
        gaitcal.reconstruct_strides(spinning)
    assert "averages" not in str(no_hint.value)


def test_recording_errors():
    with pytest.raises(gaitcal.ParseError, match="right_sensor/gyr_x|missing column"):
        gaitcal.read_recording(REAL / "imucal" / "ferraris_session.csv", format="gaitmap-right", rate_hz=100)
    with pytest.raises(gaitcal.ParameterError, match="counts samples"):
        gaitcal.read_recording(WALK, format="gaitmap-left")
    with pytest.raises(gaitcal.ParameterError, match="unknown format"):
        gaitcal.read_recording(WALK, format="nope")
    with pytest.raises(gaitcal.ParameterError, match="QUANTITY=COLUMN"):
        gaitcal.read_recording(WALK, format="gaitmap-left", map=["nonsense"], rate_hz=204.8)
    with pytest.raises(ValueError, match=r"\(n, 3\)"):
        gaitcal.Recording.from_arrays([[0.0] * 2] * 5, [[0.0] * 3] * 5, 100.0)
    with pytest.raises(ValueError, match=r"gyro_radps.T"):
        gaitcal.Recording.from_arrays(np.zeros((3, 50)), np.zeros((50, 3)), 100.0)


def test_an_unreachable_distance_raises_with_the_report_attached():
    fast = REAL / "pyshoe" / "2017-11-22-11-30-14.csv"
    rec = gaitcal.read_recording(fast, format="pyshoe")
    with pytest.raises(gaitcal.FitError, match="unreachable") as failed:
        gaitcal.fit_recording(rec, total_distance=26.9, axes="all")
    assert failed.value.report.status == "unreachable" and not failed.value.report.converged
    report = gaitcal.fit_recording(rec, total_distance=26.9, axes="all", strict=False)
    assert report.status == "unreachable" and report.to_dict()["status"] == "unreachable"


def test_a_descent_takes_a_negative_height_and_a_positive_one_says_so():
    """The climb played backwards (gyroscope negated, time reversed) descends the 4.205 m."""
    up = gaitcal.read_recording(STAIRS, format="gaitmap-left")
    down = gaitcal.Recording.from_arrays(-up.gyro[::-1], up.acc[::-1], up.rate_hz, name="descent")
    fit = gaitcal.fit_recording(down, total_height=-4.205)
    assert fit.converged and abs(fit.sensitivity - 1.0) < 0.02
    with pytest.raises(gaitcal.FitError, match="the recording descends by .* give total_height=-4.205"):
        gaitcal.fit_recording(down, total_height=4.205)


def test_a_stamp_the_host_delivered_late_is_jitter_and_lost_samples_are_refused(tmp_path):
    path = FIXTURES / "real" / "pyshoe" / "2017-11-22-11-22-03.csv"
    header, *rows = path.read_text().splitlines()
    stamps = [float(r.split(",", 1)[0]) for r in rows]
    # One sample 40 ms late (8 periods) and the next ones in a burst behind it, 0.2 ms apart,
    # until the stamps catch up: no sample is lost.
    late = stamps[3000] + 0.040
    for k in range(3000, len(stamps)):
        stamps[k] = max(stamps[k], late + (k - 3000) * 2e-4)
    burst = tmp_path / "late.csv"
    burst.write_text("\n".join([header] + [f"{t!r},{r.split(',', 1)[1]}" for t, r in zip(stamps, rows)]) + "\n")
    with pytest.warns(gaitcal.GaitcalWarning, match=r"at most 40\.0[0-9] ms"):
        rec = gaitcal.read_recording(burst, format="pyshoe")
        strides = gaitcal.reconstruct_strides(rec).to_dict()["strides"]
    whole = gaitcal.reconstruct_strides(gaitcal.read_recording(path, format="pyshoe")).to_dict()["strides"]
    assert rec.rate_hz == pytest.approx(200.0006, abs=2e-3)
    assert [s["dx_m"] for s in strides] == pytest.approx([s["dx_m"] for s in whole], abs=1e-4)
    # Five samples lost there: the stamps stay behind the grid, and the line is named.
    gap = tmp_path / "gap.csv"
    gap.write_text("\n".join([header] + rows[:3000] + rows[3005:]) + "\n")
    with pytest.raises(gaitcal.ParseError, match=r"gap\.csv:3002: .* 5 periods behind .*rate_hz="):
        gaitcal.read_recording(gap, format="pyshoe")


def test_a_last_line_cut_off_is_left_out_with_a_warning(tmp_path):
    path = FIXTURES / "real" / "pyshoe" / "2017-11-22-11-22-03.csv"
    cut = tmp_path / "cut.csv"
    cut.write_bytes(path.read_bytes()[:-40])  # the logger stopped mid-row
    rec = gaitcal.read_recording(cut, format="pyshoe")
    assert len(rec) == len(gaitcal.read_recording(path, format="pyshoe")) - 1
    with pytest.warns(gaitcal.GaitcalWarning, match=r"cut\.csv:6491: the last line is cut off \(8 of 11 fields"):
        strides = gaitcal.reconstruct_strides(rec).to_dict()["strides"]
    whole = gaitcal.reconstruct_strides(gaitcal.read_recording(path, format="pyshoe")).to_dict()["strides"]
    assert [s["dx_m"] for s in strides] == pytest.approx([s["dx_m"] for s in whole], abs=1e-4)


def test_a_recording_read_in_chunks_gives_the_strides_read_whole():
    path = FIXTURES / "real" / "pyshoe" / "2017-11-22-11-22-03.csv"
    rate = gaitcal.read_recording(path, format="pyshoe").rate_hz
    whole = gaitcal.reconstruct_strides(gaitcal.read_recording(path, format="pyshoe", rate_hz=rate)).to_dict()
    chunked = gaitcal.stream_strides(path, format="pyshoe", rate_hz=rate, chunk_samples=1024)
    assert chunked["schema"] == "gaitcal.streamed-strides.v2" and chunked["chunks"] == 7
    assert len(chunked["strides"]) == len(whole["strides"]) == 22  # VICON's 23 footfalls
    for a, b in zip(chunked["strides"], whole["strides"]):
        assert (a["start_s"], a["spatial"]["horizontal_m"], a["spatial"]["dz_m"]) == (b["start_s"], b["dx_m"], b["dz_m"])
    with pytest.raises(gaitcal.ParameterError, match="a count must be 0 or more"):
        gaitcal.stream_strides(path, format="pyshoe", chunk_samples=-1)


def test_a_fit_in_chunks_is_the_fit_read_whole():
    path = FIXTURES / "real" / "pyshoe" / "2017-11-22-11-22-03.csv"
    targets = path.with_name("2017-11-22-11-22-03_targets.csv")
    rate = gaitcal.read_recording(path, format="pyshoe").rate_hz
    whole = gaitcal.fit_recording(gaitcal.read_recording(path, format="pyshoe", rate_hz=rate), targets, axes="all")
    chunked = gaitcal.stream_fit(path, targets, format="pyshoe", rate_hz=rate, chunk_samples=1024, axes="all")
    assert chunked.to_dict() == whole.to_dict() and chunked.converged
    with pytest.raises(gaitcal.ParameterError, match="a count must be 0 or more"):
        gaitcal.stream_fit(path, targets, format="pyshoe", chunk_samples=-5)


def test_a_run_has_a_stance_per_footfall_with_its_events_and_temporal_parameters():
    """The LLIO run: 29 stances for 29 footfalls, 16 of them brief (found from the gait's
    rhythm); every stance's start and end, each stride's times with gaitmap's definitions
    (stride = stance + swing, cadence = 120 / stride), and the gait summary."""
    rec = gaitcal.read_recording(FIXTURES / "real" / "sensorconnect" / "SensorConnectData_35.csv",
                                 format="pyshoe")
    r = gaitcal.reconstruct_strides(rec).to_dict()
    footfalls = (FIXTURES / "real" / "sensorconnect" / "SensorConnectData_35_footfalls.csv").read_text()
    assert r["stances"] == len(footfalls.splitlines()) - 1 == 29
    assert len(r["stance_intervals"]) == 29 and sum(s["brief"] for s in r["stance_intervals"]) == 16
    assert r["gait"]["brief_stances"] == 16 and 120 < r["gait"]["cadence_spm"] < 150
    strides = r["strides"]
    assert strides[0]["stride_time_s"] is None and strides[0]["swing_time_s"] > 0
    for s, (a, b) in zip(strides[1:], zip(r["stance_intervals"][1:], r["stance_intervals"][2:])):
        assert s["stride_time_s"] == pytest.approx(b["start_s"] - a["start_s"], abs=1e-12)
        assert s["stance_time_s"] + s["swing_time_s"] == pytest.approx(s["stride_time_s"], abs=1e-12)
        assert s["cadence_spm"] == pytest.approx(120 / s["stride_time_s"])
        assert not s["missed_stance"] and s["plausible"]
    frame = gaitcal.reconstruct_strides(rec).strides_frame()
    assert {"stride_time_s", "stance_time_s", "swing_time_s", "cadence_spm", "missed_stance"} <= set(frame.columns)
    assert any("brief" in w for w in r["warnings"])


def test_the_rhythm_can_be_turned_off_and_a_target_across_a_missed_stance_is_refused():
    """rhythm=False keeps the fixed test's stances only (20 of the 2017-11-27 walk's 29); a fit over
    the distance walked then spans strides across missed stances and is refused, unless
    allow_missed_stances=True."""
    rec = gaitcal.read_recording(FIXTURES / "real" / "pyshoe" / "2017-11-27-11-13-10.csv", format="pyshoe")
    assert gaitcal.reconstruct_strides(rec).stances == 29
    assert gaitcal.reconstruct_strides(rec, rhythm=False).stances == 20
    with pytest.raises(gaitcal.GaitcalError, match="a stance was missed there"):
        gaitcal.fit_recording(rec, total_distance=25.0, rhythm=False)
    r = gaitcal.fit_recording(rec, total_distance=25.0, rhythm=False, allow_missed_stances=True, strict=False)
    assert r.sensitivity > 0


def test_a_target_dict_outside_the_recording_is_refused_naming_it():
    """A target window 100 s after the recording is refused, not clamped to its last stance."""
    rec = gaitcal.read_recording(FIXTURES / "real" / "pyshoe" / "2017-11-22-11-22-03.csv", format="pyshoe")
    targets = [{"start_s": 3.15, "end_s": 4.35, "dx_m": 1.2}, {"start_s": 130.0, "end_s": 131.2, "dx_m": 1.2}]
    with pytest.raises(gaitcal.GaitcalError, match=r"the target 2 \(130.000–131.200 s\) lies outside the recording"):
        gaitcal.fit_recording(rec, targets)
