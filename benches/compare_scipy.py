#!/usr/bin/env python3
"""gaitcal against the same pipeline written the way a careful numpy/scipy user would.

    python benches/compare_scipy.py                 # (a), (b), (c): ratios and peak RSS
    python benches/compare_scipy.py --quick         # fewer repeats and a 200-trial batch

Needs the gaitcal Python package (pip install ./python), numpy, scipy and pandas, and builds
the CLI (cargo build --release -p gaitcal-cli). Both sides run on the same data in the same
run, interleaved, and every figure is the median of several repeats:

  (a) strapdown per sample: gaitcal.Strapdown.displacement (the fused pass the search calls)
      against numpy (cumulative_trapezoid, cos/sin, the linear de-drift) on the same windows;
  (b) the fit of six step-up trials at 1000/500/200/100 Hz: gaitcal.fit against
      butter + filtfilt, the same still detection, cumulative_trapezoid and
      minimize_scalar(method="bounded") per trial, on the same in-memory data;
  (c) a batch of 1,000 trials end to end from CSV files on disk, as whole processes: the
      `gaitcal fit` CLI against this script's --reference-batch mode (pandas + scipy); with the
      peak RSS of both, and of a smaller batch to show how memory scales.

Before timing, it checks that both sides give the same per-trial sensitivities and the same
displacements at the mean sensitivity.
"""

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
import pandas as pd
import scipy.signal as sig
from scipy.integrate import cumulative_trapezoid
from scipy.optimize import minimize_scalar

ROOT = pathlib.Path(__file__).resolve().parents[1]
G0 = 9.80665
HEIGHT = 0.202
RATES = [1000.0, 500.0, 200.0, 100.0]


# --- the reference pipeline: docs/method.md in numpy/scipy ---------------------------------


def read_csv(path):
    """A trial CSV with pandas (its C parser)."""
    return pd.read_csv(path, comment="#")


def prepare(df, sensor, rate):
    """Sensor conversion, filtfilt (butter 2, 15 Hz), decimation, still periods, offset, θ₀ and
    the motion window, as gaitcal defines them (docs/method.md, 'Conventions')."""
    fs_native = (len(df) - 1) / (df["time_s"].iloc[-1] - df["time_s"].iloc[0])
    ax, az, g = sensor["accel"]["x"], sensor["accel"]["z"], sensor["gyro"]
    gyro = df["gyro_mV"].to_numpy()
    if "temp_C" in df and g.get("temp_coeff_per_C") is not None:
        gyro = gyro - g["temp_coeff_per_C"] * df["temp_C"].to_numpy()
    fx = (df["acc_x_mV"].to_numpy() - ax["offset"]) / ax["sensitivity_per_g"] * G0
    fz = (df["acc_z_mV"].to_numpy() - az["offset"]) / az["sensitivity_per_g"] * G0
    b, a = sig.butter(2, 15.0, fs=fs_native)
    gyro, fx, fz = sig.filtfilt(b, a, np.vstack([gyro, fx, fz]), axis=1)
    q = int(round(fs_native / rate))
    gyro, fx, fz = gyro[::q], fx[::q], fz[::q]
    fs = fs_native / q
    n = len(gyro)
    w = min(max(int(round(0.1 * fs)), 3), 2 * n + 1) | 1
    half = w // 2
    i = np.arange(n)
    lo, hi = np.maximum(i - half, 0), np.minimum(i + half + 1, n)
    m = (hi - lo).astype(float)

    def window_sums(x):
        c = np.concatenate([[0.0], np.cumsum(x)])
        return c[hi] - c[lo]

    def below(x, t):  # windowed variance < t², as m·Σx² − (Σx)² < t²·m²
        s1, s2 = window_sums(x), window_sums(x * x)
        return m * s2 - s1 * s1 < t * t * m * m

    nominal = g["nominal_per_dps"]
    still = (below((gyro - gyro[0]) / nominal, 2.0) & below(fx - fx[0], 0.15) & below(fz - fz[0], 0.15)
             & (np.abs(window_sums(np.sqrt(fx * fx + fz * fz)) - G0 * m) < 0.6 * m))
    d = np.diff(np.concatenate([[0], still.astype(np.int8), [0]]))
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
    keep = (ends - starts) >= max(1, int(round(0.3 * fs)))
    starts, ends = starts[keep], ends[keep]
    first, last = (starts[0], ends[0]), (starts[-1], ends[-1])
    offset = gyro[first[0]:first[1]].mean()
    theta0 = np.arctan2(fx[first[0]:first[1]].mean(), fz[first[0]:first[1]].mean())
    w0, w1 = first[1] - 1, last[0] + 1
    return (gyro[w0:w1] - offset) * np.pi / 180.0, fx[w0:w1], fz[w0:w1], fs, theta0


