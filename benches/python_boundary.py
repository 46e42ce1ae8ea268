#!/usr/bin/env python3
"""The Python boundary: gaitcal's calls against numpy on the same arrays, in the same process.

    python benches/python_boundary.py             # 10^6 samples, median of 9 interleaved repeats
    python benches/python_boundary.py --n 100000  # another size

Needs the gaitcal Python package (pip install ./python) and numpy, scipy. It first checks that
both sides give the same trajectory (to 1e-9 m), then times, interleaved:

  strapdown      gaitcal.strapdown(omega, fx, fz, fs) against numpy's sagittal strapdown
                 (cumulative trapezoids, cos/sin, the linear de-drift), both returning the
                 whole trajectory;
  construction   gaitcal.Strapdown(rate, fx, fz, fs): what the search prepares once, per sample;
  trajectory     Strapdown.trajectory(S) and reading its arrays;
  displacement   Strapdown.displacement(S) (the fused pass) against numpy's end point;
  converted      gaitcal.strapdown on float32 and on strided (every other sample) inputs,
                 which are converted once, against the float64 contiguous call.
"""

import argparse
import os
import statistics
import time

# One thread for numpy's BLAS, whose idle workers otherwise spin on the second core: neither side
# calls BLAS here, and both should be timed on the same quiet machine.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from scipy.integrate import cumulative_trapezoid  # noqa: E402

G0 = 9.80665


def numpy_strapdown(omega, fx, fz, fs, theta0=0.0):
    """docs/method.md in numpy: the whole trajectory (time, θ, vx, vz, x, z) with the linear de-drift."""
    dt = 1.0 / fs
    theta = theta0 + cumulative_trapezoid(omega, dx=dt, initial=0)
    c, s = np.cos(theta), np.sin(theta)
    vx = cumulative_trapezoid(c * fx - s * fz, dx=dt, initial=0)
    vz = cumulative_trapezoid(s * fx + c * fz - G0, dx=dt, initial=0)
    ramp = np.linspace(0.0, 1.0, len(vx))
    ramp_cum = cumulative_trapezoid(ramp, dx=dt, initial=0)
    x = cumulative_trapezoid(vx, dx=dt, initial=0) - vx[-1] * ramp_cum
    z = cumulative_trapezoid(vz, dx=dt, initial=0) - vz[-1] * ramp_cum
    vx -= vx[-1] * ramp
    vz -= vz[-1] * ramp
    return np.arange(len(vx)) * dt, theta, vx, vz, x, z


def numpy_end_point(omega, fx, fz, fs, theta0=0.0):
    return numpy_strapdown(omega, fx, fz, fs, theta0)[4][-1]


def median_interleaved(fns, repeats):
    """Median seconds of each function, run in turn so that all see the same machine state."""
    times = [[] for _ in fns]
    for _ in range(repeats):
        for t, fn in zip(times, fns):
            t0 = time.perf_counter()
            fn()
            t.append(time.perf_counter() - t0)
    return [statistics.median(t) for t in times]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=1_000_000, help="samples (default 10^6)")
    p.add_argument("--repeats", type=int, default=9)
    args = p.parse_args()
    import gaitcal

    n, fs = args.n, 200.0
    rng = np.random.default_rng(1)
    t = np.arange(n) / fs
    # A foot pitching ±0.3 rad once a second, its accelerometer reading gravity, a swing's force
    # and noise.
    theta = 0.3 * np.sin(2 * np.pi * t)
    omega = 0.6 * np.pi * np.cos(2 * np.pi * t) + 0.01 * rng.standard_normal(n)
    fx = G0 * np.sin(theta) + 2.0 * np.sin(4 * np.pi * t) + 0.05 * rng.standard_normal(n)
    fz = G0 * np.cos(theta) + 1.0 * np.cos(4 * np.pi * t) + 0.05 * rng.standard_normal(n)

    ours = gaitcal.strapdown(omega, fx, fz, fs)
    ref = numpy_strapdown(omega, fx, fz, fs)
    worst = max(float(np.max(np.abs(a - b))) for a, b in
                zip([ours.time, ours.theta, ours.vx, ours.vz, ours.x, ours.z], ref))
    scale = float(np.max(np.abs(ref[4])))
    print(f"gaitcal {gaitcal.__version__}, numpy {np.__version__}; {n:,} samples at {fs:g} Hz")
    print(f"check: trajectories agree to {worst:.1e} (largest |x| {scale:.3g} m)")
    if worst > 1e-9 * max(1.0, scale):
        raise SystemExit("gaitcal and numpy disagree: not timing them")

    def read_all(tr):
        return tr.time, tr.theta, tr.vx, tr.vz, tr.x, tr.z

    sd = gaitcal.Strapdown(omega, fx, fz, fs)
    f32 = [a.astype(np.float32) for a in (omega, fx, fz)]
    wide = [np.repeat(a, 2)[::2] for a in (omega, fx, fz)]  # strided views, equal values
    rows = []
    t_np, t_gc = median_interleaved(
        [lambda: numpy_strapdown(omega, fx, fz, fs), lambda: read_all(gaitcal.strapdown(omega, fx, fz, fs))],
        args.repeats)
    rows.append(("strapdown (whole trajectory)", t_np, t_gc))
    t_np, t_gc = median_interleaved(
        [lambda: numpy_strapdown(omega, fx, fz, fs), lambda: gaitcal.Strapdown(omega, fx, fz, fs)], args.repeats)
    rows.append(("Strapdown(...) construction", t_np, t_gc))
    t_np, t_gc = median_interleaved(
        [lambda: numpy_strapdown(omega, fx, fz, fs), lambda: read_all(sd.trajectory(1.0))], args.repeats)
    rows.append(("Strapdown.trajectory(S)", t_np, t_gc))
    t_np, t_gc = median_interleaved(
        [lambda: numpy_end_point(omega, fx, fz, fs), lambda: sd.displacement(1.0)], args.repeats)
    rows.append(("Strapdown.displacement(S)", t_np, t_gc))
    t_np, t_gc = median_interleaved(
        [lambda: numpy_strapdown(omega, fx, fz, fs), lambda: read_all(gaitcal.strapdown(*f32, fs))], args.repeats)
    rows.append(("strapdown on float32 inputs", t_np, t_gc))
    t_np, t_gc = median_interleaved(
        [lambda: numpy_strapdown(omega, fx, fz, fs), lambda: read_all(gaitcal.strapdown(*wide, fs))], args.repeats)
    rows.append(("strapdown on strided views", t_np, t_gc))

    print(f"\n{'call':<32} {'numpy ns/sample':>16} {'gaitcal ns/sample':>18} {'ratio':>8}")
    for label, a, b in rows:
        print(f"{label:<32} {a / n * 1e9:>16.1f} {b / n * 1e9:>18.2f} {a / b:>7.1f}×")


if __name__ == "__main__":
    main()
