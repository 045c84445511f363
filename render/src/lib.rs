//! # nearimpact-render
//!
//! Tables and pictures of the near-impact model's results: CSV rows whose header is the JSON
//! field names, and the paper's figures as SVG or PNG, drawn with a font shipped in the crate
//! so that nothing depends on the fonts of the machine.
//!
//! ```
//! use nearimpact_render::{Endpoint, Figure, RenderError};
//! assert_eq!(Figure::parse("couples", Endpoint::Sweep)?, Figure::Couples);
//! assert_eq!(Endpoint::Simulate.default_figure(), Figure::Path);
//! # Ok::<(), RenderError>(())
//! ```
//!
//! ## Layout
//!
//! * [`csv`] — CSV writers, generic over `serde::Serialize` rows, and the fit grid's cells.
//! * [`figures`] — [`render`] and its types; one module per endpoint's figures:
//!   [`figures::sweep`] (Figs. 3–9), [`figures::simulation`] (Figs. 10–14),
//!   [`figures::fit`] (Fig. 15), [`figures::recorded`] (Figs. 10–14 from a recorded swing).
//! * [`error`] — the one error type.
//! * [`gallery`] — the figures of the documentation, from the paper's cases.
//!
//! Figure numbers refer to the paper (R. D. Grober, "Forces and Torques Near to Impact in the
//! Golf Swing", 2020); equation numbers to the project's `model.md`.

pub mod csv;
pub mod error;
pub mod figures;
pub mod gallery;

pub use error::RenderError;
pub use figures::{
    render, Endpoint, Figure, FigureData, ImageFormat, ImageSize, DEFAULT_HEIGHT_PX,
    DEFAULT_WIDTH_PX, MAX_SIDE_PX, MIN_SIDE_PX,
};
