"""A whole study on a Dask cluster: one task per file, a table of results, strides to Parquet.

``pip install gaitcal[dask]`` (dask[distributed], pandas, pyarrow). Each file is one task that
reads its own file where it runs, so a cluster whose workers see the same file system (a lab's
NFS share, a SLURM cluster's scratch) moves only paths and result rows, never samples::

    from distributed import Client
    import gaitcal.dask

    table = gaitcal.dask.fit_recordings(paths, targets="{stem}_targets.csv",
                                        read={"format": "pyshoe"}, fit={"axes": "all"},
                                        client=Client("tcp://scheduler:8786"),
                                        parquet="study/strides")

``client`` is a ``distributed.Client`` or a scheduler's address (``"tcp://host:8786"``, connected
to for the call). Without it a ``LocalCluster`` of one single-threaded worker process per core
is started for the call and closed after it. The result has one row per file, in the order given:
``status`` is the fit's (``converged``, ``unreachable``, ``on_boundary``, ...) or ``error``
when the file could not be read or fitted, with ``error`` and ``error_type`` saying why; a
failing file never stops the study. Progress: ``progress=True`` shows Dask's progress bar;
the dashboard (``client.dashboard_link``) shows the tasks as they run.

``parquet=DIR`` writes each file's per-stride table (recordings: the strides at the fitted
sensitivity, or at 1 when the fit failed, with a ``sensitivity`` column saying which; trials:
the per-trial table) to ``DIR/file_id=<i>/part-0.parquet``, written by the task itself,
atomically (a temporary name, then a rename), so ``pandas.read_parquet(DIR)`` reads the whole
study with ``file_id`` as a column.
"""

from __future__ import annotations

import os
import pathlib
import shutil
import socket
import time
import warnings
from typing import Any, Callable, Mapping, Optional, Sequence, Union

import gaitcal

_PathLike = Union[str, "os.PathLike[str]"]
_Targets = Union[None, str, Mapping[str, Any], Callable[[str], Any]]

__all__ = ["fit_recordings", "fit_study", "fit_trials"]


def _need(module: str):
    try:
        return __import__(module, fromlist=["_"])
    except ImportError as e:  # pragma: no cover - the extra is installed in the tests
        raise ImportError(
            f"gaitcal.dask needs {module.split('.')[0]} (pip install 'gaitcal[dask]'): {e}"
        ) from e


