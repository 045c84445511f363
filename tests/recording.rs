//! Reading recordings from C3D files and CSV tables (`nearimpact-recording`), and the
//! service's answer to what they cannot read.
//!
//! Expectations come from outside the code under test: the C3D reference sample files and
//! what their README says (with counts given by the Python `c3d` package's reader), files
//! written by the Python `c3d` package (`tests/fixtures/c3d/make_fixtures.py`) or laid out
//! from the specification (`tests/support/c3d_writer.rs`), with coordinates from a formula
//! the test computes itself.

#[path = "support/c3d_writer.rs"]
mod c3d_writer;

use c3d_writer::{coordinate, grid, write, Proc, Spec, Value};
use nearimpact::ApiError;
use nearimpact_recording::c3d::{read_c3d, C3dFile, C3dOptions, Markers, Processor, Storage};
use nearimpact_recording::csv::{read_csv, CsvOptions};
use nearimpact_recording::{
    Dimensions, Hub, LengthUnit, Part, Point, Recording, RecordingError, Residuals, UnitsSource,
};
use proptest::prelude::*;

fn fixture(name: &str) -> Vec<u8> {
    let path = format!("{}/tests/fixtures/c3d/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read(&path).unwrap_or_else(|e| panic!("read {path}: {e}"))
}

fn open(bytes: &[u8]) -> C3dFile<'_> {
    C3dFile::open(bytes, 200_000).expect("the file opens")
}

/// Every stored point of a file, in metres: `[column][frame]`.
fn all_points(file: &C3dFile<'_>) -> Vec<Vec<Option<Point>>> {
    let columns: Vec<usize> = (0..file.info().points_per_frame).collect();
    file.points_m(&columns, LengthUnit::Millimetre, Residuals::Spec)
        .expect("the points read")
}

fn markers(hands: &[&str], head: &[&str], hub: Option<&[&str]>) -> Markers {
    let owned = |l: &[&str]| l.iter().map(|s| s.to_string()).collect();
    Markers {
        hands: owned(hands),
        head: owned(head),
        hub: hub.map(owned),
    }
}

/// `coordinate(m, f)` in metres from mm.
fn metres(m: usize, f: usize) -> Point {
    coordinate(m, f).map(|c| f64::from(c) * 1e-3)
}

fn assert_close(a: Point, b: Point, tolerance: f64) {
    for (x, y) in a.iter().zip(b) {
        assert!((x - y).abs() <= tolerance, "{a:?} against {b:?}");
    }
}

fn invalid_count(points: &[Vec<Option<Point>>]) -> usize {
    points.iter().flatten().filter(|p| p.is_none()).count()
}

// ---------------------------------------------------------------------------------------
// The C3D reference sample files (tests/fixtures/c3d/README.md)
// ---------------------------------------------------------------------------------------

#[test]
fn sample_01_has_floating_point_points_48_labels_at_50_hz_in_mm() {
    let bytes = fixture("sample_01_Eb015pr.c3d");
    let file = open(&bytes);
    let info = file.info();
    assert_eq!(info.processor, Processor::Intel);
    assert!(matches!(info.storage, Storage::Float { .. }));
    assert_eq!(info.labels.len(), 48);
    // POINT:LABELS names 48 markers; the data stores the first 26 (POINT:USED).
    assert_eq!(info.points_per_frame, 26);
    assert_eq!(info.rate_hz, 50.0);
    assert_eq!(info.units.as_deref(), Some("mm"));
    assert_eq!(info.frames, 450);
    assert_eq!(&info.labels[..3], ["RFT1", "RFT2", "RFT3"]);
    let points = all_points(&file);
    // The count of invalid points and the first frame's coordinates as the Python `c3d`
    // package's reader gives them.
    assert_eq!(invalid_count(&points), 226);
    assert_close(
        points[0][0].expect("valid"),
        [0.248_583_34, 0.226_833_34, 0.037_416_668],
        1e-8, // as printed, to 8 digits in mm
    );
    // Its header events (the file has no EVENT group).
    let times: Vec<f64> = info.events.iter().map(|e| e.time_s).collect();
    assert_eq!(times.len(), 3);
    for (t, expected) in times.iter().zip([2.72, 5.40, 7.32]) {
        assert!((t - expected).abs() < 1e-6, "{times:?}");
    }
}

#[test]
fn sample_02_integer_and_real_files_agree_within_the_integer_scale() {
    let int_bytes = fixture("sample_02_pc_int.c3d");
    let real_bytes = fixture("sample_02_pc_real.c3d");
    let (int, real) = (open(&int_bytes), open(&real_bytes));
    let scale = match int.info().storage {
        Storage::Integer { scale } => scale,
        other => panic!("pc_int stores {other:?}"),
    };
    assert!(matches!(real.info().storage, Storage::Float { .. }));
    for info in [int.info(), real.info()] {
        assert_eq!(info.labels.len(), 75);
        assert_eq!(info.points_per_frame, 36);
        assert_eq!(info.rate_hz, 50.0);
        assert_eq!(info.units.as_deref(), Some("mm"));
        assert_eq!(info.frames, 89);
    }
    let (a, b) = (all_points(&int), all_points(&real));
    assert_eq!(invalid_count(&a), 228);
    let mut compared = 0;
    for (column_a, column_b) in a.iter().zip(&b) {
        for (p, q) in column_a.iter().zip(column_b) {
            assert_eq!(p.is_some(), q.is_some(), "validity differs");
            if let (Some(p), Some(q)) = (p, q) {
                assert_close(*p, *q, scale * 1e-3);
                compared += 1;
            }
        }
    }
    assert_eq!(compared, 36 * 89 - 228);
}

