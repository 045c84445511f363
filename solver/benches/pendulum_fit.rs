//! Benchmarks of the pendulum fit to a recording (the whole HTTP answer for one
//! second of recording within 2 ms median, so one fit should take well under 1 ms): 30 ms
//! at 1000 Hz cut at impact, noise-free and with 0.2 mm of marker noise, and through impact.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nearimpact_solver::recorded::testing::{Embedding, SyntheticHub, SyntheticSwing};
use nearimpact_solver::{fit_pendulum, Model, PendulumOptions};

fn fits(c: &mut Criterion) {
    let model = Model::paper();
    let opts = PendulumOptions::default();
    let cases = [
        (
            "pendulum fit, 30 ms cut at impact, 1000 Hz, noise-free",
            0.0,
            0.0,
        ),
        (
            "pendulum fit, 30 ms cut at impact, 1000 Hz, 0.2 mm noise",
            0.0,
            0.2e-3,
        ),
        (
            "pendulum fit, ±30 ms through impact, 1000 Hz, 0.2 mm noise",
            0.03,
            0.2e-3,
        ),
    ];
    for (name, after_s, noise_m) in cases {
        let swing = SyntheticSwing {
            before_s: 0.03,
            after_s,
            noise_m,
            embedding: Embedding::model_plane(),
            hub: SyntheticHub::None,
            ..SyntheticSwing::default()
        };
        let rec = swing
            .record()
            .expect("the paper's swing simulates")
            .in_plane(&swing.embedding);
        c.bench_function(name, |b| {
            b.iter(|| {
                fit_pendulum(
                    black_box(&model),
                    black_box(&rec.motion()),
                    rec.impact_index,
                    &opts,
                )
            })
        });
    }
}

criterion_group!(benches, fits);
criterion_main!(benches);
