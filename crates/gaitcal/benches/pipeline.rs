//! Criterion benches of the pipeline at 1000/500/200/100 Hz on simulated 5 s trials and a
//! simulated 20-stride six-axis walk, and of the six-axis pipeline from a real recording's
//! CSV, with throughput in samples/s:
//! `cargo bench -p gaitcal --bench pipeline`.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use gaitcal::filter::{Padding, butter_lowpass, decimate, decimation_factor, filtfilt};
use gaitcal::fit::{FitOptions, Target, fit};
use gaitcal::simulate::{SimSensor, StepUpConfig, lab_sensor_file, simulate_stepups};
use gaitcal::strapdown::{Strapdown, StrapdownOptions};
use gaitcal::trial::Trial;
use gaitcal::trial::{PrepareOptions, PreparedTrial};

const RATES: [f64; 4] = [1000.0, 500.0, 200.0, 100.0];

/// Six 5 s step-ups at 1 kHz (1.8 s rest, 1.4 s movement, 1.8 s rest), true S = 0.64.
fn trials() -> (Vec<Trial>, gaitcal::sensor::SensorFile) {
    let mut config = StepUpConfig {
        rest_before_s: (1.8, 1.8),
        rest_after_s: (1.8, 1.8),
        ..StepUpConfig::default()
    };
    config.style.movement_s = (1.4, 1.4);
    let sensor = SimSensor {
        gyro_sensitivity_mv_per_dps: 0.64,
        ..SimSensor::default()
    };
    let sims = simulate_stepups(&config, &sensor, 6, 1).unwrap();
    (
        sims.into_iter().map(|s| s.trial).collect(),
        lab_sensor_file(&sensor, 0.68, 1).unwrap(),
    )
}

/// The whole 5 s of one trial, prepared at `rate`, as one strapdown window.
fn whole_trial_strapdown(
    trial: &Trial,
    file: &gaitcal::sensor::SensorFile,
    rate: f64,
) -> Strapdown {
    let p = PreparedTrial::new(trial, file, Some(rate), &PrepareOptions::default()).unwrap();
    Strapdown::new(
        &p.gyro_rate,
        &p.fx_mps2,
        &p.fz_mps2,
        p.rate_hz,
        p.theta0_rad,
        StrapdownOptions::default(),
    )
    .unwrap()
}

fn strapdown(c: &mut Criterion) {
    let (trials, file) = trials();
    let mut g = c.benchmark_group("strapdown");
    for rate in RATES {
        let sd = whole_trial_strapdown(&trials[0], &file, rate);
        g.throughput(Throughput::Elements(sd.len() as u64));
        g.bench_with_input(
            BenchmarkId::new("displacement_fused", rate),
            &sd,
            |b, sd| b.iter(|| black_box(sd.displacement(black_box(0.64)))),
        );
        g.bench_with_input(
            BenchmarkId::new("displacement_reference", rate),
            &sd,
            |b, sd| b.iter(|| black_box(sd.displacement_reference(black_box(0.64)))),
        );
        g.bench_with_input(BenchmarkId::new("trajectory", rate), &sd, |b, sd| {
            b.iter(|| black_box(sd.trajectory(black_box(0.64))))
        });
    }
    g.finish();
}

fn filtering(c: &mut Criterion) {
    let (trials, _) = trials();
    let raw = &trials[0].gyro().values;
    let mut g = c.benchmark_group("filtfilt");
    for rate in RATES {
        let x = decimate(raw, decimation_factor(1000.0, rate).unwrap()).unwrap();
        let coeffs = butter_lowpass(15.0, rate).unwrap();
        g.throughput(Throughput::Elements(x.len() as u64));
        g.bench_with_input(BenchmarkId::from_parameter(rate), &x, |b, x| {
            b.iter(|| black_box(filtfilt(black_box(x), &coeffs, Padding::Scipy).unwrap()))
        });
    }
    g.finish();
    let mut g = c.benchmark_group("decimate");
    g.throughput(Throughput::Elements(raw.len() as u64));
    for rate in RATES {
        let q = decimation_factor(1000.0, rate).unwrap();
        g.bench_with_input(BenchmarkId::from_parameter(rate), &q, |b, &q| {
            b.iter(|| black_box(decimate(black_box(raw), q).unwrap()))
        });
    }
    g.finish();
}

