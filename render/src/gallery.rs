//! The figures shown in the documentation, drawn from the paper's cases.
//!
//! `cargo run -p nearimpact-render --example figures` writes them under `docs/figures/`; a test
//! checks that the committed files are byte for byte what [`readme_figures`] draws, so the
//! pictures in the documentation cannot drift from the code.

use nearimpact_solver::recorded::{
    analyze, Dimensions, Hub, InverseOptions, Recording, RecordingError, UnitsSource,
};
use nearimpact_solver::{
    fit, impact, simulate, FitSearch, LinePosition, Measured, Model, SimOptions, SolverError,
    Swing, SwingParams,
};
use thiserror::Error;

use crate::{render, Figure, FigureData, ImageFormat, ImageSize, RenderError};

/// The ξ values of the sweep figures: 0.6 to 1.4 in steps of 0.1, the range of the paper's
/// Figs. 5–8 and of its fit.
pub const SWEEP_XI: [f64; 9] = [0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4];
/// Points along the accessible line per curve of the sweep figures.
pub const SWEEP_Y_STEPS: usize = 101;

/// Why a documentation figure could not be drawn.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GalleryError {
    /// The solver rejected one of the paper's cases (a bug: they are all valid).
    #[error("the solver failed: {0}")]
    Solver(#[from] SolverError),
    /// Drawing failed.
    #[error("rendering failed: {0}")]
    Render(#[from] RenderError),
    /// The example recording could not be read or analysed (a bug: it is the model's motion).
    #[error("the example recording: {0}")]
    Recording(String),
}

impl From<RecordingError> for GalleryError {
    fn from(e: RecordingError) -> Self {
        GalleryError::Recording(e.to_string())
    }
}

/// The project's example recording, `examples/recordings/swing.json`: the body of
/// `POST /inverse` in the documentation.
const EXAMPLE_RECORDING: &str = include_str!("../../examples/recordings/swing.json");

/// The example recording: its times and its grip, head and hub points, read with serde_json
/// as plain arrays (the service's own reader lives in the service).
fn example_recording() -> Result<Recording, GalleryError> {
    #[derive(serde::Deserialize)]
    struct Motion {
        t_s: Vec<f64>,
        hands_m: Vec<[f64; 3]>,
        head_m: Vec<[f64; 3]>,
        hub_m: Vec<[f64; 3]>,
    }
    #[derive(serde::Deserialize)]
    struct Body {
        motion: Motion,
    }
    let body: Body = serde_json::from_str(EXAMPLE_RECORDING)
        .map_err(|e| GalleryError::Recording(e.to_string()))?;
    let points = |p: Vec<[f64; 3]>| p.into_iter().map(Some).collect();
    let m = body.motion;
    Ok(Recording {
        t_s: m.t_s,
        frame_rate_hz: None,
        dimensions: Dimensions::Three,
        hands_m: points(m.hands_m),
        head_m: points(m.head_m),
        hub_m: Some(Hub::PerFrame(points(m.hub_m))),
        labels: Vec::new(),
        events: Vec::new(),
        units_source: UnitsSource::Metres,
        warnings: Vec::new(),
    })
}

/// One documentation figure: its file name under `docs/figures/` and its PNG bytes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GalleryFigure {
    /// The file name, e.g. `couples.png`.
    pub file_name: &'static str,
    /// The PNG image, at the default size.
    pub png: Vec<u8>,
}

/// Draws the documentation's figures, all at the default 1000 × 700 px, from the paper's cases:
///
/// * `geometry.png` — Fig. 3: the poses with the head on the target line, 100 mph,
///   δ = 7.84 cm, ξ = 1;
/// * `couples.png` — Figs. 7–8: `Kα` and `Kθ` along the line at 100 mph, δ = 7.84 cm, for
///   ξ = 0.6 … 1.4;
/// * `path.png` — Figs. 10–12: the simulated club path, ξ = 1, y = 0.5 y_max, ±10 ms;
/// * `torques.png` — Fig. 14: `Mα`, `Kα`, `Tα` through impact for the same simulation;
/// * `error_map.png` — Fig. 15: the fit to MacKenzie's golfer over the paper's search box;
/// * `recorded_torques.png` — Fig. 14 from `examples/recordings/swing.json` as
///   `POST /inverse` draws it (`Accept: image/png`).
///
/// Nothing depends on the clock, the machine's fonts or chance: the same code draws the same
/// bytes.
///
/// # Errors
/// [`GalleryError`] if the solver or the renderer fails (neither should, on these cases).
///
/// # Example
/// ```no_run
/// let figures = nearimpact_render::gallery::readme_figures()?;
/// assert!(figures.iter().any(|f| f.file_name == "couples.png"));
/// # Ok::<(), nearimpact_render::gallery::GalleryError>(())
/// ```
pub fn readme_figures() -> Result<Vec<GalleryFigure>, GalleryError> {
    let model = Model::paper();
    let mut rows = Vec::with_capacity(SWEEP_XI.len() * SWEEP_Y_STEPS);
    for xi in SWEEP_XI {
        for i in 0..SWEEP_Y_STEPS {
            let swing = Swing::new(SwingParams {
                xi,
                position: LinePosition::Fraction(i as f64 / (SWEEP_Y_STEPS - 1) as f64),
                ..SwingParams::default()
            })?;
            rows.push(impact(&model, &swing)?);
        }
    }
    // Fig. 3 shows one path: the paper's ξ = 1.
    let circle: Vec<_> = rows.iter().copied().filter(|r| r.xi == 1.0).collect();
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
    let recording = example_recording()?;
    let analysis = analyze(&recording, &InverseOptions::default())?;

    let figures = [
        (
            "geometry.png",
            Figure::Geometry,
            FigureData::Sweep {
                model: &model,
                rows: &circle,
                mark: None,
            },
        ),
        (
            "couples.png",
            Figure::Couples,
            FigureData::Sweep {
                model: &model,
                rows: &rows,
                mark: None,
            },
        ),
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
        (
            "recorded_torques.png",
            Figure::Torques,
            FigureData::Recording(&analysis),
        ),
    ];
    figures
        .into_iter()
        .map(|(file_name, figure, data)| {
            let png = render(figure, data, ImageFormat::Png, ImageSize::default())?;
            Ok(GalleryFigure { file_name, png })
        })
        .collect()
}
