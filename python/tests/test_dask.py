"""gaitcal.dask on a two-worker LocalCluster against serial gaitcal calls on the same files."""

import os
import pathlib
import shutil

import numpy as np
import pytest

import gaitcal

pd = pytest.importorskip("pandas")
pytest.importorskip("distributed")
pytest.importorskip("pyarrow")
import gaitcal.dask  # noqa: E402
from distributed import Client, LocalCluster  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
PYSHOE = ROOT / "fixtures" / "real" / "pyshoe"
STEPUP = ROOT / "fixtures" / "stepup"


@pytest.fixture(scope="module")
def client():
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as c:
            yield c


def recordings(tmp_path):
    """The eight PyShoe recordings with their targets, and a broken one (a truncated row)."""
    files = sorted(p for p in PYSHOE.glob("*.csv") if p.with_name(f"{p.stem}_targets.csv").exists())
    broken = tmp_path / "broken.csv"
    text = files[0].read_text().splitlines()
    broken.write_text("\n".join(text[:500] + [text[500].rsplit(",", 3)[0]] + text[501:]) + "\n")
    shutil.copy(PYSHOE / f"{files[0].stem}_targets.csv", tmp_path / "broken_targets.csv")
    return files[:3] + [broken] + files[3:]


def test_a_study_of_recordings_equals_serial_calls_and_a_broken_file_is_a_row(client, tmp_path):
    files = recordings(tmp_path)
    out = tmp_path / "strides"
    table = gaitcal.dask.fit_recordings(files, read={"format": "pyshoe"}, fit={"axes": "all"}, client=client,
                                        parquet=out)
    assert list(table["file"]) == [str(f) for f in files]
    assert str(table["targets"].dtype) == "Int64" and str(table["strides"].dtype) == "Int64"
    bad = table[table["file"] == str(files[3])].iloc[0]
    assert bad["status"] == "error" and bad["error_type"] == "ParseError"
    assert "broken.csv:501:" in bad["error"]  # text[500] is the file's line 501
    good = table[table["status"] != "error"]
    assert len(good) == 8
    for _, row in good.iterrows():
        rec = gaitcal.read_recording(row["file"], format="pyshoe")
        serial = gaitcal.fit_recording(rec, row["file"].replace(".csv", "_targets.csv"), axes="all", strict=False)
        assert row["sensitivity"] == serial.sensitivity and row["status"] == serial.status
        assert (row["ci95_low"], row["ci95_high"]) == serial.sensitivity_ci95
        assert row["targets"] == len(serial.to_dict()["targets"])
        assert row["seconds"] > 0 and pd.isna(row["error"])
    strides = pd.read_parquet(out)
    assert sorted(strides["file"].unique()) == sorted(good["file"])
    first = strides[strides["file"] == str(files[0])]
    serial = gaitcal.reconstruct_strides(gaitcal.read_recording(files[0], format="pyshoe"),
                                         good.iloc[0]["sensitivity"], axes="all").strides_frame()
    np.testing.assert_array_equal(first["dx_m"].to_numpy(), serial["dx_m"].to_numpy())
    assert (first["sensitivity"] == good.iloc[0]["sensitivity"]).all()
    assert not list(out.rglob("*.tmp"))
    # The same options as objects, sent to every task, give the same rows.
    again = gaitcal.dask.fit_recordings(files[:2], read=gaitcal.RecordingSource(format="pyshoe"),
                                        fit=gaitcal.FitOptions(), options=gaitcal.GaitOptions(axes="all"),
                                        client=client)
    assert list(again["sensitivity"]) == list(table["sensitivity"][:2])
    # And a FitOptions is read: the sagittal method fits another S.
    sagittal = gaitcal.dask.fit_recordings(files[:1], read=gaitcal.RecordingSource(format="pyshoe"),
                                           fit=gaitcal.FitOptions(method="2d"), client=client)
    serial = gaitcal.fit_recording(gaitcal.read_recording(files[0], format="pyshoe"),
                                   str(files[0]).replace(".csv", "_targets.csv"), method="2d", strict=False)
    assert sagittal["sensitivity"][0] == serial.sensitivity != table["sensitivity"][0]


def test_a_study_of_trials_equals_serial_fits(client, tmp_path):
    files = sorted(STEPUP.glob("trial_*.csv")) + [tmp_path / "missing.csv"]
    options = {"height": 0.202, "sensor": str(STEPUP / "sensor.json")}
    table = gaitcal.dask.fit_trials(files, fit=options, client=client)
    for f, (_, row) in zip(files[:-1], table.iterrows()):
        serial = gaitcal.fit(f, strict=False, **options)
        assert row["sensitivity"] == serial.to_dict()["rates"][0]["trials"][0]["sensitivity"]
        assert row["status"] == "converged"
    missing = table.iloc[-1]
    assert missing["status"] == "error" and missing["error_type"] == "FileError" and "missing.csv" in missing["error"]


