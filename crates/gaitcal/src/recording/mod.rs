//! Six-axis recordings: three gyroscope and three accelerometer axes in a
//! right-handed sensor frame, x forward, y left, z up (gaitmap's foot sensor frame), in
//! physical units. The sagittal (2-D) method uses −gyro_y, acc_x and acc_z
//! ([`Recording::sagittal`]); the 3-D strapdown uses all six.
//!
//! Files are read through a [`ColumnMap`]: which column holds which quantity, in which unit,
//! with which sign or scale. Three are built in ([`Format`]): the project's schema
//! (`gyro_x_dps` ... `acc_z_mps2`, `time_s`), gaitmap's two-row header (`left_sensor` /
//! `right_sensor`), and imucal's session files; `--map gyro_y=gyr_y:dps:-1` style entries
//! describe any other CSV.

use std::sync::Arc;

use crate::error::{Error, Num, Result, ensure_positive, ensure_six_axis, ensure_six_axis_shape};
use crate::io::time::TimeBase;
use crate::trial::{Channel, Trial};
use crate::units::Unit;

mod chunks;
mod columnar;
mod columns;
mod parse;

pub use parse::parse_recording;
pub(crate) use parse::{
    ColumnPlan, assemble, at_rate, check_rate_agrees, parse_columns, plan_columns,
};

pub use crate::io::csv::suggest_format;
pub(crate) use chunks::changed_while_reading;
pub use chunks::{FileStamp, RecordingChunks};
pub use columns::{ColumnMap, ColumnSource, Foot, Format, Quantity, RecordingSource, TimeUnit};

pub use crate::units::{MAX_ACC_MPS2, MAX_GYRO_RADPS};
/// The sampling rates a foot IMU records at, at most and at least (Hz): below 10 Hz no stride
/// is resolved (a time column in ms read as s gives 0.2 Hz).
pub const MIN_RATE_HZ: f64 = 10.0;
/// See [`MIN_RATE_HZ`].
pub const MAX_RATE_HZ: f64 = 20_000.0;

/// Reads a six-axis recording. `rate_hz` replaces (or supplies) the time column. A Parquet,
/// NumPy `.npy` or `.npz` file (known by its first bytes, whatever its name) is read by its
/// columns (`recording::columnar`) with the same map; any other is CSV text.
pub fn read_recording(
    path: &std::path::Path,
    map: &ColumnMap,
    rate_hz: Option<f64>,
) -> Result<Recording> {
    let read = match columnar::Columnar::of_file(path) {
        Some(kind) => columnar::read_columnar(path, kind, map, rate_hz),
        None => crate::io::read_input_mapped(path).and_then(|bytes| {
            parse_recording(&bytes, path, map, rate_hz).map_err(|e| with_format_named(e, &bytes))
        }),
    };
    let mut recording = read.map_err(|e| e.in_file(path))?;
    recording.path = Some(path.to_path_buf());
    Ok(recording)
}

/// A header that lacks a column the map asks for, with the format the header looks like, when
/// it looks like one: the format given (or the default) is the wrong one.
pub(crate) fn with_format_named(e: Error, head: &[u8]) -> Error {
    match e {
        Error::Parse { location, message }
            if location.line == Some(1) && message.starts_with("missing column") =>
        {
            let head = String::from_utf8_lossy(&head[..head.len().min(4096)]);
            let message = match suggest_format(&head) {
                Some(f) => format!(
                    "{message}; the header looks like {f}'s: give {}",
                    crate::hint::Hint::Format.with(f)
                ),
                None => message,
            };
            Error::Parse { location, message }
        }
        other => other,
    }
}

/// A six-axis recording in SI units: gyroscope in rad/s, accelerometer in m/s².
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    name: String,
    /// The file it was read from; None for arrays.
    path: Option<std::path::PathBuf>,
    rate_hz: f64,
    start_s: f64,
    gyro: [Vec<f64>; 3],
    /// Shared with the gait prepared from it ([`crate::strides::Gait`]), which integrates the
    /// accelerometer as recorded: one copy of it in memory, not two.
    acc: Arc<[Vec<f64>; 3]>,
    time_base: Option<TimeBase>,
    /// What reading the file found worth saying (a last line cut off).
    read_warning: Option<String>,
}

