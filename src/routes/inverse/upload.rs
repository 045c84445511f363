//! The body of `POST /inverse`: a JSON recording, or a `multipart/form-data` upload of a
//! file (C3D or CSV, told apart by their content) with an optional `request` part.
//!
//! The body may be up to [`crate::config::UPLOAD_LIMIT_BYTES`] (the other routes keep
//! theirs). The JSON form is read whole under that limit; the upload through axum's
//! `Multipart` (the route's `DefaultBodyLimit` layer sets its limit). Every failure is a
//! problem document: a body over the limit 413, a broken multipart body 400, a body of
//! another type 415, a part or an option that breaks the document 422 `invalid-input`, a
//! file broken beyond what peer readers tolerate 422 `unreadable-file` naming the part of the
//! file, and a file that does not fit the request (a label it lacks, no `units` where it
//! states none) 422 `infeasible`. The files are read by `nearimpact-recording`.

use std::sync::Arc;

use axum::body::Bytes;
use axum::extract::multipart::{Multipart, MultipartError, MultipartRejection};
use axum::extract::{FromRef, FromRequest, Request};
use serde::Deserialize;
use utoipa::ToSchema;

use super::request::{
    with_frame_limit, ClubSpec, FilterSpec, ImpactEstimatorSpec, InverseRequest, OptionsSpec,
    VectorSpec,
};
use super::response::{Event, Source, SourceFormat};
use crate::config::UPLOAD_LIMIT_BYTES;
use crate::error::{ApiError, FieldError};
use crate::extract::{body_kind, from_json_slice, read_limited, BodyKind};
use nearimpact_recording::c3d::{C3dFile, Markers};
use nearimpact_recording::csv::{read_csv, CsvOptions};
use nearimpact_recording::{LengthUnit, Recording, RecordingError, Residuals};
use nearimpact_recording::{UnitsSource, MAX_LISTED_LABELS};

use crate::routes::inspect::FileWarning;
use crate::schema::{present, ModelSpec};
use crate::AppState;

/// The media types the route reads.
pub(crate) const ACCEPTED_TYPES: &str = "`application/json` or `multipart/form-data`";

/// The labels of a C3D file's points for each role: each point is the mean of its labels'.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"hands": ["LGRIP", "RGRIP"], "head": ["HEAD"], "hub": ["STRN"]}))]
pub struct MarkersSpec {
    /// The labels whose mean is the grip point (between the hands).
    #[schema(min_items = 1)]
    pub hands: Vec<String>,
    /// The labels whose mean is the middle of the club face.
    #[schema(min_items = 1)]
    pub head: Vec<String>,
    /// The labels whose mean is the hub (mid-sternum): optional.
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, min_items = 1)]
    pub hub: Option<Vec<String>>,
}

/// A unit of length of a C3D file's coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, ToSchema)]
pub enum UnitsSpec {
    /// Millimetres.
    #[serde(rename = "mm")]
    Millimetre,
    /// Centimetres.
    #[serde(rename = "cm")]
    Centimetre,
    /// Metres.
    #[serde(rename = "m")]
    Metre,
    /// Inches.
    #[serde(rename = "in")]
    Inch,
    /// Feet.
    #[serde(rename = "ft")]
    Foot,
}

/// Which of a C3D file's points are valid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum ResidualsSpec {
    /// A point whose residual word is negative is invalid, as the C3D specification says
    /// (default).
    #[default]
    Spec,
    /// Every stored point with finite coordinates is taken: for files whose writer flags
    /// every point invalid while storing real coordinates.
    Ignore,
}

impl From<ResidualsSpec> for Residuals {
    fn from(r: ResidualsSpec) -> Self {
        match r {
            ResidualsSpec::Spec => Residuals::Spec,
            ResidualsSpec::Ignore => Residuals::Ignore,
        }
    }
}

