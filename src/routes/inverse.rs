//! `POST /inverse`: forces and torques on the club from its recorded motion, by rigid-body
//! inverse dynamics, and the paper's model held against the recording at impact
//! (model.md §8; `docs/api.md`, "Recorded swings").
//!
//! * [`request`] — the JSON form (`motion` and the options) and its conversion;
//! * [`upload`] — the body: JSON, or a `multipart/form-data` upload of a C3D or CSV file;
//! * [`response`] — the answer.
//!
//! The analysis is the solver's `recorded::analyze_alongside`. Reading a file and the
//! analysis run behind the admission gate, as every heavy computation does, on rayon's pool:
//! the analysis estimates the values at impact while the frames' JSON is written, and every
//! hand-over of work between threads costs tens of microseconds.

mod frames_json;
pub mod request;
pub mod response;
pub mod upload;

use std::sync::Arc;

use axum::extract::{RawQuery, State};
use axum::http::HeaderMap;
use axum::response::Response;
use nearimpact_render::{csv, render, Endpoint, FigureData};
use nearimpact_solver::recorded::{
    analyze_alongside, refuse_odd_point, Hub, Recording, RecordingError,
};
use nearimpact_solver::Parameter;
use utoipa::ToSchema;

use crate::error::{ApiError, Problem};
use crate::negotiate::{negotiate, Offer};
use crate::respond::respond_json_pieces;
use crate::routes::run_on_rayon;
use crate::AppState;

use crate::schema::model::{model_bounds, model_field};
use crate::schema::solver_error_with;
use request::{
    inverse_options, ImpactEstimatorSpec, InverseRequest, MotionRecording, MAX_COORDINATE_M,
    MAX_TIME_S,
};
use response::{frames_json, FrameRecord, InverseResponse, InverseResults, Source, SourceFormat};
use upload::{mean_rate, read_file, InverseUpload, Upload};

/// A figure drawn from the frames of `POST /inverse`.
#[derive(Debug, Clone, Copy, ToSchema)]
#[schema(rename_all = "snake_case")]
#[allow(dead_code)] // a schema only: the names are parsed by `Figure::parse`
pub(crate) enum InverseFigure {
    /// Fig. 14 from the recording: `Mα`, `Kα`, `Tα` through impact, the values at impact
    /// with ± 1 SE, and with a hub the model's (the default).
    Torques,
    /// Fig. 13: the force at the grip over time.
    Forces,
    /// Figs. 10–12: the shaft every few ms in the swing plane, force arrows at the grip.
    Path,
}

