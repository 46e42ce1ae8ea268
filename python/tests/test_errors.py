"""Bad input raises GaitcalError (a ValueError) or TypeError with a clear message; never a panic."""

import json
import pathlib
import numpy as np
import pytest

import gaitcal

FIXTURES = pathlib.Path(__file__).resolve().parents[2] / "fixtures"

FS = 1000.0


def test_the_hierarchy_is_value_errors():
    for cls in [gaitcal.FileError, gaitcal.ParseError, gaitcal.SensorFileError, gaitcal.SignalError,
                gaitcal.ParameterError, gaitcal.SegmentationError, gaitcal.FitError]:
        assert issubclass(cls, gaitcal.GaitcalError) and issubclass(cls, ValueError)


def test_wrong_shapes_are_type_errors():
    with pytest.raises(TypeError):
        gaitcal.filtfilt(np.ones((10, 2)), FS)
    with pytest.raises(TypeError):
        gaitcal.strapdown(np.ones((3, 3)), np.ones(3), np.ones(3), FS)
    with pytest.raises(TypeError):
        gaitcal.filtfilt("not numbers", FS)


def test_mismatched_lengths():
    with pytest.raises(gaitcal.SignalError, match="length mismatch"):
        gaitcal.strapdown(np.zeros(10), np.zeros(9), np.zeros(10), FS)
    with pytest.raises(gaitcal.SignalError, match="length mismatch"):
        gaitcal.Trial.from_arrays(np.zeros(10), np.zeros(10), np.zeros(11), FS)


def test_nan_and_inf():
    x = np.ones(100)
    x[42] = np.nan
    with pytest.raises(gaitcal.SignalError, match="sample 42"):
        gaitcal.filtfilt(x, FS)
    with pytest.raises(gaitcal.SignalError, match="non-finite"):
        gaitcal.strapdown(np.full(5, np.inf), np.zeros(5), np.zeros(5), FS)
    with pytest.raises(gaitcal.ParameterError, match="height"):
        gaitcal.fit([gaitcal.simulate_stepup(1)[0]], height=float("nan"))


def test_too_short():
    with pytest.raises(gaitcal.SignalError, match="at least 10"):
        gaitcal.filtfilt(np.ones(9), FS)
    with pytest.raises(gaitcal.SignalError):
        gaitcal.decimate([], 2)
    with pytest.raises(gaitcal.SignalError):
        gaitcal.strapdown([0.0], [0.0], [9.8], FS)


def test_bad_parameters():
    with pytest.raises(gaitcal.ParameterError, match="Nyquist"):
        gaitcal.filtfilt(np.ones(100), 100.0, cutoff_hz=50.0)
    with pytest.raises(gaitcal.ParameterError, match="padding"):
        gaitcal.filtfilt(np.ones(100), FS, padding="sideways")
    with pytest.raises(gaitcal.ParameterError, match="drift"):
        gaitcal.strapdown(np.zeros(5), np.zeros(5), np.zeros(5), FS, drift="quadratic")
    trial = gaitcal.simulate_stepup(1)[0]
    with pytest.raises(gaitcal.ParameterError, match="whole number"):
        gaitcal.fit([trial], height=0.202, rates=[300])
    with pytest.raises(gaitcal.ParameterError, match="objective"):
        gaitcal.fit([trial])
    with pytest.raises(gaitcal.ParameterError, match="not a step height"):
        gaitcal.fit([trial], height=5.0)


def test_missing_file(tmp_path):
    missing = tmp_path / "nope.csv"
    with pytest.raises(gaitcal.FileError, match="nope.csv") as e:
        gaitcal.read_trial(missing)
    assert e.value.path == str(missing)
    with pytest.raises(gaitcal.FileError):
        gaitcal.fit([missing], height=0.2)


def test_a_bad_cell_names_line_and_column(tmp_path):
    p = tmp_path / "bad.csv"
    p.write_text("time_s,gyro_mV,acc_x_mV,acc_z_mV\n0,1,2,3\n0.001,1,two,3\n")
    with pytest.raises(gaitcal.ParseError, match="'two'") as e:
        gaitcal.read_trial(p)
    assert (e.value.path, e.value.line, e.value.column, e.value.column_name) == (str(p), 3, 3, "acc_x_mV")


