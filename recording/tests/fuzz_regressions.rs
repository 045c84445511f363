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
