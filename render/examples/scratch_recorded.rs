use nearimpact_render::{render, Figure, FigureData, ImageFormat, ImageSize};
use nearimpact_solver::recorded::testing::SyntheticHub;
use nearimpact_solver::recorded::testing::SyntheticSwing;
use nearimpact_solver::recorded::{analyze, InverseOptions};
fn main() {
    for (name, swing) in [
        (
            "noisy",
            SyntheticSwing {
                noise_m: 2e-4,
                ..SyntheticSwing::default()
            },
        ),
        (
            "cut",
            SyntheticSwing {
                noise_m: 2e-4,
                after_s: 0.0,
                ..SyntheticSwing::default()
            },
        ),
        (
            "nohub",
            SyntheticSwing {
                noise_m: 2e-4,
                hub: SyntheticHub::None,
                contact_speed_factor: Some(0.7),
                ..SyntheticSwing::default()
            },
        ),
    ] {
        let rec = swing.record().unwrap();
        let a = analyze(&rec.recording(), &InverseOptions::default()).unwrap();
        for f in [Figure::Torques, Figure::Forces, Figure::Path] {
            let png = render(
                f,
                FigureData::Recording(&a),
                ImageFormat::Png,
                ImageSize::default(),
            )
            .unwrap();
            std::fs::write(format!("/tmp/inv/{name}_{f}.png"), png).unwrap();
            let svg = render(
                f,
                FigureData::Recording(&a),
                ImageFormat::Svg,
                ImageSize::default(),
            )
            .unwrap();
            std::fs::write(format!("/tmp/inv/{name}_{f}.svg"), svg).unwrap();
        }
    }
}
#[allow(dead_code)]
fn svg() {}
