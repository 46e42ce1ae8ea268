"""gaitcal's six-axis pipeline against gaitmap's RtsKalman (a ZUPT-aided Kalman filter with an
RTS smoother, Küderle et al.) on the eight shared PyShoe trials, in one process, on the same
samples in memory: seconds per sample of each, and their ratio.

gaitcal: `reconstruct_strides(recording)` (the stances, the gyroscope offset, every stride in
3-D and in the sagittal plane). gaitmap: `RtsKalman().estimate(df, sampling_rate_hz=...)` (a
position and orientation at every sample), with its own ZUPT detector. Both on one thread
(RAYON_NUM_THREADS=1 is set here; numba runs gaitmap's filter on one). gaitmap's first call
compiles it (numba); that call is left out. Each figure is the median of --repeats calls.

gaitmap is a bench-only dependency: without it, this says so and exits 0.

    pip install gaitmap   # its own venv is fine: gaitcal must be importable there too
    python benches/gaitmap_rts.py [--repeats 5]
"""

import argparse
import os
import pathlib
import statistics
import sys
import time
import warnings

os.environ.setdefault("RAYON_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import gaitcal  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
PYSHOE = ROOT / "fixtures" / "real" / "pyshoe"


def median_time(f, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    try:
        import pandas as pd
        from gaitmap.trajectory_reconstruction import RtsKalman
    except ImportError as e:
        print(f"gaitmap is not installed ({e}): the comparison is skipped")
        return 0
    trials = sorted(p for p in PYSHOE.glob("2017-*.csv") if "_" not in p.stem)
    print("| trial | samples | gaitmap RtsKalman | gaitcal | ratio | gaitmap path | gaitcal path |")
    print("|---|---|---|---|---|---|---|")
    total = {"n": 0, "gm": 0.0, "gc": 0.0}
    warm = False
    for path in trials:
        rec = gaitcal.read_recording(path, format="pyshoe")
        # (n, 3) arrays in rad/s and m/s², x forward, y left, z up: gravity along +z at rest,
        # as RtsKalman's default initial orientation has it.
        gyro, acc = np.asarray(rec.gyro).reshape(len(rec), 3).T, np.asarray(rec.acc).reshape(len(rec), 3).T
        df = pd.DataFrame(
            {
                **{f"acc_{k}": acc[i] for i, k in enumerate("xyz")},
                **{f"gyr_{k}": np.degrees(gyro[i]) for i, k in enumerate("xyz")},
            }
        )
        rate = rec.rate_hz
        if not warm:
            RtsKalman().estimate(df, sampling_rate_hz=rate)  # numba compiles here
            warm = True
        t_gm, gm = median_time(lambda: RtsKalman().estimate(df, sampling_rate_hz=rate), a.repeats)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", gaitcal.GaitcalWarning)
            t_gc, gc = median_time(lambda: gaitcal.reconstruct_strides(rec), a.repeats)
        pos = np.asarray(gm.position_)[:, :2]
        gm_path = float(np.sum(np.hypot(*np.diff(pos, axis=0).T)))
        gc_path = gc.horizontal_m
        n = len(rec)
        total["n"] += n
        total["gm"] += t_gm
        total["gc"] += t_gc
        print(
            f"| {path.stem} | {n:,} | {t_gm / n * 1e9:,.0f} ns | {t_gc / n * 1e9:,.0f} ns | "
            f"{t_gm / t_gc:.0f}× | {gm_path:.2f} m | {gc_path:.2f} m |",
            flush=True,
        )
    n = total["n"]
    print(
        f"| all eight | {n:,} | {total['gm'] / n * 1e9:,.0f} ns | {total['gc'] / n * 1e9:,.0f} ns | "
        f"{total['gm'] / total['gc']:.0f}× | | |"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
