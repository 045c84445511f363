//! One impact evaluation (issue target: ≤ 50 ns).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nearimpact_solver::{impact, Model, Swing, SwingParams};

fn bench_impact(c: &mut Criterion) {
    let model = Model::paper();
    let swing = Swing::new(SwingParams::default()).unwrap();
    c.bench_function("impact/section_vii_swing", |b| {
        b.iter(|| impact(black_box(&model), black_box(&swing)))
    });
}

criterion_group!(benches, bench_impact);
criterion_main!(benches);
