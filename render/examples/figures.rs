//! Regenerates the figures shown in the README, under `docs/figures/`, from the paper's cases:
//!
//! ```text
//! cargo run -p nearimpact-render --example figures [-- OUTPUT_DIR]
//! ```
//!
//! * `couples.png` — Figs. 7–8: `Kα` and `Kθ` along the target line at 100 mph, δ = 7.84 cm,
//!   for ξ = 0.6 … 1.4;
//! * `path.png` — Figs. 10–12: the simulated club path, ξ = 1, y = 0.5 y_max, ±10 ms;
//! * `torques.png` — Fig. 14: `Mα`, `Kα`, `Tα` through impact for the same simulation;
//! * `error_map.png` — Fig. 15: the fit to MacKenzie's golfer over the paper's search box.
//!
//! The output depends only on the code: the same commit writes the same bytes.

use std::error::Error;
use std::path::PathBuf;

use nearimpact_render::{render, Figure, FigureData, ImageFormat, ImageSize};
use nearimpact_solver::{
    fit, impact, simulate, FitSearch, LinePosition, Measured, Model, SimOptions, Swing, SwingParams,
};

/// The ξ values of the paper's Figs. 7–8.
const XI: [f64; 9] = [0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4];
/// Points along the accessible line per curve.
const Y_STEPS: usize = 101;

fn main() -> Result<(), Box<dyn Error>> {
    let out = std::env::args_os().nth(1).map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../docs/figures"),
        PathBuf::from,
    );
    std::fs::create_dir_all(&out)?;
    let model = Model::paper();

    let mut rows = Vec::with_capacity(XI.len() * Y_STEPS);
    for xi in XI {
        for i in 0..Y_STEPS {
            let swing = Swing::new(SwingParams {
                xi,
                position: LinePosition::Fraction(i as f64 / (Y_STEPS - 1) as f64),
                ..SwingParams::default()
            })?;
            rows.push(impact(&model, &swing)?);
        }
    }
    let simulation = simulate(
        &model,
        &Swing::new(SwingParams::default())?,
        &SimOptions::default(),
    )?;
    let search = FitSearch {
        include_grid: true,
        ..FitSearch::default()
    };
    let result = fit(&model, &Measured::MACKENZIE, &search)?;

    let sweep = FigureData::Sweep {
        model: &model,
        rows: &rows,
    };
    let figures = [
        ("couples.png", Figure::Couples, sweep),
        (
            "path.png",
            Figure::Path,
            FigureData::Simulation(&simulation),
        ),
        (
            "torques.png",
            Figure::Torques,
            FigureData::Simulation(&simulation),
        ),
        (
            "error_map.png",
            Figure::ErrorMap,
            FigureData::Fit {
                measured: &Measured::MACKENZIE,
                result: &result,
            },
        ),
    ];
    for (file, figure, data) in figures {
        let bytes = render(figure, data, ImageFormat::Png, ImageSize::default())?;
        let path = out.join(file);
        std::fs::write(&path, bytes)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