def test_options_that_do_not_apply_are_refused(client):
    with pytest.raises(gaitcal.ParameterError, match="strict"):
        gaitcal.dask.fit_recordings([PYSHOE / "x.csv"], fit={"strict": True}, client=client)
    # The gait options become one GaitOptions, checked here before any task is sent.
    with pytest.raises(gaitcal.ParameterError, match="the stance detector must be gyro or shoe"):
        gaitcal.dask.fit_recordings([PYSHOE / "x.csv"], fit={"detector": "sho"}, client=client)
    with pytest.raises(gaitcal.ParameterError, match="n_workers"):
        gaitcal.dask.fit_trials([STEPUP / "trial_01.csv"], client=client, n_workers=3)


def test_one_files_targets_failing_is_its_row_and_paths_of_any_kind(client, tmp_path):
    files = sorted(p for p in PYSHOE.glob("2017-11-22-*[0-9].csv"))[:3]
    by_path = {p: PYSHOE / f"{p.stem}_targets.csv" for p in files[:2]}  # keyed by Path, one missing
    table = gaitcal.dask.fit_recordings(files, by_path, read={"format": "pyshoe"}, client=client)
    assert list(table["status"])[:2] == ["converged", "converged"]
    assert table["status"][2] == "error" and "no targets given" in table["error"][2]

    def targets(path):
        if path.endswith("11-26-46.csv"):
            raise ValueError("no footfalls for this one")
        return os.path.join(os.path.dirname(path), pathlib.Path(path).stem + "_targets.csv")

    table = gaitcal.dask.fit_recordings([os.fsencode(f) for f in files], targets, read={"format": "pyshoe"},
                                        client=client)
    assert list(table["status"]) == ["converged", "error", "converged"]
    assert table["error_type"][1] == "ValueError" and "no footfalls" in table["error"][1]


def test_a_parquet_folder_of_an_earlier_study_is_refused_unless_overwritten(client, tmp_path):
    files = sorted(p for p in PYSHOE.glob("2017-11-22-*[0-9].csv"))[:3]
    out = tmp_path / "strides"
    gaitcal.dask.fit_recordings(files, read={"format": "pyshoe"}, client=client, parquet=out)
    assert len(pd.read_parquet(out)["file"].unique()) == 3
    with pytest.raises(gaitcal.ParameterError, match="holds 3 partitions of an earlier study"):
        gaitcal.dask.fit_recordings(files[:1], read={"format": "pyshoe"}, client=client, parquet=out)
    gaitcal.dask.fit_recordings(files[:1], read={"format": "pyshoe"}, client=client, parquet=out, overwrite=True)
    assert list(pd.read_parquet(out)["file"].unique()) == [os.fspath(files[0])]


def test_a_study_runs_on_a_cluster_started_from_the_command_line(tmp_path):
    """A scheduler and two workers started as a lab would (`dask scheduler`, `dask worker`),
    reached by address: a 100-file study gives every serial row, and both workers work."""
    import subprocess
    import sys
    import time

    dask_cli = pathlib.Path(sys.executable).with_name("dask")
    scheduler_file = tmp_path / "scheduler.json"
    env = {**os.environ, "DASK_DISTRIBUTED__WORKER__DAEMON": "False"}
    procs = [subprocess.Popen([dask_cli, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                               "--scheduler-file", scheduler_file], stderr=subprocess.DEVNULL, env=env)]
    try:
        deadline = time.monotonic() + 60
        while not scheduler_file.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        address = __import__("json").loads(scheduler_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        for name in ["w1", "w2"]:
            procs.append(subprocess.Popen([dask_cli, "worker", address, "--nworkers", "1", "--nthreads", "1",
                                           "--no-dashboard", "--name", name], stderr=subprocess.DEVNULL, env=env))
        with Client(address) as c:
            c.wait_for_workers(2, timeout=60)
        sources = sorted(p for p in PYSHOE.glob("*.csv") if p.with_name(f"{p.stem}_targets.csv").exists())
        files = []
        for i in range(100):
            src = sources[i % len(sources)]
            link = tmp_path / f"subject{i:03d}.csv"
            os.symlink(src, link)
            os.symlink(PYSHOE / f"{src.stem}_targets.csv", tmp_path / f"subject{i:03d}_targets.csv")
            files.append(link)
        table = gaitcal.dask.fit_recordings(files, read={"format": "pyshoe"}, client=address)
        assert list(table["file"]) == [str(f) for f in files]
        assert table["worker"].nunique() == 2
        serial = {}
        for src in sources:
            fit = gaitcal.fit_recording(gaitcal.read_recording(src, format="pyshoe"),
                                        PYSHOE / f"{src.stem}_targets.csv", strict=False)
            serial[src.name] = fit
        for i, row in table.iterrows():
            fit = serial[sources[i % len(sources)].name]
            assert row["status"] == fit.status and row["sensitivity"] == fit.sensitivity, row["file"]
            assert (row["ci95_low"], row["ci95_high"]) == fit.sensitivity_ci95
            assert row["rms_error_m"] == fit.to_dict()["rms_error_m"]
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            p.wait(timeout=30)


def test_an_address_no_scheduler_answers_at_is_a_clear_error():
    with pytest.raises(gaitcal.ParameterError, match="no Dask scheduler answers at 'tcp://127.0.0.1:9'"):
        gaitcal.dask.fit_recordings([str(PYSHOE / "2017-11-22-11-22-03.csv")], read={"format": "pyshoe"},
                                    client="tcp://127.0.0.1:9")