#[test]
fn short_c3d_has_49_points_at_60_hz_and_its_events_from_0_57_to_2_47_s() {
    let bytes = fixture("short.c3d");
    let file = open(&bytes);
    let info = file.info();
    assert_eq!(info.points_per_frame, 49);
    assert_eq!(info.labels.len(), 49);
    assert_eq!(info.rate_hz, 60.0);
    assert_eq!(info.frames, 151);
    assert_eq!(invalid_count(&all_points(&file)), 1208);
    let mut times: Vec<f64> = info.events.iter().map(|e| e.time_s).collect();
    assert_eq!(times.len(), 8);
    times.sort_by(f64::total_cmp);
    assert_eq!((times[0] * 100.0).round() / 100.0, 0.57);
    assert_eq!((times[7] * 100.0).round() / 100.0, 2.47);
    // Events mark frames: each time is a whole number of 1/60 s.
    for t in &times {
        let frames = t * 60.0;
        assert!(
            (frames - frames.round()).abs() < 1e-3,
            "{t} s is not on a frame"
        );
    }
    let mut contexts: Vec<&str> = info.events.iter().map(|e| e.context.as_str()).collect();
    contexts.sort_unstable();
    assert_eq!(
        contexts,
        ["LHS", "LHS", "LTO", "LTO", "RHS", "RHS", "RTO", "RTO"]
    );
}

// ---------------------------------------------------------------------------------------
// Files written by the Python `c3d` package (make_fixtures.py)
// ---------------------------------------------------------------------------------------

/// A fixture's points against the formula, `invalid` listing (marker, frame) pairs.
fn assert_formula(points: &[Vec<Option<Point>>], unit_m: f64, invalid: &[(usize, usize)]) {
    assert_eq!(points.len(), 3);
    for (m, column) in points.iter().enumerate() {
        assert_eq!(column.len(), 6);
        for (f, p) in column.iter().enumerate() {
            if invalid.contains(&(m, f)) {
                assert_eq!(*p, None, "marker {m} frame {f} should be missing");
            } else {
                let expected = coordinate(m, f).map(|c| f64::from(c) * unit_m);
                assert_close(p.expect("valid"), expected, 1e-12);
            }
        }
    }
}

#[test]
fn a_residual_above_127_times_the_scale_is_a_valid_point() {
    let bytes = fixture("residual_over_127.c3d");
    let file = open(&bytes);
    assert_formula(&all_points(&file), 1e-3, &[]);
}

#[test]
fn a_floating_point_analog_offset_does_not_stop_the_points_from_reading() {
    let bytes = fixture("float_analog_offset.c3d");
    let file = open(&bytes);
    assert_eq!(file.info().analog_samples_per_frame, 4);
    assert_formula(&all_points(&file), 1e-3, &[]);
}

#[test]
fn a_file_without_point_units_needs_units_and_then_opens() {
    let bytes = fixture("no_point_units.c3d");
    let mut options = C3dOptions::new(markers(&["A", "B"], &["C"], None));
    let err = read_c3d(&bytes, &options).unwrap_err();
    assert_eq!(err, RecordingError::MissingUnits);
    assert_eq!(err.field(), "units");
    assert!(err.to_string().contains("\"units\": \"mm\""), "{err}");

    options.units = Some(LengthUnit::Centimetre);
    let rec = read_c3d(&bytes, &options).expect("with units");
    assert_eq!(rec.units_source, UnitsSource::Given(LengthUnit::Centimetre));
    let file = open(&bytes);
    let columns = [0, 1, 2];
    let points = file
        .points_m(&columns, LengthUnit::Centimetre, Residuals::Spec)
        .unwrap();
    assert_formula(&points, 1e-2, &[]);
    for (f, p) in rec.head_m.iter().enumerate() {
        assert_close(
            p.expect("valid"),
            coordinate(2, f).map(|c| f64::from(c) * 1e-2),
            1e-12,
        );
    }
}

#[test]
fn invalid_points_are_missing_and_events_count_from_the_file_s_first_frame() {
    let bytes = fixture("invalid_points.c3d");
    let file = open(&bytes);
    let info = file.info();
    assert!(matches!(info.storage, Storage::Integer { scale } if scale == 0.25));
    assert_eq!(info.first_frame, 11);
    assert_formula(&all_points(&file), 1e-3, &[(1, 1), (1, 2), (2, 4)]);
    // EVENT:TIMES count from the trial's frame 1; this file starts at frame 11 (0.10 s).
    let events: Vec<(&str, &str, f64)> = info
        .events
        .iter()
        .map(|e| (e.label.as_str(), e.context.as_str(), e.time_s))
        .collect();
    let expected = [
        ("Top", 0.13 - 0.10),
        ("Impact", 0.15 - 0.10),
        ("Finish", 60.0 + 0.5 - 0.10),
    ];
    assert_eq!(events.len(), 3);
    for ((label, context, t), (l, e)) in events.iter().zip(expected) {
        assert_eq!((*label, *context), (l, "General"));
        assert!((t - e).abs() < 1e-6, "{label}: {t} against {e}");
    }
}

