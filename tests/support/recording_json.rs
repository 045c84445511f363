//! Recordings of the model's own motion in `POST /inverse`'s JSON form, for the tests, the
//! benchmark and the body `bench/inverse.sh` sends.

#![allow(dead_code)] // each user takes its own part

use nearimpact_solver::recorded::testing::{SyntheticRecording, SyntheticSwing};
use nearimpact_solver::recorded::{Dimensions, Hub, Point};
use serde_json::{json, Value};

/// A point as the JSON form writes it: as many coordinates as the recording's points.
fn point(p: &Option<Point>, dimensions: Dimensions) -> Value {
    match p {
        None => Value::Null,
        Some(c) => json!(c[..dimensions.count()]),
    }
}

/// A recording as the JSON form's `motion`: `t_s`, `hands_m`, `head_m` and the hub it has.
pub fn motion_json(rec: &SyntheticRecording) -> Value {
    let rec = &rec.recording;
    let track = |points: &[Option<Point>]| -> Value {
        points.iter().map(|p| point(p, rec.dimensions)).collect()
    };
    let mut motion = json!({
        "t_s": rec.t_s,
        "hands_m": track(&rec.hands_m),
        "head_m": track(&rec.head_m),
    });
    match &rec.hub_m {
        None => {}
        Some(Hub::PerFrame(hub)) => motion["hub_m"] = track(hub),
        Some(Hub::Fixed(hub)) => motion["hub_m"] = point(&Some(*hub), rec.dimensions),
    }
    motion
}

/// `v` rounded to `decimals` places, as the double nearest that decimal (so that it prints
/// with those digits only: multiplying back by an inexact `1e-7` instead leaves 30 % of the
/// numbers one ulp off, printed with 17 digits).
fn rounded(v: f64, decimals: i32) -> f64 {
    let scale = 10f64.powi(decimals);
    (v * scale).round() / scale
}

/// The benchmark's recording: one second of the paper's swing at 1000 Hz in a
/// tilted 3-D lab, grip, head and hub per frame with 0.2 mm of marker noise, 0.5 s either side
/// of impact (1001 frames). Written as a lab's export writes it: coordinates to 0.1 µm (as
/// `examples/recordings/swing.json`; motion-capture systems export mm to 3 or 4 decimals),
/// times to 1 ns, rather than the 17 digits of the simulation's doubles.
pub fn one_second_recording() -> SyntheticRecording {
    let mut rec = SyntheticSwing {
        before_s: 0.5,
        after_s: 0.5,
        noise_m: 2e-4,
        ..SyntheticSwing::default()
    }
    .record()
    .expect("the paper's swing records");
    let recording = &mut rec.recording;
    for t in &mut recording.t_s {
        *t = rounded(*t, 9);
    }
    let hub = match &mut recording.hub_m {
        Some(Hub::PerFrame(hub)) => Some(hub),
        _ => None,
    };
    let tracks = [&mut recording.hands_m, &mut recording.head_m]
        .into_iter()
        .chain(hub);
    for track in tracks {
        for c in track.iter_mut().flatten() {
            *c = c.map(|v| rounded(v, 7));
        }
    }
    rec
}

/// [`one_second_recording`] as a `POST /inverse` body.
pub fn one_second_at_1000_hz() -> Value {
    json!({"motion": motion_json(&one_second_recording())})
}