impl From<UnitsSpec> for LengthUnit {
    fn from(u: UnitsSpec) -> Self {
        match u {
            UnitsSpec::Millimetre => LengthUnit::Millimetre,
            UnitsSpec::Centimetre => LengthUnit::Centimetre,
            UnitsSpec::Metre => LengthUnit::Metre,
            UnitsSpec::Inch => LengthUnit::Inch,
            UnitsSpec::Foot => LengthUnit::Foot,
        }
    }
}

/// The `request` part of an upload: the JSON body's options without `motion`, and how to
/// read the file.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({
    "markers": {"hands": ["LGRIP", "RGRIP"], "head": ["HEAD"], "hub": ["STRN"]},
    "filter": "auto"
}))]
pub struct FileRequest {
    /// C3D: the labels of each role (required for a C3D file; a CSV table's columns name
    /// theirs, and `markers` with one is `infeasible`).
    #[serde(default, deserialize_with = "crate::strict::optional")]
    #[schema(nullable = false)]
    pub(crate) markers: Option<MarkersSpec>,
    /// C3D: the unit of the coordinates, for a file without `POINT:UNITS` (one that has it
    /// must agree). A CSV table is in metres, as its column names say.
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false)]
    pub(crate) units: Option<UnitsSpec>,
    /// C3D: which points are valid (default: `"spec"`, those whose residual word is not
    /// negative; `"ignore"` takes every stored point).
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false)]
    pub(crate) residuals: Option<ResidualsSpec>,
    /// CSV: the frame rate, Hz, from 10 to 1000000, for a table without a `t_s` column
    /// (row `i` at `i / frame_rate_hz`). A C3D file's rate is its `POINT:RATE`.
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 1000.0, minimum = 10, maximum = 1000000)]
    pub(crate) frame_rate_hz: Option<f64>,
    /// As in the JSON body.
    #[serde(default, deserialize_with = "crate::strict::optional")]
    #[schema(nullable = false)]
    pub(crate) model: Option<ModelSpec>,
    /// As in the JSON body (default: `"auto"`).
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, value_type = Option<FilterSpec>)]
    pub(crate) filter: Option<FilterSpec>,
    /// As in the JSON body (default: `"auto"`).
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false)]
    pub(crate) impact_estimator: Option<ImpactEstimatorSpec>,
    /// As in the JSON body.
    #[serde(default)]
    pub(crate) impact_t_s: Option<f64>,
    /// As in the JSON body.
    #[serde(default)]
    #[schema(value_type = Option<VectorSpec>)]
    pub(crate) gravity_m_s2: Option<VectorSpec>,
    /// As in the JSON body (default: `{"tolerance_m": 0.02}`).
    #[serde(default, deserialize_with = "crate::strict::optional")]
    #[schema(nullable = false)]
    pub(crate) club: Option<ClubSpec>,
}

/// A recording uploaded as a file: the form's parts, and no others.
#[derive(Debug, ToSchema)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)] // a schema only: the parts are read by `Upload`
pub struct InverseUpload {
    /// The recording: a C3D file or a CSV table whose columns are the JSON form's names
    /// (`t_s`, `hands_x_m`, `hands_y_m`, `hands_z_m`, `head_x_m`, …, `hub_x_m`, …; an empty
    /// cell is a missing point). Which it is is read from its content (a C3D file's header
    /// marks its second byte 0x50), not from its name. A file that is neither, or is broken
    /// beyond what peer readers tolerate, is `unreadable-file`.
    #[schema(value_type = String, format = Binary, content_media_type = "application/octet-stream")]
    file: Vec<u8>,
    /// How to read and analyse it (optional): a JSON object.
    #[schema(nullable = false)]
    request: Option<FileRequest>,
}

/// The body of a request, read but not yet analysed.
#[derive(Debug)]
pub(crate) enum Upload {
    /// The JSON form.
    Json(Box<InverseRequest>),
    /// A file and its options.
    File {
        /// The file's bytes.
        bytes: Bytes,
        /// The `request` part (its defaults when absent).
        request: Box<FileRequest>,
    },
}