#[test]
fn each_role_is_the_mean_of_its_labels_and_missing_when_any_label_is() {
    let bytes = fixture("invalid_points.c3d");
    let options = C3dOptions::new(markers(&["A", "B"], &["C"], Some(&["A"])));
    let rec = read_c3d(&bytes, &options).unwrap();
    assert_eq!(rec.t_s, [0.0, 0.01, 0.02, 0.03, 0.04, 0.05]);
    assert_eq!(rec.frame_rate_hz, Some(100.0));
    assert_eq!(rec.dimensions, Dimensions::Three);
    assert_eq!(rec.labels, ["A", "B", "C"]);
    assert_eq!(
        rec.units_source,
        UnitsSource::PointUnits(LengthUnit::Millimetre)
    );
    for f in 0..6 {
        let hands = rec.hands_m[f];
        if f == 1 || f == 2 {
            assert_eq!(hands, None, "B is missing in frame {f}");
        } else {
            let (a, b) = (metres(0, f), metres(1, f));
            let mean = [0, 1, 2].map(|i| (a[i] + b[i]) / 2.0);
            assert_close(hands.expect("both present"), mean, 1e-12);
        }
        assert_eq!(rec.head_m[f].is_none(), f == 4);
    }
    match rec.hub_m {
        Some(Hub::PerFrame(hub)) => assert!(hub.iter().all(Option::is_some)),
        other => panic!("hub {other:?}"),
    }
}

// ---------------------------------------------------------------------------------------
// Files laid out from the specification (tests/support/c3d_writer.rs)
// ---------------------------------------------------------------------------------------

#[test]
fn intel_dec_and_mips_files_of_integer_or_float_points_read_alike() {
    let mut baseline: Option<Vec<Vec<Option<Point>>>> = None;
    for processor in [Proc::Intel, Proc::Dec, Proc::Mips] {
        for scale in [-0.25f32, 0.25] {
            let mut frames = grid(3, 5);
            frames[2][1] = None;
            let mut spec = Spec::new(&["A", "B", "C"], frames);
            spec.processor = processor;
            spec.scale = scale;
            spec.rate = 250.0;
            spec.header_events = vec![("HIT".into(), 0.012)];
            let bytes = write(&spec);
            let file = open(&bytes);
            let info = file.info();
            let read = match info.processor {
                Processor::Intel => Proc::Intel,
                Processor::Dec => Proc::Dec,
                Processor::Mips => Proc::Mips,
            };
            assert_eq!(read, processor);
            assert_eq!(info.rate_hz, 250.0);
            assert_eq!(info.events.len(), 1);
            assert!((info.events[0].time_s - 0.012).abs() < 1e-7);
            let points = all_points(&file);
            assert_eq!(points[1][2], None);
            for (m, column) in points.iter().enumerate() {
                for (f, p) in column.iter().enumerate() {
                    if (m, f) != (1, 2) {
                        assert_close(p.expect("valid"), metres(m, f), 1e-12);
                    }
                }
            }
            match &baseline {
                None => baseline = Some(points),
                Some(b) => assert_eq!(&points, b, "{processor:?}, scale {scale}"),
            }
        }
    }
}

#[test]
fn an_integer_point_whose_word_is_negative_is_missing_whatever_its_low_byte() {
    // 0x8005: the sign bit set (invalid) and a low byte of 5, which a reader that takes the
    // low byte alone reads as a residual of 5 × scale.
    let mut frames = grid(2, 3);
    frames[1][0] = None;
    let mut spec = Spec::new(&["A", "B"], frames);
    spec.scale = 0.25;
    spec.invalid_word = 0x8005_u16 as i16;
    let bytes = write(&spec);
    let points = all_points(&open(&bytes));
    assert_eq!(points[0][1], None);
    assert_eq!(invalid_count(&points), 1);
}

#[test]
fn more_than_255_labels_continue_in_point_labels2() {
    let labels: Vec<String> = (0..300).map(|i| format!("P{i}")).collect();
    let refs: Vec<&str> = labels.iter().map(String::as_str).collect();
    let bytes = write(&Spec::new(&refs, grid(300, 2)));
    let file = open(&bytes);
    assert_eq!(file.info().labels.len(), 300);
    assert_eq!(file.column("P299"), Some(299));
    let options = C3dOptions::new(markers(&["P299"], &["P256"], None));
    let rec = read_c3d(&bytes, &options).unwrap();
    assert_close(rec.hands_m[1].unwrap(), metres(299, 1), 1e-12);
    assert_close(rec.head_m[0].unwrap(), metres(256, 0), 1e-12);
}

#[test]
fn more_than_18_events_in_the_event_group_all_read() {
    let n = 25;
    let times: Vec<f32> = (0..n).flat_map(|i| [0.0, 0.01 * i as f32]).collect();
    let mut spec = Spec::new(&["A"], grid(1, 4));
    spec.extra = vec![
        (
            "EVENT".into(),
            "USED".into(),
            Value::Int(vec![n as i16], vec![]),
        ),
        (
            "EVENT".into(),
            "TIMES".into(),
            Value::Float(times, vec![2, n as u8]),
        ),
        (
            "EVENT".into(),
            "LABELS".into(),
            Value::Strings((0..n).map(|i| format!("E{i}")).collect()),
        ),
    ];
    let bytes = write(&spec);
    let file = open(&bytes);
    let events = &file.info().events;
    assert_eq!(events.len(), n);
    assert_eq!(events[24].label, "E24");
    assert!((events[24].time_s - 0.24).abs() < 1e-6);
}

#[test]
fn point_rate_wins_over_a_header_rate_that_differs() {
    let mut spec = Spec::new(&["A"], grid(1, 4));
    spec.rate = 240.0;
    spec.header_rate = Some(239.76);
    let bytes = write(&spec);
    let rec = read_c3d(&bytes, &C3dOptions::new(markers(&["A"], &["A"], None))).unwrap();
    assert_eq!(rec.frame_rate_hz, Some(240.0));
    assert_eq!(rec.t_s[3], 3.0 / 240.0);
}