/// Forces and torques on the club from its recorded motion.
///
/// Takes a recording of the grip and the club head (and optionally the hub, mid-sternum) —
/// as JSON, or as a C3D file or CSV table uploaded as `multipart/form-data` — and answers the
/// force of the hands on the club, its moment `Mα` about the club's centre of mass, the
/// couple `Kα` and the club torque `Tα` frame by frame in the swing plane (model.md §8); the
/// values at impact (MacKenzie's numbers) with one standard error each — by default from the
/// constant-couple pendulum fitted around impact when there is a hub (model-based), from a
/// local polynomial otherwise (model-free; `impact_estimator` chooses, `provenance` says which
/// ran and what rests on the model); and with a hub, the model's inputs read off the
/// recording, the model's impact state for them and how well the two agree. `Accept: text/csv` gives the frames as a table; `image/svg+xml` or `image/png`
/// draws the figure `?figure=` names.
#[utoipa::path(
    post,
    path = "/inverse",
    operation_id = "inverse",
    tag = "inverse",
    request_body(
        description = "The recording: JSON with `motion`, or a form with a `file` part (C3D or \
            CSV) and an optional `request` part (the JSON's options without `motion`, with \
            `markers`, `units` and `frame_rate_hz` to read the file). At most 32 MiB.",
        content(
            (InverseRequest = "application/json"),
            (InverseUpload = "multipart/form-data"),
        )
    ),
    params(
        ("figure" = inline(Option<InverseFigure>), Query,
         description = "The figure drawn for `Accept: image/svg+xml` or `image/png` (default: `torques`)"),
        ("width" = Option<u32>, Query, minimum = 200, maximum = 4000,
         description = "Image width, px, 200–4000 (default: 1000)"),
        ("height" = Option<u32>, Query, minimum = 200, maximum = 4000,
         description = "Image height, px, 200–4000 (default: 700)"),
    ),
    responses(
        (status = 200, description = "The analysis, by `Accept`: JSON (the default), a CSV table of the \
            frames with the JSON field names of `FrameRecord` as header, or the figure",
         content(
            (InverseResponse = "application/json"),
            (String = "text/csv", example = "t_s,frame,filled,hands_x_m,hands_y_m,...\r\n0,0,false,0.6882276154077999,-0.33263224914245365,...\r\n"),
            (String = "image/svg+xml"),
            ("image/png"),
         )),
        (status = 400, description = "The body is not JSON, or not a well-formed multipart form", content_type = "application/problem+json", body = Problem),
        (status = 406, description = "`Accept` admits none of JSON, CSV, SVG, PNG", content_type = "application/problem+json", body = Problem),
        (status = 413, description = "The body is over 32 MiB", content_type = "application/problem+json", body = Problem),
        (status = 415, description = "The body is neither `application/json` nor `multipart/form-data`", content_type = "application/problem+json", body = Problem),
        (status = 422, description = "Invalid input (`invalid-input`); a recording the analysis cannot \
            use (`infeasible`: too few frames, time not increasing or unevenly sampled, arrays of \
            different lengths, a gap too long to fill, a club that is not rigid, a C3D label not in \
            the file, `impact_estimator` = `pendulum_fit` without a hub or where the fit cannot be \
            used); a file broken beyond what peer readers tolerate (`unreadable-file`, naming the \
            part: header, parameter section and byte, frame); more frames than `--max-frames` \
            (`limit-exceeded`); an unknown figure or a size out of bounds. Each offending field is named.",
         content_type = "application/problem+json", body = Problem),
    )
)]
pub(crate) async fn inverse(
    State(state): State<Arc<AppState>>,
    headers: HeaderMap,
    RawQuery(query): RawQuery,
    upload: Upload,
) -> Result<Response, ApiError> {
    let choice = negotiate(
        &headers,
        query.as_deref(),
        Offer::Figures(Endpoint::Inverse),
    )?;
    let max_frames = state.config.max_frames;
    // On rayon's pool: the analysis splits itself across it (`analyze_alongside`).
    run_on_rayon(move || {
        let (recording, odd_point, spec, options, source) = match upload {
            Upload::Json(request) => {
                let spec = request.options();
                let options = inverse_options(&spec, max_frames)?;
                let MotionRecording {
                    recording,
                    odd_point,
                } = MotionRecording::from_motion(request.motion)?;
                let source = json_source(&recording);
                (recording, odd_point, spec, options, source)
            }
            Upload::File { bytes, request } => {
                let spec = request.options();
                let options = inverse_options(&spec, max_frames)?;
                let (recording, source) = read_file(&bytes, &request, max_frames)?;
                (recording, None, spec, options, source)
            }
        };
        let requested = spec.impact_estimator.unwrap_or_default();
        let form = source.format;
        if requested == ImpactEstimatorSpec::PendulumFit && recording.hub_m.is_none() {
            let hub = match named(Parameter::HubPosition, form) {
                (_, Some(word)) => word.to_string(),
                (field, None) => format!("`{field}`"),
            };
            return Err(ApiError::infeasible(
                "impact_estimator",
                format!(
                    "pendulum_fit needs the hub ({hub}): the pendulum swings about it; give \
                     one, or choose `auto` or `local_polynomial`"
                ),
            ));
        }
        if let Some(odd) = odd_point {
            return Err(locate(&refuse_odd_point(&recording, &options, odd), form));
        }
        // For JSON, the frames are written while the values at impact are estimated.
        let json = choice.is_json();
        let (analysis, frames) =
            analyze_alongside(&recording, &options, |f| json.then(|| frames_json(f)))
                .map_err(|e| locate(&e, form))?;
        let results = InverseResults::new(&analysis, source, requested);
        choice.answer_with(
            || {
                let frames = frames.unwrap_or_else(|| frames_json(&analysis.frames));
                respond_json_pieces(results.to_json(frames))
            },
            || csv::to_csv(analysis.frames.iter().map(FrameRecord::from)),
            |figure, format, size| render(figure, FigureData::Recording(&analysis), format, size),
        )
    })
    .await?
}

