"""Type stubs of the compiled extension (hand-written; checked by `python -m mypy.stubtest gaitcal`)."""

import os
from typing import Any, ClassVar, Literal, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt
from typing_extensions import TypeAlias

__version__: str
__all__ = [
    "FileError",
    "FitError",
    "FitOptions",
    "FitReport",
    "GaitOptions",
    "GaitcalError",
    "GaitcalWarning",
    "ParameterError",
    "ParseError",
    "Recording",
    "RecordingFitReport",
    "RecordingSource",
    "SegmentationError",
    "Sensor",
    "SensorFileError",
    "SignalError",
    "StairsReport",
    "Strapdown",
    "StreamOptions",
    "StudyReport",
    "Trajectory",
    "Trajectory3d",
    "Trial",
    "__version__",
    "butter_lowpass",
    "calibrate_accel",
    "calibrate_ferraris",
    "calibrate_gyro",
    "compare",
    "decimate",
    "filtfilt",
    "fit",
    "fit_recording",
    "fit_recording_rates",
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
    "targets_from_footfalls",
    "track",
    "trajectory",
    "update_sensor_accel",
    "update_sensor_gyro",
    "update_sensor_temperature",
]

_ArrayLike: TypeAlias = npt.ArrayLike
_FloatArray: TypeAlias = npt.NDArray[np.float64]
_PathLike: TypeAlias = Union[str, os.PathLike[str]]
_SensorLike: TypeAlias = Union[None, "Sensor", _PathLike, dict[str, Any]]
_Targets: TypeAlias = Union[_PathLike, Sequence[dict[str, Any]]]
_Detector: TypeAlias = Literal["shoe", "gyro"]
_Axes: TypeAlias = Literal["pitch", "all"]
_Drift: TypeAlias = Literal["linear", "none"]
_Method: TypeAlias = Literal["3d", "2d", "ekf"]
_Padding: TypeAlias = Literal["scipy", "matlab"]
_Format: TypeAlias = Literal["six-axis", "gaitmap-left", "gaitmap-right", "imucal", "pyshoe"]

class GaitcalError(ValueError):
    """Base class of every error gaitcal raises (a ValueError)."""

    path: Optional[str]
    line: Optional[int]
    column: Optional[int]
    column_name: Optional[str]

class FileError(GaitcalError): ...
class ParseError(GaitcalError): ...
class SensorFileError(GaitcalError): ...
class SignalError(GaitcalError): ...
class ParameterError(GaitcalError): ...
class SegmentationError(GaitcalError): ...
class FitError(GaitcalError):
    report: Any

class GaitcalWarning(UserWarning): ...

@final
class Sensor:
    """A sensor file, gaitcal.sensor.v1."""

    @staticmethod
    def read(path: _PathLike) -> Sensor: ...
    @staticmethod
    def from_json(text: str) -> Sensor: ...
    def to_json(self) -> str: ...
    def to_dict(self) -> dict[str, Any]: ...
    def __eq__(self, value: object, /) -> bool: ...

@final
class Trial:
    """One recording: sagittal gyroscope, accelerometer x and z, optional temperature."""

    @staticmethod
    def from_arrays(
        gyro: _ArrayLike,
        acc_x: _ArrayLike,
        acc_z: _ArrayLike,
        rate_hz: float,
        *,
        gyro_unit: str = ...,
        acc_unit: str = ...,
        temp_c: Optional[_ArrayLike] = None,
        name: str = "array",
        sensor: _SensorLike = None,
    ) -> Trial: ...
    @property
    def name(self) -> str: ...
    @property
    def rate_hz(self) -> float: ...
    @property
    def time_s(self) -> _FloatArray: ...
    @property
    def gyro(self) -> _FloatArray: ...
    @property
    def acc_x(self) -> _FloatArray: ...
    @property
    def acc_z(self) -> _FloatArray: ...
    @property
    def temp_c(self) -> Optional[_FloatArray]: ...
    @property
    def gyro_unit(self) -> str: ...
    @property
    def acc_x_unit(self) -> str: ...
    @property
    def acc_z_unit(self) -> str: ...
    @property
    def sensor(self) -> Optional[Sensor]: ...
    def to_csv(self, path: _PathLike) -> None: ...
    def __len__(self) -> int: ...