#[test]
fn a_parameter_section_after_block_2_and_analog_channels_are_read_past() {
    let mut spec = Spec::new(&["A", "B"], grid(2, 6));
    spec.param_block = 4;
    spec.analog_channels = 3;
    spec.zero_last_offset = false;
    let bytes = write(&spec);
    let file = open(&bytes);
    assert_eq!(file.info().analog_samples_per_frame, 3);
    let points = all_points(&file);
    for (m, column) in points.iter().enumerate() {
        for (f, p) in column.iter().enumerate() {
            assert_close(p.expect("valid"), metres(m, f), 1e-12);
        }
    }
}

/// The codes of a file's warnings.
fn codes<'a>(file: &'a C3dFile<'_>) -> Vec<&'a str> {
    file.warnings().iter().map(|w| w.code).collect()
}

/// `(group, name)` as the writer names a parameter.
fn param(group: &str, name: &str) -> (String, String) {
    (group.to_string(), name.to_string())
}

#[test]
fn point_frames_past_the_data_reads_the_frames_the_header_counts_and_says_so() {
    // The data and the header hold 514 frames; POINT:FRAMES says 515.
    let mut spec = Spec::new(&["A", "B"], grid(2, 514));
    spec.omit = vec![param("POINT", "FRAMES")];
    spec.extra = vec![(
        "POINT".into(),
        "FRAMES".into(),
        Value::Int(vec![515], vec![]),
    )];
    let bytes = write(&spec);
    let file = open(&bytes);
    assert_eq!(file.info().frames, 514);
    assert_eq!(codes(&file), ["frame_count_disagrees"]);
    let message = &file.warnings()[0].message;
    assert!(
        message.contains("515") && message.contains("514"),
        "{message}"
    );
    assert_close(
        file.points_m(&[1], LengthUnit::Millimetre, Residuals::Spec)
            .unwrap()[0][513]
            .expect("valid"),
        metres(1, 513),
        1e-12,
    );
    // Cut so that neither count fits: truncated, naming the first frame missing.
    let cut = &bytes[..bytes.len() - 600];
    let err = C3dFile::open(cut, 200_000).unwrap_err();
    assert!(matches!(err, RecordingError::Truncated { .. }), "{err:?}");
    assert!(err.to_string().contains("frame 509 (0-based)"), "{err}");
}

#[test]
fn a_file_without_point_frames_rate_scale_or_data_start_takes_the_header_s() {
    let mut spec = Spec::new(&["A", "B", "A"], grid(3, 7));
    spec.rate = 120.0;
    spec.omit = ["FRAMES", "RATE", "SCALE", "DATA_START"]
        .into_iter()
        .map(|n| param("POINT", n))
        .collect();
    let bytes = write(&spec);
    let file = open(&bytes);
    let info = file.info();
    assert_eq!((info.frames, info.rate_hz), (7, 120.0));
    assert!(matches!(info.storage, Storage::Float { scale } if (scale - 0.1).abs() < 1e-7));
    assert_eq!(
        codes(&file),
        [
            "point_scale_missing",
            "point_rate_missing",
            "data_start_missing",
            "point_frames_missing",
            "duplicate_labels"
        ]
    );
    // Duplicates are kept; a marker named by one is its first point.
    assert_eq!(file.point_labels(), ["A", "B", "A"]);
    assert_eq!(file.column("A"), Some(0));
    assert_close(
        file.point(2, 6, Residuals::Spec).expect("valid"),
        coordinate(2, 6).map(f64::from),
        1e-4,
    );
}

#[test]
fn more_than_65535_frames_are_counted_by_long_frames_and_the_trial_fields() {
    let frames = 70_000;
    let mut spec = Spec::new(&["A"], grid(1, frames));
    // POINT:FRAMES as an int16 cannot hold 70,000: the writer's wraps to 4,464.
    let with_long = {
        let mut spec = spec.clone();
        spec.extra = vec![(
            "POINT".into(),
            "LONG_FRAMES".into(),
            Value::Float(vec![frames as f32], vec![]),
        )];
        write(&spec)
    };
    let file = open(&with_long);
    assert_eq!(file.info().frames, frames);
    assert!(file.warnings().is_empty(), "{:?}", file.warnings());
    assert_close(
        file.point(0, frames - 1, Residuals::Spec).expect("valid"),
        coordinate(0, frames - 1).map(f64::from),
        0.01,
    );
    // The trial's fields: frames 1 to 70,000 as two words each (low, high).
    let end = frames as u32;
    spec.extra = vec![
        (
            "TRIAL".into(),
            "ACTUAL_START_FIELD".into(),
            Value::Int(vec![1, 0], vec![2]),
        ),
        (
            "TRIAL".into(),
            "ACTUAL_END_FIELD".into(),
            Value::Int(
                vec![(end & 0xffff) as u16 as i16, (end >> 16) as i16],
                vec![2],
            ),
        ),
    ];
    let bytes = write(&spec);
    let file = open(&bytes);
    assert_eq!(file.info().frames, frames);
    assert_eq!(file.info().first_frame, 1);
}

