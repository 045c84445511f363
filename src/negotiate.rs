//! Content negotiation: which representation of a result a request gets, and how to build it.
//!
//! Every route that answers in more than JSON calls [`negotiate`] first, with the request's
//! headers, its query string and what the route can [`Offer`], and [`Choice::answer`] last,
//! inside the same blocking task as the computation (drawing a figure is CPU work too).
//!
//! * `Accept` is read as RFC 9110 §12.5.1 says: each media range may carry a `q` weight;
//!   a media type takes the weight of the most specific range that matches it (`text/csv`
//!   over `text/*` over `*/*`), `q=0` refuses it. Among the media types of highest weight,
//!   the one named by the more specific range wins, then the one whose range comes first in
//!   the header, then the route's own order (JSON first). Parameters other than `q` are
//!   ignored. No `Accept`, an empty one or `*/*` gives JSON. An `Accept` that admits none of
//!   the route's media types is a 406 listing them.
//! * `?figure=`, `?width=`, `?height=` pick the picture; they are checked whatever the
//!   `Accept`, so that a typo does not wait for the day an image is asked for. Routes without
//!   figures take no query parameters.

use axum::http::header::{self, HeaderMap, HeaderValue};
use axum::response::{IntoResponse, Response};
use headers_accept::Accept;
use mediatype::{names, MediaType, MediaTypeBuf, ReadParams};
use nearimpact_render::{
    csv, Endpoint, Figure, ImageFormat, ImageSize, RenderError, DEFAULT_HEIGHT_PX,
    DEFAULT_WIDTH_PX, MAX_SIDE_PX, MIN_SIDE_PX,
};
use serde::Serialize;

use crate::error::{ApiError, FieldError};
use crate::respond::respond;
use crate::schema::ImpactState;

/// `application/json`.
pub(crate) const JSON: &str = "application/json";
/// `text/csv`, the media type of tables.
pub(crate) const CSV: &str = "text/csv";
/// The `Content-Type` of tables: UTF-8, and a header row (RFC 4180).
const CSV_CONTENT_TYPE: &str = "text/csv; charset=utf-8; header=present";
/// `image/svg+xml`.
pub(crate) const SVG: &str = "image/svg+xml";
/// `image/png`.
pub(crate) const PNG: &str = "image/png";

/// What a route can answer with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Offer {
    /// JSON, or its records as a CSV table.
    Table,
    /// JSON, a CSV table, or one of the endpoint's figures as SVG or PNG.
    Figures(Endpoint),
}

impl Offer {
    /// The media types of this offer, the default first.
    pub(crate) fn media_types(self) -> &'static [&'static str] {
        match self {
            Offer::Table => &[JSON, CSV],
            Offer::Figures(_) => &[JSON, CSV, SVG, PNG],
        }
    }
}

/// The representation chosen for a request.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Choice {
    /// `application/json`.
    Json,
    /// `text/csv`.
    Csv,
    /// A figure as `image/svg+xml` or `image/png`.
    Image {
        /// The figure asked for by `?figure=`, or the endpoint's default.
        figure: Figure,
        /// SVG or PNG.
        format: ImageFormat,
        /// `?width=` × `?height=`, px (default: 1000 × 700).
        size: ImageSize,
    },
}

/// The representation of the answer to a request with these `headers` and this `query`
/// string, among what the route can `offer`.
///
/// # Errors
/// [`ApiError::NotAcceptable`] when `Accept` admits none of the offer's media types;
/// [`ApiError::InvalidInput`] naming `figure`, `width` or `height` for a name the endpoint
/// does not draw or a side outside 200–4000 px, or naming an unknown or repeated parameter.
pub(crate) fn negotiate(
    headers: &HeaderMap,
    query: Option<&str>,
    offer: Offer,
) -> Result<Choice, ApiError> {
    let media_type = choose(headers, offer)?;
    let picture = picture_params(query.unwrap_or_default(), offer)?;
    let format = ImageFormat::from_media_type(media_type);
    Ok(match (media_type, format, picture) {
        (CSV, ..) => Choice::Csv,
        (_, Some(format), Some(picture)) => Choice::Image {
            figure: picture.figure,
            format,
            size: picture.size,
        },
        // `choose` offers images only to routes with figures, which have picture parameters.
        _ => Choice::Json,
    })
}

