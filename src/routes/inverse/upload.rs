//! The body of `POST /inverse`: a JSON recording, or a `multipart/form-data` upload of a
//! file (C3D or CSV, told apart by their content) with an optional `request` part.
//!
//! The body may be up to [`crate::config::UPLOAD_LIMIT_BYTES`] (the other routes keep
//! theirs). The JSON form is read whole under that limit; the upload through axum's
//! `Multipart` (the route's `DefaultBodyLimit` layer sets its limit). Every failure is a
//! problem document: a body over the limit 413, a broken multipart body 400, a body of
//! another type 415, a part or an option that breaks the document 422 `invalid-input`, and a
//! file the service cannot read as a recording 422 `infeasible` (the document types the file
//! as bytes, so what is in them is beyond its rules).

use std::sync::Arc;

use axum::body::Bytes;
use axum::extract::multipart::{Multipart, MultipartError, MultipartRejection};
use axum::extract::{FromRef, FromRequest, Request};
use serde::Deserialize;
use utoipa::ToSchema;

use nearimpact_solver::recorded::Point;

use super::request::{
    with_frame_limit, ClubSpec, FilterSpec, HubSpec, ImpactEstimatorSpec, InverseRequest,
    OptionsSpec, OwnedRecording, VectorSpec,
};
use super::response::{Event, Source, SourceFormat};
use crate::config::UPLOAD_LIMIT_BYTES;
use crate::error::{ApiError, FieldError};
use crate::extract::{body_kind, from_json_slice, read_limited, BodyKind};
use crate::recording::c3d::{read_c3d, C3dOptions, Markers};
use crate::recording::csv::{read_csv, CsvOptions};
use crate::recording::{self, Dimensions, LengthUnit, RecordingError, UnitsSource};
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
    /// marks its second byte 0x50), not from its name. A file that is neither, or that
    /// cannot be read as a recording, is `infeasible`.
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

fn multipart_rejection(err: MultipartRejection) -> ApiError {
    ApiError::MalformedBody {
        detail: format!("not a multipart/form-data body: {}", err.body_text()),
    }
}