#[test]
fn a_file_whose_every_point_is_flagged_invalid_is_read_with_residuals_ignore() {
    let mut spec = Spec::new(&["A", "B"], grid(2, 5));
    spec.valid_word = Some(-1);
    let bytes = write(&spec);
    let file = open(&bytes);
    assert_eq!(file.valid_frames(Residuals::Spec), [0, 0]);
    assert_eq!(file.valid_frames(Residuals::Ignore), [5, 5]);
    assert_eq!(codes(&file), ["every_point_invalid"]);
    assert!(file.warnings()[0].message.contains("residuals"));
    let mut options = default_options();
    options.residuals = Residuals::Ignore;
    let rec = read_c3d(&bytes, &options).unwrap();
    assert_close(rec.head_m[4].expect("taken"), metres(1, 4), 1e-9);
}

#[test]
fn descriptions_follow_the_labels_and_are_none_where_absent() {
    let mut spec = Spec::new(&["LGRIP", "HEAD", "STRN"], grid(3, 2));
    spec.extra = vec![(
        "POINT".into(),
        "DESCRIPTIONS".into(),
        Value::Strings(vec!["left grip".into(), "club tip".into()]),
    )];
    let bytes = write(&spec);
    let file = open(&bytes);
    assert_eq!(
        file.point_descriptions(),
        [
            Some("left grip".to_string()),
            Some("club tip".to_string()),
            None
        ]
    );
}

#[test]
fn a_record_offset_that_points_back_is_malformed_at_its_byte() {
    let mut bytes = small();
    // The first group record (byte 516: name length, id, name, offset word) points back.
    let name_len = usize::from(bytes[516]);
    let word = 516 + 2 + name_len;
    bytes[word..word + 2].copy_from_slice(&(-4i16).to_le_bytes());
    let err = C3dFile::open(&bytes, 200_000).unwrap_err();
    assert_eq!(
        err,
        RecordingError::Malformed {
            part: Part::Parameter { at: 516 },
            reason: "the record's offset to the next is -4: it points back, where the records \
                     chain forward (the section ends with a zero byte)"
                .to_string()
        }
    );
    assert!(err.is_unreadable());
}

#[test]
fn labels_match_without_trailing_padding_and_then_without_case() {
    let bytes = write(&Spec::new(&["LGRIP", "RGRIP", "Head"], grid(3, 2)));
    let options = C3dOptions::new(markers(&["LGRIP  ", "rgrip"], &["HEAD"], None));
    let rec = read_c3d(&bytes, &options).unwrap();
    assert_close(rec.head_m[0].unwrap(), metres(2, 0), 1e-12);
}

// ---------------------------------------------------------------------------------------
// Bad C3D files and requests: each a typed error naming the field
// ---------------------------------------------------------------------------------------

fn small() -> Vec<u8> {
    write(&Spec::new(&["A", "B"], grid(2, 4)))
}

fn default_options() -> C3dOptions {
    C3dOptions::new(markers(&["A"], &["B"], None))
}

fn error_of(bytes: &[u8]) -> RecordingError {
    read_c3d(bytes, &default_options()).unwrap_err()
}

#[test]
fn a_file_cut_short_anywhere_is_truncated() {
    let bytes = small();
    let data_end = bytes.len() - 512 + 2 * 4 * 16; // the four frames of two float points
    for cut in [100, 511, 600, data_end - 1] {
        let err = error_of(&bytes[..cut]);
        assert!(
            matches!(err, RecordingError::Truncated { found, .. } if found == cut),
            "cut at {cut}: {err:?}"
        );
        assert_eq!(err.field(), "file");
    }
}

#[test]
fn a_file_that_is_not_c3d_says_so() {
    let mut bytes = small();
    bytes[1] = 0x51;
    assert!(matches!(error_of(&bytes), RecordingError::NotC3d(_)));
    let mut bytes = small();
    bytes[512 + 3] = 99;
    let err = error_of(&bytes);
    assert!(err.to_string().contains("84 (Intel)"), "{err}");
}

#[test]
fn a_zero_rate_no_points_or_no_frames_are_refused() {
    let mut spec = Spec::new(&["A"], grid(1, 3));
    spec.rate = 0.0;
    let err = error_of(&write(&spec));
    assert!(
        matches!(err, RecordingError::BadRate { rate, .. } if rate == 0.0),
        "{err:?}"
    );
    assert!(err.to_string().contains("POINT:RATE"));

    let spec = Spec::new(&[], vec![vec![]; 3]);
    assert_eq!(error_of(&write(&spec)), RecordingError::NoPoints);

    // One point per frame, POINT:FRAMES 0.
    let spec = Spec::new(&["A"], Vec::new());
    assert_eq!(error_of(&write(&spec)), RecordingError::NoFrames);
}

#[test]
fn more_frames_than_max_frames_is_a_limit() {
    let bytes = write(&Spec::new(&["A", "B"], grid(2, 50)));
    let mut options = default_options();
    options.max_frames = 49;
    let err = read_c3d(&bytes, &options).unwrap_err();
    assert_eq!(
        err,
        RecordingError::TooManyFrames {
            frames: 50,
            max: 49
        }
    );
    match ApiError::from(err) {
        ApiError::LimitExceeded { field, limit, .. } => {
            assert_eq!(field, "file");
            assert_eq!(limit, "max_frames = 49");
        }
        other => panic!("{other:?}"),
    }
    options.max_frames = 50;
    assert!(read_c3d(&bytes, &options).is_ok());
}

