//! The schema tags of every file and report gaitcal writes, in one place (`docs/formats.md`).
//! A tag changes only with an incompatible change of its document.

/// The sensor file.
pub const SENSOR: &str = "gaitcal.sensor.v1";
/// A six-axis IMU's calibration (`gaitcal calibrate ferraris`).
pub const IMU6: &str = "gaitcal.imu6.v1";
/// A six-axis IMU's calibration file with its optional parts: the Ferraris calibration (a v1
/// document) and the in-use sensitivity of a study (`gaitcal fit --study --write-sensor`).
pub const IMU6_V2: &str = "gaitcal.imu6.v2";
/// The in-use fit of a study of six-axis recordings (`gaitcal fit --study`).
pub const STUDY_FIT: &str = "gaitcal.study-fit.v1";
/// The in-use fit of trials.
pub const FIT: &str = "gaitcal.fit.v1";
/// One trial's trajectory (`gaitcal track`).
pub const TRACK: &str = "gaitcal.track.v1";
/// A stair climb, from a trial or (with its 3-D and sagittal totals) from a recording.
pub const STAIRS: &str = "gaitcal.stairs.v1";
/// The in-use fit of a six-axis recording.
pub const RECORDING_FIT: &str = "gaitcal.recording-fit.v1";
/// The in-use fit of a six-axis recording at several rates (`gaitcal fit REC --rates`).
pub const RECORDING_RATES: &str = "gaitcal.recording-rates.v1";
/// The strides of a recording read in chunks (`gaitcal strides REC --stream`).
pub const STREAMED_STRIDES: &str = "gaitcal.streamed-strides.v2";
/// The truth of a simulated session (`gaitcal simulate`).
pub const TRUTH: &str = "gaitcal.truth.v1";
/// A recording's strides against a reference's footfalls (`gaitcal compare --json`).
pub const COMPARE: &str = "gaitcal.compare.v1";
/// A recording's path sample by sample (`gaitcal trajectory --json`).
pub const TRAJECTORY: &str = "gaitcal.trajectory.v1";
