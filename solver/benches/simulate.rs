//! Benchmarks of the simulation (target: the default ±10 ms window at tolerance
//! `1e-10`, 41 samples, in at most 50 µs).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nearimpact_solver::{simulate, Couples, Model, SimOptions, Swing, SwingParams};

fn paper_swing() -> Swing {
    Swing::new(SwingParams::default()).expect("the paper's swing is valid")
}

/// The target case: the paper's swing, ±10 ms, 41 samples, tolerance 1e-10.
fn default_window(c: &mut Criterion) {
    let (model, swing, opts) = (Model::paper(), paper_swing(), SimOptions::default());
    c.bench_function("simulate ±10 ms, 41 samples, tol 1e-10", |b| {
        b.iter(|| simulate(black_box(&model), black_box(&swing), black_box(&opts)))
    });
}

/// The largest request the default limits admit: a 1 s window with 200,000 samples.
fn largest_request(c: &mut Criterion) {
    let (model, swing) = (Model::paper(), paper_swing());
    let opts = SimOptions {
        t_start_s: -0.5,
        t_end_s: 0.5,
        sample_interval_s: 1.0 / 199_999.0,
        ..SimOptions::default()
    };
    let mut group = c.benchmark_group("limits");
    group.sample_size(10);
    group.bench_function("simulate 1 s, 200,000 samples", |b| {
        b.iter(|| simulate(black_box(&model), black_box(&swing), black_box(&opts)))
    });
    // Couples large enough that the integrator runs into its step cap in both directions:
    // the most work a single request can cause.
    let wild = SimOptions {
        couples: Some(Couples {
            k_theta_n_m: 1e9,
            k_alpha_n_m: -1e9,
        }),
        ..SimOptions::default()
    };
    group.bench_function("simulate with 1e9 N m couples (step cap)", |b| {
        b.iter(|| simulate(black_box(&model), black_box(&swing), black_box(&wild)))
    });
    group.finish();
}

criterion_group!(benches, default_window, largest_request);
criterion_main!(benches);
