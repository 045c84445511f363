//! SVG and PNG figures of the paper, drawn from the solver's results.
//!
//! One entry point, [`render`]: a [`Figure`] (parsed from the `?figure=` names of the HTTP
//! API with [`Figure::parse`]), the results it is drawn from ([`FigureData`]), an
//! [`ImageFormat`] and an [`ImageSize`]. Text uses the DejaVu Sans font shipped in the crate,
//! so rendering needs no fonts installed; nothing depends on the clock or on chance, so the
//! same inputs give the same bytes.
//!
//! * [`sweep`] — Figs. 3–9, from impact states over `y / y_max` for several `ξ`;
//! * [`simulation`] — Figs. 10–14, from a simulation near impact;
//! * [`recorded`] — Figs. 10–14 again, from a recorded swing's inverse dynamics;
//! * [`fit`] — Fig. 15, from a fit's error surfaces.
//!
//! Figs. 10–14 are one figure each whatever they are drawn from: [`motion`] draws them from
//! any source of poses, forces and torques over time, and the simulation and the recording
//! each say which of their values go where.

mod draw;
pub mod fit;
mod motion;
pub mod recorded;
pub mod simulation;
pub mod sweep;
mod text;

use std::fmt;
use std::sync::OnceLock;

use plotters::backend::{BitMapBackend, DrawingBackend, SVGBackend};
use plotters::coord::Shift;
use plotters::drawing::{DrawingArea, IntoDrawingArea};
use plotters::style::FontStyle;

use nearimpact_solver::recorded::Analysis;
use nearimpact_solver::{FitResult, ImpactState, Measured, Model, Simulation};

use crate::error::RenderError;

/// The family name the shipped font is registered under; SVG text names it too, so a viewer
/// without DejaVu falls back to its own sans-serif face.
pub(crate) const FONT_FAMILY: &str = "sans-serif";

/// DejaVu Sans 2.37 (licence in `assets/fonts/LICENSE-DejaVu.txt`).
static FONT_TTF: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Smallest width or height of an image, px.
pub const MIN_SIDE_PX: u32 = 200;
/// Largest width or height of an image, px.
pub const MAX_SIDE_PX: u32 = 4000;
/// Default image width, px.
pub const DEFAULT_WIDTH_PX: u32 = 1000;
/// Default image height, px.
pub const DEFAULT_HEIGHT_PX: u32 = 700;

/// The results a figure is drawn from, named by the endpoint that produces them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Endpoint {
    /// `POST /couples/sweep`: impact states over `y / y_max` for several `ξ`.
    Sweep,
    /// `POST /simulate`: a simulation near impact.
    Simulate,
    /// `POST /fit`: a fit to measured force and torques.
    Fit,
    /// `POST /inverse`: the inverse dynamics of a recorded swing.
    Inverse,
}

