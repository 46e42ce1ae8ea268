//! Parquet and NumPy recordings are read as their CSV is: the shared PyShoe trials written as
//! Parquet (several row groups, Snappy), as a structured `.npy`, a 2-D `.npy` in Fortran order
//! and an `.npz` give the CSV's samples, rate and start bit for bit, read whole and in chunks,
//! and the same strides; a null cell, a text column, a cut-off file and a missing column are
//! named. A CSV over 1 MiB, mapped rather than read, gives what its bytes give.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use gaitcal::recording::{ColumnMap, Format, Recording, RecordingChunks, read_recording};
use gaitcal::strides::{GaitOptions, stream_strides};
use parquet::basic::Compression;
use parquet::data_type::DoubleType;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::parser::parse_message_type;

fn fixture(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/real")
        .join(p)
}

/// A CSV's header and numeric columns (read by `str::parse`).
fn csv_columns(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let names: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let mut cols = vec![Vec::new(); names.len()];
    for l in lines {
        for (c, v) in cols.iter_mut().zip(l.split(',')) {
            c.push(v.parse::<f64>().unwrap());
        }
    }
    (names, cols)
}

/// Writes `cols` as Parquet, `group_rows` rows a row group; `optional` columns may be null
/// where `nulls` says.
fn write_parquet(
    path: &Path,
    names: &[String],
    cols: &[Vec<f64>],
    group_rows: usize,
    null_at: Option<(usize, usize)>,
) {
    let fields: String = names
        .iter()
        .enumerate()
        .map(|(j, n)| {
            let rep = if null_at.is_some_and(|(c, _)| c == j) {
                "optional"
            } else {
                "required"
            };
            format!("{rep} double {n}; ")
        })
        .collect();
    let schema = Arc::new(parse_message_type(&format!("message rec {{ {fields} }}")).unwrap());
    let props = Arc::new(
        WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .build(),
    );
    let file = std::fs::File::create(path).unwrap();
    let mut w = SerializedFileWriter::new(file, schema, props).unwrap();
    let rows = cols[0].len();
    for start in (0..rows).step_by(group_rows) {
        let end = (start + group_rows).min(rows);
        let mut rg = w.next_row_group().unwrap();
        for (j, col) in cols.iter().enumerate() {
            let mut c = rg.next_column().unwrap().unwrap();
            match null_at {
                Some((cj, row)) if cj == j => {
                    let levels: Vec<i16> = (start..end).map(|r| i16::from(r != row)).collect();
                    let values: Vec<f64> =
                        (start..end).filter(|&r| r != row).map(|r| col[r]).collect();
                    c.typed::<DoubleType>()
                        .write_batch(&values, Some(&levels), None)
                        .unwrap();
                }
                _ => {
                    c.typed::<DoubleType>()
                        .write_batch(&col[start..end], None, None)
                        .unwrap();
                }
            }
            c.close().unwrap();
        }
        rg.close().unwrap();
    }
    w.close().unwrap();
}

/// A `.npy` of `descr` and `shape` with `data` after its header.
fn npy_bytes(descr: &str, fortran: bool, shape: &str, data: &[u8]) -> Vec<u8> {
    let mut header = format!(
        "{{'descr': {descr}, 'fortran_order': {}, 'shape': {shape}, }}",
        if fortran { "True" } else { "False" }
    );
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(data);
    out
}

/// The same samples, rate, start and time grid (the name aside).
fn assert_same(a: &Recording, b: &Recording, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}");
    assert_eq!(a.rate_hz().to_bits(), b.rate_hz().to_bits(), "{what}");
    assert_eq!(a.start_s().to_bits(), b.start_s().to_bits(), "{what}");
    assert_eq!(a.gyro(), b.gyro(), "{what}");
    assert_eq!(a.acc(), b.acc(), "{what}");
    assert_eq!(a.time_base(), b.time_base(), "{what}");
}

/// Every chunk's samples, joined.
fn chunked(path: &Path, map: &ColumnMap) -> Recording {
    let mut chunks = RecordingChunks::open(path, map, None).unwrap();
    let (mut gyro, mut acc): ([Vec<f64>; 3], [Vec<f64>; 3]) = Default::default();
    let mut n = 0;
    while let Some(c) = chunks.next_chunk(1500).unwrap() {
        for k in 0..3 {
            gyro[k].extend_from_slice(&c.gyro()[k]);
            acc[k].extend_from_slice(&c.acc()[k]);
        }
        n += 1;
    }
    assert!(n > 3, "{n} chunks");
    Recording::new("joined", chunks.rate_hz().unwrap(), gyro, acc)
        .unwrap()
        .with_start(chunks.start_s())
        .unwrap()
}