#[test]
fn a_label_not_in_the_file_is_named_with_the_labels_the_file_has() {
    let bytes = small();
    let options = C3dOptions::new(markers(&["A", "RGRIP"], &["B"], None));
    let err = read_c3d(&bytes, &options).unwrap_err();
    assert_eq!(err.field(), "markers.hands[1]");
    let message = err.to_string();
    assert!(message.contains("\"RGRIP\""), "{message}");
    assert!(message.contains("\"A\", \"B\""), "{message}");
    let problem = ApiError::from(err).problem();
    assert_eq!(problem.type_uri, "urn:nearimpact:problem:infeasible");
    assert_eq!(problem.errors[0].field, "markers.hands[1]");

    let options = C3dOptions::new(markers(&[], &["B"], None));
    let err = read_c3d(&bytes, &options).unwrap_err();
    assert_eq!(err.field(), "markers.hands");

    let options = C3dOptions::new(markers(&["A"], &["B"], Some(&["STRN"])));
    assert_eq!(
        read_c3d(&bytes, &options).unwrap_err().field(),
        "markers.hub[0]"
    );
}

#[test]
fn a_label_beyond_the_stored_points_names_no_point() {
    // Three labels, two points per frame.
    let bytes = write(&Spec::new(&["A", "B", "C"], grid(2, 3)));
    let options = C3dOptions::new(markers(&["A"], &["C"], None));
    let err = read_c3d(&bytes, &options).unwrap_err();
    assert!(
        matches!(
            err,
            RecordingError::LabelWithoutPoint {
                number: 3,
                points: 2,
                ..
            }
        ),
        "{err:?}"
    );
    assert_eq!(err.field(), "markers.head[0]");
}

#[test]
fn units_that_disagree_or_are_unknown_name_the_units_field() {
    let bytes = small();
    let mut options = default_options();
    options.units = Some(LengthUnit::Metre);
    let err = read_c3d(&bytes, &options).unwrap_err();
    assert_eq!(
        err,
        RecordingError::ConflictingUnits {
            given: "m",
            file: "mm"
        }
    );
    assert_eq!(err.field(), "units");
    options.units = Some(LengthUnit::Millimetre);
    assert!(read_c3d(&bytes, &options).is_ok());

    let mut spec = Spec::new(&["A", "B"], grid(2, 2));
    spec.units = Some("furlongs".into());
    let bytes = write(&spec);
    let err = error_of(&bytes);
    assert!(
        matches!(err, RecordingError::UnknownUnits { .. }),
        "{err:?}"
    );
    assert_eq!(err.field(), "units");
    let mut options = default_options();
    options.units = Some(LengthUnit::Inch);
    let rec = read_c3d(&bytes, &options).unwrap();
    assert_eq!(rec.units_source, UnitsSource::Given(LengthUnit::Inch));
    assert_close(
        rec.hands_m[0].unwrap(),
        coordinate(0, 0).map(|c| f64::from(c) * 0.0254),
        1e-12,
    );
}

#[test]
fn a_broken_parameter_section_is_malformed() {
    // A parameter whose dimensions (255 × 255 floats) run past the one-block section.
    let mut spec = Spec::new(&["A", "B"], grid(2, 2));
    spec.extra = vec![(
        "POINT".into(),
        "HUGE".into(),
        Value::Raw(4, vec![255, 255], vec![]),
    )];
    let err = error_of(&write(&spec));
    assert!(
        matches!(
            &err,
            RecordingError::Malformed { part: Part::Parameter { .. }, reason } if reason.contains("runs past")
        ),
        "{err:?}"
    );

    // A data type C3D does not have.
    let mut spec = Spec::new(&["A", "B"], grid(2, 2));
    spec.extra = vec![(
        "POINT".into(),
        "ODD".into(),
        Value::Raw(3, vec![1], vec![0; 3]),
    )];
    let err = error_of(&write(&spec));
    assert!(err.to_string().contains("data type 3"), "{err}");
}

#[test]
fn a_valid_point_that_is_not_a_number_is_invalid_and_a_warning() {
    let mut frames = grid(2, 3);
    frames[2][1] = Some([f32::NAN, 0.0, 0.0]);
    let bytes = write(&Spec::new(&["A", "B"], frames));
    let file = open(&bytes);
    assert_eq!(file.point(1, 2, Residuals::Spec), None);
    assert_eq!(file.valid_frames(Residuals::Spec), [3, 2]);
    let codes: Vec<&str> = file.warnings().iter().map(|w| w.code).collect();
    assert_eq!(codes, ["point_not_a_number"]);
    let rec = read_c3d(&bytes, &default_options()).unwrap();
    assert_eq!(rec.head_m[2], None);
    assert_eq!(rec.warnings.len(), 1);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    /// Whatever bytes of a small file are changed, and wherever it is cut, the reader answers
    /// with a recording or a typed error, and never panics.
    #[test]
    fn damaged_files_give_a_recording_or_a_typed_error(
        edits in prop::collection::vec((0usize..1100, any::<u8>()), 1..6),
        cut in prop::option::of(0usize..1600),
    ) {
        let mut spec = Spec::new(&["A", "B", "C"], grid(3, 8));
        spec.analog_channels = 2;
        spec.extra = vec![(
            "EVENT".into(),
            "TIMES".into(),
            Value::Float(vec![0.0, 0.01, 0.0, 0.02], vec![2, 2]),
        )];
        let mut bytes = write(&spec);
        for (at, value) in edits {
            if at < bytes.len() {
                bytes[at] = value;
            }
        }
        if let Some(cut) = cut {
            bytes.truncate(cut.min(bytes.len()));
        }
        let options = C3dOptions::new(markers(&["A", "B"], &["C"], None));
        match read_c3d(&bytes, &options) {
            Ok(rec) => prop_assert_eq!(rec.hands_m.len(), rec.t_s.len()),
            Err(err) => prop_assert!(!err.to_string().is_empty()),
        }
    }
}

