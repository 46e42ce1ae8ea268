#!/usr/bin/env python3
"""gaitcal.dask on a study of many files: the speed-up of 2 workers over 1, and peak memory.

    python benches/dask_study.py              # 1,000 recordings (the eight PyShoe trials, linked)
    python benches/dask_study.py --files 200

The study's files are symbolic links to the eight shipped PyShoe recordings (and their targets)
in a scratch folder, so that every task reads a file of its own by path, as on a cluster. Each
configuration runs on a fresh LocalCluster of single-threaded worker processes; the time is the
wall time of `fit_recordings` (the cluster already started), and the memory each worker's peak
RSS (ru_maxrss) after the study. The first configuration is run twice and the first run thrown
away, so that neither side pays for the page cache.
"""

import argparse
import os
import pathlib
import resource
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
PYSHOE = ROOT / "fixtures" / "real" / "pyshoe"


def peak_rss_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def study(files, workers, parquet):
    import gaitcal.dask
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            client.run(lambda: __import__("gaitcal"))  # imported before the clock starts
            t0 = time.perf_counter()
            table = gaitcal.dask.fit_recordings(files, read={"format": "pyshoe"}, fit={"axes": "all"},
                                                client=client, parquet=parquet)
            elapsed = time.perf_counter() - t0
            rss = client.run(peak_rss_mb)
    return elapsed, table, sorted(rss.values())


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--files", type=int, default=1000)
    args = p.parse_args()
    sources = sorted(f for f in PYSHOE.glob("*.csv") if f.with_name(f"{f.stem}_targets.csv").exists())
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="gaitcal-dask-"))
    files = []
    for i in range(args.files):
        src = sources[i % len(sources)]
        link = tmp / f"subject{i:04d}.csv"
        os.symlink(src, link)
        os.symlink(PYSHOE / f"{src.stem}_targets.csv", tmp / f"subject{i:04d}_targets.csv")
        files.append(str(link))
    print(f"{args.files} recordings ({len(sources)} PyShoe trials, linked) in {tmp}; {os.cpu_count()} cores")
    study(files[:50], 1, tmp / "warm")  # page cache and imports
    results = {}
    for workers in (1, 2):
        elapsed, table, rss = study(files, workers, tmp / f"strides-{workers}")
        results[workers] = (elapsed, table)
        ok = (table["status"] == "converged").sum()
        print(f"  {workers} worker(s): {elapsed:6.2f} s ({elapsed / len(files) * 1e3:5.1f} ms a file), "
              f"{ok}/{len(files)} converged, peak RSS per worker {', '.join(f'{r:.0f}' for r in rss)} MB")
    s1, s2 = results[1][1]["sensitivity"], results[2][1]["sensitivity"]
    assert (s1.to_numpy() == s2.to_numpy()).all(), "the two studies disagree"
    print(f"  speed-up of 2 workers over 1: {results[1][0] / results[2][0]:.2f}x (S equal in both)")
    print(f"(scratch left in {tmp}; remove it when done)")


if __name__ == "__main__":
    main()