@final
class Trajectory:
    """A sagittal trajectory (SI units)."""

    @property
    def time(self) -> _FloatArray: ...
    @property
    def theta(self) -> _FloatArray: ...
    @property
    def vx(self) -> _FloatArray: ...
    @property
    def vz(self) -> _FloatArray: ...
    @property
    def x(self) -> _FloatArray: ...
    @property
    def z(self) -> _FloatArray: ...
    @property
    def displacement(self) -> Tuple[float, float]: ...
    @property
    def terminal_velocity(self) -> Tuple[float, float]: ...
    def __len__(self) -> int: ...

@final
class Strapdown:
    """A strapdown integrator prepared for repeated evaluation over the sensitivity S."""

    def __new__(
        cls,
        rate: _ArrayLike,
        fx_mps2: _ArrayLike,
        fz_mps2: _ArrayLike,
        fs: float,
        theta0: float = 0.0,
        drift: str = "linear",
        g0: Optional[float] = None,
    ) -> Strapdown: ...
    def displacement(self, sensitivity: float = 1.0) -> Tuple[float, float]: ...
    def trajectory(self, sensitivity: float = 1.0) -> Trajectory: ...
    def __len__(self) -> int: ...

@final
class FitReport:
    """The in-use calibration report, gaitcal.fit.v1."""

    def to_dict(self) -> dict[str, Any]: ...
    def to_json(self) -> str: ...
    @property
    def sensitivity(self) -> Optional[float]: ...
    @property
    def sensitivity_unit(self) -> str: ...
    @property
    def rates_hz(self) -> list[float]: ...
    @property
    def converged(self) -> bool: ...
    @property
    def warnings(self) -> list[str]: ...
    def trials_frame(self) -> Any: ...
    def raise_for_status(self) -> None: ...

@final
class Recording:
    """A six-axis recording in SI units, sensor frame x forward, y left, z up."""

    @staticmethod
    def from_arrays(
        gyro_radps: _ArrayLike, acc_mps2: _ArrayLike, rate_hz: float, name: str = "array", *, start_s: float = 0.0
    ) -> Recording: ...
    @staticmethod
    def from_dataframe(
        df: Any,
        rate_hz: float,
        columns: Optional[Sequence[str]] = None,
        *,
        gyro_unit: str = "dps",
        name: str = "dataframe",
        start_s: float = 0.0,
    ) -> Recording: ...
    @property
    def name(self) -> str: ...
    @property
    def start_s(self) -> float: ...
    @property
    def rate_hz(self) -> float: ...
    @property
    def gyro(self) -> _FloatArray: ...
    @property
    def acc(self) -> _FloatArray: ...
    def calibrated(self, calibration: Union[_PathLike, dict[str, Any]]) -> Recording: ...
    def sagittal(self) -> Trial: ...
    def with_gyro_scaled(self, factor: Union[float, Sequence[float]]) -> Recording: ...
    def __len__(self) -> int: ...

@final
class GaitOptions:
    """The stride pipeline's options as one frozen object (each field the core's default
    unless given); the recording functions take it as ``options=`` and its fields as keywords."""

    keywords: ClassVar[list[str]]
    def __new__(
        cls,
        *,
        cutoff_hz: Optional[float] = ...,
        stance_dps: Optional[float] = ...,
        detector: _Detector = ...,
        axes: Optional[_Axes] = ...,
        tilt_correction: bool = ...,
        impact_step: bool = ...,
        drift: _Drift = ...,
        rhythm: bool = ...,
        allow_missed_stances: bool = ...,
        g0: float = ...,
    ) -> GaitOptions: ...
    def replace(
        self,
        *,
        cutoff_hz: Optional[float] = ...,
        stance_dps: Optional[float] = ...,
        detector: _Detector = ...,
        axes: Optional[_Axes] = ...,
        tilt_correction: bool = ...,
        impact_step: bool = ...,
        drift: _Drift = ...,
        rhythm: bool = ...,
        allow_missed_stances: bool = ...,
        g0: float = ...,
    ) -> GaitOptions: ...
    def to_dict(self) -> dict[str, Any]: ...
    @property
    def cutoff_hz(self) -> Optional[float]: ...
    @property
    def stance_dps(self) -> Optional[float]: ...
    @property
    def detector(self) -> str: ...
    @property
    def axes(self) -> Optional[str]: ...
    @property
    def tilt_correction(self) -> bool: ...
    @property
    def impact_step(self) -> bool: ...
    @property
    def drift(self) -> str: ...
    @property
    def rhythm(self) -> bool: ...
    @property
    def allow_missed_stances(self) -> bool: ...
    @property
    def g0(self) -> float: ...