impl Recording {
    /// A recording from arrays already in rad/s and m/s².
    pub fn new(
        name: impl Into<String>,
        rate_hz: f64,
        gyro_radps: [Vec<f64>; 3],
        acc_mps2: [Vec<f64>; 3],
    ) -> Result<Self> {
        ensure_positive("sampling rate (Hz)", rate_hz)?;
        let (gyro, acc) = (
            [&gyro_radps[0][..], &gyro_radps[1], &gyro_radps[2]],
            [&acc_mps2[0][..], &acc_mps2[1], &acc_mps2[2]],
        );
        // Every sample finite and within range, in one pass that vectorises (`|x| ≤ limit` is
        // false for NaN and ±∞); only a recording that fails it is searched for its first
        // fault, in the order the checks name faults.
        let within = |v: &[f64], limit: f64| v.iter().fold(true, |ok, x| ok & (x.abs() <= limit));
        if gyro.iter().all(|v| within(v, MAX_GYRO_RADPS))
            && acc.iter().all(|v| within(v, MAX_ACC_MPS2))
        {
            ensure_six_axis_shape("recording", gyro, acc)?;
        } else {
            ensure_six_axis("recording", gyro, acc)?;
            // The range a file's cells are held to, for samples from any front end: a sample
            // of 1e300 (or a wrong unit) is named, never a NaN or a kilometre in every total.
            for (what, data, limit, unit) in [
                ("gyroscope", &gyro_radps, MAX_GYRO_RADPS, "rad/s"),
                ("accelerometer", &acc_mps2, MAX_ACC_MPS2, "m/s²"),
            ] {
                for (axis, v) in ["x", "y", "z"].iter().zip(data) {
                    if let Some(k) = v.iter().position(|x| x.abs() > limit) {
                        return Err(Error::invalid(format!(
                            "the {what} {axis} reads {:.4e} {unit} at sample {k}, beyond any \
                             body-worn IMU's range (±{limit:.0} {unit}): a corrupt sample, or \
                             the wrong unit (the gyroscope in rad/s, the accelerometer in m/s²)",
                            v[k]
                        )));
                    }
                }
            }
        }
        Ok(Self {
            name: name.into(),
            path: None,
            rate_hz,
            start_s: 0.0,
            gyro: gyro_radps,
            acc: Arc::new(acc_mps2),
            time_base: None,
            read_warning: None,
        })
    }

    /// The same recording with its first sample at `start_s` (s): the clock its targets and
    /// events are given in (a file's time column starts where the logger's clock stood).
    pub fn with_start(mut self, start_s: f64) -> Result<Self> {
        if !start_s.is_finite() {
            return Err(Error::invalid(format!(
                "the start time must be a finite number of seconds, not {start_s}",
                start_s = Num(start_s)
            )));
        }
        self.start_s = start_s;
        Ok(self)
    }

    /// The file it was read from; None for a recording made from arrays.
    pub fn path(&self) -> Option<&std::path::Path> {
        self.path.as_deref()
    }

    /// An error about this recording's content: located in its file when it was read from one,
    /// else prefixed with its name.
    pub(crate) fn content_error(&self, message: String) -> Error {
        match &self.path {
            Some(p) => Error::invalid_in(p, message),
            None => Error::invalid(format!("{}: {message}", self.name)),
        }
    }