fn in_use_fit(c: &mut Criterion) {
    let (trials, file) = trials();
    let samples: u64 = trials.iter().map(|t| t.len() as u64).sum();
    let mut g = c.benchmark_group("fit_six_trials");
    g.throughput(Throughput::Elements(samples));
    for rate in RATES {
        for (label, jobs) in [("1 thread", Some(1)), ("all cores", None)] {
            let options = FitOptions {
                target: Some(Target::Height(0.202)),
                rates_hz: vec![rate],
                jobs,
                ..FitOptions::default()
            };
            g.bench_with_input(BenchmarkId::new(label, rate), &options, |b, o| {
                b.iter(|| black_box(fit(&trials, &file, o).unwrap()))
            });
        }
    }
    g.finish();
}

/// The six-axis stride pipeline on a simulated 20-stride walk (27 s): the preparation (stance
/// detection by SHOE, offset, anchors), the strides' models, and the in-use fit over one
/// target a stride.
fn stride_pipeline(c: &mut Criterion) {
    use gaitcal::simulate::{WalkConfig, simulate_walk};
    use gaitcal::strides::{Gait, GaitOptions, Method, fit_recording};
    let mut g = c.benchmark_group("six_axis_walk");
    for rate in RATES {
        let config = WalkConfig {
            rate_hz: rate,
            strides: 20,
            turn_deg: 3.0,
            gyro_noise_dps: 0.3,
            acc_noise_mps2: 0.02,
            ..WalkConfig::default()
        };
        let walk = simulate_walk(&config, 1).unwrap();
        let options = GaitOptions::default();
        g.throughput(Throughput::Elements(walk.recording.len() as u64));
        g.bench_with_input(BenchmarkId::new("prepare", rate), &walk, |b, w| {
            b.iter(|| black_box(Gait::new(black_box(&w.recording), &options).unwrap()))
        });
        let gait = Gait::new(&walk.recording, &options).unwrap();
        g.bench_with_input(BenchmarkId::new("strides", rate), &gait, |b, gait| {
            b.iter(|| black_box(gait.strides(Method::Spatial).unwrap()))
        });
        g.bench_with_input(BenchmarkId::new("fit", rate), &gait, |b, gait| {
            b.iter(|| {
                black_box(fit_recording(gait, &walk.strides, Method::Spatial, (0.8, 1.2)).unwrap())
            })
        });
    }
    g.finish();
}

/// What users run on real data, from the CSV's bytes: the shipped PyShoe trial (6,490 samples
/// at 200 Hz) repeated 20 times with its time column renumbered (129,800 samples, 17 MB), read
/// (`parse_recording`), prepared (`Gait::new`) and reconstructed at S = 1, each step and the
/// three together, in samples a second.
fn csv_pipeline(c: &mut Criterion) {
    use gaitcal::recording::{ColumnMap, Format, parse_recording};
    use gaitcal::strides::{Gait, GaitOptions};
    use std::path::Path;
    let trial = include_str!("../../../fixtures/real/pyshoe/2017-11-22-11-22-03.csv");
    let mut rows = trial.lines();
    let mut text = format!("{}\n", rows.next().unwrap());
    let rows: Vec<&str> = rows.collect();
    let mut n = 0u32;
    for _ in 0..20 {
        for row in &rows {
            let (_, rest) = row.split_once(',').unwrap();
            n += 1;
            text += &format!("{:.6},{rest}\n", f64::from(n) * 0.005);
        }
    }
    let bytes = text.into_bytes();
    let (path, map, options) = (
        Path::new("pyshoe.csv"),
        ColumnMap::of(Format::Pyshoe),
        GaitOptions::default(),
    );
    let mut g = c.benchmark_group("csv_pipeline");
    g.sample_size(10);
    g.throughput(Throughput::Elements(u64::from(n)));
    g.bench_function("read", |b| {
        b.iter(|| black_box(parse_recording(black_box(&bytes), path, &map, None).unwrap()))
    });
    let rec = parse_recording(&bytes, path, &map, None).unwrap();
    g.bench_function("prepare", |b| {
        b.iter(|| black_box(Gait::new(&rec, &options).unwrap()))
    });
    let gait = Gait::new(&rec, &options).unwrap();
    g.bench_function("reconstruct", |b| {
        b.iter(|| black_box(gait.reconstruct(1.0).unwrap()))
    });
    g.bench_function("all", |b| {
        b.iter(|| {
            let rec = parse_recording(black_box(&bytes), path, &map, None).unwrap();
            black_box(Gait::new(&rec, &options).unwrap().reconstruct(1.0).unwrap())
        })
    });
    g.finish();
}

criterion_group!(
    benches,
    strapdown,
    filtering,
    in_use_fit,
    stride_pipeline,
    csv_pipeline
);
criterion_main!(benches);