/// How the JSON form's recording was given.
fn json_source(rec: &Recording) -> Source {
    let hub = match &rec.hub_m {
        Some(Hub::PerFrame(h)) => h.len(),
        _ => 0,
    };
    Source {
        format: SourceFormat::Json,
        // The longest array.
        frames: rec
            .t_s
            .len()
            .max(rec.hands_m.len())
            .max(rec.head_m.len())
            .max(hub),
        dimensions: rec.dimensions.count(),
        frame_rate_hz: rec.frame_rate_hz.unwrap_or_else(|| mean_rate(&rec.t_s)),
        units: "m".to_string(),
        events: Vec::new(),
        warnings: Vec::new(),
    }
}

/// How the request of `form` names the solver's `parameter`: the field to report, and the
/// words a message calls it by (`None`: by the field). The JSON form by its own paths; a C3D
/// file's markers by their place in `markers`, its clock as the file's; a CSV table's markers
/// and clock as its columns.
pub(super) fn named(parameter: Parameter, form: SourceFormat) -> (String, Option<&'static str>) {
    use Parameter as P;
    let json = json_field(parameter);
    let named = |name: &'static str| (name.to_string(), Some(name));
    let file = |words: &'static str| ("file".to_string(), Some(words));
    match (form, parameter) {
        (SourceFormat::Json, _) => (json, None),
        (SourceFormat::C3d, P::HandsPosition) => named("markers.hands"),
        (SourceFormat::C3d, P::HeadPosition) => named("markers.head"),
        (SourceFormat::C3d, P::HubPosition) => named("markers.hub"),
        (SourceFormat::Csv, P::HandsPosition) => file("the hands_* columns"),
        (SourceFormat::Csv, P::HeadPosition) => file("the head_* columns"),
        (SourceFormat::Csv, P::HubPosition) => file("the hub_* columns"),
        (SourceFormat::Csv, P::Times) => file("the t_s column"),
        (SourceFormat::Csv, P::FrameRate) => named("frame_rate_hz"),
        (_, P::Recording | P::Times | P::FrameRate) => file("the file"),
        _ => (json, None),
    }
}

/// The field of the JSON form that gives the solver's `parameter`.
pub(super) fn json_field(parameter: Parameter) -> String {
    use Parameter as P;
    let field = match parameter {
        P::Recording => "motion",
        P::Times => "motion.t_s",
        P::FrameRate => "motion.frame_rate_hz",
        P::HandsPosition => "motion.hands_m",
        P::HeadPosition => "motion.head_m",
        P::HubPosition => "motion.hub_m",
        P::Gravity => "gravity_m_s2",
        P::Club => "club",
        P::ImpactTime => "impact_t_s",
        P::FilterCutoff => "filter.cutoff_hz",
        P::MaxGap => "max_gap_s",
        P::MaxLengthRange => "club.tolerance_m",
        P::PlaneWindow => "plane_window_s",
        P::EstimatorDegree => "estimator.degree",
        P::EstimatorOneSidedDegree => "estimator.one_sided_degree",
        P::EstimatorSpan => "estimator.span_s",
        P::EstimatorOneSidedSpan => "estimator.one_sided_span_s",
        P::PendulumWindow => "pendulum.window_s",
        P::PendulumMaxHubAcceleration => "pendulum.max_hub_acceleration_m_s2",
        other => match model_field(other) {
            Some(field) => return format!("model.{field}"),
            None => other.name(),
        },
    };
    field.to_string()
}

