//! Every input kept from a fault found on damaged files (`fuzz/regressions/<target>/`), run
//! through what its fuzz target runs: each must be answered or refused without a panic.

use std::path::Path;

use nearimpact_recording::c3d::{C3dFile, Markers};
use nearimpact_recording::{LengthUnit, Residuals};

fn inputs(target: &str) -> Vec<(String, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../fuzz/regressions")
        .join(target);
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
        .map(|entries| {
            entries
                .flatten()
                .filter(|e| e.path().is_file())
                .map(|e| {
                    let bytes = std::fs::read(e.path()).expect("a regression input");
                    (e.file_name().to_string_lossy().into_owned(), bytes)
                })
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    files
}

#[test]
fn the_c3d_reader_answers_every_input_kept() {
    let kept = inputs("c3d");
    assert!(!kept.is_empty(), "fuzz/regressions/c3d holds the inputs");
    for (name, bytes) in kept {
        let Ok(file) = C3dFile::open(&bytes, 200_000) else {
            continue;
        };
        let info = file.info();
        // Every frame counted is held by the file: a stored point takes 8 bytes or more.
        assert!(
            info.frames
                .saturating_mul(info.points_per_frame)
                .saturating_mul(8)
                <= bytes.len(),
            "{name}: {} frames of {} points in {} bytes",
            info.frames,
            info.points_per_frame,
            bytes.len()
        );
        for residuals in [Residuals::Spec, Residuals::Ignore] {
            assert_eq!(
                file.valid_frames(residuals).len(),
                info.points_per_frame,
                "{name}"
            );
            for column in 0..info.points_per_frame {
                for frame in 0..info.frames {
                    let _ = file.point(column, frame, residuals);
                }
            }
        }
        let some = |i: usize| info.labels.get(i).cloned().into_iter().collect::<Vec<_>>();
        let markers = Markers {
            hands: some(0),
            head: some(1),
            hub: Some(some(2)),
        };
        let _ = file.recording(&markers, Some(LengthUnit::Millimetre), Residuals::Spec);
    }
}

#[test]
fn a_header_counting_more_frames_than_the_data_holds_gives_way_to_point_frames() {
    let (_, bytes) = inputs("c3d")
        .into_iter()
        .find(|(name, _)| name == "header_frames_beyond_the_data.c3d")
        .expect("the input kept");
    let file = C3dFile::open(&bytes, 200_000).expect("POINT:FRAMES fits the data");
    // The header counts frames 140 to 19340; POINT:FRAMES says 1, and the 17,193 bytes
    // after the data's start hold 4 frames of 138 float points and 380 analog samples.
    assert_eq!(file.info().frames, 1);
    let warning = file
        .warnings()
        .iter()
        .find(|w| w.code == "frame_count_disagrees")
        .expect("the disagreement said");
    assert_eq!(
        warning.message,
        "the header counts 19201 frames, but the file holds 4: the 1 that POINT:FRAMES counts \
         are read"
    );
}

#[test]
fn a_data_start_at_block_zero_in_the_header_and_the_parameters_is_refused_naming_both() {
    let (_, bytes) = inputs("c3d")
        .into_iter()
        .find(|(name, _)| name == "data_start_block_zero.c3d")
        .expect("the input kept");
    let Err(err) = C3dFile::open(&bytes, 200_000) else {
        panic!("a data start before the parameters cannot be read");
    };
    assert_eq!(
        err.to_string(),
        "malformed C3D file, the header: it puts the data at block 0 and POINT:DATA_START at \
         block 0, neither after the parameter section (block 2)"
    );
}