def displacement(p, s):
    """docs/method.md with scipy's cumulative_trapezoid and the linear de-drift: (dx, dz)."""
    rate, fx, fz, fs, theta0 = p
    dt = 1.0 / fs
    theta = theta0 + cumulative_trapezoid(rate / s, dx=dt, initial=0)
    c, sn = np.cos(theta), np.sin(theta)
    vx = cumulative_trapezoid(c * fx - sn * fz, dx=dt, initial=0)
    vz = cumulative_trapezoid(sn * fx + c * fz - G0, dx=dt, initial=0)
    ramp = np.linspace(0.0, 1.0, len(vx))
    vx -= vx[-1] * ramp
    vz -= vz[-1] * ramp
    return np.trapezoid(vx, dx=dt), np.trapezoid(vz, dx=dt)


def fit_trial(p, bracket):
    res = minimize_scalar(lambda s: (displacement(p, s)[1] - HEIGHT) ** 2, bounds=bracket, method="bounded")
    return res.x


def reference_fit(dfs, sensor, rates):
    """Per rate: per-trial S, their mean, and every trial's dz at the mean (Table 2)."""
    nominal, tol = sensor["gyro"]["nominal_per_dps"], sensor["gyro"].get("tolerance", 0.2)
    bracket = (nominal * (1 - tol), nominal * (1 + tol))
    out = []
    for rate in rates:
        prepared = [prepare(df, sensor, rate) for df in dfs]
        s = [fit_trial(p, bracket) for p in prepared]
        mean = float(np.mean(s))
        out.append({"rate_hz": rate, "sensitivities": s, "mean": mean,
                    "dz_at_mean": [displacement(p, mean)[1] for p in prepared]})
    return out


def reference_batch(argv):
    """--reference-batch SENSOR FILES...: the (c) reference as a whole process."""
    sensor = json.loads(pathlib.Path(argv[0]).read_text())
    dfs = [read_csv(f) for f in argv[1:]]
    print(json.dumps(reference_fit(dfs, sensor, [1000.0])))


# --- measurement helpers ---------------------------------------------------------------------