// ---------------------------------------------------------------------------------------
// CSV tables
// ---------------------------------------------------------------------------------------

fn csv(text: &str) -> Result<Recording, RecordingError> {
    read_csv(text.as_bytes(), &CsvOptions::default())
}

fn csv_at(text: &str, rate: f64) -> Result<Recording, RecordingError> {
    let options = CsvOptions {
        frame_rate_hz: Some(rate),
        ..CsvOptions::default()
    };
    read_csv(text.as_bytes(), &options)
}

#[test]
fn a_3d_table_with_a_hub_reads_in_any_column_order() {
    let rec = csv(
        "head_x_m,head_y_m,head_z_m,t_s,hands_x_m,hands_y_m,hands_z_m,hub_x_m,hub_y_m,hub_z_m\n\
         1.5,-0.4,0.1,0.000,0.6,-0.1,0.05,0.1,0.2,1.3\n\
         1.6,-0.2,0.1,0.001,,,,0.1,0.2,1.3\n",
    )
    .unwrap();
    assert_eq!(rec.t_s, [0.0, 0.001]);
    assert_eq!(rec.frame_rate_hz, None);
    assert_eq!(rec.dimensions, Dimensions::Three);
    assert_eq!(rec.hands_m, [Some([0.6, -0.1, 0.05]), None]);
    assert_eq!(rec.head_m[1], Some([1.6, -0.2, 0.1]));
    assert_eq!(
        rec.hub_m,
        Some(Hub::PerFrame(vec![Some([0.1, 0.2, 1.3]); 2]))
    );
    assert_eq!(rec.units_source, UnitsSource::Metres);
    assert!(rec.labels.is_empty() && rec.events.is_empty());
}

#[test]
fn a_2d_table_without_times_takes_the_given_rate() {
    let rec = csv_at(
        "\u{feff}Hands_X_m , hands_y_m,HEAD_X_M,head_y_m\n0.6,-0.1,1.5,-0.4\n 0.61 ,-0.09,1.52,-0.3\n\n0.62,-0.08,1.54,-0.2\n",
        400.0,
    )
    .unwrap();
    assert_eq!(rec.dimensions, Dimensions::Two);
    assert_eq!(rec.t_s, [0.0, 0.0025, 0.005]);
    assert_eq!(rec.frame_rate_hz, Some(400.0));
    assert_eq!(rec.hands_m[1], Some([0.61, -0.09, 0.0]));
    assert_eq!(rec.hub_m, None);
}

#[test]
fn the_time_must_come_from_a_column_or_a_rate_but_not_both() {
    let table = "hands_x_m,hands_y_m,head_x_m,head_y_m\n0,0,1,1\n";
    assert_eq!(csv(table).unwrap_err(), RecordingError::NoTime);
    let timed = "t_s,hands_x_m,hands_y_m,head_x_m,head_y_m\n0,0,0,1,1\n";
    let err = csv_at(timed, 100.0).unwrap_err();
    assert_eq!(err, RecordingError::TimeAndRate);
    assert_eq!(err.field(), "frame_rate_hz");
    for rate in [0.0, -5.0, f64::NAN, f64::INFINITY] {
        let err = csv_at(table, rate).unwrap_err();
        assert!(
            matches!(err, RecordingError::BadRate { .. }),
            "{rate}: {err:?}"
        );
        assert_eq!(err.field(), "frame_rate_hz");
    }
}

#[test]
fn header_problems_name_the_column() {
    let err = csv("t_s,hands_x_m,hands_y_m,head_x_m,head_y_m,club_x_m\n").unwrap_err();
    assert_eq!(
        err,
        RecordingError::UnknownColumn {
            number: 6,
            name: "club_x_m".into()
        }
    );
    let err = csv("t_s,hands_x_m,hands_y_m,head_x_m,head_y_m,t_s\n").unwrap_err();
    assert!(matches!(
        err,
        RecordingError::DuplicateColumn {
            first: 1,
            second: 6,
            ..
        }
    ));
    for (header, missing) in [
        ("t_s,hands_x_m,head_x_m,head_y_m", "hands_y_m"),
        (
            "t_s,hands_x_m,hands_y_m,hands_z_m,head_x_m,head_y_m",
            "head_z_m",
        ),
        (
            "t_s,hands_x_m,hands_y_m,head_x_m,head_y_m,hub_x_m",
            "hub_y_m",
        ),
        (
            "t_s,hands_x_m,hands_y_m,head_x_m,head_y_m,hub_x_m,hub_y_m,hub_z_m",
            "hands_z_m",
        ),
    ] {
        let err = csv(&format!("{header}\n")).unwrap_err();
        assert!(
            matches!(err, RecordingError::MissingColumn { name, .. } if name == missing),
            "{header}: {err:?}"
        );
        assert_eq!(err.field(), "file");
    }
}