/// The offer's media types as `mediatype` values, in the order of [`Offer::media_types`].
const MEDIA_TYPES: [(&str, MediaType<'static>); 4] = [
    (JSON, MediaType::new(names::APPLICATION, names::JSON)),
    (CSV, MediaType::new(names::TEXT, names::CSV)),
    (
        SVG,
        MediaType::from_parts(names::IMAGE, names::SVG, Some(names::XML), &[]),
    ),
    (PNG, MediaType::new(names::IMAGE, names::PNG)),
];

/// The media type `Accept` prefers among the offer's, chosen by `headers-accept` (RFC 9110
/// §12.5.1: the most specific range decides a type's weight; at equal weight the more
/// specific range, then the earlier one, then the offer's order).
fn choose(headers: &HeaderMap, offer: Offer) -> Result<&'static str, ApiError> {
    let values: Vec<String> = headers
        .get_all(header::ACCEPT)
        .iter()
        .map(|v| String::from_utf8_lossy(v.as_bytes()).into_owned())
        .collect();
    let accept = values.join(", ");
    if accept.trim().is_empty() {
        return Ok(JSON);
    }
    let offered = &MEDIA_TYPES[..offer.media_types().len()];
    let ranges: Vec<String> = accept.split(',').filter_map(media_range).collect();
    let best = ranges.join(", ").parse::<Accept>().ok().and_then(|accept| {
        let best = accept.negotiate(offered.iter().map(|(_, media_type)| media_type))?;
        offered
            .iter()
            .find(|(_, m)| m == best)
            .map(|(name, _)| *name)
    });
    best.ok_or_else(|| ApiError::NotAcceptable {
        accept,
        available: offer.media_types().to_vec(),
    })
}

/// One media range of an `Accept` header as `headers-accept` reads it, or `None` for a range
/// that cannot be matched: not `type/subtype` (a bare `*`, which some clients send, is `*/*`),
/// `*/subtype`, or a `q` that is not a number from 0 to 1. `headers-accept` refuses a whole
/// header for one such range, and matches parameters exactly: they are dropped here but for
/// `q`, written with three decimals at most (RFC 9110 §12.4.2; more are rounded).
fn media_range(item: &str) -> Option<String> {
    let item = item.trim();
    let range: MediaTypeBuf = match item.strip_prefix('*') {
        Some(rest) if rest.is_empty() || rest.starts_with(';') => format!("*/*{rest}").parse(),
        _ => item.parse(),
    }
    .ok()?;
    if range.ty() == names::_STAR && range.subty() != names::_STAR {
        return None;
    }
    let essence = range.essence().to_string();
    let Some(q) = range.get_param(names::Q) else {
        return Some(essence);
    };
    let q: f64 = q.as_str().parse().ok()?;
    let q_milli = (0.0..=1.0)
        .contains(&q)
        .then(|| (q * 1000.0).round() as u16)?;
    Some(match q_milli {
        1000 => essence,
        q_milli => format!("{essence};q=0.{q_milli:03}"),
    })
}

/// `?figure=`, `?width=`, `?height=`, with their defaults.
#[derive(Debug)]
struct PictureParams {
    figure: Figure,
    size: ImageSize,
}

/// Parses the query string of a route that can `offer`: the picture parameters of a route
/// with figures, nothing for one without.
fn picture_params(query: &str, offer: Offer) -> Result<Option<PictureParams>, ApiError> {
    let endpoint = match offer {
        Offer::Figures(endpoint) => Some(endpoint),
        Offer::Table => None,
    };
    let mut figure = None;
    let mut width = None;
    let mut height = None;
    let (pairs, mut errors) = crate::extract::query_pairs(query);
    for (name, value) in pairs {
        let slot = match (name.as_str(), endpoint) {
            ("figure", Some(_)) => &mut figure,
            ("width", Some(_)) => &mut width,
            ("height", Some(_)) => &mut height,
            (other, Some(_)) => {
                errors.push(FieldError::new(
                    other,
                    "unknown query parameter: this route takes `figure`, `width` and `height`",
                ));
                continue;
            }
            (other, None) => {
                errors.push(FieldError::new(
                    other,
                    "unknown query parameter: this route takes none (it draws no figures)",
                ));
                continue;
            }
        };
        *slot = Some(value);
    }
    let Some(endpoint) = endpoint else {
        return match errors.is_empty() {
            true => Ok(None),
            false => Err(ApiError::InvalidInput { errors }),
        };
    };
    let figure = match figure.as_deref() {
        None => Some(endpoint.default_figure()),
        Some(name) => match Figure::parse(name, endpoint) {
            Ok(figure) => Some(figure),
            Err(err) => {
                errors.push(render_field_error(&err, "figure"));
                None
            }
        },
    };
    let width_px = side("width", width.as_deref(), DEFAULT_WIDTH_PX, &mut errors);
    let height_px = side("height", height.as_deref(), DEFAULT_HEIGHT_PX, &mut errors);
    match (figure, width_px, height_px, errors.is_empty()) {
        (Some(figure), Some(width_px), Some(height_px), true) => {
            let size = ImageSize::new(width_px, height_px).map_err(|e| render_error(&e))?;
            Ok(Some(PictureParams { figure, size }))
        }
        _ => Err(ApiError::InvalidInput { errors }),
    }
}