def median_time(fn, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def interleaved(a, b, repeats, inner=1):
    """Median times of a and b, alternating them so that both see the same machine state."""
    ta, tb = [], []
    for _ in range(repeats):
        ta.append(median_time(a, inner))
        tb.append(median_time(b, inner))
    return statistics.median(ta), statistics.median(tb)


# A child's ru_maxrss includes the memory of the process it was forked from (Linux records the
# old image's high-water mark at exec), so the measured commands are started by a minimal
# interpreter (python -S, a few MB) rather than by this one, which holds numpy, scipy and pandas.
SPAWNER = """
import os, sys, time
t0 = time.perf_counter()
fa = [(os.POSIX_SPAWN_OPEN, 1, os.devnull, os.O_WRONLY, 0)]
pid = os.posix_spawnp(sys.argv[1], sys.argv[1:], os.environ, file_actions=fa)
_, status, ru = os.wait4(pid, 0)
print(time.perf_counter() - t0, ru.ru_maxrss, status)
"""


def run_process(cmd):
    """Wall time (s) and peak RSS (MB) of one whole process."""
    out = subprocess.run([sys.executable, "-S", "-c", SPAWNER, *cmd], capture_output=True, text=True, check=True)
    elapsed, maxrss_kb, status = out.stdout.split()
    if int(status) != 0:
        raise SystemExit(f"{cmd[0]} failed: {out.stderr}")
    return float(elapsed), int(maxrss_kb) / 1024.0


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="fewer repeats and a smaller batch")
    p.add_argument("--sizes", default="250,1000,2000", help="trials in the (c) batches (the largest is simulated)")
    args = p.parse_args()
    repeats = 3 if args.quick else 9
    sizes = [50, 200] if args.quick else [int(v) for v in args.sizes.split(",")]
    batch = max(sizes)

    import warnings

    import gaitcal  # noqa: E402  (the package under test)

    # The simulated trials are short of information by design; their warnings are not timed.
    warnings.simplefilter("ignore", gaitcal.GaitcalWarning)

    subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "gaitcal-cli"], cwd=ROOT, check=True)
    cli = str(ROOT / "target" / "release" / "gaitcal")
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="gaitcal-bench-"))
    print(f"machine: {os.cpu_count()} cores; numpy {np.__version__}, scipy {sig.__name__.split('.')[0]} "
          f"{__import__('scipy').__version__}, pandas {pd.__version__}, gaitcal {gaitcal.__version__}")
    print(f"data: `gaitcal simulate` in {tmp} (seeds 1 and 1001)\n")

    six = tmp / "six"
    subprocess.run([cli, "simulate", "--out", str(six), "--trials", "6", "--sensitivity", "0.64", "--seed", "1"],
                   check=True, stdout=subprocess.DEVNULL)
    sensor_path = six / "sensor.json"
    sensor = json.loads(sensor_path.read_text())
    files = sorted(str(f) for f in six.glob("trial_*.csv"))
    dfs = [read_csv(f) for f in files]
    trials = [gaitcal.read_trial(f, sensor=sensor) for f in files]

    # --- same numbers first ---
    ours = gaitcal.fit(trials, height=HEIGHT, rates=RATES, strict=False).to_dict()
    ref = reference_fit(dfs, sensor, RATES)
    worst_s = worst_dz = 0.0
    for o, r in zip(ours["rates"], ref):
        for t, s_ref in zip(o["trials"], r["sensitivities"]):
            if t["converged"]:  # a trial whose optimum lies outside the bracket ends at its edge
                worst_s = max(worst_s, abs(t["sensitivity"] - s_ref) / s_ref)
        # The displacement at the reference's mean S, through gaitcal's strapdown on the same windows.
        windows = [prepare(df, sensor, r["rate_hz"]) for df in dfs]
        for w, dz in zip(windows, r["dz_at_mean"]):
            sd = gaitcal.Strapdown(w[0], w[1], w[2], w[3], theta0=w[4])
            worst_dz = max(worst_dz, abs(sd.displacement(r["mean"])[1] - dz))
    print(f"check: per-trial S agree to {worst_s:.1e} (relative; both searches stop at ~1e-5), "
          f"dz at the mean S to {worst_dz:.1e} m")
    if worst_s > 1e-4 or worst_dz > 1e-9:
        raise SystemExit("the two pipelines disagree: not timing them")

    # --- (a) strapdown per sample ---
    rows = []
    for label, windows in [
        ("motion windows (what the search integrates)", [prepare(df, sensor, 1000.0) for df in dfs]),
    ]:
        samples = sum(len(w[0]) for w in windows)
        sds = [gaitcal.Strapdown(w[0], w[1], w[2], w[3], theta0=w[4]) for w in windows]
        t_np, t_gc = interleaved(lambda: [displacement(w, 0.64) for w in windows],
                                 lambda: [sd.displacement(0.64) for sd in sds], repeats, inner=20)
        rows.append((label, samples, t_np / samples * 1e9, t_gc / samples * 1e9))
    # The whole recording as one window (longer arrays: numpy's per-call overhead amortised).
    whole = []
    for df in dfs:
        g = sensor["gyro"]
        rate = (df["gyro_mV"].to_numpy() - df["gyro_mV"].iloc[0]) * np.pi / 180
        ax, az = sensor["accel"]["x"], sensor["accel"]["z"]
        fx = (df["acc_x_mV"].to_numpy() - ax["offset"]) / ax["sensitivity_per_g"] * G0
        fz = (df["acc_z_mV"].to_numpy() - az["offset"]) / az["sensitivity_per_g"] * G0
        whole.append((rate, fx, fz, 1000.0, -0.5))
    samples = sum(len(w[0]) for w in whole)
    sds = [gaitcal.Strapdown(*w[:4], theta0=w[4]) for w in whole]
    t_np, t_gc = interleaved(lambda: [displacement(w, 0.64) for w in whole],
                             lambda: [sd.displacement(0.64) for sd in sds], repeats, inner=20)
    rows.append(("whole recordings (3.5–4.6 s at 1 kHz)", samples, t_np / samples * 1e9, t_gc / samples * 1e9))
    print("\n(a) strapdown per sample, 1000 Hz")
    print(f"  {'windows':<46} {'samples':>8} {'numpy ns':>9} {'gaitcal ns':>11} {'ratio':>7}")
    for label, n, a, b in rows:
        print(f"  {label:<46} {n:>8} {a:>9.1f} {b:>11.2f} {a / b:>6.1f}×")

    # --- (b) six-trial fit at each rate ---
    print("\n(b) fit of six step-up trials (height 0.202 m), in memory")
    print(f"  {'rate':>6} {'scipy ms':>9} {'gaitcal 1 thread ms':>20} {'ratio':>7} {'all cores ms':>13} {'ratio':>7}")
    for rate in RATES:
        t_ref, t_one = interleaved(lambda: reference_fit(dfs, sensor, [rate]),
                                   lambda: gaitcal.fit(trials, height=HEIGHT, rates=[rate], jobs=1, strict=False), repeats, inner=3)
        _, t_all = interleaved(lambda: None, lambda: gaitcal.fit(trials, height=HEIGHT, rates=[rate], jobs=None, strict=False),
                               repeats, inner=3)
        print(f"  {rate:>6.0f} {t_ref * 1e3:>9.2f} {t_one * 1e3:>20.3f} {t_ref / t_one:>6.1f}× {t_all * 1e3:>13.3f} "
              f"{t_ref / t_all:>6.1f}×")

    # --- (c) the batch, as whole processes ---
    print(f"\n(c) batch from CSV files on disk, whole processes (1000 Hz, height 0.202 m)")
    print(f"  {'trials':>6} {'pandas+scipy s':>15} {'RSS MB':>7} {'gaitcal CLI s':>14} {'RSS MB':>7} {'ratio':>7}")
    big = tmp / "batch"
    subprocess.run([cli, "simulate", "--out", str(big), "--trials", str(batch), "--sensitivity", "0.64",
                    "--seed", "1001"], check=True, stdout=subprocess.DEVNULL)
    all_files = sorted(str(f) for f in big.glob("trial_*.csv"))
    for n in sorted(set(sizes)):
        subset = all_files[:n]
        ref_cmd = [sys.executable, __file__, "--reference-batch", str(big / "sensor.json"), *subset]
        cli_cmd = [cli, "fit", "--height", str(HEIGHT), "--json", "--min-converged", "1", "--sensor",
                   str(big / "sensor.json"), *subset]
        tr, tc, rr, rc = [], [], [], []
        for _ in range(1 if args.quick else 3):
            t, r = run_process(ref_cmd)
            tr.append(t)
            rr.append(r)
            t, r = run_process(cli_cmd)
            tc.append(t)
            rc.append(r)
        t_ref, t_cli = statistics.median(tr), statistics.median(tc)
        print(f"  {n:>6} {t_ref:>15.2f} {max(rr):>7.0f} {t_cli:>14.3f} {max(rc):>7.0f} {t_ref / t_cli:>6.1f}×")
    print(f"\n(data left in {tmp}; remove it when done)")


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--reference-batch":
        reference_batch(sys.argv[2:])
    else:
        main()