fn multipart_error(err: MultipartError) -> ApiError {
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
async fn read_parts(mut multipart: Multipart) -> Result<Upload, ApiError> {
    let mut file: Option<Bytes> = None;
    let mut request: Option<FileRequest> = None;
    while let Some(field) = multipart.next_field().await.map_err(multipart_error)? {
        let name = field.name().unwrap_or_default().to_string();
        match name.as_str() {
            "file" | "request" => {
                if (name == "file" && file.is_some()) || (name == "request" && request.is_some()) {
                    return Err(ApiError::invalid(
                        name,
                        "given more than once: send one `file` part and at most one `request` part",
                    ));
                }
                let bytes = field.bytes().await.map_err(multipart_error)?;
                if name == "file" {
                    file = Some(bytes);
                } else {
                    // The options name their fields relative to the part, as the document's
                    // `FileRequest` does.
                    request = Some(from_json_slice::<FileRequest>(&bytes)?);
                }
            }
            other => {
                return Err(ApiError::invalid(
                    if other.is_empty() { "(part)" } else { other },
                    "unknown part: the form has a `file` part and an optional `request` part",
                ))
            }
        }
    }
    let Some(bytes) = file else {
        return Err(ApiError::invalid(
            "file",
            "required: send the recording (a C3D file or a CSV table) as the `file` part",
        ));
    };
    Ok(Upload::File {
        bytes,
        request: Box::new(request.unwrap_or_default()),
    })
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
    if bytes.get(1) == Some(&0x50) && bytes.len() >= 512 {
        return Ok(FileKind::C3d);
    }
    if std::str::from_utf8(bytes).is_ok() {
        return Ok(FileKind::Csv);
    }
    Err(RecordingError::NotC3d(
        "its second byte is not 0x50, the key every C3D header has; nor is it a CSV table: \
         it is not UTF-8 text"
            .to_string(),
    ))
}

/// The file's recording in the solver's terms, how it was read, and the options.
pub(crate) fn read_file(
    bytes: &[u8],
    request: &FileRequest,
    max_frames: usize,
) -> Result<(OwnedRecording, Source), ApiError> {
    let kind = file_kind(bytes).map_err(file_error)?;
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
            let Some(m) = &request.markers else {
                // Read the file for its labels, so that the answer can list them.
                let labels = crate::recording::c3d::C3dFile::open(bytes, max_frames)
                    .map(|f| crate::recording::c3d::list_labels(&f.info().labels))
                    .map_err(file_error)?;
                return Err(misplaced(
                    "markers",
                    &format!(
                        "required for a C3D file: name the labels of the grip, the head and \
                         optionally the hub, e.g. {{\"hands\": [\"LGRIP\", \"RGRIP\"], \
                         \"head\": [\"HEAD\"]}}; the file's labels are: {labels}"
                    ),
                ));
            };
            let options = C3dOptions {
                markers: Markers {
                    hands: m.hands.clone(),
                    head: m.head.clone(),
                    hub: m.hub.clone(),
                },
                units: request.units.map(LengthUnit::from),
                max_frames,
            };
            read_c3d(bytes, &options).map_err(file_error)?
        }
        FileKind::Csv => {
            if request.markers.is_some() {
                return Err(misplaced(
                    "markers",
                    "the file is a CSV table, whose columns name the markers: leave `markers` \
                     out (it is for a C3D file)",
                ));
            }
            if request.units.is_some_and(|u| u != UnitsSpec::Metre) {
                return Err(misplaced(
                    "units",
                    "the file is a CSV table, in metres as its column names (`…_m`) say: \
                     leave `units` out (it is for a C3D file without POINT:UNITS)",
                ));
            }
            let options = CsvOptions {
                frame_rate_hz: request.frame_rate_hz,
                max_frames,
            };
            read_csv(bytes, &options).map_err(file_error)?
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
    };
    Ok((owned(rec), source))
}

/// A file's problem as the service answers it: `limit-exceeded` over the frame limit, and
/// `infeasible` for the rest, naming the part to fix.
fn file_error(err: RecordingError) -> ApiError {
    match err {
        RecordingError::TooManyFrames { .. } => ApiError::from(err),
        other => ApiError::Infeasible {
            errors: vec![FieldError::from(other)],
        },
    }
}

/// Frames per second from the first to the last frame.
pub(crate) fn mean_rate(t_s: &[f64]) -> f64 {
    match (t_s.first(), t_s.last()) {
        (Some(a), Some(b)) if t_s.len() > 1 && b > a => (t_s.len() - 1) as f64 / (b - a),
        _ => 0.0,
    }
}

/// A file's recording as the solver takes it.
fn owned(rec: recording::Recording) -> OwnedRecording {
    let dims = rec.dimensions;
    let point = move |p: recording::Point| match dims {
        Dimensions::Two => Point::Plane([p[0], p[1]]),
        Dimensions::Three => Point::Lab(p),
    };
    let track = move |t: Vec<Option<recording::Point>>| -> Vec<Option<Point>> {
        t.into_iter().map(|p| p.map(point)).collect()
    };
    OwnedRecording {
        // A declared rate is kept as a rate, so that the frames are exactly `i / rate`.
        t_s: rec.frame_rate_hz.is_none().then_some(rec.t_s),
        frame_rate_hz: rec.frame_rate_hz,
        hands_m: track(rec.hands_m),
        head_m: track(rec.head_m),
        hub_m: rec.hub_m.map(|h| match h {
            recording::Hub::Fixed(p) => HubSpec::Fixed(point(p)),
            recording::Hub::PerFrame(points) => HubSpec::PerFrame(track(points)),
        }),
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