/// One side of the image, px: `value` parsed and checked against the bounds, or `default`.
fn side(
    name: &'static str,
    value: Option<&str>,
    default: u32,
    errors: &mut Vec<FieldError>,
) -> Option<u32> {
    let Some(value) = value else {
        return Some(default);
    };
    let bounds = format!("a whole number of pixels from {MIN_SIDE_PX} to {MAX_SIDE_PX}");
    match value.trim().parse::<u32>() {
        Ok(px) if (MIN_SIDE_PX..=MAX_SIDE_PX).contains(&px) => Some(px),
        Ok(px) => {
            errors.push(FieldError::new(
                name,
                format!("{name} = {px} px is out of bounds: must be {bounds}"),
            ));
            None
        }
        Err(_) => {
            errors.push(FieldError::new(
                name,
                format!("{name} = `{value}`: must be {bounds}"),
            ));
            None
        }
    }
}

/// The response headers every negotiated answer carries: its type, and `Vary: Accept`, so
/// that a cache keeps the JSON and the PNG of one request apart.
fn with_headers(mut response: Response, content_type: Option<&'static str>) -> Response {
    let headers = response.headers_mut();
    if let Some(content_type) = content_type {
        headers.insert(header::CONTENT_TYPE, HeaderValue::from_static(content_type));
    }
    headers.insert(header::VARY, HeaderValue::from_static("accept"));
    response
}

impl Choice {
    /// Whether the answer is drawn or tabulated rather than JSON (a fit then needs its error
    /// surface, whatever `include_grid` says).
    pub(crate) fn is_json(&self) -> bool {
        matches!(self, Choice::Json)
    }

    /// The answer in the chosen representation: `value` as JSON, the table `csv` builds, or
    /// the figure `draw` draws. Only the chosen one is built.
    ///
    /// # Errors
    /// A request error (422) when the results hold nothing the figure can be drawn from;
    /// [`ApiError::Internal`] (logged) when drawing or encoding fails.
    pub(crate) fn answer<T, C, D>(self, value: &T, csv: C, draw: D) -> Result<Response, ApiError>
    where
        T: Serialize,
        C: FnOnce() -> Result<String, RenderError>,
        D: FnOnce(Figure, ImageFormat, ImageSize) -> Result<Vec<u8>, RenderError>,
    {
        self.answer_with(|| respond(value), csv, draw)
    }

    /// [`Choice::answer`] with the JSON answer built by `json` (for a route that writes part of
    /// its JSON itself).
    ///
    /// # Errors
    /// As [`Choice::answer`].
    pub(crate) fn answer_with<J, C, D>(self, json: J, csv: C, draw: D) -> Result<Response, ApiError>
    where
        J: FnOnce() -> Response,
        C: FnOnce() -> Result<String, RenderError>,
        D: FnOnce(Figure, ImageFormat, ImageSize) -> Result<Vec<u8>, RenderError>,
    {
        match self {
            Choice::Json => Ok(with_headers(json(), None)),
            Choice::Csv => {
                let table = csv().map_err(|e| render_error(&e))?;
                Ok(with_headers(table.into_response(), Some(CSV_CONTENT_TYPE)))
            }
            Choice::Image {
                figure,
                format,
                size,
            } => {
                let image = draw(figure, format, size).map_err(|e| render_error(&e))?;
                let mut response = with_headers(image.into_response(), Some(format.media_type()));
                let extension = match format {
                    ImageFormat::Svg => "svg",
                    ImageFormat::Png => "png",
                };
                let disposition = format!("inline; filename=\"{figure}.{extension}\"");
                if let Ok(value) = HeaderValue::from_str(&disposition) {
                    response
                        .headers_mut()
                        .insert(header::CONTENT_DISPOSITION, value);
                }
                Ok(response)
            }
        }
    }

