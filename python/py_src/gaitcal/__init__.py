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

from ._gaitcal import (
    FileError,
    FitError,
    FitReport,
    GaitcalError,
    GaitcalWarning,
    ParameterError,
    ParseError,
    Recording,
    RecordingFitReport,
    SegmentationError,
    Sensor,
    SensorFileError,
    SignalError,
    StairsReport,
    Strapdown,
    StudyReport,
    Trajectory,
    Trial,
    __version__,
    butter_lowpass,
    calibrate_accel,
    calibrate_ferraris,
    calibrate_gyro,
    decimate,
    filtfilt,
    fit,
    fit_recording,
    fit_study,
    fit_temperature,
    read_recording,
    read_trial,
    reconstruct_strides,
    simulate_stepup,
    simulate_walk,
    strapdown,
    stream_fit,
    stream_strides,
    track,
    update_sensor_accel,
    update_sensor_gyro,
    update_sensor_temperature,
)

__all__ = [
    "FileError",
    "FitError",
    "FitReport",
    "GaitcalError",
    "GaitcalWarning",
    "ParameterError",
    "ParseError",
    "Recording",
    "RecordingFitReport",
    "SegmentationError",
    "Sensor",
    "SensorFileError",
    "SignalError",
    "StairsReport",
    "Strapdown",
    "StudyReport",
    "Trajectory",
    "Trial",
    "__version__",
    "butter_lowpass",
    "calibrate_accel",
    "calibrate_ferraris",
    "calibrate_gyro",
    "decimate",
    "filtfilt",
    "fit",
    "fit_recording",
    "fit_study",
    "fit_temperature",
    "read_recording",
    "read_trial",
    "reconstruct_strides",
    "simulate_stepup",
    "simulate_walk",
    "strapdown",
    "stream_fit",
    "stream_strides",
    "track",
    "update_sensor_accel",
    "update_sensor_gyro",
    "update_sensor_temperature",
]