#[test]
fn parquet_and_numpy_recordings_read_as_their_csv() {
    let dir = tempfile::tempdir().unwrap();
    let map = ColumnMap::of(Format::Pyshoe);
    let options = GaitOptions::default();
    for trial in ["pyshoe/2017-11-22-11-22-03", "pyshoe/2017-11-27-11-25-12"] {
        let csv = fixture(&format!("{trial}.csv"));
        let (names, cols) = csv_columns(&csv);
        let want = read_recording(&csv, &map, None).unwrap();
        // In chunks the rate is the first chunk's time column's, as for the CSV.
        let want_chunked = chunked(&csv, &map);
        let want_strides = stream_strides(&csv, &map, None, &options, 2000)
            .unwrap()
            .strides;
        let rows = cols[0].len();

        let pq = dir.path().join("rec.parquet");
        write_parquet(&pq, &names, &cols, 2500, None);
        // A structured array of the same columns, and a 2-D array in Fortran order read by
        // position (`#0` is the first column).
        let descr = format!(
            "[{}]",
            names
                .iter()
                .map(|n| format!("('{n}', '<f8')"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        let mut records = Vec::new();
        for r in 0..rows {
            for c in &cols {
                records.extend_from_slice(&c[r].to_le_bytes());
            }
        }
        let structured = dir.path().join("rec.npy");
        std::fs::write(
            &structured,
            npy_bytes(&descr, false, &format!("({rows},)"), &records),
        )
        .unwrap();
        let mut by_column = Vec::new();
        for c in &cols {
            for v in c {
                by_column.extend_from_slice(&v.to_le_bytes());
            }
        }
        let fortran = dir.path().join("array.data");
        std::fs::write(
            &fortran,
            npy_bytes(
                "'<f8'",
                true,
                &format!("({rows}, {})", cols.len()),
                &by_column,
            ),
        )
        .unwrap();
        let mut by_position = ColumnMap::of(Format::Pyshoe);
        for (k, name) in names.iter().enumerate().take(7) {
            let spec = by_position
                .entries
                .iter()
                .find(|(_, s)| &s.column == name)
                .map(|(q, s)| (*q, s.clone()));
            if let Some((q, mut s)) = spec {
                s.column = format!("#{k}");
                by_position.entries.retain(|(p, _)| *p != q);
                by_position.entries.push((q, s));
            }
        }
        // An .npz of one member a column, compressed.
        let npz = dir.path().join("rec.npz");
        let mut zip = zip::ZipWriter::new(std::fs::File::create(&npz).unwrap());
        for (n, c) in names.iter().zip(&cols) {
            let bytes: Vec<u8> = c.iter().flat_map(|v| v.to_le_bytes()).collect();
            zip.start_file(
                format!("{n}.npy"),
                zip::write::SimpleFileOptions::default()
                    .compression_method(zip::CompressionMethod::Deflated),
            )
            .unwrap();
            zip.write_all(&npy_bytes("'<f8'", false, &format!("({rows},)"), &bytes))
                .unwrap();
        }
        zip.finish().unwrap();

        for (path, map) in [
            (&pq, &map),
            (&structured, &map),
            (&fortran, &by_position),
            (&npz, &map),
        ] {
            let what = format!("{trial} as {}", path.display());
            assert_same(&read_recording(path, map, None).unwrap(), &want, &what);
            assert_same(&chunked(path, map), &want_chunked, &what);
            let strides = stream_strides(path, map, None, &options, 2000)
                .unwrap()
                .strides;
            assert_eq!(strides, want_strides, "{what}");
            let at_rate = read_recording(path, map, Some(200.0)).unwrap();
            assert_eq!(at_rate.gyro(), want.gyro(), "{what}");
        }
    }
}

#[test]
fn a_columnar_files_faults_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let csv = fixture("pyshoe/2017-11-22-11-22-03.csv");
    let (names, cols) = csv_columns(&csv);
    let map = ColumnMap::of(Format::Pyshoe);
    let err = |path: &Path| read_recording(path, &map, None).unwrap_err().to_string();

    let nulls = dir.path().join("nulls.parquet");
    write_parquet(&nulls, &names, &cols, 2500, Some((5, 3000)));
    let e = err(&nulls);
    assert!(
        e.contains("column 'gyro_y'") && e.contains("row 3001 is null"),
        "{e}"
    );

    let missing = dir.path().join("missing.parquet");
    write_parquet(&missing, &names[..5], &cols[..5], 2500, None);
    let e = err(&missing);
    assert!(e.contains("missing column 'gyro_y'"), "{e}");

    let cut = dir.path().join("cut.parquet");
    let bytes = std::fs::read(&nulls).unwrap();
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let e = err(&cut);
    assert!(
        e.starts_with(&format!("{}: cannot read it as Parquet", cut.display())),
        "{e}"
    );

    let short = dir.path().join("short.npy");
    std::fs::write(&short, npy_bytes("'<f8'", false, "(100, 11)", &[0u8; 800])).unwrap();
    let e = err(&short);
    assert!(
        e.contains("needs 8928 bytes but the file has") && e.contains("cut off"),
        "{e}"
    );

    let text = dir.path().join("text.npy");
    std::fs::write(&text, npy_bytes("'<U8'", false, "(10, 11)", &[0u8; 3520])).unwrap();
    let e = err(&text);
    assert!(e.contains("the type '<U8'"), "{e}");
}

/// Headers the fuzzer (`fuzz/fuzz_targets/columnar_files.rs`) and a review found: a shape that
/// is not a tuple (`'shape': ),` made the reader slice a string backwards and panic), a shape
/// whose product overflows, and a column count no recording has. Each is an error.
#[test]
fn corrupt_npy_headers_are_errors_not_panics() {
    let dir = tempfile::tempdir().unwrap();
    let map = ColumnMap::of(Format::Pyshoe);
    for (header, says) in [
        ("'<f8'", "'shape': ).(40,)"),
        (
            "[('timestamp_s', '<f8'), ('acc_x', '<f8')]",
            "'shape': ).(40,)",
        ),
        ("'<f8'", "'shape': (18446744073709551615, 7)"),
        ("'<f8'", "'shape': (10, 10000000000)"),
        ("[('a', '<f8'", "'shape': (3,)"),
    ] {
        let text = format!("{{'descr': {header}, 'fortran_order': False, {says}, }}");
        let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
        bytes.extend_from_slice(&(text.len() as u16).to_le_bytes());
        bytes.extend_from_slice(text.as_bytes());
        bytes.extend_from_slice(&[0u8; 640]);
        let path = dir.path().join("bad.npy");
        std::fs::write(&path, &bytes).unwrap();
        let e = read_recording(&path, &map, None).unwrap_err().to_string();
        assert!(e.starts_with(&path.display().to_string()), "{e}");
        assert!(RecordingChunks::open(&path, &map, None).is_err(), "{text}");
    }
}

/// A Parquet footer whose column chunk starts at a negative offset (found by the fuzzer,
/// `fixtures/fuzz/parquet_negative_column_offset.parquet`): the parquet crate asserts on it, so
/// gaitcal checks every chunk against the file first and names the file.
#[test]
fn a_parquet_chunk_outside_the_file_is_an_error_not_a_panic() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/fuzz/parquet_negative_column_offset.parquet");
    // By position, so that the columns are found and read (by name, none is).
    let mut map = ColumnMap::of(Format::Pyshoe);
    for (k, (_, source)) in map.entries.iter_mut().enumerate() {
        source.column = format!("#{k}");
    }
    for rate in [None, Some(200.0)] {
        let e = read_recording(&path, &map, rate).unwrap_err().to_string();
        assert!(
            e.contains("cannot read it as Parquet") && e.contains("outside the file"),
            "{e}"
        );
        assert!(RecordingChunks::open(&path, &map, rate).is_err());
    }
}

/// A CSV recording over 1 MiB, mapped rather than read, is what its bytes are when parsed:
/// the samples with LF or CRLF line ends, the error of a bad cell far into the file, and the
/// refusal of a NUL byte.
#[test]
fn a_mapped_csv_recording_reads_as_its_bytes_parse() {
    let dir = tempfile::tempdir().unwrap();
    let map = ColumnMap::of(Format::Pyshoe);
    let text = std::fs::read_to_string(fixture("pyshoe/2017-11-22-11-22-03.csv")).unwrap();
    let (header, rows) = text.split_once('\n').unwrap();
    let rows: Vec<&str> = rows.lines().collect();
    // Three copies of the trial (over 2 MiB), its time column renumbered at 200 Hz.
    let mut lf = format!("{header}\n");
    for (k, row) in rows.iter().cycle().take(3 * rows.len()).enumerate() {
        let rest = row.split_once(',').unwrap().1;
        lf.push_str(&format!("{:.6},{rest}\n", k as f64 * 0.005));
    }
    assert!(lf.len() > 2 << 20);
    let read = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        let parsed = gaitcal::recording::parse_recording(text.as_bytes(), &p, &map, None);
        (read_recording(&p, &map, None), parsed)
    };
    let (mapped, parsed) = read("lf.csv", &lf);
    let mapped = mapped.unwrap();
    assert_same(&mapped, &parsed.unwrap(), "LF");
    assert_eq!(mapped.len(), 3 * rows.len());
    let (crlf, _) = read("crlf.csv", &lf.replace('\n', "\r\n"));
    assert_same(&crlf.unwrap(), &mapped, "CRLF");
    let bad: String = lf
        .split_inclusive('\n')
        .enumerate()
        .map(|(k, line)| {
            if k == 15_000 {
                line.replacen(',', ",1.2.3", 1)
            } else {
                line.to_string()
            }
        })
        .collect();
    let (mapped, parsed) = read("bad.csv", &bad);
    let (mapped, parsed) = (
        mapped.unwrap_err().to_string(),
        parsed.unwrap_err().to_string(),
    );
    assert_eq!(mapped, parsed);
    assert!(mapped.contains("bad.csv:15001"), "{mapped}");
    let mut nul = lf.into_bytes();
    nul[100] = 0;
    let p = dir.path().join("nul.csv");
    std::fs::write(&p, &nul).unwrap();
    let e = read_recording(&p, &map, None).unwrap_err().to_string();
    assert!(e.contains("binary data (NUL bytes)"), "{e}");
}