def test_bad_sensor_files(tmp_path):
    trial = gaitcal.simulate_stepup(1)[0]
    bad = tmp_path / "s.json"
    for text, needle in [
        ("{ not json", "not valid JSON"),
        ('{"schema": "gaitcal.sensor.v9"}', "unsupported schema version"),
        ('{"schema": "gaitcal.sensor.v1", "gyro": {"nominal_per_dps": 0.67}}', "missing field `unit`"),
        ('{"schema": "gaitcal.sensor.v1", "gyro": {"unit": "V"}}', "does not match"),
    ]:
        bad.write_text(text)
        with pytest.raises(gaitcal.SensorFileError, match=needle):
            gaitcal.fit([trial], height=0.202, sensor=bad)
    with pytest.raises(gaitcal.FileError):
        gaitcal.Sensor.read(tmp_path / "missing.json")
    with pytest.raises(TypeError):
        gaitcal.fit([trial], height=0.202, sensor=42)


def test_wrong_trial_types():
    with pytest.raises(TypeError, match="paths or gaitcal.Trial"):
        gaitcal.fit([1.5], height=0.2)
    with pytest.raises(gaitcal.ParameterError, match="no trials"):
        gaitcal.fit([], height=0.2)


def test_no_rest_at_the_start_is_a_segmentation_error():
    trial = gaitcal.simulate_stepup(2)[0]
    start = int(1.2 * trial.rate_hz)
    moving = gaitcal.Trial.from_arrays(trial.gyro[start:], trial.acc_x[start:], trial.acc_z[start:], trial.rate_hz, sensor=trial.sensor)
    with pytest.raises(gaitcal.SegmentationError, match="no still period at the start"):
        gaitcal.fit([moving], height=0.202)


def _trial_lines():
    
    return (FIXTURES / "stepup" / "trial_01.csv").read_text().splitlines()


def _cell(lines, row, col, value):
    out = list(lines)
    cells = out[row + 1].split(",")
    cells[col] = value
    out[row + 1] = ",".join(cells)
    return out


def _join(lines):
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize(
    "case, make, error, needle",
    [
        ("empty-file", lambda l: "", gaitcal.ParseError, "the file is empty"),
        ("header-only", lambda l: l[0] + "\n", gaitcal.ParseError, "no data rows"),
        ("semicolon", lambda l: _join(x.replace(",", ";") for x in l), gaitcal.ParseError, "';' as its delimiter"),
        ("non-utf8", lambda l: _join(l[:100]).encode() + b"0.1,\xff\xfe,1,2,3\n", gaitcal.ParseError, "not valid UTF-8"),
        ("duplicate-column", lambda l: _join(x + "," + x.split(",")[1] for x in l), gaitcal.ParseError, "duplicate column"),
        ("unknown-unit", lambda l: _join(l).replace("gyro_mV", "gyro_furlongs", 1), gaitcal.ParseError, "unknown unit suffix"),
        ("nan-cell", lambda l: _join(_cell(l, 10, 2, "NaN")), gaitcal.ParseError, "'NaN' is not a finite number"),
        ("time-repeats", lambda l: _join(l[:22] + [l[21].split(",")[0] + "," + l[22].split(",", 1)[1]] + l[23:]), gaitcal.ParseError, "does not increase"),
        ("dropped-packets", lambda l: _join(l[:501] + l[521:]), gaitcal.ParseError, "non-uniform sampling"),
        ("shorter-than-pad", lambda l: _join(l[:6]), gaitcal.SignalError, "filter's pad"),
        ("no-still-start", lambda l: _join(l[:1] + l[1081:]), gaitcal.SegmentationError, "no still period at the start"),
        ("never-stops", lambda l: _join(l[:2400]), gaitcal.SegmentationError, "never stops"),
    ],
)
def test_bad_trial_files_raise_the_cli_message(tmp_path, case, make, error, needle):
    """The bad-input table of docs/bad-input.md, from Python: the exception type and the CLI's message."""
    
    data = make(_trial_lines())
    p = tmp_path / "t.csv"
    p.write_bytes(data if isinstance(data, bytes) else data.encode())
    before = p.read_bytes()
    with pytest.raises(error, match=needle.replace("(", r"\(").replace("?", r"\?")) as e:
        gaitcal.fit([p], height=0.202, sensor=FIXTURES / "stepup" / "sensor.json")
    assert "t.csv" in str(e.value), str(e.value)
    assert p.read_bytes() == before