    /// The recording's name (its path when read from a file).
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The sampling rate (Hz).
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }
    /// The time of the first sample (s).
    pub fn start_s(&self) -> f64 {
        self.start_s
    }
    /// The grid fitted to the file's time column (None when the rate was given).
    pub fn time_base(&self) -> Option<&TimeBase> {
        self.time_base.as_ref()
    }
    /// What reading the file found worth saying: a last line cut off while it was written,
    /// which is left out.
    pub fn read_warning(&self) -> Option<&str> {
        self.read_warning.as_deref()
    }
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.gyro[0].len()
    }
    /// Always false: a recording has at least two samples.
    pub fn is_empty(&self) -> bool {
        self.gyro[0].is_empty()
    }
    /// Gyroscope x, y, z (rad/s).
    pub fn gyro(&self) -> &[Vec<f64>; 3] {
        &self.gyro
    }
    /// Accelerometer x, y, z (m/s²).
    pub fn acc(&self) -> &[Vec<f64>; 3] {
        &self.acc
    }
    /// The accelerometer, shared: a gait prepared without a low-pass keeps it as it is.
    pub(crate) fn acc_shared(&self) -> &Arc<[Vec<f64>; 3]> {
        &self.acc
    }

    /// The sagittal trial the paper's method uses: toe-up rate −gyro_y (rad/s), acc_x, acc_z.
    pub fn sagittal(&self) -> Result<Trial> {
        let mut t = Trial::new(
            self.name.clone(),
            self.rate_hz,
            Channel::new(Unit::RadPerSec, self.gyro[1].iter().map(|v| -v).collect()),
            Channel::new(Unit::MetersPerSec2, self.acc[0].clone()),
            Channel::new(Unit::MetersPerSec2, self.acc[2].clone()),
            None,
        )?;
        t = t.with_start_s(self.start_s);
        Ok(t)
    }

    /// The recording as an IMU at about `rate_hz` would have given it: every channel low-passed
    /// (the zero-phase second-order Butterworth at 0.4 × the new rate, as a digital IMU's own
    /// anti-alias filter cuts below its Nyquist frequency), then every q-th sample kept,
    /// q = round(rate / rate_hz). The new rate is `rate_hz()/q`; a factor that misses `rate_hz`
    /// by more than 5 % is refused, as is q < 1.
    pub fn decimated(&self, rate_hz: f64) -> Result<Self> {
        ensure_positive("rate (Hz)", rate_hz)?;
        let q = (self.rate_hz / rate_hz).round();
        if q < 1.0 || (self.rate_hz / q / rate_hz - 1.0).abs() > 0.05 {
            return Err(self.content_error(format!(
                "{rate_hz} Hz is not reached from {} Hz by keeping every q-th sample (within 5 %)",
                Num(self.rate_hz),
                rate_hz = Num(rate_hz)
            )));
        }
        let q = q as usize;
        if q == 1 {
            return Ok(self.clone());
        }
        let rate = self.rate_hz / q as f64;
        let c = crate::filter::butter_lowpass(0.4 * rate, self.rate_hz)?;
        let pass = |x: &[Vec<f64>; 3]| -> Result<[Vec<f64>; 3]> {
            let f = crate::filter::filtfilt_many(
                [&x[0], &x[1], &x[2]],
                &c,
                crate::filter::Padding::Scipy,
            )?;
            Ok(f.map(|v| v.into_iter().step_by(q).collect()))
        };
        Ok(Self {
            name: self.name.clone(),
            path: self.path.clone(),
            rate_hz: rate,
            start_s: self.start_s,
            gyro: pass(&self.gyro)?,
            acc: Arc::new(pass(&self.acc)?),
            time_base: None,
            read_warning: None,
        })
    }

    /// The same recording (name, rate, start, time stamps) with other samples of its length.
    pub(crate) fn with_samples(&self, gyro: [Vec<f64>; 3], acc: [Vec<f64>; 3]) -> Self {
        let mut r = self.clone();
        (r.gyro, r.acc) = (gyro, Arc::new(acc));
        r
    }

    /// The same recording with the gyroscope multiplied by `factor` per axis: a drifted
    /// sensitivity with a known truth.
    pub fn with_gyro_scaled(&self, factor: [f64; 3]) -> Self {
        let mut r = self.clone();
        for (axis, k) in r.gyro.iter_mut().zip(factor) {
            axis.iter_mut().for_each(|v| *v *= k);
        }
        r
    }

    /// The same recording with the accelerometer corrected by per-axis offset and gain:
    /// `f = gain·(f_recorded − offset)`.
    pub fn with_acc_corrected(&self, offset: [f64; 3], gain: [f64; 3]) -> Self {
        let mut r = self.clone();
        for ((axis, o), k) in Arc::make_mut(&mut r.acc).iter_mut().zip(offset).zip(gain) {
            axis.iter_mut().for_each(|v| *v = k * (*v - o));
        }
        r
    }

    /// The time (s) of sample `i`.
    pub fn time_s(&self, i: usize) -> f64 {
        self.start_s + i as f64 / self.rate_hz
    }

    /// The samples, gyroscope then accelerometer, taken out of the recording.
    pub(crate) fn into_samples(self) -> ([Vec<f64>; 3], [Vec<f64>; 3]) {
        (self.gyro, Arc::unwrap_or_clone(self.acc))
    }

    /// The recording less its first sample (a chunk's overlap with the one before).
    fn without_first_sample(mut self) -> Self {
        for axis in self
            .gyro
            .iter_mut()
            .chain(Arc::make_mut(&mut self.acc).iter_mut())
        {
            axis.remove(0);
        }
        self
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::units::STANDARD_GRAVITY;

    #[test]
    fn specs_parse_and_reject() {
        let mut m = ColumnMap {
            header_rows: 1,
            entries: Vec::new(),
        };
        m.set("gyro_y=gyr_y:dps:-1").unwrap();
        assert_eq!(m.entries[0].1.scale, -1.0);
        m.set("gyro_y=other:radps").unwrap();
        assert_eq!(m.entries.len(), 1);
        assert_eq!(m.entries[0].1.column, "other");
        m.set("time=n:samples").unwrap();
        for bad in [
            "gyro_q=a:dps",
            "gyro_x",
            "gyro_x=:dps",
            "gyro_x=a",
            "gyro_x=a:mV",
            "acc_x=a:dps",
            "gyro_x=a:dps:0",
            "gyro_x=a:dps:x",
            "time=t:h",
            "acc_x=a:g:1:2",
        ] {
            assert!(m.clone().set(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn reads_gaitmap_two_row_headers_and_the_project_schema() {
        let text = ",left_sensor,left_sensor,left_sensor,left_sensor,left_sensor,left_sensor,right_sensor\n,acc_x,acc_y,acc_z,gyr_x,gyr_y,gyr_z,acc_x\n0.0,1,2,9.8,10,20,30,5\n0.005,1,2,9.8,10,20,30,5\n0.01,1,2,9.8,10,20,30,5\n";
        let r = parse_recording(
            text.as_bytes(),
            Path::new("g.csv"),
            &ColumnMap::of(Format::Gaitmap(Foot::Left)),
            None,
        )
        .unwrap();
        assert!((r.rate_hz() - 200.0).abs() < 1e-9);
        assert!((r.gyro()[1][0] - 20f64.to_radians()).abs() < 1e-15);
        assert_eq!(r.acc()[2][0], 9.8);
        let t = r.sagittal().unwrap();
        assert!(
            (t.gyro().values[0] + 20f64.to_radians()).abs() < 1e-15,
            "toe-up is -gyro_y"
        );
        let e = parse_recording(
            text.as_bytes(),
            Path::new("g.csv"),
            &ColumnMap::of(Format::Gaitmap(Foot::Right)),
            None,
        )
        .unwrap_err();
        assert!(e.to_string().contains("right_sensor/gyr_x"), "{e}");
        let counted = text
            .replace("0.005,", "1,")
            .replace("0.01,", "2,")
            .replace("0.0,", "0,");
        let e = parse_recording(
            counted.as_bytes(),
            Path::new("g.csv"),
            &ColumnMap::of(Format::Gaitmap(Foot::Left)),
            None,
        )
        .unwrap_err();
        assert!(e.to_string().contains("counts samples"), "{e}");
        assert!(
            parse_recording(
                counted.as_bytes(),
                Path::new("g.csv"),
                &ColumnMap::of(Format::Gaitmap(Foot::Left)),
                Some(204.8)
            )
            .is_ok()
        );
        let own = "time_s,gyro_x_dps,gyro_y_dps,gyro_z_dps,acc_x_g,acc_y_g,acc_z_g\n0,1,2,3,0,0,1\n0.01,1,2,3,0,0,1\n";
        let r = parse_recording(
            own.as_bytes(),
            Path::new("o.csv"),
            &ColumnMap::of(Format::Gaitcal),
            None,
        )
        .unwrap();
        assert!((r.acc()[2][1] - STANDARD_GRAVITY).abs() < 1e-12);
        let e = parse_recording(
            b"time_s,gyro_x_dps\n0,1\n",
            Path::new("o.csv"),
            &ColumnMap::of(Format::Gaitcal),
            None,
        )
        .unwrap_err();
        assert!(e.to_string().contains("missing column"), "{e}");
    }

    #[test]
    fn bad_arrays_are_errors() {
        let v = || vec![0.0; 3];
        assert!(Recording::new("r", 100.0, [v(), v(), v()], [v(), v(), vec![0.0; 2]]).is_err());
        assert!(
            Recording::new("r", 100.0, [v(), v(), vec![f64::NAN; 3]], [v(), v(), v()]).is_err()
        );
        assert!(Recording::new("r", 0.0, [v(), v(), v()], [v(), v(), v()]).is_err());
        assert!(
            Recording::new(
                "r",
                100.0,
                [vec![0.0], vec![0.0], vec![0.0]],
                [vec![0.0], vec![0.0], vec![0.0]]
            )
            .is_err()
        );
    }
}