impl Endpoint {
    /// The HTTP path of the endpoint, for messages.
    ///
    /// # Example
    /// ```
    /// assert_eq!(nearimpact_render::Endpoint::Sweep.path(), "/couples/sweep");
    /// ```
    pub fn path(self) -> &'static str {
        match self {
            Endpoint::Sweep => "/couples/sweep",
            Endpoint::Simulate => "/simulate",
            Endpoint::Fit => "/fit",
            Endpoint::Inverse => "/inverse",
        }
    }

    /// The figures drawn from this endpoint's results, the default first.
    ///
    /// # Example
    /// ```
    /// use nearimpact_render::{Endpoint, Figure};
    /// assert_eq!(Endpoint::Fit.figures(), &[Figure::ErrorMap]);
    /// ```
    pub fn figures(self) -> &'static [Figure] {
        match self {
            Endpoint::Sweep => &[
                Figure::Couples,
                Figure::Geometry,
                Figure::AngularSpeeds,
                Figure::AngularAccelerations,
                Figure::HandleTorques,
            ],
            Endpoint::Simulate => &[Figure::Path, Figure::Forces, Figure::Torques],
            Endpoint::Fit => &[Figure::ErrorMap],
            Endpoint::Inverse => &[Figure::Torques, Figure::Forces, Figure::Path],
        }
    }

    /// The `?figure=` names this endpoint accepts, the default first.
    ///
    /// # Example
    /// ```
    /// use nearimpact_render::Endpoint;
    /// assert_eq!(Endpoint::Simulate.figure_names(), &["path", "forces", "torques"]);
    /// ```
    pub fn figure_names(self) -> &'static [&'static str] {
        match self {
            Endpoint::Sweep => &[
                "couples",
                "geometry",
                "angular_speeds",
                "angular_accelerations",
                "handle_torques",
            ],
            Endpoint::Simulate => &["path", "forces", "torques"],
            Endpoint::Fit => &["error_map"],
            Endpoint::Inverse => &["torques", "forces", "path"],
        }
    }

    /// The figure drawn when `?figure=` is absent.
    ///
    /// # Example
    /// ```
    /// use nearimpact_render::{Endpoint, Figure};
    /// assert_eq!(Endpoint::Sweep.default_figure(), Figure::Couples);
    /// ```
    pub fn default_figure(self) -> Figure {
        self.figures()[0]
    }
}

impl fmt::Display for Endpoint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.path())
    }
}

/// A figure of the paper, by its `?figure=` name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Figure {
    /// `geometry` (Fig. 3): the poses of the double pendulum with the head on the target line.
    Geometry,
    /// `angular_speeds` (Fig. 4): `θ̇` and `φ̇` against `y / y_max`.
    AngularSpeeds,
    /// `angular_accelerations` (Figs. 5–6): `φ̈` and `θ̈` per `ξ`, unrealizable parts dashed.
    AngularAccelerations,
    /// `couples` (Figs. 7–8): `Kα` and `Kθ` per `ξ`, unrealizable parts dashed.
    Couples,
    /// `handle_torques` (Fig. 9): the terms of eq. 51 in the frame of the hands.
    HandleTorques,
    /// `path` (Figs. 10–12): the club's positions, head path and force arrows at the hands.
    /// From a simulation or a recording.
    Path,
    /// `forces` (Fig. 13): force components over time; from a simulation, theory against
    /// inverse dynamics, from a recording, the recovered force with its values at impact.
    Forces,
    /// `torques` (Fig. 14): `Mα`, `Kα`, `Tα` over time; from a simulation with `Mα + Kα`
    /// from inverse dynamics, from a recording with its values at impact.
    Torques,
    /// `error_map` (Fig. 15): `log10 E` per `δ` panel, best cell marked.
    ErrorMap,
}

impl Figure {
    /// The figure `name` of `endpoint`.
    ///
    /// # Errors
    /// [`RenderError::UnknownFigure`], listing the endpoint's valid names, when `name` is
    /// not one of them (names are exact: lower case, underscores).
    ///
    /// # Example
    /// ```
    /// use nearimpact_render::{Endpoint, Figure, RenderError};
    /// assert_eq!(Figure::parse("torques", Endpoint::Simulate).unwrap(), Figure::Torques);
    /// let err = Figure::parse("torques", Endpoint::Fit).unwrap_err();
    /// assert!(matches!(err, RenderError::UnknownFigure { valid: &["error_map"], .. }));
    /// ```
    pub fn parse(name: &str, endpoint: Endpoint) -> Result<Figure, RenderError> {
        endpoint
            .figures()
            .iter()
            .copied()
            .find(|f| f.name() == name)
            .ok_or_else(|| RenderError::UnknownFigure {
                name: name.to_owned(),
                endpoint,
                valid: endpoint.figure_names(),
            })
    }