def test_a_huge_file_is_refused_before_it_is_read(tmp_path):
    p = tmp_path / "huge.csv"
    with open(p, "wb") as f:
        f.truncate(1 << 30)
    with pytest.raises(gaitcal.FileError, match="over the 512 MiB"):
        gaitcal.read_trial(p)


def test_targets_from_python_go_through_the_cli_checks():
    walk = gaitcal.read_recording(FIXTURES / "real" / "gaitmap" / "level_walk_lateral.csv", format="gaitmap-left", rate_hz=204.8)
    with pytest.raises(gaitcal.ParameterError, match="finite start_s < end_s"):
        gaitcal.fit_recording(walk, [{"start_s": float("nan"), "end_s": 3.4, "dx_m": 1.4}])
    with pytest.raises(gaitcal.ParameterError, match="unknown key 'dx'"):
        gaitcal.fit_recording(walk, [{"start_s": 2.4, "end_s": 3.4, "dx": 1.4}])
    with pytest.raises(gaitcal.ParameterError, match="neither dx_m nor dz_m"):
        gaitcal.fit_recording(walk, [{"start_s": 2.4, "end_s": 3.4, "dx_m": None, "dz_m": None}])
    with pytest.raises(gaitcal.ParameterError, match="span the same strides"):
        gaitcal.fit_recording(walk, [{"start_s": 2.4, "end_s": 3.4, "dx_m": 1.4}] * 2)
    with pytest.raises(gaitcal.ParameterError, match="positive and finite"):
        walk.with_gyro_scaled(float("nan"))


def test_counts_are_parameter_errors_and_every_error_has_its_location_attributes():
    rec = gaitcal.read_recording(FIXTURES / "real" / "gaitmap" / "stair_up_instep.csv", format="gaitmap-left")
    for call in [lambda: gaitcal.reconstruct_strides(rec, rise_m=0.145, risers=-1),
                 lambda: gaitcal.butter_lowpass(15.0, FS, order=-1),
                 lambda: gaitcal.fit(FIXTURES / "stepup" / "trial_01.csv", height=0.2, jobs=-1)]:
        with pytest.raises(gaitcal.ParameterError) as e:
            call()
        assert e.value.path is None and e.value.line is None and e.value.column_name is None


def test_an_error_about_a_files_content_names_the_file(tmp_path):
    """A file's content out of its domain (a time column that counts samples, an accelerometer
    that reads no gravity, a rate no IMU records at) is a ParameterError located in the file:
    its path in the message and in `.path`; the same from arrays names no file."""
    untimed = tmp_path / "untimed.csv"
    untimed.write_text("gyro_x_dps,gyro_y_dps,gyro_z_dps,acc_x_mps2,acc_y_mps2,acc_z_mps2\n"
                       + "0,0,0,0,0,9.81\n" * 50)
    with pytest.raises(gaitcal.ParameterError, match="no time column") as e:
        gaitcal.read_recording(untimed)
    assert e.value.path == str(untimed) and str(e.value).startswith(f"{untimed}: ")
    gyro = np.zeros((50, 3))
    gyro[7, 1] = 3e9
    with pytest.raises(gaitcal.ParameterError, match="beyond any body-worn IMU's range") as e:
        gaitcal.Recording.from_arrays(gyro, np.tile([0.0, 0.0, 9.81], (50, 1)), 100.0)
    assert e.value.path is None


def test_jobs_beyond_the_cores_are_capped_with_a_warning():
    import os
    with pytest.warns(gaitcal.GaitcalWarning, match="jobs asked"):
        r = gaitcal.fit(FIXTURES / "stepup" / "trial_01.csv", height=0.202, distance=0.3,
                        sensor=FIXTURES / "stepup" / "sensor.json", jobs=(os.cpu_count() or 1) * 100)
    assert r.converged


def test_an_absurd_rate_is_refused_not_integrated_to_nan():
    with pytest.raises(gaitcal.ParameterError, match="implausible for a body-worn IMU"):
        gaitcal.strapdown(np.zeros(100), np.zeros(100), np.full(100, 9.81), 1e-300)


def test_devices_are_refused_as_binary_data_not_read_without_limit():
    pyshoe = FIXTURES / "real" / "pyshoe" / "2017-11-22-11-22-03.csv"
    with pytest.raises(gaitcal.GaitcalError, match="/dev/zero: binary data"):
        gaitcal.read_recording("/dev/zero", format="pyshoe")
    rec = gaitcal.read_recording(pyshoe, format="pyshoe")
    with pytest.raises(gaitcal.GaitcalError, match="/dev/zero: binary data"):
        gaitcal.fit_recording(rec, "/dev/zero")