def fit_recordings(
    paths: Sequence[_PathLike],
    targets: _Targets = "{stem}_targets.csv",
    *,
    read: Union[Mapping[str, Any], "gaitcal.RecordingSource", None] = None,
    fit: Union[Mapping[str, Any], "gaitcal.FitOptions", None] = None,
    options: Optional["gaitcal.GaitOptions"] = None,
    client: Any = None,
    n_workers: Optional[int] = None,
    parquet: Optional[_PathLike] = None,
    overwrite: bool = False,
    progress: bool = False,
) -> Any:
    """The in-use fit of every six-axis recording in ``paths``, one Dask task per file.

    ``targets`` says where each recording's known displacements are: a template such as
    ``"{stem}_targets.csv"`` (``{stem}``, ``{name}`` and ``{dir}`` of the recording; relative
    to its folder), a mapping from path to targets (a path or a list of dicts), a function of
    the path, or None when ``fit`` gives ``total_distance`` or ``total_height``. ``read`` is a
    :class:`gaitcal.RecordingSource` or :func:`gaitcal.read_recording`'s keywords (``format``,
    ``map``, ``rate_hz``), ``fit`` a :class:`gaitcal.FitOptions` or
    :func:`gaitcal.fit_recording`'s keywords (``method``, ``total_distance``, ``sensor``, ...),
    and ``options`` a :class:`gaitcal.GaitOptions` (the fields in ``fit``, such as ``axes``, go
    over it). The one options object is checked here and sent to every task, which fits the
    recording and reconstructs its strides with it.

    Returns a pandas DataFrame, one row per file: ``file``, ``status``, ``sensitivity``,
    ``sensitivity_se``, ``ci95_low``, ``ci95_high``, ``slope_m_per_unit``, ``rms_error_m``,
    ``error_dx_mae_m``, ``targets`` and ``strides`` (integers, missing for a failed file), ``warnings``, ``error``, ``error_type``,
    ``seconds`` (the task's own time) and ``worker`` (the Dask worker's name: by default its
address, which names its machine). A file whose targets cannot be found (a
    mapping without it, a function that raises) is that file's error row. ``parquet=DIR`` must
    not hold an earlier study's partitions unless ``overwrite=True``, which removes them.
    """
    files = _paths(paths)
    fit_options: dict[str, Any] = {"fit_options": fit} if isinstance(fit, gaitcal.FitOptions) else dict(fit or {})
    if "strict" in fit_options:
        raise gaitcal.ParameterError("gaitcal.dask sets strict itself: a failed fit is a row, not an exception")
    gait = {k: fit_options.pop(k) for k in list(fit_options) if k in gaitcal.GaitOptions.keywords}
    gait_options = (options or gaitcal.GaitOptions()).replace(**gait)
    read_options: dict[str, Any] = {"source": read} if isinstance(read, gaitcal.RecordingSource) else dict(read or {})
    if isinstance(targets, Mapping):
        targets = {os.fsdecode(k): v for k, v in targets.items()}
    folder = _parquet_folder(parquet, overwrite)
    jobs = []
    for i, f in enumerate(files):
        job = {"kind": "recording", "path": f, "file_id": i, "read": read_options, "fit": fit_options,
               "options": gait_options, "parquet": folder, "targets": None, "targets_error": None}
        try:
            job["targets"] = _targets_for(targets, f)
        except Exception as e:  # noqa: BLE001 - one file's targets failing is that file's row
            job["targets_error"] = (type(e).__name__, str(e))
        jobs.append(job)
    return _run(jobs, client, n_workers, progress)


def fit_trials(
    paths: Sequence[_PathLike],
    *,
    fit: Optional[Mapping[str, Any]] = None,
    client: Any = None,
    n_workers: Optional[int] = None,
    parquet: Optional[_PathLike] = None,
    overwrite: bool = False,
    progress: bool = False,
) -> Any:
    """The paper's fit of every sagittal trial in ``paths`` on its own, one Dask task per file:
    ``fit`` are :func:`gaitcal.fit`'s options (``height``, ``distance``, ``sensor``, ``rates``,
    ...). One row per file as for :func:`fit_recordings` (``sensitivity`` the trial's own; its
    ``ci95_*`` and ``sensitivity_se`` are empty, one trial having no scatter)."""
    fit_options = dict(fit or {})
    if "strict" in fit_options or "jobs" in fit_options:
        raise gaitcal.ParameterError("gaitcal.dask sets strict and jobs itself: one task per file, a failed fit is a row")
    folder = _parquet_folder(parquet, overwrite)
    jobs = [
        {"kind": "trial", "path": p, "file_id": i, "fit": fit_options, "parquet": folder}
        for i, p in enumerate(_paths(paths))
    ]
    return _run(jobs, client, n_workers, progress)


def fit_study(
    study: Any,
    *,
    client: Any = None,
    n_workers: Optional[int] = None,
    strict: bool = True,
    **options: Any,
) -> "gaitcal.StudyReport":
    """:func:`gaitcal.fit_study` with each recording's passes as Dask tasks: the same report.

    ``study`` is a study file or a list of row dicts; ``options`` are ``fit_study``'s. The first
    pass (each recording's fit) and the second (its errors at the study's sensitivities, which
    come from the first pass's rows alone) run on the cluster, each task reading its own file;
    the study's rows are assembled here. A failing recording is a failed row, as in
    ``fit_study``.
    """
    name, rows, labels, lines = gaitcal._gaitcal._study_rows(study)
    options = dict(options)
    rates = options.get("rates") or [None]
    client, close = _client(client, n_workers)
    try:
        out = []
        for rate in rates:
            fitted = client.gather(client.map(
                gaitcal._gaitcal._study_fit_row, rows, labels, lines,
                [rate] * len(rows), [options] * len(rows), pure=False,
            ))
            plans = gaitcal._gaitcal._study_plan(fitted)
            todo = [i for i, r in enumerate(fitted) if r["error"] is None]
            errors = client.gather(client.map(
                _evaluate, [rows[i] for i in todo], [rate] * len(todo), [plans[i] for i in todo],
                [options] * len(todo), pure=False,
            ))
            for i, (e, message) in zip(todo, errors):
                if message is None:
                    fitted[i]["errors"] = e
                else:
                    fitted[i]["error"] = message
            out.append((rate, fitted))
    finally:
        close()
    return gaitcal._gaitcal._study_assemble(name, out, options, strict)


