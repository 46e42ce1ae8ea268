"""The path in plan view on the eight shared PyShoe trials (docs/accuracy.md): gaitcal's
trajectory by each 3-D method, and PyShoe's own EKF trajectory, each against the VICON path
after one rigid 2-D alignment (rotation and translation, mirrored or not, whichever fits
better). The alignment is re-done here in numpy, independently of the Rust code, and the two
must agree; PyShoe's path is aligned by this numpy code alone.

    python scripts/trajectory_table.py            # prints the Markdown table
"""

import pathlib
import sys

import numpy as np

import gaitcal

ROOT = pathlib.Path(__file__).resolve().parents[1]
TRIALS = sorted(p for p in (ROOT / "fixtures" / "real" / "pyshoe").glob("2017-*.csv") if "_" not in p.stem)


def rigid(ours: np.ndarray, theirs: np.ndarray) -> tuple[float, float, bool]:
    """(RMS, final error, mirrored) of the best rigid 2-D motion of `ours` onto `theirs`."""
    best = None
    for mirrored in (False, True):
        p = ours * np.array([1.0, -1.0]) if mirrored else ours
        a, b = p - p.mean(0), theirs - theirs.mean(0)
        angle = np.arctan2((a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]).sum(), (a * b).sum())
        r = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
        d = np.hypot(*((a @ r.T) - b).T)
        rms = float(np.sqrt((d**2).mean()))
        if best is None or rms < best[0]:
            best = (rms, float(d[-1]), mirrored)
    return best


def main() -> int:
    rows, pooled = [], {"3d": [], "ekf": [], "pyshoe": []}
    for trial in TRIALS:
        data = np.genfromtxt(trial, delimiter=",", names=True)
        vicon = np.column_stack([data["vicon_x_m"], data["vicon_y_m"]])
        rec = gaitcal.read_recording(trial, format="pyshoe")
        figures = {}
        for method in ("3d", "ekf"):
            t = gaitcal.trajectory(rec, method=method, reference=trial, reference_map=["x=vicon_x_m", "y=vicon_y_m"])
            r = t.reference
            # The same pairs (the path at each VICON time stamp) aligned in numpy.
            at = np.column_stack([np.interp(data["timestamp_s"], t.time_s, t.position_m[:, k]) for k in (0, 1)])
            inside = (data["timestamp_s"] >= t.time_s[0]) & (data["timestamp_s"] <= t.time_s[-1])
            rms, final, mirrored = rigid(at[inside], vicon[inside])
            assert abs(rms - r["rms_m"]) < 1e-9 and abs(final - r["final_m"]) < 1e-9 and mirrored == r["mirrored"], trial
            figures[method] = (r["rms_m"], r["final_m"], r["reference_path_m"], t.strides)
        theirs = np.column_stack([data["pyshoe_x_m"], data["pyshoe_y_m"]])
        figures["pyshoe"] = rigid(theirs, vicon)[:2]
        for k in pooled:
            pooled[k].append(figures[k][:2])
        cm = lambda v: f"{100 * v:.1f}"  # noqa: E731
        rows.append(
            f"| {trial.stem} | {figures['3d'][3]} | {figures['3d'][2]:.1f} | "
            + " | ".join(f"{cm(figures[k][0])} | {cm(figures[k][1])}" for k in ("3d", "ekf", "pyshoe"))
            + " |"
        )
    print("| trial | strides | VICON path (m) | 3d RMS (cm) | 3d final (cm) | ekf RMS (cm) | ekf final (cm) | PyShoe RMS (cm) | PyShoe final (cm) |")
    print("|---|---|---|---|---|---|---|---|---|")
    print("\n".join(rows))
    means = {k: np.mean(np.array(v), axis=0) for k, v in pooled.items()}
    print(
        "| **mean of the eight** | | | "
        + " | ".join(f"**{100 * means[k][0]:.1f}** | **{100 * means[k][1]:.1f}**" for k in ("3d", "ekf", "pyshoe"))
        + " |"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