def test_a_targets_file_with_a_bom_and_crlf_fits_as_without(tmp_path):
    pyshoe = FIXTURES / "real" / "pyshoe" / "2017-11-22-11-22-03.csv"
    targets = FIXTURES / "real" / "pyshoe" / "2017-11-22-11-22-03_targets.csv"
    p = tmp_path / "t.csv"
    p.write_bytes(b"\xef\xbb\xbf" + targets.read_bytes().replace(b"\n", b"\r\n"))
    rec = gaitcal.read_recording(pyshoe, format="pyshoe")
    plain, bom = gaitcal.fit_recording(rec, targets), gaitcal.fit_recording(rec, p)
    assert len(bom.to_dict()["targets"]) == 22 and bom.sensitivity == plain.sensitivity


def test_an_output_that_cannot_be_written_is_refused_and_nothing_is_replaced(tmp_path):
    trial = gaitcal.read_trial(FIXTURES / "stepup" / "trial_01.csv", sensor=FIXTURES / "stepup" / "sensor.json")
    with pytest.raises(gaitcal.FileError, match="the output folder does not exist"):
        trial.to_csv(tmp_path / "no" / "such" / "t.csv")
    with pytest.raises(gaitcal.GaitcalError, match="not a regular file"):
        trial.to_csv("/dev/null")
    assert list(tmp_path.iterdir()) == []


def test_a_cutoff_too_low_for_the_rate_is_refused_not_all_nan():
    with pytest.raises(gaitcal.ParameterError, match="too low for a 1000 Hz signal"):
        gaitcal.filtfilt(np.ones(100), 1000.0, cutoff_hz=1e-7)


def pyshoe_with_cell(path, line, column, value):
    """A PyShoe trial written to `path` with the cell at (1-based) line and column set to `value`."""
    lines = (FIXTURES / "real" / "pyshoe" / "2017-11-22-11-22-03.csv").read_text().splitlines()
    cells = lines[line - 1].split(",")
    cells[column - 1] = value
    lines[line - 1] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    return path


def test_a_recording_bracket_of_orders_of_magnitude_and_a_huge_cell_are_refused(tmp_path):
    pyshoe = FIXTURES / "real" / "pyshoe" / "2017-11-22-11-22-03.csv"
    rec = gaitcal.read_recording(pyshoe, format="pyshoe")
    with pytest.raises(gaitcal.ParameterError, match=r"must lie within \[0.1, 10\]"):
        gaitcal.fit_recording(rec, pyshoe.with_name("2017-11-22-11-22-03_targets.csv"), bracket=(1e-9, 1e9))
    p = pyshoe_with_cell(tmp_path / "huge_cell.csv", line=101, column=5, value="1e300")
    with pytest.raises(gaitcal.ParseError, match="beyond any body-worn IMU's range") as e:
        gaitcal.read_recording(p, format="pyshoe")
    assert (e.value.line, e.value.column) == (101, 5)


def test_a_recording_read_in_chunks_must_be_a_file_and_its_faults_name_their_line(tmp_path):
    with pytest.raises(gaitcal.FileError, match="read twice"):
        gaitcal.stream_strides("/dev/zero", format="pyshoe")
    pyshoe = FIXTURES / "real" / "pyshoe" / "2017-11-22-11-22-03.csv"
    p = pyshoe_with_cell(tmp_path / "bad.csv", line=5002, column=6, value="x")
    with pytest.raises(gaitcal.ParseError) as e:
        gaitcal.stream_strides(p, format="pyshoe", chunk_samples=1024)
    assert (e.value.line, e.value.column, e.value.column_name) == (5002, 6, "gyro_y")
    with pytest.raises(gaitcal.ParameterError, match="too small"):
        gaitcal.stream_fit(pyshoe, [{"start_s": 3.2, "end_s": 4.4, "dx_m": 1.2}], format="pyshoe", chunk_samples=100)


def test_track_never_overwrites_its_trial_or_sensor_file(tmp_path):
    """csv= equal to the trial's path or the sensor file's is refused, both left as they were."""
    import shutil

    trial = tmp_path / "trial.csv"
    sensor = tmp_path / "sensor.json"
    shutil.copy(FIXTURES / "stepup" / "trial_01.csv", trial)
    shutil.copy(FIXTURES / "stepup" / "sensor.json", sensor)
    before = (trial.read_bytes(), sensor.read_bytes())
    for out in (trial, sensor):
        with pytest.raises(gaitcal.GaitcalError, match="overwrite an input"):
            gaitcal.track(str(trial), 0.64, str(sensor), csv=str(out))
    assert (trial.read_bytes(), sensor.read_bytes()) == before