    /// The figure's `?figure=` name.
    ///
    /// # Example
    /// ```
    /// assert_eq!(nearimpact_render::Figure::ErrorMap.name(), "error_map");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            Figure::Geometry => "geometry",
            Figure::AngularSpeeds => "angular_speeds",
            Figure::AngularAccelerations => "angular_accelerations",
            Figure::Couples => "couples",
            Figure::HandleTorques => "handle_torques",
            Figure::Path => "path",
            Figure::Forces => "forces",
            Figure::Torques => "torques",
            Figure::ErrorMap => "error_map",
        }
    }

    /// The endpoints whose results the figure is drawn from.
    ///
    /// # Example
    /// ```
    /// use nearimpact_render::{Endpoint, Figure};
    /// assert_eq!(Figure::Forces.endpoints(), &[Endpoint::Simulate, Endpoint::Inverse]);
    /// assert_eq!(Figure::ErrorMap.endpoints(), &[Endpoint::Fit]);
    /// ```
    pub fn endpoints(self) -> &'static [Endpoint] {
        match self {
            Figure::Geometry
            | Figure::AngularSpeeds
            | Figure::AngularAccelerations
            | Figure::Couples
            | Figure::HandleTorques => &[Endpoint::Sweep],
            Figure::Path | Figure::Forces | Figure::Torques => {
                &[Endpoint::Simulate, Endpoint::Inverse]
            }
            Figure::ErrorMap => &[Endpoint::Fit],
        }
    }
}

impl fmt::Display for Figure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The results a figure is drawn from.
#[derive(Debug, Clone, Copy)]
pub enum FigureData<'a> {
    /// A sweep: impact states at one speed and `δ`, over `y / y_max` for one or more `ξ`, in
    /// any order. The model gives `B` for Fig. 9.
    Sweep {
        /// The model the rows were computed with.
        model: &'a Model,
        /// The impact states.
        rows: &'a [ImpactState],
        /// One swing at the sweep's speed and `δ` to mark on the per-`ξ` figures (`couples`,
        /// `angular_accelerations`): a filled dot at its `y / y_max` on each panel, named in
        /// the legend. The other figures of a sweep do not show it.
        mark: Option<&'a ImpactState>,
    },
    /// A simulation near impact.
    Simulation(&'a Simulation),
    /// A fit, with the measurement it was fitted to (for the title).
    Fit {
        /// What was measured.
        measured: &'a Measured,
        /// The fit; the error map needs its `grid`.
        result: &'a FitResult,
    },
    /// A recorded swing's analysis: its frames, its values at impact and, with a hub, the
    /// model's values for the identified swing.
    Recording(&'a Analysis),
}

impl FigureData<'_> {
    /// The endpoint these results come from.
    ///
    /// # Example
    /// ```
    /// use nearimpact_render::{Endpoint, FigureData};
    /// let model = nearimpact_solver::Model::paper();
    /// let data = FigureData::Sweep { model: &model, rows: &[], mark: None };
    /// assert_eq!(data.endpoint(), Endpoint::Sweep);
    /// ```
    pub fn endpoint(&self) -> Endpoint {
        match self {
            FigureData::Sweep { .. } => Endpoint::Sweep,
            FigureData::Simulation(_) => Endpoint::Simulate,
            FigureData::Fit { .. } => Endpoint::Fit,
            FigureData::Recording(_) => Endpoint::Inverse,
        }
    }
}

/// The image formats a figure can be drawn in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ImageFormat {
    /// `image/svg+xml`: vector, text as `<text>` elements.
    Svg,
    /// `image/png`: 8-bit RGB.
    Png,
}

impl ImageFormat {
    /// The media type, for `Content-Type`.
    ///
    /// # Example
    /// ```
    /// assert_eq!(nearimpact_render::ImageFormat::Png.media_type(), "image/png");
    /// ```
    pub fn media_type(self) -> &'static str {
        match self {
            ImageFormat::Svg => "image/svg+xml",
            ImageFormat::Png => "image/png",
        }
    }

    /// The format of a media type (`image/svg+xml` or `image/png`, ASCII case-insensitive,
    /// parameters after `;` ignored), or `None`.
    ///
    /// # Example
    /// ```
    /// use nearimpact_render::ImageFormat;
    /// assert_eq!(ImageFormat::from_media_type("image/SVG+xml; q=0.9"), Some(ImageFormat::Svg));
    /// assert_eq!(ImageFormat::from_media_type("text/csv"), None);
    /// ```
    pub fn from_media_type(media_type: &str) -> Option<ImageFormat> {
        let essence = media_type.split(';').next().unwrap_or("").trim();
        [ImageFormat::Svg, ImageFormat::Png]
            .into_iter()
            .find(|f| f.media_type().eq_ignore_ascii_case(essence))
    }
}

