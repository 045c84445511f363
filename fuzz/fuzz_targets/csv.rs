//! The CSV reader on arbitrary bytes, with and without a frame rate: a recording or a typed
//! error, never a panic.

#![no_main]

use libfuzzer_sys::fuzz_target;
use nearimpact_recording::csv::{read_csv, CsvOptions};

fuzz_target!(|bytes: &[u8]| {
    for frame_rate_hz in [None, Some(100.0)] {
        let options = CsvOptions {
            frame_rate_hz,
            max_frames: 200_000,
        };
        if let Ok(rec) = read_csv(bytes, &options) {
            assert_eq!(rec.hands_m.len(), rec.t_s.len());
            assert_eq!(rec.head_m.len(), rec.t_s.len());
        }
    }
});
