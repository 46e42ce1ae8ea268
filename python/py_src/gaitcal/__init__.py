"""gaitcal: in-use calibration of body-mounted gyroscopes (Scapellato et al., 2005).

A foot IMU's gyroscope sensitivity drifts and it cannot be put on a turntable. The subject
steps onto a step of known height (or walks a known distance); gaitcal integrates the motion
in the sagittal plane and finds the sensitivity at which the reconstructed displacement matches
the known one.

Arrays go in as any numeric array-like (lists, int arrays, strided views) and come out as
float64 numpy arrays. Units are in the names: ``cutoff_hz``, ``fx_mps2``, ``height`` in m.
Every error is a :class:`GaitcalError` (a ``ValueError``), or a ``TypeError`` for arguments of
the wrong type; every warning a :class:`GaitcalWarning` through :func:`warnings.warn`. The heavy work runs without the GIL, so threads run in parallel.

>>> import gaitcal
>>> trial, truth = gaitcal.simulate_stepup(seed=1, sensitivity=0.62)
>>> report = gaitcal.fit([trial], height=0.202, distance=0.30)
>>> abs(report.sensitivity / 0.62 - 1) < 0.02
True
"""

from . import _gaitcal
from ._gaitcal import *  # noqa: F401,F403

# The public names: the extension's own list, as python/src/lib.rs registers them (written out
# for type checkers; tests/test_stubs.py holds it, and the stub's, to the extension's).
__all__ = [
    "__version__",
    "GaitcalError",
    "FileError",
    "ParseError",
    "SensorFileError",
    "SignalError",
    "ParameterError",
    "SegmentationError",
    "FitError",
    "GaitcalWarning",
    "Sensor",
    "Trial",
    "Trajectory",
    "Strapdown",
    "Recording",
    "GaitOptions",
    "RecordingSource",
    "FitOptions",
    "StreamOptions",
    "read_recording",
    "stream_strides",
    "reconstruct_strides",
    "stream_fit",
    "fit_recording",
    "fit_recording_rates",
    "compare",
    "targets_from_footfalls",
    "trajectory",
    "Trajectory3d",
    "FitReport",
    "RecordingFitReport",
    "StairsReport",
    "StudyReport",
    "fit_study",
    "read_trial",
    "track",
    "strapdown",
    "butter_lowpass",
    "filtfilt",
    "decimate",
    "fit",
    "simulate_stepup",
    "simulate_walk",
    "calibrate_accel",
    "calibrate_gyro",
    "fit_temperature",
    "update_sensor_accel",
    "update_sensor_gyro",
    "update_sensor_temperature",
    "calibrate_ferraris",
]