impl<S> FromRequest<S> for Upload
where
    S: Send + Sync,
    Arc<AppState>: FromRef<S>,
{
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &S) -> Result<Self, Self::Rejection> {
        let (kind, declared) = body_kind(req.headers());
        let max_frames = Arc::<AppState>::from_ref(state).config.max_frames;
        match kind {
            BodyKind::Json => {
                let bytes = read_limited(req.into_body(), UPLOAD_LIMIT_BYTES).await?;
                let (parsed, exceeded) =
                    with_frame_limit(max_frames, || from_json_slice::<InverseRequest>(&bytes));
                parsed.map(|r| Upload::Json(Box::new(r))).map_err(|e| {
                    if exceeded {
                        frames_over(e, max_frames)
                    } else {
                        e
                    }
                })
            }
            BodyKind::Multipart => {
                let multipart = Multipart::from_request(req, state)
                    .await
                    .map_err(multipart_rejection)?;
                read_parts(multipart).await
            }
            BodyKind::Other => Err(ApiError::UnsupportedMediaType {
                found: declared,
                expected: ACCEPTED_TYPES,
            }),
        }
    }
}

/// A parse error from the frame limit, as the limit it is.
fn frames_over(err: ApiError, max_frames: usize) -> ApiError {
    let field = match &err {
        ApiError::InvalidInput { errors } => errors
            .first()
            .map_or_else(|| "motion".to_string(), |e| e.field.clone()),
        _ => "motion".to_string(),
    };
    ApiError::LimitExceeded {
        field,
        limit: format!("max_frames = {max_frames}"),
        requested: format!("more than {max_frames} frames"),
    }
}

pub(crate) fn multipart_rejection(err: MultipartRejection) -> ApiError {
    ApiError::MalformedBody {
        detail: format!("not a multipart/form-data body: {}", err.body_text()),
    }
}

pub(crate) fn multipart_error(err: MultipartError) -> ApiError {
    if err.status() == axum::http::StatusCode::PAYLOAD_TOO_LARGE {
        ApiError::PayloadTooLarge {
            limit_bytes: UPLOAD_LIMIT_BYTES,
        }
    } else {
        ApiError::MalformedBody {
            detail: format!(
                "the multipart/form-data body is broken: {}",
                err.body_text()
            ),
        }
    }
}

/// Reads the `file` and `request` parts; any other part, or one given twice, is refused.
async fn read_parts(multipart: Multipart) -> Result<Upload, ApiError> {
    // The options name their fields relative to the part, as the document's `FileRequest` does.
    let (bytes, request) = read_file_form::<FileRequest>(multipart).await?;
    Ok(Upload::File {
        bytes,
        request: Box::new(request.unwrap_or_default()),
    })
}

/// A recording's form, for `POST /inverse` and `POST /inspect`: its `file` part and, read as
/// `R`, its optional `request` part; any other part, or one given twice, is refused.
pub(crate) async fn read_file_form<R: serde::de::DeserializeOwned>(
    mut multipart: Multipart,
) -> Result<(Bytes, Option<R>), ApiError> {
    let mut file: Option<Bytes> = None;
    let mut request: Option<R> = None;
    while let Some(field) = multipart.next_field().await.map_err(multipart_error)? {
        let name = field.name().unwrap_or_default().to_string();
        let twice = match name.as_str() {
            "file" => file.is_some(),
            "request" => request.is_some(),
            other => {
                return Err(ApiError::invalid(
                    if other.is_empty() { "(part)" } else { other },
                    "unknown part: the form has a `file` part and an optional `request` part",
                ))
            }
        };
        if twice {
            return Err(ApiError::invalid(
                name,
                "given more than once: send one `file` part and at most one `request` part",
            ));
        }
        let bytes = field.bytes().await.map_err(multipart_error)?;
        if name == "file" {
            file = Some(bytes);
        } else {
            request = Some(from_json_slice::<R>(&bytes)?);
        }
    }
    let Some(bytes) = file else {
        return Err(ApiError::invalid(
            "file",
            "required: send the recording (a C3D file or a CSV table) as the `file` part",
        ));
    };
    Ok((bytes, request))
}

