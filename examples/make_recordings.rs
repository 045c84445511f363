//! Writes the example recording `examples/recordings/swing.json` and `swing.csv`: the
//! model's own motion (the paper's section VII swing, `simulate()` at 1000 Hz for the 40 ms
//! that end at impact) as a motion-capture lab would see it, and
//! `examples/recordings/swing_to_c3d.py` turns the JSON into `swing.c3d`.
//!
//! ```sh
//! cargo run --example make_recordings
//! python3 -m pip install 'c3d==0.6.0' numpy
//! python3 examples/recordings/swing_to_c3d.py
//! ```
//!
//! The lab frame is z-up. The swing plane passes through the hub, at `HUB_LAB_M`, away from
//! the lab's origin, and is inclined `PLANE_TILT_DEG` from the horizontal; its in-plane axes
//! are the model's: `x` from the hub down the plane towards the ball, `y` along the target
//! line. The whole set-up is turned `YAW_DEG` about the vertical, so that no lab axis lies
//! along the target line. Coordinates are rounded to 0.1 µm, so that the JSON and the CSV
//! hold the same numbers in few digits.

use std::error::Error;
use std::fmt::Write as _;
use std::path::Path;

use nearimpact_solver::{simulate, Model, SimOptions, Swing, SwingParams};
use serde_json::json;

/// The hub (mid-sternum) in the lab, m: high enough that the head meets a ball on the
/// floor (`z` ≈ 0.02 m at impact).
const HUB_LAB_M: [f64; 3] = [1.20, -0.45, 1.56];
/// The swing plane's inclination from the horizontal, degrees.
const PLANE_TILT_DEG: f64 = 60.0;
/// The turn of the set-up about the lab's vertical, degrees.
const YAW_DEG: f64 = 20.0;
/// The frame rate, Hz, and the recording's length before impact, s.
const RATE_HZ: f64 = 1000.0;
const LENGTH_S: f64 = 0.040;

/// The lab point of an in-plane point `(x, y)` (model coordinates, hub at the origin), m.
fn to_lab(x: f64, y: f64) -> [f64; 3] {
    let (tilt, yaw) = (PLANE_TILT_DEG.to_radians(), YAW_DEG.to_radians());
    // Before the yaw: y along lab X (the target line), x down the inclined plane.
    let e_x = [0.0, tilt.cos(), -tilt.sin()];
    let e_y = [1.0, 0.0, 0.0];
    let p: [f64; 3] = std::array::from_fn(|i| x * e_x[i] + y * e_y[i]);
    let (c, s) = (yaw.cos(), yaw.sin());
    let turned = [c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]];
    std::array::from_fn(|i| round(HUB_LAB_M[i] + turned[i]))
}

/// To 0.1 µm.
fn round(v: f64) -> f64 {
    (v * 1e7).round() / 1e7
}

fn main() -> Result<(), Box<dyn Error>> {
    let swing = Swing::new(SwingParams::default())?;
    let options = SimOptions {
        t_start_s: -LENGTH_S,
        t_end_s: 0.0,
        sample_interval_s: 1.0 / RATE_HZ,
        ..SimOptions::default()
    };
    let sim = simulate(&Model::paper(), &swing, &options)?;
    let frames = sim.samples.len();
    // Frame i at i / rate from the first frame, as a C3D file's clock runs.
    let t_s: Vec<f64> = (0..frames).map(|i| i as f64 / RATE_HZ).collect();
    let hands: Vec<[f64; 3]> = sim
        .samples
        .iter()
        .map(|s| to_lab(s.hands_x_m, s.hands_y_m))
        .collect();
    let head: Vec<[f64; 3]> = sim
        .samples
        .iter()
        .map(|s| to_lab(s.head_x_m, s.head_y_m))
        .collect();
    let hub = vec![HUB_LAB_M; frames];

    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/recordings");
    std::fs::create_dir_all(&dir)?;
    let document = json!({
        "motion": {"t_s": t_s, "hands_m": hands, "head_m": head, "hub_m": hub}
    });
    let mut text = serde_json::to_string(&document)?;
    text.push('\n');
    std::fs::write(dir.join("swing.json"), text)?;

    let mut table = String::from(
        "t_s,hands_x_m,hands_y_m,hands_z_m,head_x_m,head_y_m,head_z_m,hub_x_m,hub_y_m,hub_z_m\n",
    );
    for i in 0..frames {
        let [a, b, c] = hands[i];
        let [d, e, f] = head[i];
        let [g, h, k] = hub[i];
        writeln!(table, "{},{a},{b},{c},{d},{e},{f},{g},{h},{k}", t_s[i])?;
    }
    std::fs::write(dir.join("swing.csv"), table)?;
    println!(
        "wrote {frames} frames to {} (swing.json, swing.csv)",
        dir.display()
    );
    Ok(())
}