def test_a_trial_given_twice_is_refused(tmp_path):
    path = FIXTURES / "stepup" / "trial_01.csv"
    copy = tmp_path / "copy.csv"
    copy.write_bytes(path.read_bytes())
    sensor = FIXTURES / "stepup" / "sensor.json"
    with pytest.raises(gaitcal.ParameterError, match="is given twice"):
        gaitcal.fit([path, path], sensor=sensor, height=0.202)
    with pytest.raises(gaitcal.ParameterError, match="holds the same samples as"):
        gaitcal.fit([path, copy], sensor=sensor, height=0.202)
    trial, _ = gaitcal.simulate_stepup(1)
    with pytest.raises(gaitcal.ParameterError, match="given twice"):
        gaitcal.fit([trial, trial], height=0.202)


def test_a_recording_from_arrays_keeps_the_clock_its_targets_are_in():
    pyshoe = FIXTURES / "real" / "pyshoe"
    rec = gaitcal.read_recording(pyshoe / "2017-11-22-11-22-03.csv", format="pyshoe")
    targets = pyshoe / "2017-11-22-11-22-03_targets.csv"
    assert rec.start_s > 0
    same = gaitcal.Recording.from_arrays(rec.gyro, rec.acc, rec.rate_hz, start_s=rec.start_s)
    assert same.start_s == rec.start_s
    a = gaitcal.fit_recording(rec, targets).sensitivity
    assert gaitcal.fit_recording(same, targets).sensitivity == a
    # Started at 0, the last targets fall after the recording's end: refused, naming one.
    shifted = gaitcal.Recording.from_arrays(rec.gyro[2000:], rec.acc[2000:], rec.rate_hz)
    with pytest.raises(gaitcal.ParameterError, match="lies outside the recording"):
        gaitcal.fit_recording(shifted, targets)
    with pytest.raises(gaitcal.ParameterError, match="start time must be a finite"):
        gaitcal.Recording.from_arrays(rec.gyro, rec.acc, rec.rate_hz, start_s=float("nan"))


def test_numpy_inputs_meet_the_checks_a_file_meets():
    n = 400
    gyro, acc = np.zeros((n, 3)), np.tile([0.0, 0.0, 9.81], (n, 1))
    wild = gyro.copy()
    wild[10, 1] = 1e300
    with pytest.raises(gaitcal.ParameterError, match=r"gyroscope y reads 1.0000e300 rad/s at sample 10"):
        gaitcal.Recording.from_arrays(wild, acc, 200.0)
    wild[10, 1] = 1e30
    with pytest.raises(gaitcal.ParameterError, match="beyond any body-worn IMU's range"):
        gaitcal.Recording.from_arrays(wild, acc, 200.0)
    with pytest.raises(TypeError, match="not complex"):
        gaitcal.Recording.from_arrays(gyro + 1j, acc, 200.0)
    with pytest.raises(TypeError, match="not complex"):
        gaitcal.filtfilt(np.ones(100) + 1j, 1000.0)
    walk, targets = gaitcal.simulate_walk(seed=1)
    with pytest.raises(gaitcal.ParameterError, match="dx_m = NaN"):
        gaitcal.fit_recording(walk, [{"start_s": 1.0, "end_s": 3.4, "dx_m": float("nan")}])


def test_a_whole_walk_tracked_as_one_trial_is_refused():
    rec = gaitcal.read_recording(FIXTURES / "real" / "pyshoe" / "2017-11-22-11-22-03.csv", format="pyshoe")
    with pytest.raises(gaitcal.ParameterError, match="not one movement"):
        gaitcal.track(rec.sagittal(), sensitivity=1.0)