#[test]
fn cell_problems_name_the_data_row_and_column() {
    let head = "t_s,hands_x_m,hands_y_m,head_x_m,head_y_m\n0,0,0,1,1\n";
    let err = csv(&format!("{head}0.001,0,abc,1,1\n")).unwrap_err();
    assert_eq!(
        err,
        RecordingError::NotANumber {
            row: 2,
            column: "hands_y_m".into(),
            value: "abc".into()
        }
    );
    assert!(err.to_string().contains("data row 2, column \"hands_y_m\""));
    for bad in ["NaN", "inf", "-infinity", "1e400"] {
        let err = csv(&format!("{head}0.001,0,0,{bad},1\n")).unwrap_err();
        assert!(
            matches!(err, RecordingError::NotANumber { row: 2, .. }),
            "{bad}: {err:?}"
        );
    }
    let err = csv(&format!("{head}0.001,0,0,1\n")).unwrap_err();
    assert_eq!(
        err,
        RecordingError::RaggedRow {
            row: 2,
            expected: 5,
            found: 4
        }
    );
    let err = csv(&format!("{head}0.001,0,,1,1\n")).unwrap_err();
    assert!(
        matches!(&err, RecordingError::PartialPoint { row: 2, empty, given } if empty == "hands_y_m" && given == "hands_x_m"),
        "{err:?}"
    );
    let err = csv(&format!("{head},0,0,1,1\n")).unwrap_err();
    assert_eq!(err, RecordingError::MissingTime { row: 2 });
    assert_eq!(err.field(), "file");
}

#[test]
fn an_empty_table_has_no_frames_and_a_long_one_is_counted_against_the_limit() {
    assert_eq!(csv("").unwrap_err(), RecordingError::NoFrames);
    assert_eq!(
        csv("t_s,hands_x_m,hands_y_m,head_x_m,head_y_m\n").unwrap_err(),
        RecordingError::NoFrames
    );
    let mut table = String::from("t_s,hands_x_m,hands_y_m,head_x_m,head_y_m\n");
    for i in 0..30 {
        table.push_str(&format!("{i},0,0,1,1\n"));
    }
    let options = CsvOptions {
        max_frames: 20,
        ..CsvOptions::default()
    };
    let err = read_csv(table.as_bytes(), &options).unwrap_err();
    assert_eq!(
        err,
        RecordingError::TooManyFrames {
            frames: 30,
            max: 20
        }
    );
}

#[test]
fn text_that_is_not_utf8_is_not_a_number_named_by_row() {
    let mut table = b"t_s,hands_x_m,hands_y_m,head_x_m,head_y_m\n0,0,0,1,".to_vec();
    table.extend([0xff, 0xfe, b'\n']);
    let err = read_csv(&table, &CsvOptions::default()).unwrap_err();
    assert!(
        matches!(err, RecordingError::NotANumber { row: 1, .. }),
        "{err:?}"
    );
}

// ---------------------------------------------------------------------------------------
// The example recording in three forms (examples/recordings)
// ---------------------------------------------------------------------------------------

fn example(name: &str) -> Vec<u8> {
    let path = format!("{}/examples/recordings/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read(&path).unwrap_or_else(|e| panic!("read {path}: {e}"))
}

/// The JSON form's points (`[[x, y, z] | null, ...]`).
fn json_points(value: &serde_json::Value) -> Vec<Option<Point>> {
    value
        .as_array()
        .expect("an array of points")
        .iter()
        .map(|p| {
            p.as_array().map(|c| {
                let c: Vec<f64> = c.iter().map(|x| x.as_f64().expect("a number")).collect();
                [c[0], c[1], c[2]]
            })
        })
        .collect()
}

#[test]
fn the_example_swing_reads_the_same_from_c3d_csv_and_json() {
    let json: serde_json::Value =
        serde_json::from_slice(&example("swing.json")).expect("swing.json is JSON");
    let motion = &json["motion"];
    let t_s: Vec<f64> = motion["t_s"]
        .as_array()
        .expect("t_s")
        .iter()
        .map(|t| t.as_f64().expect("a number"))
        .collect();
    let hands = json_points(&motion["hands_m"]);
    let head = json_points(&motion["head_m"]);
    let hub = json_points(&motion["hub_m"]);
    assert_eq!(t_s.len(), 41);

    let table = read_csv(&example("swing.csv"), &CsvOptions::default()).expect("swing.csv");
    assert_eq!(table.t_s, t_s);
    assert_eq!(table.hands_m, hands);
    assert_eq!(table.head_m, head);
    assert_eq!(table.hub_m, Some(Hub::PerFrame(hub.clone())));

    let bytes = example("swing.c3d");
    let options = C3dOptions::new(markers(&["LGRIP", "RGRIP"], &["HEAD"], Some(&["STRN"])));
    let c3d = read_c3d(&bytes, &options).expect("swing.c3d");
    assert_eq!(c3d.t_s.len(), t_s.len());
    for (a, b) in c3d.t_s.iter().zip(&t_s) {
        assert!((a - b).abs() < 1e-12);
    }
    assert_eq!(c3d.frame_rate_hz, Some(1000.0));
    assert_eq!(
        c3d.units_source,
        UnitsSource::PointUnits(LengthUnit::Millimetre)
    );
    // Single precision in mm: coordinates up to about 2,000 mm are stored to 2⁻¹³ mm; the
    // grip is the mean of two such markers.
    let tolerance = 2.0 * 2000.0 * f64::from(f32::EPSILON) * 1e-3;
    let c3d_hub = match c3d.hub_m {
        Some(Hub::PerFrame(hub)) => hub,
        other => panic!("hub {other:?}"),
    };
    for (role, read, expected) in [
        ("hands", &c3d.hands_m, &hands),
        ("head", &c3d.head_m, &head),
        ("hub", &c3d_hub, &hub),
    ] {
        assert_eq!(read.len(), expected.len(), "{role}");
        for (p, q) in read.iter().zip(expected) {
            assert_close(p.expect("valid"), q.expect("valid"), tolerance);
        }
    }
    assert_eq!(c3d.events.len(), 1);
    assert_eq!(c3d.events[0].label, "Impact");
    assert!((c3d.events[0].time_s - t_s[40]).abs() < 1e-6);
}
