//! The long-recording benchmark (not in CI): writes a simulated six-axis walk of `--samples`
//! samples at 200 Hz as CSV (a 200-stride walk with turns, noise and a pause at each end,
//! repeated), then, on the first `--check` samples of it, checks that the chunked read gives the
//! in-memory path's strides bit for bit. Time and peak memory of the chunked read of the whole
//! file are measured on the command line:
//!
//! ```sh
//! cargo run --release -p gaitcal --example long_recording -- --samples 120000000 --out /tmp/long.csv
//! /usr/bin/time -v target/release/gaitcal strides /tmp/long.csv --format six-axis --rate 200
//! ```
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::io::Write;

use gaitcal::recording::{ColumnMap, Format, read_recording};
use gaitcal::simulate::{WalkConfig, simulate_walk};
use gaitcal::strides::{Gait, GaitOptions, stream_strides};

fn arg(name: &str, default: &str) -> String {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1).cloned())
        .unwrap_or_else(|| default.to_string())
}

fn write_walk(path: &str, samples: usize, config: &WalkConfig) {
    let walk = simulate_walk(config, 11).unwrap();
    let (g, a) = (walk.recording.gyro(), walk.recording.acc());
    let rows: Vec<String> = (0..walk.recording.len())
        .map(|i| {
            format!(
                "{:.4},{:.4},{:.4},{:.5},{:.5},{:.5}\n",
                g[0][i].to_degrees(),
                g[1][i].to_degrees(),
                g[2][i].to_degrees(),
                a[0][i],
                a[1][i],
                a[2][i]
            )
        })
        .collect();
    let mut f = std::io::BufWriter::with_capacity(1 << 22, std::fs::File::create(path).unwrap());
    f.write_all(b"gyro_x_dps,gyro_y_dps,gyro_z_dps,acc_x_mps2,acc_y_mps2,acc_z_mps2\n")
        .unwrap();
    for k in 0..samples {
        f.write_all(rows[k % rows.len()].as_bytes()).unwrap();
    }
}

fn main() {
    let samples: usize = arg("--samples", "120000000").parse().unwrap();
    let check: usize = arg("--check", "2000000").parse().unwrap();
    let out = arg("--out", "/tmp/gaitcal-long.csv");
    let config = WalkConfig {
        strides: 200,
        turn_deg: 2.0,
        gyro_noise_dps: 0.4,
        acc_noise_mps2: 0.03,
        ..WalkConfig::default()
    };
    // The shorter one: chunked (2^16 samples a chunk) against in memory.
    let short = format!("{out}.short.csv");
    write_walk(&short, check.min(samples), &config);
    let map = ColumnMap::of(Format::Gaitcal);
    let options = GaitOptions::default();
    let t = std::time::Instant::now();
    let rec = read_recording(std::path::Path::new(&short), &map, Some(200.0)).unwrap();
    let whole = Gait::new(&rec, &options).unwrap().reconstruct(1.0).unwrap();
    let in_memory_s = t.elapsed().as_secs_f64();
    let t = std::time::Instant::now();
    let streamed = stream_strides(
        std::path::Path::new(&short),
        &map,
        Some(200.0),
        &options,
        1 << 16,
    )
    .unwrap();
    let streamed_s = t.elapsed().as_secs_f64();
    assert_eq!(
        streamed.strides, whole.strides,
        "the chunked strides differ"
    );
    println!(
        "{} samples: {} strides, the same bit for bit in memory ({in_memory_s:.1} s) and in {} \
         chunks of 65,536 ({streamed_s:.1} s)",
        rec.len(),
        whole.strides.len(),
        streamed.chunks
    );
    std::fs::remove_file(&short).unwrap();
    let t = std::time::Instant::now();
    write_walk(&out, samples, &config);
    println!(
        "wrote {out}: {samples} samples, {:.2} GB, in {:.0} s",
        std::fs::metadata(&out).unwrap().len() as f64 / 1e9,
        t.elapsed().as_secs_f64()
    );
}
