//! Content negotiation: which representation of a result a request gets, and building it.
//! A route calls [`negotiate`] first with what it can [`Offer`], and [`Choice::answer`] last,
//! in the same blocking task as the computation. `Accept` is matched by `headers-accept`
//! (RFC 9110 §12.5.1; no `Accept` or `*/*` gives JSON; none offered is a 406); `?figure=`,
//! `?width=`, `?height=` pick the picture and are checked whatever the `Accept`.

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

pub(crate) const JSON: &str = "application/json";
pub(crate) const CSV: &str = "text/csv";
/// The `Content-Type` of tables: UTF-8, and a header row (RFC 4180).
const CSV_CONTENT_TYPE: &str = "text/csv; charset=utf-8; header=present";
pub(crate) const SVG: &str = "image/svg+xml";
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
    Json,
    Csv,
    /// A figure (`?figure=` or the endpoint's default) as SVG or PNG, `?width=` × `?height=`.
    Image {
        figure: Figure,
        format: ImageFormat,
        size: ImageSize,
    },
}

/// The representation of the answer to a request with these `headers` and `query` string.
///
/// # Errors
/// [`ApiError::NotAcceptable`] when `Accept` admits none of the offer's media types;
/// [`ApiError::InvalidInput`] naming each bad, unknown or repeated picture parameter.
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

/// The media type `Accept` prefers among the offer's (at equal weight the more specific
/// range, then the earlier one, then the offer's order).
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

/// One media range of an `Accept` header as `headers-accept` reads it (which refuses a whole
/// header for one bad range, and matches parameters exactly): `None` for a range that cannot
/// match (`*/subtype`, a `q` not from 0 to 1); a bare `*` is `*/*`; parameters dropped but `q`,
/// with three decimals at most (RFC 9110 §12.4.2).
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

#[derive(Debug)]
struct PictureParams {
    figure: Figure,
    size: ImageSize,
}

/// The picture parameters of a route with figures; none for one without.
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

/// The headers of every negotiated answer: its type, and `Vary: Accept`.
fn with_headers(mut response: Response, content_type: Option<&'static str>) -> Response {
    let headers = response.headers_mut();
    if let Some(content_type) = content_type {
        headers.insert(header::CONTENT_TYPE, HeaderValue::from_static(content_type));
    }
    headers.insert(header::VARY, HeaderValue::from_static("accept"));
    response
}

impl Choice {
    /// Whether the answer is JSON (a figure or table of a fit needs its error surface).
    pub(crate) fn is_json(&self) -> bool {
        matches!(self, Choice::Json)
    }

    /// The answer in the chosen representation: `value` as JSON, the table `csv` builds, or
    /// the figure `draw` draws; only the chosen one is built.
    ///
    /// # Errors
    /// A 422 when the results hold nothing the figure can be drawn from; [`ApiError::Internal`]
    /// (logged) when drawing or encoding fails.
    pub(crate) fn answer<T, C, D>(self, value: &T, csv: C, draw: D) -> Result<Response, ApiError>
    where
        T: Serialize,
        C: FnOnce() -> Result<String, RenderError>,
        D: FnOnce(Figure, ImageFormat, ImageSize) -> Result<Vec<u8>, RenderError>,
    {
        self.answer_with(|| respond(value), csv, draw)
    }

    /// [`Choice::answer`] with the JSON answer built by `json`.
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

/// A rendering error: a 422 naming the input the client can fix, else logged and a 500.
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
    fn equal_weights_go_to_the_more_specific_then_the_earlier_range() {
        assert_eq!(accept("image/png, image/svg+xml", SWEEP).unwrap(), PNG);
        assert_eq!(accept("image/svg+xml, image/png", SWEEP).unwrap(), SVG);
        assert_eq!(accept("*/*, image/png", SWEEP).unwrap(), PNG);
        assert_eq!(accept("text/*, application/json", SWEEP).unwrap(), JSON);
        assert_eq!(accept("TEXT/CSV", SWEEP).unwrap(), CSV);
    }

    #[test]
    fn several_accept_headers_are_one_list() {
        let mut headers = HeaderMap::new();
        headers.append(header::ACCEPT, HeaderValue::from_static("text/html"));
        headers.append(header::ACCEPT, HeaderValue::from_static("text/csv;q=0.3"));
        assert_eq!(choose(&headers, SWEEP).unwrap(), CSV);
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