    /// One impact state in the chosen representation: its JSON, or a one-row table.
    ///
    /// # Errors
    /// As [`Choice::answer`].
    pub(crate) fn answer_state(self, state: &ImpactState) -> Result<Response, ApiError> {
        self.answer_table(state, || impact_csv(std::slice::from_ref(state)))
    }

    /// [`Choice::answer`] for a route that draws no figures ([`Offer::Table`]).
    ///
    /// # Errors
    /// As [`Choice::answer`].
    pub(crate) fn answer_table<T, C>(self, value: &T, csv: C) -> Result<Response, ApiError>
    where
        T: Serialize,
        C: FnOnce() -> Result<String, RenderError>,
    {
        self.answer(value, csv, |figure, _, _| {
            // `negotiate` offers no image for such a route.
            Err(RenderError::Drawing(format!(
                "figure `{figure}` asked of a route that draws none"
            )))
        })
    }
}

/// A rendering error as the service reports it: what the client can fix is a 422 naming the
/// input, the rest is logged and a 500.
fn render_error(err: &RenderError) -> ApiError {
    match err {
        RenderError::SizeOutOfBounds { field, .. } => ApiError::InvalidInput {
            errors: vec![render_field_error(err, field)],
        },
        RenderError::UnknownFigure { .. }
        | RenderError::WrongData { .. }
        | RenderError::NoData { .. }
        | RenderError::MixedSweep { .. }
        | RenderError::MissingGrid
        | RenderError::MalformedGrid { .. } => ApiError::InvalidInput {
            errors: vec![render_field_error(err, "figure")],
        },
        RenderError::NotFlat { .. } | RenderError::RaggedRows { .. } => ApiError::InvalidInput {
            errors: vec![render_field_error(err, "Accept")],
        },
        RenderError::Serialize { .. }
        | RenderError::Font
        | RenderError::Drawing(_)
        | RenderError::Encoding(_) => {
            tracing::error!(
                error = %err,
                "rendering a table or figure failed"
            );
            ApiError::Internal
        }
    }
}

fn render_field_error(err: &RenderError, field: &str) -> FieldError {
    FieldError::new(field, err.to_string())
}

/// A CSV table of impact states, one per row; the header alone when there are none.
///
/// # Errors
/// As [`csv::to_csv`].
pub(crate) fn impact_csv(rows: &[ImpactState]) -> Result<String, RenderError> {
    if rows.is_empty() {
        return Ok(header_only(&ImpactState::FIELD_NAMES));
    }
    csv::to_csv(rows)
}

/// A CSV table of no rows: the header line alone.
pub(crate) fn header_only(fields: &[&str]) -> String {
    let mut line = fields.join(",");
    line.push_str("\r\n");
    line
}

#[cfg(test)]
mod tests {
    use super::*;