def test_dict_errors_name_the_key_and_numpy_values_are_taken():
    cal = {"schema": "gaitcal.imu6.v1", "acc_offset_mps2": [0.0, 0.0, 0.0], "acc_matrix": np.eye(3),
           "gyro_offset_radps": np.zeros(3), "gyro_matrix": np.eye(3), "g0": 9.80665}
    walk, _ = gaitcal.simulate_walk(seed=1)
    assert len(walk.calibrated(cal)) == len(walk)  # numpy arrays in the dict are lists
    with pytest.raises(gaitcal.ParameterError, match="the key 'g0'") as e:
        walk.calibrated({**cal, "g0": "nine"})
    assert "line 1 column" not in str(e.value)
    with pytest.raises(gaitcal.GaitcalError, match="near-singular"):
        walk.calibrated({**cal, "gyro_matrix": np.diag([1.0, 1.0, 1e-6])})
    with pytest.raises(TypeError, match="object is not a number, string, list or dict"):
        walk.calibrated({**cal, "g0": object()})
    sensor = json.loads((FIXTURES / "stepup" / "sensor.json").read_text())
    sensor["gyro"]["tolerance"] = "wide"
    with pytest.raises(gaitcal.SensorFileError, match="the key 'tolerance'") as e:
        gaitcal.read_trial(FIXTURES / "stepup" / "trial_01.csv", sensor=sensor)
    assert "line 1 column" not in str(e.value)


PYSHOE = FIXTURES / "real" / "pyshoe" / "2017-11-22-11-22-03.csv"


def test_a_total_over_the_targeted_strides_counts_once():
    rec = gaitcal.read_recording(PYSHOE, format="pyshoe")
    targets = PYSHOE.with_name("2017-11-22-11-22-03_targets.csv")
    strides = gaitcal.fit_recording(rec, targets).to_dict()
    with pytest.warns(gaitcal.GaitcalWarning, match="spans exactly the strides of targets 1–22"):
        total = gaitcal.fit_recording(rec, targets, total_distance=27.339198).to_dict()
    for key in ["sensitivity", "sensitivity_se", "independent_components"]:
        assert total[key] == strides[key], key
    assert len(total["targets"]) == len(strides["targets"]) + 1


def test_streamed_and_whole_strides_report_one_accelerometer_check():
    streamed = gaitcal.stream_strides(PYSHOE, format="pyshoe", chunk_samples=2048)
    whole = gaitcal.reconstruct_strides(gaitcal.read_recording(PYSHOE, format="pyshoe")).to_dict()
    assert streamed["schema"] == "gaitcal.streamed-strides.v2" and "rest_gravity_mps2" not in streamed
    assert streamed["gravity"] == whole["gravity"]
    assert abs(streamed["gravity"]["median_mps2"] - 9.804) < 1e-3


def test_a_recording_with_lone_carriage_returns_reads_whole_and_in_chunks(tmp_path):
    p = tmp_path / "cr.csv"
    p.write_bytes(PYSHOE.read_bytes().replace(b"\n", b"\r"))
    whole = gaitcal.read_recording(p, format="pyshoe")
    assert np.array_equal(whole.gyro, gaitcal.read_recording(PYSHOE, format="pyshoe").gyro)
    chunked = gaitcal.stream_strides(p, format="pyshoe", chunk_samples=1024)
    assert chunked["strides"] == gaitcal.stream_strides(PYSHOE, format="pyshoe", chunk_samples=1024)["strides"]


def test_numbers_in_messages_have_a_sensible_precision():
    rec = gaitcal.read_recording(PYSHOE, format="pyshoe")
    with pytest.raises(gaitcal.ParameterError, match=r"dx 1e300 m must be a distance") as e:
        gaitcal.fit_recording(rec, total_distance=1e300)
    assert "000000000000" not in str(e.value)
    with pytest.raises(gaitcal.ParameterError, match=r"the target 1 \(3\.150–1e300 s\) lies outside"):
        gaitcal.fit_recording(rec, [{"start_s": 3.15, "end_s": 1e300, "dx_m": 1.0}])
    with pytest.raises(gaitcal.ParameterError, match=r"got -1e-300"):
        gaitcal.Strapdown(np.zeros(10), np.zeros(10), np.full(10, 9.81), FS).displacement(-1e-300)


def test_messages_name_python_keywords_not_cli_flags(tmp_path):
    """The core points to options by marker; Python renders them as its own keywords."""
    p = tmp_path / "no_time.csv"
    p.write_text("gyro_x_dps,gyro_y_dps,gyro_z_dps,acc_x_mps2,acc_y_mps2,acc_z_mps2\n" + "0,0,0,0,0,9.8\n" * 50)
    with pytest.raises(gaitcal.GaitcalError) as e:
        gaitcal.read_recording(p)
    message = str(e.value)
    assert "give the sampling rate (rate_hz=)" in message, message
    assert "--" not in message and "⟨" not in message, message
    with pytest.raises(gaitcal.GaitcalError) as e:
        gaitcal.stream_strides(p, rate_hz=200, chunk_samples=10)
    assert "(chunk_samples=)" in str(e.value) and "--" not in str(e.value), str(e.value)