/// The words a message of the request of `form` calls `parameter` by.
fn word(parameter: Parameter, form: SourceFormat) -> String {
    match named(parameter, form) {
        (_, Some(word)) => word.to_string(),
        (field, None) => field,
    }
}

/// An analysis error as the request of `form` names its inputs: the field and the message.
pub(super) fn in_request(err: &RecordingError, form: SourceFormat) -> (String, String) {
    let (field, _) = named(err.parameter(), form);
    (field, err.message(&|p| word(p, form)))
}

/// An analysis error, located in the request: `limit-exceeded` over the frame limit,
/// `invalid-input` for a value outside a bound the document states, and `infeasible` for a
/// recording the document's rules allow but the analysis cannot use.
fn locate(err: &RecordingError, form: SourceFormat) -> ApiError {
    let (field, message) = in_request(err, form);
    match err {
        RecordingError::LimitExceeded {
            what,
            limit,
            requested,
        } => ApiError::LimitExceeded {
            field,
            limit: format!("max_frames = {limit}"),
            requested: format!("{what} = {requested}"),
        },
        RecordingError::Solver(e) => match model_field(e.parameter()) {
            // The model's own names: the message is about the `model` object's values.
            Some(name) => {
                let bounds = model_bounds(e.parameter());
                solver_error_with(e, format!("model.{name}"), e.to_string(), None, bounds)
            }
            // The pendulum fit's own errors (only it calls the solver), with `pendulum_fit`
            // asked for: the recording is not one it can fit.
            None => ApiError::infeasible(
                "impact_estimator",
                format!(
                    "the pendulum fit cannot be used on this recording ({}: {}); `auto` falls \
                     back to the local polynomial where it cannot",
                    word(e.parameter(), form),
                    e.message(&|p| word(p, form))
                ),
            ),
        },
        _ if breaks_stated_bound(err, form) => ApiError::invalid(field, message),
        _ => ApiError::infeasible(field, message),
    }
}

/// Whether the error is about a value outside a bound the document states for it alone:
/// in the JSON form a coordinate beyond ±1e6 m or a time beyond ±1e9 s; a frame rate outside
/// 10 Hz – 1 MHz given in the request (a file's own is the file's content); a cutoff that is
/// not positive.
fn breaks_stated_bound(err: &RecordingError, form: SourceFormat) -> bool {
    match err {
        RecordingError::InvalidValue { .. } if form != SourceFormat::Json => false,
        RecordingError::InvalidOption {
            parameter: Parameter::FrameRate,
            ..
        } if form == SourceFormat::C3d => false,
        RecordingError::InvalidValue {
            parameter, value, ..
        } => match parameter {
            Parameter::Times => !within(*value, MAX_TIME_S),
            Parameter::Gravity => false,
            _ => !within(*value, MAX_COORDINATE_M),
        },
        RecordingError::InvalidOption {
            parameter, value, ..
        } => match parameter {
            Parameter::FrameRate => true,
            Parameter::FilterCutoff => value.is_nan() || *value <= 0.0,
            _ => false,
        },
        _ => false,
    }
}

/// Whether `value` is a number within `±bound`.
fn within(value: f64, bound: f64) -> bool {
    value.is_finite() && value.abs() <= bound
}

/// Adds to the document what the route's attributes cannot state: that the form's `request`
/// part is JSON.
pub(crate) fn document(doc: &mut utoipa::openapi::OpenApi) {
    use utoipa::openapi::encoding::EncodingBuilder;
    // `POST /inspect` takes the same form.
    for path in ["/inverse", "/inspect"] {
        let form = doc
            .paths
            .paths
            .get_mut(path)
            .and_then(|item| item.post.as_mut())
            .and_then(|op| op.request_body.as_mut())
            .and_then(|body| body.content.get_mut("multipart/form-data"));
        if let Some(form) = form {
            form.encoding.insert(
                "request".to_string(),
                EncodingBuilder::new()
                    .content_type(Some("application/json"))
                    .build(),
            );
        }
    }
}
