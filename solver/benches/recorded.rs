//! Benchmark of the recorded-motion analysis (issue 9's target: one second of a 3-D recording
//! at 1000 Hz — grip, head and hub per frame — answered over HTTP in at most 2 ms median,
//! so the analysis itself should take well under 1 ms).
//!
//! The recording is the model's swing in the tilted lab, 0.2 mm of marker noise, 800 ms
//! before impact and 199 ms after it, with a ball contact at impact (the head slows to 70 %):
//! the analysis detects the contact and leaves the frames after it out, as on a real swing.
//! The default analysis (automatic cutoff, impact detected, the pendulum fit at impact with
//! the hub, identification) against the model-free local polynomial and a fixed cutoff.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nearimpact_solver::recorded::testing::SyntheticSwing;
use nearimpact_solver::recorded::{
    analyze, DetectedBy, EstimatorChoice, FilterChoice, InverseOptions,
};

fn one_second_lab_recording(c: &mut Criterion) {
    let rec = SyntheticSwing {
        before_s: 0.8,
        after_s: 0.199,
        noise_m: 2e-4,
        contact_speed_factor: Some(0.7),
        ..SyntheticSwing::default()
    }
    .record()
    .expect("the paper's swing simulates");
    assert_eq!(rec.t_s.len(), 1000);
    let recording = rec.recording();
    let cases = [
        (
            "recorded/analyze 1 s at 1000 Hz, 3-D, hub, auto filter, pendulum fit (default)",
            InverseOptions::default(),
        ),
        (
            "recorded/analyze 1 s at 1000 Hz, 3-D, hub, auto filter, local polynomial",
            InverseOptions {
                impact_estimator: EstimatorChoice::LocalPolynomial,
                ..InverseOptions::default()
            },
        ),
        (
            "recorded/analyze 1 s at 1000 Hz, 3-D, hub, 40 Hz filter, pendulum fit",
            InverseOptions {
                filter: FilterChoice::CutoffHz(40.0),
                ..InverseOptions::default()
            },
        ),
    ];
    for (name, opts) in cases {
        let a = analyze(&recording, &opts).expect("the recording analyses");
        assert_eq!(
            (a.impact.detected_by, a.impact.t_s),
            (DetectedBy::Contact, 0.0)
        );
        c.bench_function(name, |b| {
            b.iter(|| analyze(black_box(&recording), black_box(&opts)))
        });
    }
}

criterion_group!(benches, one_second_lab_recording);
criterion_main!(benches);