def _evaluate(row: dict, rate: Any, plan: tuple, options: dict) -> tuple:
    """One second-pass task: the row's errors, or the message of what failed."""
    try:
        return gaitcal._gaitcal._study_evaluate_row(row, rate, plan, options), None
    except gaitcal.GaitcalError as e:
        return None, str(e)


def _paths(paths: Any) -> list:
    """The paths as str: one path or many, each a str, bytes or os.PathLike."""
    if isinstance(paths, (str, bytes, os.PathLike)):
        paths = [paths]
    return [os.fsdecode(p) for p in paths]


def _parquet_folder(parquet: Optional[_PathLike], overwrite: bool) -> Optional[str]:
    """The Parquet folder, refused when it holds an earlier study's partitions (they would be
    read back with this one's) unless ``overwrite``, which removes them."""
    if parquet is None:
        return None
    folder = pathlib.Path(os.fsdecode(parquet))
    old = sorted(folder.glob("file_id=*")) if folder.is_dir() else []
    if old and not overwrite:
        raise gaitcal.ParameterError(
            f"{folder} holds {len(old)} partitions of an earlier study, which would be read back with this "
            "one's: give an empty folder, or overwrite=True to remove them"
        )
    for p in old:
        shutil.rmtree(p)
    return os.fspath(folder)


def _targets_for(targets: _Targets, path: str) -> Any:
    if targets is None:
        return None
    if callable(targets):
        return targets(path)
    if isinstance(targets, Mapping):
        if path not in targets:
            raise gaitcal.ParameterError(f"{path}: no targets given for it (the targets mapping has no such key)")
        return targets[path]
    if isinstance(targets, str):
        p = pathlib.Path(path)
        return os.fspath(p.parent / targets.format(stem=p.stem, name=p.name, dir=os.fspath(p.parent)))
    raise TypeError("targets must be None, a template string, a mapping or a function of the path")


def _run(jobs: list, client: Any, n_workers: Optional[int], progress: bool) -> Any:
    pd = _need("pandas")
    distributed = _need("distributed")
    client, close = _client(client, n_workers)
    try:
        futures = client.map(_one_file, jobs, pure=False)
        if progress:
            distributed.progress(futures)
        rows = []
        for job, future in zip(jobs, futures):
            try:
                rows.append(future.result())
            except Exception as e:  # the worker itself failed (killed, out of memory, ...)
                rows.append(_error_row(job, e, 0.0))
    finally:
        close()
    table = pd.DataFrame(rows, columns=_COLUMNS)
    # Counts are integers; a failed file's are missing (pandas' nullable Int64, not float).
    return table.astype({"targets": "Int64", "strides": "Int64"})


def _client(client: Any, n_workers: Optional[int]) -> tuple:
    """The client to use and how to close what was started for the call: a ``distributed.Client``
    as given; a scheduler's address (``"tcp://host:8786"``), connected to for the call; or,
    with neither, a LocalCluster of one single-threaded worker process per core."""
    distributed = _need("distributed")
    if client is not None and n_workers is not None:
        raise gaitcal.ParameterError("n_workers applies only to the LocalCluster started without a client")
    if isinstance(client, str):
        try:
            connected = distributed.Client(client, timeout=10)
        except (OSError, TimeoutError, ValueError) as e:
            raise gaitcal.ParameterError(
                f"no Dask scheduler answers at {client!r} ({e}): start one with `dask scheduler`, "
                "and workers with `dask worker ADDRESS`"
            ) from e
        return connected, connected.close
    if client is not None:
        return client, lambda: None
    cluster = distributed.LocalCluster(
        n_workers=n_workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
        dashboard_address=None,
    )
    client = distributed.Client(cluster)

    def close() -> None:
        client.close()
        cluster.close()

    return client, close