@final
class RecordingSource:
    """How a six-axis recording's file is read, as one frozen object (``source=``): its
    format (None: the project's schema; for a study, each row's own), map entries over the
    format's, header rows (None: the format's) and the rate that replaces the time column."""

    keywords: ClassVar[list[str]]
    def __new__(
        cls,
        *,
        format: Optional[_Format] = ...,
        map: Optional[Sequence[str]] = ...,
        header_rows: Optional[int] = ...,
        rate_hz: Optional[float] = ...,
    ) -> RecordingSource: ...
    def replace(
        self,
        *,
        format: Optional[_Format] = ...,
        map: Optional[Sequence[str]] = ...,
        header_rows: Optional[int] = ...,
        rate_hz: Optional[float] = ...,
    ) -> RecordingSource: ...
    def to_dict(self) -> dict[str, Any]: ...
    @property
    def format(self) -> Optional[str]: ...
    @property
    def map(self) -> list[str]: ...
    @property
    def header_rows(self) -> Optional[int]: ...
    @property
    def rate_hz(self) -> Optional[float]: ...

@final
class FitOptions:
    """A recording's fit as one frozen object (``fit_options=``): the method, the bracket of S
    and the whole-recording totals (m), each the core's default unless given."""

    keywords: ClassVar[list[str]]
    def __new__(
        cls,
        *,
        method: _Method = ...,
        bracket: Tuple[float, float] = ...,
        total_height: Optional[float] = ...,
        total_distance: Optional[float] = ...,
    ) -> FitOptions: ...
    def replace(
        self,
        *,
        method: _Method = ...,
        bracket: Tuple[float, float] = ...,
        total_height: Optional[float] = ...,
        total_distance: Optional[float] = ...,
    ) -> FitOptions: ...
    def to_dict(self) -> dict[str, Any]: ...
    @property
    def method(self) -> str: ...
    @property
    def bracket(self) -> Tuple[float, float]: ...
    @property
    def total_height(self) -> Optional[float]: ...
    @property
    def total_distance(self) -> Optional[float]: ...

@final
class StreamOptions:
    """How a recording too long to read whole is read (``stream_options=``): ``chunk_samples``
    at a time."""

    keywords: ClassVar[list[str]]
    def __new__(cls, *, chunk_samples: int = ...) -> StreamOptions: ...
    def replace(self, *, chunk_samples: int = ...) -> StreamOptions: ...
    def to_dict(self) -> dict[str, Any]: ...
    @property
    def chunk_samples(self) -> int: ...
    def __eq__(self, value: object, /) -> bool: ...

@final
class StudyReport:
    """The in-use fit of a study of recordings, gaitcal.study-fit.v1."""

    def to_dict(self) -> dict[str, Any]: ...
    @property
    def sensitivity(self) -> Optional[float]: ...
    @property
    def sensitivity_ci95(self) -> Optional[Tuple[float, float]]: ...
    @property
    def converged(self) -> bool: ...
    @property
    def warnings(self) -> list[str]: ...
    def to_dataframe(self) -> Any: ...
    def write_sensor(self, path: _PathLike) -> dict[str, Any]: ...
    def raise_for_status(self) -> None: ...

@final
class RecordingFitReport:
    """The in-use fit of one recording, gaitcal.recording_fit.v1."""

    def to_dict(self) -> dict[str, Any]: ...
    @property
    def sensitivity(self) -> float: ...
    @property
    def status(self) -> str: ...
    @property
    def converged(self) -> bool: ...
    @property
    def sensitivity_se(self) -> Optional[float]: ...
    @property
    def sensitivity_ci95(self) -> Optional[Tuple[float, float]]: ...
    @property
    def slope_m_per_unit(self) -> float: ...
    @property
    def warnings(self) -> list[str]: ...
    def targets_frame(self) -> Any: ...
    def raise_for_status(self) -> None: ...

@final
class StairsReport:
    """A recording reconstructed stride by stride, gaitcal.stairs.v1."""

    def to_dict(self) -> dict[str, Any]: ...
    @property
    def vertical_m(self) -> float: ...
    @property
    def horizontal_m(self) -> float: ...
    @property
    def stances(self) -> int: ...
    @property
    def warnings(self) -> list[str]: ...
    def strides_frame(self) -> Any: ...

