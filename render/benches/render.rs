//! What one figure costs the server: the default figure of each endpoint at the default size
//! (1000 × 700 px), as SVG and as PNG, from the paper's cases, and `POST /inverse`'s default
//! figure of one second of a noisy recording.
//!
//! `cargo bench -p nearimpact-render --bench render`

use criterion::{criterion_group, criterion_main, Criterion};

use nearimpact_render::{render, Figure, FigureData, ImageFormat, ImageSize};
use nearimpact_solver::recorded::testing::SyntheticSwing;
use nearimpact_solver::recorded::{analyze, InverseOptions};
use nearimpact_solver::{
    fit, impact, simulate, FitSearch, LinePosition, Measured, Model, SimOptions, Swing, SwingParams,
};

fn figures(c: &mut Criterion) {
    let model = Model::paper();
    // Figs. 7–8: five ξ curves of 101 points.
    let mut rows = Vec::new();
    for xi in [0.6, 0.8, 1.0, 1.2, 1.4] {
        for i in 0..=100 {
            let swing = Swing::new(SwingParams {
                xi,
                position: LinePosition::Fraction(f64::from(i) / 100.0),
                ..SwingParams::default()
            })
            .unwrap();
            rows.push(impact(&model, &swing).unwrap());
        }
    }
    let simulation = simulate(
        &model,
        &Swing::new(SwingParams::default()).unwrap(),
        &SimOptions::default(),
    )
    .unwrap();
    let search = FitSearch {
        include_grid: true,
        ..FitSearch::default()
    };
    let result = fit(&model, &Measured::MACKENZIE, &search).unwrap();
    // One second of the paper's swing recorded at 1000 Hz with 0.2 mm of marker noise.
    let recording = SyntheticSwing {
        before_s: 0.5,
        after_s: 0.5,
        noise_m: 2e-4,
        ..SyntheticSwing::default()
    }
    .record()
    .unwrap();
    let analysis = analyze(&recording.recording, &InverseOptions::default()).unwrap();
    let cases = [
        (
            Figure::Couples,
            FigureData::Sweep {
                model: &model,
                rows: &rows,
                mark: None,
            },
        ),
        (Figure::Path, FigureData::Simulation(&simulation)),
        (
            Figure::ErrorMap,
            FigureData::Fit {
                measured: &Measured::MACKENZIE,
                result: &result,
            },
        ),
        (Figure::Torques, FigureData::Recording(&analysis)),
    ];
    let mut group = c.benchmark_group("render");
    for (figure, data) in cases {
        for (format, ext) in [(ImageFormat::Svg, "svg"), (ImageFormat::Png, "png")] {
            let source = match data {
                FigureData::Recording(_) => "_recorded",
                _ => "",
            };
            group.bench_function(format!("{}{source}_{ext}", figure.name()), |b| {
                b.iter(|| render(figure, data, format, ImageSize::default()).unwrap())
            });
        }
    }
    group.finish();
}

criterion_group!(benches, figures);
criterion_main!(benches);