def test_messages_say_what_the_input_looks_like(tmp_path):
    """A footfalls file given as targets, targets in milliseconds, a folder, a PyShoe file
    read with another format, and an accelerometer in m/s² read as g: each message says what
    was given and what fits it (#29, messages)."""
    pyshoe = FIXTURES / "real" / "pyshoe" / "2017-11-22-11-22-03.csv"
    rec = gaitcal.read_recording(pyshoe, format="pyshoe")
    with pytest.raises(gaitcal.ParseError, match="looks like a file of footfalls .* not of targets"):
        gaitcal.fit_recording(rec, str(pyshoe).replace(".csv", "_footfalls.csv"))
    with pytest.raises(gaitcal.ParameterError, match="divided by 1000 every target falls within it"):
        gaitcal.fit_recording(rec, [{"start_s": 3150.0, "end_s": 4425.2, "dx_m": 1.23}])
    with pytest.raises(gaitcal.FileError, match=r"a folder, not a file: give the files in it \(for example DIR/\*\.csv\)"):
        gaitcal.read_recording(pyshoe.parent, format="pyshoe")
    for read in (gaitcal.read_recording, gaitcal.stream_strides):
        with pytest.raises(gaitcal.ParseError, match="the header looks like pyshoe's: give format=\"pyshoe\""):
            read(pyshoe, format="gaitmap-left")
    in_g = [f"acc_{a}=acc_{a}:g" for a in "xyz"]
    with pytest.raises(gaitcal.SegmentationError, match=r"is it in m/s² \(read as g, or scaled\)\? \(map=\[\"acc_x=COLUMN:mps2\"\]"):
        gaitcal.reconstruct_strides(gaitcal.read_recording(pyshoe, format="pyshoe", map=in_g))


def test_targets_ending_off_the_detected_stances_are_named():
    """Brisk walking (2017-11-27-11-25-12): the VICON footfalls' times fall outside the stances
    the detector found at 39 of 42 targets' ends, and the fit says which; on the walk of
    2017-11-22-11-22-03 every end is in a stance and nothing is said."""
    pyshoe = FIXTURES / "real" / "pyshoe"
    brisk = gaitcal.read_recording(pyshoe / "2017-11-27-11-25-12.csv", format="pyshoe")
    with pytest.warns(gaitcal.GaitcalWarning, match=r"39 of the 42 targets have an end outside every stance the detector found \(targets 1–6, 9, 10, 12–42\)"):
        gaitcal.fit_recording(brisk, pyshoe / "2017-11-27-11-25-12_targets.csv", strict=False)
    walk = gaitcal.read_recording(pyshoe / "2017-11-22-11-22-03.csv", format="pyshoe")
    import warnings as w
    with w.catch_warnings():
        w.simplefilter("ignore")
        fit = gaitcal.fit_recording(walk, pyshoe / "2017-11-22-11-22-03_targets.csv")
    assert not any("outside every stance" in m for m in fit.warnings)


def test_one_target_says_why_it_has_no_interval():
    """A fit to one total (the gaitmap staircase's 4.205 m) has no interval: it says why, the
    span the known value must cover, and what a cm of error does to S (1 cm over the slope);
    two targets or more say nothing of it."""
    rec = gaitcal.read_recording(FIXTURES / "real" / "gaitmap" / "stair_up_instep.csv", format="gaitmap-left")
    with pytest.warns(gaitcal.GaitcalWarning, match=r"one target carries the whole fit \(\d+\.\d{3}–\d+\.\d{3} s, stance to stance") as w:
        fit = gaitcal.fit_recording(rec, total_height=4.205)
    assert fit.sensitivity_ci95 is None and fit.sensitivity_se is None
    message = next(str(m.message) for m in w if "one target" in str(m.message))
    per_cm = float(message.split("moving S by ")[1].split(";")[0])
    assert per_cm == pytest.approx(0.01 / abs(fit.slope_m_per_unit), abs=1e-4)
    d = fit.to_dict()["targets"][0]["window_s"]
    assert f"{d[0]:.3f}–{d[1]:.3f} s" in message
