//! The fit of model.md §6 against MacKenzie's measurement.
//!
//! * `fit/paper_grid_4x161x301` — the target (≤ 2 ms on 2 cores): δ = 2, 3, 4, 5 in,
//!   ξ 0.6–1.4 in 161 steps, y_frac 0–1 in 301 steps, no refinement, no surface returned.
//! * `fit/paper_grid_4x161x301_with_surface` — the same with the `log10 E` surface returned.
//! * `fit/default_search_refined` — the service's default: 4 × 81 × 101 plus Nelder–Mead.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nearimpact_solver::{fit, FitSearch, Measured, Model, Range};

fn paper_grid() -> FitSearch {
    FitSearch {
        xi: Range {
            min: 0.6,
            max: 1.4,
            steps: 161,
        },
        y_frac: Range {
            min: 0.0,
            max: 1.0,
            steps: 301,
        },
        refine: false,
        ..FitSearch::default()
    }
}

fn bench_fit(c: &mut Criterion) {
    let model = Model::paper();
    let measured = Measured::MACKENZIE;

    let grid = paper_grid();
    c.bench_function("fit/paper_grid_4x161x301", |b| {
        b.iter(|| fit(black_box(&model), black_box(&measured), black_box(&grid)).unwrap())
    });

    let with_surface = FitSearch {
        include_grid: true,
        ..paper_grid()
    };
    c.bench_function("fit/paper_grid_4x161x301_with_surface", |b| {
        b.iter(|| {
            fit(
                black_box(&model),
                black_box(&measured),
                black_box(&with_surface),
            )
            .unwrap()
        })
    });

    let default = FitSearch::default();
    c.bench_function("fit/default_search_refined", |b| {
        b.iter(|| fit(black_box(&model), black_box(&measured), black_box(&default)).unwrap())
    });
}

criterion_group!(benches, bench_fit);
criterion_main!(benches);