/// The size of an image, px; each side within [`MIN_SIDE_PX`]`..=`[`MAX_SIDE_PX`].
///
/// # Example
/// ```
/// use nearimpact_render::ImageSize;
/// assert_eq!(ImageSize::default(), ImageSize { width_px: 1000, height_px: 700 });
/// assert!(ImageSize::new(100, 700).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ImageSize {
    /// Width, px (default: [`DEFAULT_WIDTH_PX`] = 1000).
    pub width_px: u32,
    /// Height, px (default: [`DEFAULT_HEIGHT_PX`] = 700).
    pub height_px: u32,
}

impl Default for ImageSize {
    fn default() -> Self {
        ImageSize {
            width_px: DEFAULT_WIDTH_PX,
            height_px: DEFAULT_HEIGHT_PX,
        }
    }
}

impl ImageSize {
    /// A checked size.
    ///
    /// # Errors
    /// [`RenderError::SizeOutOfBounds`] naming `width` or `height` when a side is outside
    /// [`MIN_SIDE_PX`]`..=`[`MAX_SIDE_PX`].
    ///
    /// # Example
    /// ```
    /// use nearimpact_render::{ImageSize, RenderError};
    /// let err = ImageSize::new(1000, 5000).unwrap_err();
    /// assert!(matches!(err, RenderError::SizeOutOfBounds { field: "height", value: 5000, .. }));
    /// ```
    pub fn new(width_px: u32, height_px: u32) -> Result<ImageSize, RenderError> {
        let size = ImageSize {
            width_px,
            height_px,
        };
        size.check()?;
        Ok(size)
    }

    fn check(&self) -> Result<(), RenderError> {
        for (field, value) in [("width", self.width_px), ("height", self.height_px)] {
            if !(MIN_SIDE_PX..=MAX_SIDE_PX).contains(&value) {
                return Err(RenderError::SizeOutOfBounds {
                    field,
                    value,
                    min: MIN_SIDE_PX,
                    max: MAX_SIDE_PX,
                });
            }
        }
        Ok(())
    }
}

