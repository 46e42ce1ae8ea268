"""Recordings saved by pandas/pyarrow as Parquet and by numpy as .npy/.npz read as their CSV:
the same samples, the same streamed strides, and the same study, row by row."""

import pathlib
import shutil
import warnings

import numpy as np
import pytest

import gaitcal

ROOT = pathlib.Path(__file__).resolve().parents[2]
PYSHOE = ROOT / "fixtures" / "real" / "pyshoe"
TRIAL = PYSHOE / "2017-11-22-11-22-03.csv"


def table(path):
    names = path.read_text().splitlines()[0].split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    return names, data


def save_all(names, data, folder, stem):
    """The trial as a structured .npy, a 2-D .npy, an .npz and (with pyarrow) Parquet."""
    out = {}
    records = np.rec.fromarrays(data.T, names=names)
    out["npy"] = folder / f"{stem}.npy"
    np.save(out["npy"], records)
    out["npz"] = folder / f"{stem}.npz"
    np.savez_compressed(out["npz"], **{n: data[:, j] for j, n in enumerate(names)})
    try:
        import pandas as pd
        import pyarrow  # noqa: F401
    except ImportError:
        return out
    out["parquet"] = folder / f"{stem}.parquet"
    pd.DataFrame(data, columns=names).to_parquet(out["parquet"], row_group_size=2000)
    return out


def test_parquet_and_numpy_files_read_as_their_csv(tmp_path):
    pytest.importorskip("pyarrow")
    names, data = table(TRIAL)
    files = save_all(names, data, tmp_path, "trial")
    assert set(files) == {"npy", "npz", "parquet"}
    want = gaitcal.read_recording(TRIAL, format="pyshoe")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gaitcal.GaitcalWarning)
        want_strides = gaitcal.stream_strides(TRIAL, format="pyshoe", chunk_samples=2000)["strides"]
    for kind, path in files.items():
        got = gaitcal.read_recording(path, format="pyshoe")
        assert got.rate_hz == want.rate_hz, kind
        assert np.array_equal(got.gyro, want.gyro), kind
        assert np.array_equal(got.acc, want.acc), kind
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", gaitcal.GaitcalWarning)
            strides = gaitcal.stream_strides(path, format="pyshoe", chunk_samples=2000)["strides"]
        assert strides == want_strides, kind
    # A plain 2-D array is read by position.
    plain = tmp_path / "plain.npy"
    np.save(plain, data)
    by_position = gaitcal.read_recording(
        plain,
        map=["time=#0:s", "acc_x=#1:mps2", "acc_y=#2:mps2:-1", "acc_z=#3:mps2:-1",
             "gyro_x=#4:radps", "gyro_y=#5:radps:-1", "gyro_z=#6:radps:-1"],
    )
    assert np.array_equal(by_position.gyro, want.gyro)


def test_a_study_reads_parquet_recordings_as_it_reads_csv(tmp_path):
    pytest.importorskip("pyarrow")
    import csv

    rows = list(csv.DictReader((PYSHOE / "study.csv").open()))[:3]
    for row in rows:
        names, data = table(PYSHOE / row["recording"])
        stem = pathlib.Path(row["recording"]).stem
        save_all(names, data, tmp_path, stem)
        shutil.copy(PYSHOE / row["targets"], tmp_path / row["targets"])
    as_csv = [{**r, "recording": str(PYSHOE / r["recording"]), "targets": str(PYSHOE / r["targets"])} for r in rows]
    as_parquet = [
        {**r, "recording": str(tmp_path / (pathlib.Path(r["recording"]).stem + ".parquet")),
         "targets": str(tmp_path / r["targets"])}
        for r in rows
    ]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gaitcal.GaitcalWarning)
        a = gaitcal.fit_study(as_csv)
        b = gaitcal.fit_study(as_parquet)
    assert a.sensitivity == b.sensitivity
    ra, rb = a.to_dict()["rates"][0]["recordings"], b.to_dict()["rates"][0]["recordings"]
    assert [r["sensitivity"] for r in ra] == [r["sensitivity"] for r in rb]


def test_a_broken_columnar_file_raises_with_its_path(tmp_path):
    names, data = table(TRIAL)
    files = save_all(names, data, tmp_path, "trial")
    cut = tmp_path / "cut.npy"
    cut.write_bytes(files["npy"].read_bytes()[:5000])
    with pytest.raises(gaitcal.GaitcalError, match="cut off") as e:
        gaitcal.read_recording(cut, format="pyshoe")
    assert e.value.path == str(cut)
    missing = tmp_path / "few.npz"
    np.savez(missing, timestamp_s=data[:, 0], acc_x=data[:, 1])
    with pytest.raises(gaitcal.GaitcalError, match="missing column .gyro_x."):
        gaitcal.read_recording(missing, format="pyshoe")
