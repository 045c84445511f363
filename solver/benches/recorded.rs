//! Benchmark of the recorded-motion analysis (target: one second of a 3-D recording
//! at 1000 Hz — grip, head and hub per frame — answered over HTTP in at most 2 ms median,
//! so the analysis itself should take well under 1 ms).
//!
//! The recordings are the model's swing in the tilted lab with 0.2 mm of marker noise and a
//! hub per frame: 995 ms up to impact and none after (*cut*, as a recording stopped at ball
//! contact; 996 frames, the most the simulation's 1 s window gives), or 800 ms before and
//! 199 ms after (*through*, 1000 frames). The impact is
//! given at `t = 0`: the model's constant-couple motion, which no golfer makes for a second,
//! runs faster 0.8 s before impact than at it, so neither a contact nor the peak speed would
//! find it. The default analysis (automatic cutoff, the pendulum fit at impact with the hub,
//! identification) against the model-free local polynomial and a fixed cutoff.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nearimpact_solver::recorded::testing::SyntheticSwing;
use nearimpact_solver::recorded::{analyze, EstimatorChoice, FilterChoice, InverseOptions};

fn one_second_lab_recording(c: &mut Criterion) {
    let record = |before_s: f64, after_s: f64| {
        SyntheticSwing {
            before_s,
            after_s,
            noise_m: 2e-4,
            ..SyntheticSwing::default()
        }
        .record()
        .expect("the paper's swing simulates")
    };
    let cut = record(0.995, 0.0);
    let through = record(0.8, 0.199);
    let given = InverseOptions {
        impact_t_s: Some(0.0),
        ..InverseOptions::default()
    };
    let cases = [
        (
            "recorded/analyze 1 s at 1000 Hz, 3-D, hub, cut, auto filter, pendulum fit (default)",
            &cut,
            given,
        ),
        (
            "recorded/analyze 1 s at 1000 Hz, 3-D, hub, cut, auto filter, local polynomial",
            &cut,
            InverseOptions {
                impact_estimator: EstimatorChoice::LocalPolynomial,
                ..given
            },
        ),
        (
            "recorded/analyze 1 s at 1000 Hz, 3-D, hub, cut, 40 Hz filter, pendulum fit",
            &cut,
            InverseOptions {
                filter: FilterChoice::CutoffHz(40.0),
                ..given
            },
        ),
        (
            "recorded/analyze 1 s at 1000 Hz, 3-D, hub, through, auto filter, pendulum fit (default)",
            &through,
            given,
        ),
    ];
    for (name, rec, opts) in cases {
        assert!(rec.recording.t_s.len() >= 996);
        let recording = &rec.recording;
        let a = analyze(recording, &opts).expect("the recording analyses");
        assert_eq!(a.impact.t_s, 0.0);
        c.bench_function(name, |b| {
            b.iter(|| analyze(black_box(recording), black_box(&opts)))
        });
    }
}

criterion_group!(benches, one_second_lab_recording);
criterion_main!(benches);