/// Draws `figure` from `data` as an SVG document or a PNG image of `size`.
///
/// # Errors
/// * [`RenderError::SizeOutOfBounds`] for a side outside [`MIN_SIDE_PX`]`..=`[`MAX_SIDE_PX`];
/// * [`RenderError::WrongData`] when `data` comes from an endpoint the figure is not drawn
///   from;
/// * [`RenderError::NoData`] when there is nothing finite to draw (no rows, no samples, no
///   frames, an error surface with no admissible cell);
/// * [`RenderError::MixedSweep`] for a sweep mixing speeds or `δ`, or a marked swing of
///   another speed or `δ` than its rows;
/// * [`RenderError::MissingGrid`] / [`RenderError::MalformedGrid`] for an error map without
///   a usable error surface;
/// * [`RenderError::Font`], [`RenderError::Drawing`], [`RenderError::Encoding`] for failures
///   of the drawing library or the PNG encoder.
///
/// # Example
/// ```
/// use nearimpact_render::{render, Figure, FigureData, ImageFormat, ImageSize};
/// use nearimpact_solver::{impact, LinePosition, Model, Swing, SwingParams};
/// let model = Model::paper();
/// let rows: Vec<_> = (0..=10)
///     .map(|i| {
///         let swing = SwingParams { position: LinePosition::Fraction(i as f64 / 10.0),
///                                   ..SwingParams::default() };
///         impact(&model, &Swing::new(swing)?)
///     })
///     .collect::<Result<_, _>>()?;
/// let svg = render(Figure::Couples, FigureData::Sweep { model: &model, rows: &rows, mark: None },
///                  ImageFormat::Svg, ImageSize::default())?;
/// assert!(String::from_utf8(svg)?.contains("y / y_max"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn render(
    figure: Figure,
    data: FigureData<'_>,
    format: ImageFormat,
    size: ImageSize,
) -> Result<Vec<u8>, RenderError> {
    size.check()?;
    if !figure.endpoints().contains(&data.endpoint()) {
        return Err(RenderError::WrongData {
            figure: figure.name(),
            expected: figure.endpoints(),
            found: data.endpoint(),
        });
    }
    register_font()?;
    let dims = (size.width_px, size.height_px);
    match format {
        ImageFormat::Svg => {
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, dims).into_drawing_area();
                draw_figure(figure, &data, &root)?;
                root.present()?;
            }
            Ok(svg.into_bytes())
        }
        ImageFormat::Png => {
            let mut rgb = vec![255u8; dims.0 as usize * dims.1 as usize * 3];
            {
                let bitmap = BitMapBackend::with_buffer(&mut rgb, dims);
                let root = text::Typeset::new(bitmap, FONT_TTF)
                    .ok_or(RenderError::Font)?
                    .into_drawing_area();
                draw_figure(figure, &data, &root)?;
                root.present()?;
            }
            encode_png(&rgb, dims)
        }
    }
}

/// Dispatches to the figure's module.
fn draw_figure<DB>(
    figure: Figure,
    data: &FigureData<'_>,
    root: &DrawingArea<DB, Shift>,
) -> Result<(), RenderError>
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
{
    match (figure, *data) {
        (Figure::Geometry, FigureData::Sweep { model, rows, .. }) => {
            sweep::geometry(root, model, rows)
        }
        (Figure::AngularSpeeds, FigureData::Sweep { model, rows, .. }) => {
            sweep::angular_speeds(root, model, rows)
        }
        (Figure::AngularAccelerations, FigureData::Sweep { rows, mark, .. }) => {
            sweep::angular_accelerations(root, rows, mark)
        }
        (Figure::Couples, FigureData::Sweep { rows, mark, .. }) => sweep::couples(root, rows, mark),
        (Figure::HandleTorques, FigureData::Sweep { model, rows, .. }) => {
            sweep::handle_torques(root, model, rows)
        }
        (Figure::Path, FigureData::Simulation(sim)) => simulation::path(root, sim),
        (Figure::Forces, FigureData::Simulation(sim)) => simulation::forces(root, sim),
        (Figure::Torques, FigureData::Simulation(sim)) => simulation::torques(root, sim),
        (Figure::ErrorMap, FigureData::Fit { measured, result }) => {
            fit::error_map(root, measured, result)
        }
        (Figure::Path, FigureData::Recording(analysis)) => recorded::path(root, analysis),
        (Figure::Forces, FigureData::Recording(analysis)) => recorded::forces(root, analysis),
        (Figure::Torques, FigureData::Recording(analysis)) => recorded::torques(root, analysis),
        // `render` has checked that the figure is drawn from the data's endpoint.
        (figure, data) => Err(RenderError::WrongData {
            figure: figure.name(),
            expected: figure.endpoints(),
            found: data.endpoint(),
        }),
    }
}

/// Registers the shipped font with plotters, once per process.
fn register_font() -> Result<(), RenderError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, FONT_TTF).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(RenderError::Font)
    }
}

/// 8-bit RGB to PNG. The encoder writes no time or text chunks, so equal pixels give equal bytes.
fn encode_png(rgb: &[u8], (width, height): (u32, u32)) -> Result<Vec<u8>, RenderError> {
    let mut out = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut out, width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::Default);
        encoder.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
        let mut writer = encoder.write_header()?;
        writer.write_image_data(rgb)?;
        writer.finish()?;
    }
    Ok(out)
}