/// What kind of file the bytes are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum FileKind {
    /// A C3D file: 512-byte blocks, the header's second byte 0x50.
    C3d,
    /// Text: a CSV table.
    Csv,
}

/// Tells a C3D file from a CSV table by content: every C3D file's header has 0x50 as its
/// second byte (the C3D specification's "key value"), which no CSV table's text has there
/// (it would be `P` after a single character: no recording column name is one character).
///
/// # Errors
/// [`RecordingError::NotC3d`] for bytes that are neither: not a C3D header, and not UTF-8
/// text.
pub(crate) fn file_kind(bytes: &[u8]) -> Result<FileKind, RecordingError> {
    let text = std::str::from_utf8(bytes).is_ok();
    // A C3D file cut inside its header is still one (and is truncated).
    if bytes.get(1) == Some(&0x50) && (bytes.len() >= 512 || !text) {
        return Ok(FileKind::C3d);
    }
    if text {
        return Ok(FileKind::Csv);
    }
    Err(RecordingError::NotC3d(
        "its second byte is not 0x50, the key every C3D header has; nor is it a CSV table: \
         it is not UTF-8 text"
            .to_string(),
    ))
}

/// The file's recording, as the solver takes it, and how it was read.
///
/// # Errors
/// [`ApiError::UnreadableFile`] for a file broken beyond what peer readers tolerate;
/// [`ApiError::Infeasible`] for a file that does not fit the request (options of the other
/// format, a label it lacks, no `markers` for a C3D file: the answer lists its labels and
/// their descriptions); [`ApiError::LimitExceeded`] over `max_frames`.
pub(crate) fn read_file(
    bytes: &[u8],
    request: &FileRequest,
    max_frames: usize,
) -> Result<(Recording, Source), ApiError> {
    let kind = file_kind(bytes)?;
    let misplaced = |field: &str, why: &str| ApiError::infeasible(field, why.to_string());
    let rec = match kind {
        FileKind::C3d => {
            if request.frame_rate_hz.is_some() {
                return Err(misplaced(
                    "frame_rate_hz",
                    "the file is a C3D file, whose frame rate is its POINT:RATE: leave \
                     `frame_rate_hz` out (it is for a CSV table without a t_s column)",
                ));
            }
            let file = C3dFile::open(bytes, max_frames)?;
            let Some(m) = &request.markers else {
                return Err(misplaced(
                    "markers",
                    &format!(
                        "required for a C3D file: name the labels of the grip, the head and \
                         optionally the hub, e.g. {{\"hands\": [\"LGRIP\", \"RGRIP\"], \
                         \"head\": [\"HEAD\"]}}; the file's labels are: {}",
                        described_labels(&file)
                    ),
                ));
            };
            let markers = Markers {
                hands: m.hands.clone(),
                head: m.head.clone(),
                hub: m.hub.clone(),
            };
            let units = request.units.map(LengthUnit::from);
            file.recording(
                &markers,
                units,
                request.residuals.unwrap_or_default().into(),
            )?
        }
        FileKind::Csv => {
            for (given, field, why) in [
                (
                    request.markers.is_some(),
                    "markers",
                    "the file is a CSV table, whose columns name the markers: leave `markers` \
                     out (it is for a C3D file)",
                ),
                (
                    request.units.is_some_and(|u| u != UnitsSpec::Metre),
                    "units",
                    "the file is a CSV table, in metres as its column names (`…_m`) say: \
                     leave `units` out (it is for a C3D file without POINT:UNITS)",
                ),
                (
                    request.residuals.is_some(),
                    "residuals",
                    "the file is a CSV table, whose empty cells are its missing points: leave \
                     `residuals` out (it is for a C3D file)",
                ),
            ] {
                if given {
                    return Err(misplaced(field, why));
                }
            }
            let options = CsvOptions {
                frame_rate_hz: request.frame_rate_hz,
                max_frames,
            };
            read_csv(bytes, &options)?
        }
    };
    let source = Source {
        format: match kind {
            FileKind::C3d => SourceFormat::C3d,
            FileKind::Csv => SourceFormat::Csv,
        },
        frames: rec.t_s.len(),
        dimensions: rec.dimensions.count(),
        frame_rate_hz: rec.frame_rate_hz.unwrap_or_else(|| mean_rate(&rec.t_s)),
        units: match rec.units_source {
            UnitsSource::PointUnits(u) | UnitsSource::Given(u) => u.symbol().to_string(),
            UnitsSource::Metres => "m".to_string(),
        },
        events: rec
            .events
            .iter()
            .map(|e| Event {
                label: e.label.clone(),
                context: e.context.clone(),
                time_s: e.time_s,
            })
            .collect(),
        warnings: rec.warnings.iter().map(FileWarning::from).collect(),
    };
    Ok((rec, source))
}

