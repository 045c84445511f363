//! Benchmarks of the pendulum fit to a recording (issue 9: the whole HTTP answer for one
//! second of recording within 2 ms median, so one fit should take well under 1 ms): 30 ms
//! at 1000 Hz cut at impact, noise-free and with 0.2 mm of marker noise, and through impact.

#[path = "../tests/support/recordings.rs"]
mod recordings;

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nearimpact_solver::{fit_pendulum, Model, PendulumOptions};
use recordings::{paper_swing, record, rng, Capture};

fn fits(c: &mut Criterion) {
    let model = Model::paper();
    let opts = PendulumOptions::default();
    let cases = [
        (
            "pendulum fit, 30 ms cut at impact, 1000 Hz, noise-free",
            false,
            0.0,
        ),
        (
            "pendulum fit, 30 ms cut at impact, 1000 Hz, 0.2 mm noise",
            false,
            0.2e-3,
        ),
        (
            "pendulum fit, ±30 ms through impact, 1000 Hz, 0.2 mm noise",
            true,
            0.2e-3,
        ),
    ];
    for (name, through, sigma_m) in cases {
        let capture = Capture {
            rate_hz: 1000.0,
            span_s: 0.03,
            through,
        };
        let clean = record(&model, &paper_swing(), capture);
        let rec = if sigma_m > 0.0 {
            clean.noisy(sigma_m, &mut rng(1))
        } else {
            clean
        };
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