def read_recording(
    path: _PathLike,
    *,
    source: Optional[RecordingSource] = None,
    format: Optional[_Format] = ...,
    map: Optional[Sequence[str]] = ...,
    rate_hz: Optional[float] = ...,
    header_rows: Optional[int] = ...,
) -> Recording: ...
def stream_fit(
    path: _PathLike,
    targets: _Targets,
    *,
    source: Optional[RecordingSource] = None,
    format: Optional[_Format] = ...,
    map: Optional[Sequence[str]] = ...,
    rate_hz: Optional[float] = ...,
    header_rows: Optional[int] = ...,
    stream_options: Optional[StreamOptions] = None,
    chunk_samples: int = ...,
    fit_options: Optional[FitOptions] = None,
    method: _Method = ...,
    bracket: Tuple[float, float] = ...,
    options: Optional[GaitOptions] = None,
    cutoff_hz: Optional[float] = ...,
    stance_dps: Optional[float] = ...,
    detector: _Detector = ...,
    axes: Optional[_Axes] = ...,
    tilt_correction: bool = ...,
    impact_step: bool = ...,
    drift: _Drift = ...,
    rhythm: bool = ...,
    allow_missed_stances: bool = ...,
    g0: Optional[float] = ...,
    strict: bool = True,
) -> RecordingFitReport: ...
def stream_strides(
    path: _PathLike,
    *,
    method: Literal["3d", "ekf"] = ...,
    source: Optional[RecordingSource] = None,
    format: Optional[_Format] = ...,
    map: Optional[Sequence[str]] = ...,
    rate_hz: Optional[float] = ...,
    header_rows: Optional[int] = ...,
    stream_options: Optional[StreamOptions] = None,
    chunk_samples: int = ...,
    options: Optional[GaitOptions] = None,
    cutoff_hz: Optional[float] = ...,
    stance_dps: Optional[float] = ...,
    detector: _Detector = ...,
    tilt_correction: bool = ...,
    impact_step: bool = ...,
    drift: _Drift = ...,
    rhythm: bool = ...,
    g0: Optional[float] = ...,
) -> dict[str, Any]: ...
def reconstruct_strides(
    recording: Recording,
    sensitivity: Optional[float] = None,
    *,
    sensor: Optional[_PathLike] = None,
    rise_m: Optional[float] = None,
    risers: Optional[int] = None,
    correct_accel: bool = False,
    method: Literal["3d", "ekf"] = ...,
    options: Optional[GaitOptions] = None,
    cutoff_hz: Optional[float] = ...,
    stance_dps: Optional[float] = ...,
    detector: _Detector = ...,
    axes: Optional[_Axes] = ...,
    tilt_correction: bool = ...,
    impact_step: bool = ...,
    drift: _Drift = ...,
    rhythm: bool = ...,
    g0: Optional[float] = ...,
) -> StairsReport: ...
def fit_recording(
    recording: Recording,
    targets: Optional[_Targets] = None,
    *,
    sensor: Optional[_PathLike] = None,
    fit_options: Optional[FitOptions] = None,
    method: _Method = ...,
    bracket: Tuple[float, float] = ...,
    total_height: Optional[float] = ...,
    total_distance: Optional[float] = ...,
    options: Optional[GaitOptions] = None,
    cutoff_hz: Optional[float] = ...,
    stance_dps: Optional[float] = ...,
    detector: _Detector = ...,
    axes: Optional[_Axes] = ...,
    tilt_correction: bool = ...,
    impact_step: bool = ...,
    drift: _Drift = ...,
    rhythm: bool = ...,
    allow_missed_stances: bool = ...,
    g0: Optional[float] = ...,
    strict: bool = True,
) -> RecordingFitReport: ...
def compare(
    recording: Recording,
    reference: _PathLike,
    sensitivity: Optional[float] = None,
    *,
    reference_map: Optional[Sequence[str]] = None,
    method: Literal["3d", "ekf"] = ...,
    options: Optional[GaitOptions] = None,
    cutoff_hz: Optional[float] = ...,
    stance_dps: Optional[float] = ...,
    detector: _Detector = ...,
    axes: Optional[_Axes] = ...,
    tilt_correction: bool = ...,
    impact_step: bool = ...,
    drift: _Drift = ...,
    rhythm: bool = ...,
    g0: Optional[float] = ...,
) -> dict[str, Any]: ...
def trajectory(
    recording: Recording,
    sensitivity: Optional[float] = None,
    *,
    reference: Optional[_PathLike] = None,
    reference_map: Optional[Sequence[str]] = None,
    method: Literal["3d", "ekf"] = ...,
    options: Optional[GaitOptions] = None,
    cutoff_hz: Optional[float] = ...,
    stance_dps: Optional[float] = ...,
    detector: _Detector = ...,
    axes: Optional[_Axes] = ...,
    tilt_correction: bool = ...,
    impact_step: bool = ...,
    drift: _Drift = ...,
    rhythm: bool = ...,
    g0: Optional[float] = ...,
) -> Trajectory3d: ...
@final
class Trajectory3d:
    """A recording's path sample by sample (``gaitcal trajectory``)."""

    def to_dict(self) -> dict[str, Any]: ...
    def to_dataframe(self) -> Any: ...
    @property
    def time_s(self) -> _FloatArray: ...
    @property
    def position_m(self) -> _FloatArray: ...
    @property
    def heading_deg(self) -> _FloatArray: ...
    @property
    def final_m(self) -> Tuple[float, float, float]: ...
    @property
    def strides(self) -> int: ...
    @property
    def reference(self) -> Optional[dict[str, Any]]: ...
    @property
    def warnings(self) -> list[str]: ...
    def __len__(self) -> int: ...

