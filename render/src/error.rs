//! The one error type of the rendering crate.

use thiserror::Error;

use crate::figures::Endpoint;

/// Everything that can go wrong while turning results into a table or a picture.
///
/// The variants a client can cause (a bad figure name, a size out of bounds, data a figure
/// cannot be drawn from) carry what the caller needs to say so; the rest ([`Drawing`],
/// [`Encoding`], [`Font`]) are internal failures a server should log and report as its own.
///
/// [`Drawing`]: RenderError::Drawing
/// [`Encoding`]: RenderError::Encoding
/// [`Font`]: RenderError::Font
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RenderError {
    /// `?figure=` names no figure of this endpoint.
    #[error("unknown figure `{name}` for {}: expected one of {}", endpoint.path(), valid.join(", "))]
    UnknownFigure {
        /// The name given.
        name: String,
        /// The endpoint it was asked of.
        endpoint: Endpoint,
        /// The figure names that endpoint can draw.
        valid: &'static [&'static str],
    },
    /// The figure is not drawn from the results of the data's endpoint.
    #[error("figure `{figure}` is drawn from {} results, not from {} results", paths(expected), found.path())]
    WrongData {
        /// The figure asked for.
        figure: &'static str,
        /// The endpoints whose results it is drawn from.
        expected: &'static [Endpoint],
        /// The endpoint whose results were given.
        found: Endpoint,
    },
    /// The image width or height is outside the documented bounds.
    #[error("{field} = {value} px is out of bounds: must be between {min} and {max}")]
    SizeOutOfBounds {
        /// `width` or `height`.
        field: &'static str,
        /// The value given, px.
        value: u32,
        /// Smallest allowed, px.
        min: u32,
        /// Largest allowed, px.
        max: u32,
    },
    /// There is nothing (finite) to draw or tabulate.
    #[error("nothing to draw: {what}")]
    NoData {
        /// What was missing, e.g. `the sweep has no rows`.
        what: String,
    },
    /// A sweep mixes rows of different speeds or `δ`, so its curves share no one title.
    #[error(
        "the sweep mixes {field} = {first} and {other}: a figure shows one speed and one delta"
    )]
    MixedSweep {
        /// `club_speed_m_s` or `delta_m`.
        field: &'static str,
        /// The first row's value.
        first: f64,
        /// A later row's different value.
        other: f64,
    },
    /// The fit result has no error surface (`include_grid` was false).
    #[error("the error map needs the fit's error surface: ask the fit with include_grid = true")]
    MissingGrid,
    /// An error surface whose cell count does not match its axes.
    #[error("the error surface for delta = {delta_m} m has {found} cells, expected {expected}")]
    MalformedGrid {
        /// The panel's `δ`, m.
        delta_m: f64,
        /// `xi.len() × y_frac.len()`.
        expected: usize,
        /// `log10_error.len()`.
        found: usize,
    },
    /// A CSV row whose JSON form is not a flat object of numbers, booleans, strings and nulls.
    #[error("row {row} is not a flat record: {reason}")]
    NotFlat {
        /// Index of the row, from 0.
        row: usize,
        /// What was found instead.
        reason: String,
    },
    /// A CSV row whose fields differ from the first row's, so it would not fit the header.
    #[error("row {row} has fields [{found}], but the header is [{expected}]")]
    RaggedRows {
        /// Index of the row, from 0.
        row: usize,
        /// The header's field names, comma-separated.
        expected: String,
        /// The row's field names, comma-separated.
        found: String,
    },
    /// Serializing a row failed.
    #[error("could not serialize row {row}: {reason}")]
    Serialize {
        /// Index of the row, from 0.
        row: usize,
        /// The serializer's message.
        reason: String,
    },
    /// The shipped font could not be registered with the drawing library.
    #[error("the shipped font could not be loaded")]
    Font,
    /// The drawing library failed.
    #[error("drawing failed: {0}")]
    Drawing(String),
    /// Encoding the PNG failed.
    #[error("PNG encoding failed: {0}")]
    Encoding(String),
}

/// `/simulate or /inverse`.
fn paths(endpoints: &[Endpoint]) -> String {
    let paths: Vec<&str> = endpoints.iter().map(|e| e.path()).collect();
    paths.join(" or ")
}

impl<E> From<plotters::drawing::DrawingAreaErrorKind<E>> for RenderError
where
    E: std::error::Error + Send + Sync,
{
    fn from(e: plotters::drawing::DrawingAreaErrorKind<E>) -> Self {
        RenderError::Drawing(e.to_string())
    }
}

impl From<png::EncodingError> for RenderError {
    fn from(e: png::EncodingError) -> Self {
        RenderError::Encoding(e.to_string())
    }
}
