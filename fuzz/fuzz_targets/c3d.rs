//! The C3D reader on arbitrary bytes: opening, every point under both residual rules, and a
//! recording of the first labels, must answer or refuse, never panic, hang or exhaust memory.

#![no_main]

use libfuzzer_sys::fuzz_target;
use nearimpact_recording::c3d::{C3dFile, Markers};
use nearimpact_recording::{LengthUnit, Residuals};

fuzz_target!(|bytes: &[u8]| {
    let Ok(file) = C3dFile::open(bytes, 200_000) else {
        return;
    };
    let info = file.info();
    // Every frame counted is held by the file: a stored point takes 8 bytes or more.
    assert!(
        info.frames
            .saturating_mul(info.points_per_frame)
            .saturating_mul(8)
            <= bytes.len()
    );
    let labels = file.point_labels();
    let _ = file.point_descriptions();
    for residuals in [Residuals::Spec, Residuals::Ignore] {
        assert_eq!(file.valid_frames(residuals).len(), labels.len());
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
    if let Ok(rec) = file.recording(&markers, Some(LengthUnit::Millimetre), Residuals::Spec) {
        assert_eq!(rec.hands_m.len(), rec.t_s.len());
    }
});
