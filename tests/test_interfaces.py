"""The command line and the Python package are two faces of one core: for the same input, the
CLI's JSON report equals the Python call's dict, key for key and number for number."""

import json
import pathlib
import subprocess

import gaitcal
import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]

STEPUP = [str(ROOT / "fixtures" / "stepup" / f"trial_{i:02d}.csv") for i in range(1, 7)]
SENSOR = str(ROOT / "fixtures" / "stepup" / "sensor.json")
GAITMAP = ROOT / "fixtures" / "real" / "gaitmap"


def cli_json(gaitcal_cli, *args):
    run = subprocess.run([gaitcal_cli, *args, "--json"], cwd=ROOT, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    return json.loads(run.stdout)


@pytest.mark.parametrize(
    "args,kwargs",
    [
        (["--height", "0.202"], dict(height=0.202)),
        (["--height", "0.202", "--distance", "0.3", "--rates", "1000,200"], dict(height=0.202, distance=0.3, rates=[1000, 200])),
        (["--height", "0.202", "--stop-at-error", "0.02"], dict(height=0.202, stop_at_error=0.02)),
    ],
)
def test_trial_fit(gaitcal_cli, args, kwargs):
    cli = cli_json(gaitcal_cli, "fit", "--sensor", SENSOR, *args, *STEPUP)
    assert gaitcal.fit(STEPUP, sensor=SENSOR, **kwargs).to_dict() == cli


def test_a_refused_objective_is_refused_by_both(gaitcal_cli):
    run = subprocess.run([gaitcal_cli, "fit", "--zero-velocity", "--stop-at-error", "0.02", "--sensor", SENSOR, *STEPUP], capture_output=True, text=True)
    assert run.returncode == 2 and "early stop" in run.stderr
    with pytest.raises(gaitcal.ParameterError, match="early stop"):
        gaitcal.fit(STEPUP, zero_velocity=True, stop_at_error=0.02, sensor=SENSOR)


def test_recording_fit_on_the_stairs_and_the_walk(gaitcal_cli, tmp_path):
    stairs = str(GAITMAP / "stair_up_instep.csv")
    cli = cli_json(gaitcal_cli, "fit", stairs, "--format", "gaitmap-left", "--total-height", "4.205")
    rec = gaitcal.read_recording(stairs, format="gaitmap-left")
    assert gaitcal.fit_recording(rec, total_height=4.205).to_dict() == cli
    assert cli["method"] == "3d" and cli["scaled_axes"] == "pitch" and cli["status"] == "converged"
    walk, targets = str(GAITMAP / "level_walk_lateral.csv"), str(GAITMAP / "level_walk_targets_right.csv")
    cli = cli_json(gaitcal_cli, "fit", walk, "--format", "gaitmap-right", "--rate", "204.8", "--targets", targets, "--axes", "all")
    rec = gaitcal.read_recording(walk, format="gaitmap-right", rate_hz=204.8)
    assert gaitcal.fit_recording(rec, targets, axes="all").to_dict() == cli
    # The ZUPT smoother, on three of the walk's strides (a debug CLI is slow on all 28).
    three = tmp_path / "three.csv"
    three.write_text("".join(open(targets).readlines()[:5]))
    cli = cli_json(gaitcal_cli, "fit", walk, "--format", "gaitmap-right", "--rate", "204.8", "--targets", str(three), "--method", "ekf")
    assert gaitcal.fit_recording(rec, three, method="ekf").to_dict() == cli and cli["method"] == "ekf"


def test_recording_stairs_with_the_accelerometer_correction(gaitcal_cli):
    stairs = str(GAITMAP / "stair_up_instep.csv")
    cli = cli_json(gaitcal_cli, "stairs", stairs, "--format", "gaitmap-right", "--rise", "0.145", "--risers", "29", "--correct-accel")
    rec = gaitcal.read_recording(stairs, format="gaitmap-right")
    ours = gaitcal.reconstruct_strides(rec, rise_m=0.145, risers=29, correct_accel=True).to_dict()
    assert ours == cli
    assert cli["accel_correction"]["model"] == "offset" and cli["gravity_uncorrected"]["warning"]


def test_track_report_and_csv(gaitcal_cli, tmp_path):
    trial = STEPUP[0]
    cli_csv, py_csv = tmp_path / "cli.csv", tmp_path / "py.csv"
    cli = cli_json(gaitcal_cli, "track", trial, "--sensitivity", "0.64", "--sensor", SENSOR, "--csv", str(cli_csv))
    ours = gaitcal.track(trial, 0.64, sensor=SENSOR, csv=py_csv)
    assert ours == cli and cli["schema"] == "gaitcal.track.v1"
    assert py_csv.read_text() == cli_csv.read_text()
    header, *rows = cli_csv.read_text().splitlines()
    assert header == "time_s,theta_deg,vx_mps,vz_mps,x_m,z_m"
    # The trajectory ends where the report says the foot ends.
    last = [float(v) for v in rows[-1].split(",")]
    assert last[4] == pytest.approx(cli["displacement"]["dx_m"], abs=1e-12)
    assert last[5] == pytest.approx(cli["displacement"]["dz_m"], abs=1e-12)


def test_lab_calibrations_update_the_same_sensor_file(gaitcal_cli, tmp_path):
    lab = ROOT / "fixtures" / "lab"
    cli_file = tmp_path / "cli.json"
    for args in (
        ["accel", "--up", lab / "accel_x_up.csv", "--down", lab / "accel_x_down.csv", "--axis", "x"],
        ["accel", "--up", lab / "accel_z_up.csv", "--down", lab / "accel_z_down.csv", "--axis", "z"],
        ["gyro", lab / "gyro_turn_90.csv", "--angle", "90"],
        ["temperature", lab / "temperature.csv"],
    ):
        run = subprocess.run([gaitcal_cli, "calibrate", *map(str, args), "--sensor", str(cli_file)], capture_output=True, text=True)
        assert run.returncode == 0, run.stderr
    sensor, found = gaitcal.update_sensor_accel(lab / "accel_x_up.csv", lab / "accel_x_down.csv", "x")
    assert found["axis"] == "x" and found["samples"] == [201, 201]
    sensor, _ = gaitcal.update_sensor_accel(lab / "accel_z_up.csv", lab / "accel_z_down.csv", "z", sensor)
    sensor, found = gaitcal.update_sensor_gyro(lab / "gyro_turn_90.csv", 90.0, sensor)
    assert abs(found["turn"]["sensitivity_per_dps"] - 0.68) < 0.001
    sensor, found = gaitcal.update_sensor_temperature(lab / "temperature.csv", sensor)
    assert found["fit"]["n"] == 2341
    assert sensor.to_json() + "\n" == cli_file.read_text()


def test_strides_read_in_chunks(gaitcal_cli):
    rec = str(ROOT / "fixtures" / "real" / "pyshoe" / "2017-11-22-11-22-03.csv")
    cli = cli_json(gaitcal_cli, "strides", rec, "--format", "pyshoe", "--chunk-samples", "2048")
    ours = gaitcal.stream_strides(rec, format="pyshoe", chunk_samples=2048)
    ours = ours if isinstance(ours, dict) else ours.to_dict()
    assert ours == cli and cli["chunks"] == 4


def test_a_fit_read_in_chunks(gaitcal_cli):
    pyshoe = ROOT / "fixtures" / "real" / "pyshoe"
    rec, targets = str(pyshoe / "2017-11-27-11-13-10.csv"), str(pyshoe / "2017-11-27-11-13-10_targets.csv")
    cli = cli_json(gaitcal_cli, "fit", rec, "--format", "pyshoe", "--targets", targets, "--stream", "--chunk-samples", "4096")
    assert gaitcal.stream_fit(rec, targets, format="pyshoe", chunk_samples=4096).to_dict() == cli


def test_a_warning_names_the_option_in_each_front_ends_words(gaitcal_cli, tmp_path):
    """The one place the two faces differ: an option a warning points to is a flag in the CLI's
    report and a keyword in Python's, and the rest of the report is the same."""
    stairs = GAITMAP / "stair_up_instep.csv"
    lines = stairs.read_text().splitlines()
    # The left foot's gyroscope x and y swapped: the IMU turned on the foot.
    header = lines[1].split(",")
    gx, gy = header.index("gyr_x"), header.index("gyr_y")
    rows = []
    for line in lines[2:]:
        c = line.split(",")
        c[gx], c[gy] = c[gy], c[gx]
        rows.append(",".join(c))
    turned = tmp_path / "turned.csv"
    turned.write_text("\n".join(lines[:2] + rows) + "\n")
    cli = cli_json(gaitcal_cli, "stairs", str(turned), "--format", "gaitmap-left")
    ours = gaitcal.reconstruct_strides(gaitcal.read_recording(turned, format="gaitmap-left")).to_dict()
    pitch = [w for w in cli["warnings"] if "pitch axis" in w]
    assert pitch and "--axes all" in pitch[0] and "⟨" not in pitch[0]
    assert [w.replace('axes="all"', "--axes all").replace('axes="pitch"', "--axes pitch")
            .replace('map=["gyro_y=COLUMN"]', "--map gyro_y=COLUMN").replace("format=", "--format")
            for w in ours["warnings"]] == cli["warnings"]
    assert {k: v for k, v in ours.items() if k != "warnings"} == {k: v for k, v in cli.items() if k != "warnings"}


def test_a_study_and_the_options_object(gaitcal_cli):
    """`fit --study` and `fit_study`, the CLI's gait flags and Python's GaitOptions: one report."""
    study = str(ROOT / "fixtures" / "real" / "pyshoe" / "study.csv")
    cli = cli_json(gaitcal_cli, "fit", "--study", study, "--axes", "all")
    py = gaitcal.fit_study(study, options=gaitcal.GaitOptions(axes="all")).to_dict()
    for d in (cli, py):
        d.pop("time_ms", None)
    assert py == cli
    walk, targets = str(GAITMAP / "level_walk_lateral.csv"), str(GAITMAP / "level_walk_targets_right.csv")
    cli = cli_json(gaitcal_cli, "fit", walk, "--format", "gaitmap-right", "--rate", "204.8", "--targets", targets,
                   "--detector", "gyro", "--stance-dps", "40", "--no-rhythm")
    rec = gaitcal.read_recording(walk, format="gaitmap-right", rate_hz=204.8)
    options = gaitcal.GaitOptions(detector="gyro", stance_dps=40.0, rhythm=False)
    assert gaitcal.fit_recording(rec, targets, options=options).to_dict() == cli


def test_compare_and_the_targets_footfalls_give(gaitcal_cli, tmp_path):
    """`gaitcal compare` and `gaitcal.compare`: one report; on the walk of 2017-11-22-11-22-03
    every VICON stride pairs with one of gaitcal's, the last (its footfall at the trial's end,
    32.45 s) with the stride into the standing period it falls in, at the MAE that
    docs/accuracy.md's table gives (2.60 cm). `--targets-from` writes the targets that
    make_targets.py wrote, to their 6 decimals."""
    trial = ROOT / "fixtures" / "real" / "pyshoe" / "2017-11-22-11-22-03"
    footfalls = f"{trial}_footfalls.csv"
    cli = cli_json(gaitcal_cli, "compare", f"{trial}.csv", "--format", "pyshoe", "--reference", footfalls)
    rec = gaitcal.read_recording(f"{trial}.csv", format="pyshoe")
    assert gaitcal.compare(rec, footfalls) == cli
    assert cli["reference_strides"] == 22 and len(cli["matched"]) == 22 and cli["missed"] == cli["extra"] == []
    assert round(cli["mae_m"] * 100, 2) == 2.60 and cli["matched"][-1]["reference_s"][1] == 32.449892
    assert abs(cli["bias_m"]) < 0.05 and cli["limits_of_agreement_m"][0] < cli["bias_m"] < cli["limits_of_agreement_m"][1]
    out = tmp_path / "targets.csv"
    run = subprocess.run([gaitcal_cli, "compare", "--targets-from", footfalls, "--csv", str(out)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    made = [line.split(",") for line in out.read_text().splitlines()[1:]]
    kept = [line.split(",") for line in open(f"{trial}_targets.csv") if line[0].isdigit()]
    assert len(made) == len(kept) == 22
    for m, k in zip(made, kept):
        assert [float(v) for v in m[:2]] == [float(v) for v in k[:2]] and abs(float(m[2]) - float(k[2])) < 5e-7
    targets = gaitcal.targets_from_footfalls(footfalls)
    assert [t["dx_m"] for t in targets] == [float(m[2]) for m in made]
    # A flag for the recording does not apply to the footfalls alone.
    run = subprocess.run([gaitcal_cli, "compare", "--targets-from", footfalls, "--format", "pyshoe"], capture_output=True, text=True)
    assert run.returncode == 2 and "--format does not apply to --targets-from" in run.stderr


def test_help_and_usage_say_what_applies(gaitcal_cli):
    """`fit --decimate-to` names fit's own way (--rates), not clap's nearest flag (--detector);
    `stairs --help` says its FILE may be a six-axis recording."""
    run = subprocess.run([gaitcal_cli, "fit", "--decimate-to", "100", *STEPUP], capture_output=True, text=True)
    assert run.returncode == 2 and "fit decimates with --rates: --rates 100" in run.stderr
    assert "--detector" not in run.stderr
    help_text = subprocess.run([gaitcal_cli, "stairs", "--help"], capture_output=True, text=True).stdout
    assert "Trial CSV file" not in help_text and "six-axis recording with --format or --map" in help_text


def test_a_decimation_study_of_a_recording(gaitcal_cli):
    """`fit REC --rates` and `gaitcal.fit_recording_rates`: one report, but for each rate's time."""
    trial = ROOT / "fixtures" / "real" / "pyshoe" / "2017-11-22-11-22-03"
    targets = f"{trial}_targets.csv"
    cli = cli_json(gaitcal_cli, "fit", f"{trial}.csv", "--format", "pyshoe", "--targets", targets, "--rates", "200,100,50")
    rec = gaitcal.read_recording(f"{trial}.csv", format="pyshoe")
    py = gaitcal.fit_recording_rates(rec, targets, [200, 100, 50])
    for d in (cli, py):
        for r in d["rates"]:
            r.pop("time_ms")
    assert py == cli and [r["decimation"] for r in py["rates"]] == [1, 2, 4]
    with pytest.raises(gaitcal.FitError) as e:
        gaitcal.fit_recording_rates(rec, targets, [200], bracket=(0.99, 1.01))
    assert e.value.report["rates"][0]["status"] != "converged"


def test_strides_of_a_recording_by_either_3d_method(gaitcal_cli):
    """`stairs --method ekf` and `reconstruct_strides(method="ekf")`: one report, whose 3-D
    strides are the smoother's (not the 3-D strapdown's), the sagittal ones the same; `2d` is
    refused by both, the sagittal strides being in every report. `strides --method` (and
    `stream_strides(method=)`) likewise."""
    stairs = str(GAITMAP / "stair_up_instep.csv")
    cli = cli_json(gaitcal_cli, "stairs", stairs, "--format", "gaitmap-left", "--method", "ekf")
    rec = gaitcal.read_recording(stairs, format="gaitmap-left")
    assert gaitcal.reconstruct_strides(rec, method="ekf").to_dict() == cli and cli["method"] == "ekf"
    strapdown = gaitcal.reconstruct_strides(rec).to_dict()
    assert strapdown["method"] == "3d" and strapdown["vertical_m"] != cli["vertical_m"]
    assert strapdown["sagittal"] == cli["sagittal"]
    run = subprocess.run([gaitcal_cli, "stairs", stairs, "--format", "gaitmap-left", "--method", "2d"], capture_output=True, text=True)
    assert run.returncode == 2 and "sagittal (2d) strides are in every report" in run.stderr
    with pytest.raises(gaitcal.ParameterError, match="sagittal \\(2d\\) strides are in every report"):
        gaitcal.reconstruct_strides(rec, method="2d")
    # The strides command (read in chunks, any length) takes the method too, and gives the
    # in-memory strides bit for bit with the rate given.
    streamed = cli_json(gaitcal_cli, "strides", stairs, "--format", "gaitmap-left", "--method", "ekf",
                        "--rate", "204.8", "--chunk-samples", "2048")
    assert streamed == gaitcal.stream_strides(stairs, format="gaitmap-left", method="ekf", rate_hz=204.8,
                                              chunk_samples=2048)
    assert streamed["method"] == "ekf"
    at_rate = gaitcal.reconstruct_strides(gaitcal.read_recording(stairs, format="gaitmap-left", rate_hz=204.8),
                                          method="ekf").to_dict()
    assert [(s["dx_m"], s["dz_m"]) for s in at_rate["strides"]] == [
        (s["spatial"]["horizontal_m"], s["spatial"]["dz_m"]) for s in streamed["strides"]]
    assert streamed["strides"] != cli_json(gaitcal_cli, "strides", stairs, "--format", "gaitmap-left",
                                           "--rate", "204.8")["strides"]
    run = subprocess.run([gaitcal_cli, "strides", stairs, "--format", "gaitmap-left", "--method", "2d"],
                         capture_output=True, text=True)
    assert run.returncode == 2 and "sagittal (2d) strides are in every report" in run.stderr


def test_the_path_against_vicon(gaitcal_cli, tmp_path):
    """`gaitcal trajectory` and `gaitcal.trajectory`: one report. On 2017-11-22-11-22-03 (tight
    loops, 3.5 turns) the chained strides lie within 10 cm RMS of the VICON path after one rigid
    2-D alignment, found mirrored (the data's README: VICON's plane is left-handed against z up);
    each stride's net displacement is the stride `stairs` reports, so that the path's length is
    their sum; the CSV holds one row a sample."""
    trial = str(ROOT / "fixtures" / "real" / "pyshoe" / "2017-11-22-11-22-03.csv")
    vicon = ["--reference", trial, "--reference-map", "x=vicon_x_m", "--reference-map", "y=vicon_y_m"]
    out = tmp_path / "path.csv"
    cli = cli_json(gaitcal_cli, "trajectory", trial, "--format", "pyshoe", "--method", "ekf", *vicon, "--csv", str(out))
    rec = gaitcal.read_recording(trial, format="pyshoe")
    t = gaitcal.trajectory(rec, method="ekf", reference=trial, reference_map=["x=vicon_x_m", "y=vicon_y_m"])
    assert t.to_dict() == cli and cli["schema"] == "gaitcal.trajectory.v1"
    strides = gaitcal.reconstruct_strides(rec, method="ekf").to_dict()
    assert t.strides == len(strides["strides"]) == 22 and len(t) == len(rec)
    assert abs(cli["horizontal_path_m"] - strides["horizontal_m"]) < 1e-9
    r = t.reference
    assert r["mirrored"] and r["rms_m"] < 0.10 and r["final_m"] < 0.15 and r["samples"] > 6000
    assert list(t.position_m[-1]) == list(t.final_m)
    rows = out.read_text().splitlines()
    assert rows[0] == "time_s,x_m,y_m,z_m,heading_deg" and len(rows) == len(rec) + 1
    frame = t.to_dataframe()
    assert list(frame.columns) == ["time_s", "x_m", "y_m", "z_m", "heading_deg"]
    assert (frame["x_m"].to_numpy() == t.position_m[:, 0]).all()
    # The loops turn the heading by about 3.5 turns, clockwise seen from above (z up).
    assert -1400 < t.heading_deg[-1] - t.heading_deg[0] < -1100
    run = subprocess.run([gaitcal_cli, "trajectory", trial, "--format", "pyshoe", "--method", "2d"],
                         capture_output=True, text=True)
    assert run.returncode == 2 and "has no heading" in run.stderr
    with pytest.raises(gaitcal.ParameterError, match="does not know"):
        gaitcal.trajectory(rec, method="2d")


def test_a_straight_simulated_walk_ends_where_its_strides_sum():
    """The simulator's walk is straight: the path ends at the strides' summed length along the
    heading it starts with (the IMU's x axis), level, within 1 %."""
    rec, truth = gaitcal.simulate_walk(3, strides=6)
    t = gaitcal.trajectory(rec)
    x, y, z = t.final_m
    heading = np.radians(t.heading_deg[0])
    along = x * np.cos(heading) + y * np.sin(heading)
    across = -x * np.sin(heading) + y * np.cos(heading)
    walked = sum(s["dx_m"] for s in truth)
    assert abs(along / walked - 1) < 0.01 and abs(across) < 0.02 * walked and abs(z) < 0.05
    assert t.reference is None and t.strides == 6
