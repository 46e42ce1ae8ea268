"""The six-axis pipeline end to end from a file: `gaitcal stairs` (read whole) and `gaitcal strides`
(read in chunks, two passes) on a PyShoe-like recording of about 1 M samples, from CSV, Parquet
and .npy, on 1 and 2 threads (RAYON_NUM_THREADS), best of N wall times, with each run's peak RSS.

The recording is the shared trial 2017-11-22-11-22-03 repeated 155 times (1,005,950 samples),
its time column renumbered at 200 Hz; the Parquet (Snappy, pyarrow's default row groups) and
.npy (a structured array) files hold the same numbers. Without pyarrow the Parquet rows are
skipped, and said to be.

    cargo build --release -p gaitcal-cli
    python benches/six_axis_pipeline.py [--cli target/release/gaitcal] [--repeats 5] [--copies 155]
        [--baseline OTHER_BUILD]
"""

import argparse
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
TRIAL = ROOT / "fixtures" / "real" / "pyshoe" / "2017-11-22-11-22-03.csv"


def make_files(folder, copies):
    lines = TRIAL.read_text().splitlines()
    header, rows = lines[0], lines[1:]
    csv = folder / "rec.csv"
    with csv.open("w") as out:
        out.write(header + "\n")
        k = 0
        for _ in range(copies):
            for r in rows:
                out.write(f"{k * 0.005:.6f},{r.split(',', 1)[1]}\n")
                k += 1
    names = header.split(",")
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    files = {"CSV": csv}
    npy = folder / "rec.npy"
    np.save(npy, np.rec.fromarrays(data.T, names=names))
    files[".npy"] = npy
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        print("pyarrow is not installed: the Parquet rows are skipped", file=sys.stderr)
        return files, len(data)
    parquet = folder / "rec.parquet"
    pq.write_table(pa.table({n: data[:, j] for j, n in enumerate(names)}), parquet)
    files["Parquet"] = parquet
    return files, len(data)


def run(cli, args, threads, folder):
    """Wall time (s) and peak RSS (MB) of one run, by GNU time (a child's own peak: the
    rusage of a child forked from this process counts this process's pages too)."""
    env = {**os.environ, "RAYON_NUM_THREADS": str(threads)}
    out = folder / "time.txt"
    t0 = time.perf_counter()
    p = subprocess.run(["/usr/bin/time", "-o", str(out), "-f", "%M", cli, *args],
                       stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise SystemExit(f"{' '.join(args)} failed: {p.stderr.decode()}")
    return wall, int(out.read_text().split()[-1]) / 1024


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cli", default=str(ROOT / "target" / "release" / "gaitcal"))
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--copies", type=int, default=155)
    ap.add_argument("--baseline", help="another gaitcal build, timed on the same files in the same runs, alternately")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        folder = pathlib.Path(d)
        files, n = make_files(folder, a.copies)
        sizes = {k: v.stat().st_size / 1e6 for k, v in files.items()}
        print(f"{n:,} samples; " + ", ".join(f"{k} {s:.0f} MB" for k, s in sizes.items()))
        builds = [("this build", a.cli)] + ([("baseline", a.baseline)] if a.baseline else [])
        print("| command | file | build | threads | best wall | per sample | peak RSS |")
        print("|---|---|---|---|---|---|---|")
        for command in ["stairs", "strides"]:
            for kind, path in files.items():
                for threads in [1, 2]:
                    which = builds
                    runs = {name: [] for name, _ in which}
                    for _ in range(a.repeats):
                        for name, cli in which:
                            runs[name].append(run(cli, [command, str(path), "--format", "pyshoe"], threads, folder))
                    for name, _ in which:
                        wall = min(w for w, _ in runs[name])
                        rss = max(m for _, m in runs[name])
                        print(f"| `{command}` | {kind} | {name} | {threads} | {wall:.3f} s | "
                              f"{wall / n * 1e9:.0f} ns | {rss:.0f} MB |", flush=True)

if __name__ == "__main__":
    main()