def targets_from_footfalls(path: _PathLike, *, reference_map: Optional[Sequence[str]] = None) -> list[dict[str, Any]]: ...
def fit_recording_rates(
    recording: Recording,
    targets: Optional[_Targets],
    rates: Sequence[float],
    *,
    sensor: Optional[_PathLike] = None,
    fit_options: Optional[FitOptions] = None,
    method: _Method = ...,
    bracket: Tuple[float, float] = ...,
    total_height: Optional[float] = ...,
    total_distance: Optional[float] = ...,
    options: Optional[GaitOptions] = None,
    cutoff_hz: Optional[float] = ...,
    stance_dps: Optional[float] = ...,
    detector: _Detector = ...,
    axes: Optional[_Axes] = ...,
    tilt_correction: bool = ...,
    impact_step: bool = ...,
    drift: _Drift = ...,
    rhythm: bool = ...,
    allow_missed_stances: bool = ...,
    g0: Optional[float] = ...,
    strict: bool = True,
) -> dict[str, Any]: ...
def fit_study(
    study: Union[_PathLike, Sequence[dict[str, Any]]],
    *,
    strict: bool = True,
    source: Optional[RecordingSource] = None,
    format: Optional[_Format] = ...,
    map: Optional[Sequence[str]] = ...,
    header_rows: Optional[int] = ...,
    rate_hz: Optional[float] = ...,
    fit_options: Optional[FitOptions] = None,
    method: _Method = ...,
    bracket: Tuple[float, float] = ...,
    rates: Optional[Sequence[float]] = None,
    min_converged: Optional[int] = None,
    sensor: Optional[_PathLike] = None,
    options: Optional[GaitOptions] = None,
    cutoff_hz: Optional[float] = ...,
    stance_dps: Optional[float] = ...,
    detector: _Detector = ...,
    axes: Optional[_Axes] = ...,
    tilt_correction: bool = ...,
    impact_step: bool = ...,
    drift: _Drift = ...,
    rhythm: bool = ...,
    allow_missed_stances: bool = ...,
    g0: Optional[float] = ...,
) -> StudyReport: ...
def read_trial(path: _PathLike, sensor: _SensorLike = None, rate_hz: Optional[float] = None) -> Trial: ...
def track(
    trial: Union[_PathLike, Trial],
    sensitivity: float,
    sensor: _SensorLike = None,
    *,
    decimate_to: Optional[float] = None,
    cutoff_hz: float = ...,
    padding: _Padding = ...,
    drift: _Drift = ...,
    g0: float = ...,
    rate_hz: Optional[float] = None,
    csv: Optional[_PathLike] = None,
) -> dict[str, Any]: ...
def strapdown(
    omega_radps: _ArrayLike,
    fx_mps2: _ArrayLike,
    fz_mps2: _ArrayLike,
    fs: float,
    theta0: float = 0.0,
    drift: str = "linear",
    g0: Optional[float] = None,
) -> Trajectory: ...
def butter_lowpass(cutoff_hz: float, fs: float, order: int = 2) -> Tuple[_FloatArray, _FloatArray]: ...
def filtfilt(x: _ArrayLike, fs: float, cutoff_hz: Optional[float] = None, order: int = 2, padding: str = "scipy") -> _FloatArray: ...
def decimate(x: _ArrayLike, q: int) -> _FloatArray: ...
def fit(
    trials: Union[Trial, _PathLike, Sequence[Union[Trial, _PathLike]]],
    height: Optional[float] = None,
    distance: Optional[float] = None,
    *,
    zero_velocity: bool = False,
    rates: Optional[Sequence[float]] = None,
    bracket: Optional[Tuple[float, float]] = None,
    sensor: _SensorLike = None,
    stop_at_error: Optional[float] = None,
    min_converged: Optional[int] = None,
    cutoff_hz: float = ...,
    padding: _Padding = ...,
    drift: _Drift = ...,
    rate_hz: Optional[float] = None,
    jobs: Optional[int] = 1,
    strict: bool = True,
) -> FitReport: ...
def simulate_stepup(
    seed: int = 1,
    *,
    sensitivity: float = ...,
    lab_sensitivity: float = ...,
    height_m: float = ...,
    distance_m: float = ...,
    rate_hz: float = ...,
    ideal: bool = False,
    lab_seed: int = 0,
) -> Tuple[Trial, dict[str, Any]]: ...
def simulate_walk(
    seed: int = 1,
    *,
    strides: int = ...,
    stride_m: float = ...,
    rise_m: float = ...,
    turn_deg: float = ...,
    sensitivity: float = ...,
    lost_impact_mps: Tuple[float, float] = ...,
    acc_bias_mps2: Tuple[float, float, float] = ...,
    gyro_noise_dps: float = ...,
    acc_noise_mps2: float = ...,
    rate_hz: float = ...,
) -> Tuple[Recording, list[dict[str, Any]]]: ...
def calibrate_accel(up: _ArrayLike, down: _ArrayLike, unit: str = "mV") -> dict[str, Any]: ...
def calibrate_gyro(
    gyro: _ArrayLike,
    rate_hz: float,
    angle_deg: float = 90.0,
    *,
    unit: str = "mV",
    nominal_per_dps: Optional[float] = None,
    window: Optional[Tuple[int, int]] = None,
    still: Optional[Sequence[Tuple[int, int]]] = None,
) -> dict[str, Any]: ...
def fit_temperature(temp_c: _ArrayLike, output: _ArrayLike) -> dict[str, Any]: ...
def update_sensor_accel(
    up: _PathLike, down: _PathLike, axis: str, sensor: _SensorLike = None, *, rate_hz: Optional[float] = None
) -> Tuple[Sensor, dict[str, Any]]: ...
def update_sensor_gyro(
    path: _PathLike, angle_deg: float, sensor: _SensorLike = None, *, rate_hz: Optional[float] = None
) -> Tuple[Sensor, dict[str, Any]]: ...
def update_sensor_temperature(path: _PathLike, sensor: _SensorLike = None) -> Tuple[Sensor, dict[str, Any]]: ...
def calibrate_ferraris(
    path: _PathLike,
    sections: _PathLike,
    *,
    format: str = "imucal",
    rate_hz: Optional[float] = None,
    angle_deg: float = -360.0,
    g0: Optional[float] = None,
) -> dict[str, Any]: ...

# The two passes of a study apart, for gaitcal.dask.fit_study (private).
_Plan = Tuple[Optional[float], Optional[float], Optional[float]]

def _study_rows(study: Any) -> Tuple[str, list[dict[str, Any]], list[str], list[int]]: ...
def _study_fit_row(
    row: dict[str, Any], name: str, line: int, rate_hz: Optional[float], options: dict[str, Any]
) -> dict[str, Any]: ...
def _study_plan(rows: Sequence[dict[str, Any]]) -> list[_Plan]: ...
def _study_evaluate_row(
    row: dict[str, Any], rate_hz: Optional[float], plan: _Plan, options: dict[str, Any]
) -> dict[str, Any]: ...
def _study_assemble(
    name: str,
    rates: Sequence[Tuple[Optional[float], Sequence[dict[str, Any]]]],
    options: dict[str, Any],
    strict: bool = True,
) -> StudyReport: ...
