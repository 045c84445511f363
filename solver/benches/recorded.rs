//! Benchmark of the recorded-motion analysis (issue 9's target: one second of a 3-D recording
//! at 1000 Hz — grip, head and hub per frame — answered over HTTP in at most 2 ms median,
//! so the analysis itself should take well under 1 ms).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nearimpact_solver::recorded::testing::SyntheticSwing;
use nearimpact_solver::recorded::{analyze, FilterChoice, InverseOptions};

/// One second at 1000 Hz, 0.2 mm marker noise, the default analysis (automatic cutoff,
/// impact detected, local polynomial at impact, identification).
fn one_second_lab_recording(c: &mut Criterion) {
    let rec = SyntheticSwing {
        before_s: 0.8,
        after_s: 0.199,
        noise_m: 2e-4,
        ..SyntheticSwing::default()
    }
    .record()
    .expect("the paper's swing simulates");
    assert_eq!(rec.t_s.len(), 1000);
    let recording = rec.recording();
    let opts = InverseOptions::default();
    c.bench_function(
        "recorded/analyze 1 s at 1000 Hz, 3-D, hub, auto filter",
        |b| b.iter(|| analyze(black_box(&recording), black_box(&opts))),
    );
    let fixed = InverseOptions {
        filter: FilterChoice::CutoffHz(40.0),
        ..InverseOptions::default()
    };
    c.bench_function(
        "recorded/analyze 1 s at 1000 Hz, 3-D, hub, 40 Hz filter",
        |b| b.iter(|| analyze(black_box(&recording), black_box(&fixed))),
    );
}

criterion_group!(benches, one_second_lab_recording);
criterion_main!(benches);