/// A C3D file's labels for a message, each with its description where the file gives one:
/// `"LGRIP" (left grip), "HEAD"`; the first [`MAX_LISTED_LABELS`], then how many more.
fn described_labels(file: &C3dFile<'_>) -> String {
    let labels = file.point_labels();
    if file.info().labels.is_empty() {
        return format!(
            "none (the file has no POINT:LABELS; its {} points are named POINT1 to POINT{})",
            labels.len(),
            labels.len()
        );
    }
    let descriptions = file.point_descriptions();
    let mut list = labels
        .iter()
        .zip(&descriptions)
        .take(MAX_LISTED_LABELS)
        .map(|(l, d)| match d {
            Some(d) if d != l => format!("\"{l}\" ({d})"),
            _ => format!("\"{l}\""),
        })
        .collect::<Vec<_>>()
        .join(", ");
    if labels.len() > MAX_LISTED_LABELS {
        list.push_str(&format!(" and {} more", labels.len() - MAX_LISTED_LABELS));
    }
    list
}

impl From<RecordingError> for ApiError {
    /// A 422: `limit-exceeded` over the frame limit, `unreadable-file` for a file broken
    /// beyond what peer readers tolerate, and `infeasible` for a file that does not fit the
    /// request, each naming the part of the request to fix.
    fn from(err: RecordingError) -> Self {
        let error = FieldError::new(err.field(), err.to_string());
        match err {
            RecordingError::TooManyFrames { frames, max } => ApiError::LimitExceeded {
                field: "file".to_string(),
                limit: format!("max_frames = {max}"),
                requested: format!("a recording of {frames} frames"),
            },
            err if err.is_unreadable() => ApiError::UnreadableFile {
                errors: vec![error],
            },
            _ => ApiError::Infeasible {
                errors: vec![error],
            },
        }
    }
}

/// Frames per second from the first to the last frame.
pub(crate) fn mean_rate(t_s: &[f64]) -> f64 {
    match (t_s.first(), t_s.last()) {
        (Some(a), Some(b)) if t_s.len() > 1 && b > a => (t_s.len() - 1) as f64 / (b - a),
        _ => 0.0,
    }
}

impl FileRequest {
    /// The analysis options of the part.
    pub(crate) fn options(&self) -> OptionsSpec {
        OptionsSpec {
            model: self.model.clone(),
            filter: self.filter,
            impact_estimator: self.impact_estimator,
            impact_t_s: self.impact_t_s,
            gravity_m_s2: self.gravity_m_s2,
            club: self.club,
        }
    }
}