    fn accept(value: &str, offer: Offer) -> Result<&'static str, ApiError> {
        let mut headers = HeaderMap::new();
        headers.insert(header::ACCEPT, HeaderValue::from_str(value).unwrap());
        choose(&headers, offer)
    }

    const SWEEP: Offer = Offer::Figures(Endpoint::Sweep);

    #[test]
    fn no_accept_an_empty_one_or_any_type_is_json() {
        assert_eq!(choose(&HeaderMap::new(), SWEEP).unwrap(), JSON);
        for value in [
            "",
            "*/*",
            "*",
            "application/*",
            "application/json; charset=utf-8",
        ] {
            assert_eq!(accept(value, SWEEP).unwrap(), JSON, "{value}");
        }
    }

    #[test]
    fn q_values_rank_the_media_types() {
        assert_eq!(
            accept("application/json;q=0.5, text/csv", SWEEP).unwrap(),
            CSV
        );
        assert_eq!(
            accept("image/png;q=0.9, image/svg+xml;q=0.8", SWEEP).unwrap(),
            PNG
        );
        assert_eq!(accept("text/csv;q=0.2, */*;q=0.1", SWEEP).unwrap(), CSV);
        // `*/*` weighs 1 for JSON; the explicit csv weight only lowers csv.
        assert_eq!(accept("text/csv;q=0.5, */*", SWEEP).unwrap(), JSON);
        // The most specific range decides: image/png is refused although image/* is welcome.
        assert_eq!(accept("image/*, image/png;q=0", SWEEP).unwrap(), SVG);
        assert_eq!(
            accept("*/*;q=0.1, application/json;q=0", SWEEP).unwrap(),
            CSV
        );
    }

    #[test]
    fn equal_weights_go_to_the_more_specific_then_the_earlier_range() {
        assert_eq!(accept("image/png, image/svg+xml", SWEEP).unwrap(), PNG);
        assert_eq!(accept("image/svg+xml, image/png", SWEEP).unwrap(), SVG);
        assert_eq!(accept("*/*, image/png", SWEEP).unwrap(), PNG);
        assert_eq!(accept("text/*, application/json", SWEEP).unwrap(), JSON);
        assert_eq!(accept("TEXT/CSV", SWEEP).unwrap(), CSV);
    }

    #[test]
    fn an_accept_that_admits_nothing_offered_is_a_406_listing_the_offer() {
        for value in [
            "text/html",
            "image/png",
            "application/json;q=0, text/csv;q=0",
            "nonsense",
            "*/*;q=2",
        ] {
            let err = accept(value, Offer::Table).unwrap_err();
            assert_eq!(err.status(), 406, "{value}");
            let problem = err.problem();
            assert!(
                problem.detail.contains("application/json, text/csv"),
                "{problem:?}"
            );
            assert_eq!(problem.errors[0].field, "Accept");
        }
        assert_eq!(accept("image/png", SWEEP).unwrap(), PNG);
    }

    #[test]
    fn several_accept_headers_are_one_list() {
        let mut headers = HeaderMap::new();
        headers.append(header::ACCEPT, HeaderValue::from_static("text/html"));
        headers.append(header::ACCEPT, HeaderValue::from_static("text/csv;q=0.3"));
        assert_eq!(choose(&headers, SWEEP).unwrap(), CSV);
    }

    fn fields(err: ApiError) -> Vec<String> {
        err.problem().errors.into_iter().map(|e| e.field).collect()
    }

    #[test]
    fn figure_and_size_come_from_the_query_with_defaults() {
        let p = picture_params("", SWEEP).unwrap().unwrap();
        assert_eq!(p.figure, Figure::Couples);
        assert_eq!(p.size, ImageSize::default());
        let p = picture_params("figure=geometry&width=1200&height=900", SWEEP)
            .unwrap()
            .unwrap();
        assert_eq!(p.figure, Figure::Geometry);
        assert_eq!(p.size, ImageSize::new(1200, 900).unwrap());
        let p = picture_params("width=200&height=4000", SWEEP)
            .unwrap()
            .unwrap();
        assert_eq!((p.size.width_px, p.size.height_px), (200, 4000));
        assert!(picture_params("", Offer::Table).unwrap().is_none());
    }

    #[test]
    fn bad_figures_sizes_and_parameters_are_named() {
        let err = picture_params("figure=path", SWEEP).unwrap_err();
        assert_eq!(err.status(), 422);
        let message = &err.problem().errors[0].message;
        assert!(message.contains("couples, geometry"), "{message}");
        assert_eq!(
            fields(picture_params("width=199&height=4001", SWEEP).unwrap_err()),
            ["width", "height"]
        );
        assert_eq!(
            fields(picture_params("width=-5", SWEEP).unwrap_err()),
            ["width"]
        );
        assert_eq!(
            fields(picture_params("width=99999999999", SWEEP).unwrap_err()),
            ["width"]
        );
        assert_eq!(
            fields(picture_params("widht=500", SWEEP).unwrap_err()),
            ["widht"]
        );
        assert_eq!(
            fields(
                picture_params(
                    "figure=path&figure=path",
                    Offer::Figures(Endpoint::Simulate)
                )
                .unwrap_err()
            ),
            ["figure"]
        );
        assert_eq!(
            fields(picture_params("figure=couples", Offer::Table).unwrap_err()),
            ["figure"]
        );
    }

    #[test]
    fn the_impact_state_fields_are_its_json_keys_in_order() {
        use nearimpact_solver::{impact, Model, Swing, SwingParams};
        let swing = Swing::new(SwingParams::default()).unwrap();
        let state = ImpactState::from(&impact(&Model::paper(), &swing).unwrap());
        let json = serde_json::to_value(state).unwrap();
        let keys: Vec<&String> = json.as_object().unwrap().keys().collect();
        assert_eq!(keys, ImpactState::FIELD_NAMES);
        assert!(impact_csv(&[])
            .unwrap()
            .starts_with("club_speed_m_s,delta_m,xi,"));
    }
}