_COLUMNS = [
    "file", "status", "sensitivity", "sensitivity_se", "ci95_low", "ci95_high", "slope_m_per_unit",
    "rms_error_m", "error_dx_mae_m", "targets", "strides", "warnings", "error", "error_type", "seconds", "worker",
]


def _worker_name() -> str:
    """The Dask worker running the task: its name (by default its address, ``tcp://host:port``,
    which names the machine), or the host's name outside a worker."""
    try:
        return str(_need("distributed").get_worker().name)
    except ValueError:  # not in a worker
        return socket.gethostname()


def _error_row(job: dict, e: BaseException, seconds: float) -> dict:
    row = dict.fromkeys(_COLUMNS)
    row.update(file=job["path"], status="error", error=str(e), error_type=type(e).__name__,
               seconds=seconds, worker=_worker_name(), warnings="")
    return row


def _one_file(job: dict) -> dict:
    """One task: read the file, fit it, write its strides; every failure is the row's."""
    t0 = time.perf_counter()
    if job.get("targets_error") is not None:
        kind, message = job["targets_error"]
        row = _error_row(job, gaitcal.ParameterError(message), 0.0)
        row["error_type"] = kind
        return row
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", gaitcal.GaitcalWarning)
            row, table = (_recording if job["kind"] == "recording" else _trial)(job)
        row["warnings"] = "; ".join(str(w.message) for w in caught)
        if job["parquet"] is not None:
            _write_parquet(table, job)
    except Exception as e:  # noqa: BLE001 - a failing file is a row, whatever failed
        return _error_row(job, e, time.perf_counter() - t0)
    row.update(file=job["path"], error=None, error_type=None, seconds=time.perf_counter() - t0,
               worker=_worker_name())
    return row


def _recording(job: dict):
    rec = gaitcal.read_recording(job["path"], **job["read"])
    report = gaitcal.fit_recording(rec, job["targets"], options=job["options"], strict=False, **job["fit"])
    d = report.to_dict()
    ci = d["sensitivity_ci95"] or (None, None)
    converged = report.converged
    strides = gaitcal.reconstruct_strides(rec, report.sensitivity if converged else 1.0, options=job["options"])
    table = strides.strides_frame()
    table.insert(0, "sensitivity", report.sensitivity if converged else 1.0)
    row = {
        "status": d["status"], "sensitivity": d["sensitivity"], "sensitivity_se": d["sensitivity_se"],
        "ci95_low": ci[0], "ci95_high": ci[1], "slope_m_per_unit": d["slope_m_per_unit"],
        "rms_error_m": d["rms_error_m"], "error_dx_mae_m": d["error_dx_mae_m"], "targets": len(d["targets"]),
        "strides": len(table),
    }
    return row, table


def _trial(job: dict):
    report = gaitcal.fit(job["path"], strict=False, jobs=1, **job["fit"])
    table = report.trials_frame()
    rates = report.to_dict()["rates"]
    trial = rates[0]["trials"][0]  # the first rate's one trial
    row = {
        "status": trial["status"], "sensitivity": trial["sensitivity"], "sensitivity_se": None,
        "ci95_low": None, "ci95_high": None, "slope_m_per_unit": trial["slope_m_per_unit"],
        "rms_error_m": trial["error_m"], "error_dx_mae_m": None, "targets": 1, "strides": len(table),
    }
    return row, table


def _write_parquet(table: Any, job: dict) -> None:
    pq = _need("pyarrow.parquet")
    pa = _need("pyarrow")
    folder = pathlib.Path(job["parquet"]) / f"file_id={job['file_id']}"
    folder.mkdir(parents=True, exist_ok=True)
    table = table.copy()
    table.insert(0, "file", job["path"])
    final = folder / "part-0.parquet"
    tmp = folder / f".part-0.parquet.{os.getpid()}.tmp"
    pq.write_table(pa.Table.from_pandas(table, preserve_index=False), tmp)
    os.replace(tmp, final)
