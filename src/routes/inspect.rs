//! `POST /inspect`: what a recording file holds, read exactly as `POST /inverse` reads it,
//! analysing nothing (`docs/api.md`, "What a file holds").
//!
//! The body is the file itself (`application/octet-stream` for C3D, `text/csv`) or a
//! `multipart/form-data` form with a `file` part and an optional `request` part (`units`,
//! `residuals`). The answer lists the labels, their descriptions and valid frames, the rate,
//! the frames, the events, the analog data and every departure from the specification the
//! reader tolerated; `?points=true` adds the coordinates, `?labels=A,B` keeps only those
//! labels' points, and `Accept: text/csv` gives the points as a table.

use std::fmt::Write as _;
use std::sync::Arc;

use axum::body::Bytes;
use axum::extract::multipart::Multipart;
use axum::extract::{FromRef, FromRequest, RawQuery, Request};
use axum::http::HeaderMap;
use axum::response::Response;
use mediatype::{names, MediaType};
use nearimpact_recording::c3d::C3dFile;
use nearimpact_recording::csv::{read_csv, CsvOptions};
use nearimpact_recording::{LengthUnit, Point, Recording, Residuals, Warning};
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::config::UPLOAD_LIMIT_BYTES;
use crate::error::{ApiError, Problem};
use crate::extract::{body_kind, read_limited, BodyKind};
use crate::negotiate::{negotiate, Offer};
use crate::routes::inverse::upload::{
    file_kind, mean_rate, multipart_rejection, read_file_form, FileKind, ResidualsSpec, UnitsSpec,
};
use crate::routes::run_blocking;
use crate::schema::present;
use crate::AppState;

/// The media types the route reads.
const ACCEPTED_TYPES: &str =
    "`multipart/form-data`, `application/octet-stream` (a C3D file) or `text/csv`";

/// A departure from the specification that the reader met, and what it did.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, ToSchema)]
#[schema(example = json!({
    "code": "frame_count_disagrees",
    "message": "POINT:FRAMES counts 515 frames, but the file holds 514; the header counts 514: \
        514 frames are read"
}))]
pub struct FileWarning {
    /// What kind of departure: `frame_count_disagrees`, `point_frames_missing`,
    /// `point_rate_missing`, `point_scale_missing`, `data_start_missing`,
    /// `data_start_disagrees`, `rate_disagrees`, `scale_disagrees`, `point_count_disagrees`,
    /// `analog_count_disagrees`, `parameter_section_longer`, `parameter_offset_past_end`,
    /// `duplicate_labels`, `unlabelled_points`, `every_point_invalid`, `point_not_a_number`.
    pub code: String,
    /// What the file says and what was read, in words.
    pub message: String,
}

impl From<&Warning> for FileWarning {
    fn from(w: &Warning) -> Self {
        FileWarning {
            code: w.code.to_string(),
            message: w.message.clone(),
        }
    }
}

/// How to read the file: the `request` part of the form.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"units": "mm", "residuals": "ignore"}))]
pub struct InspectRequest {
    /// C3D: the unit of the coordinates, for a file without `POINT:UNITS` (one that has it
    /// must agree).
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false)]
    units: Option<UnitsSpec>,
    /// C3D: which points are valid (default: `"spec"`).
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false)]
    residuals: Option<ResidualsSpec>,
    /// CSV: the frame rate, Hz, from 10 to 1000000, for a table without a `t_s` column.
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 1000.0, minimum = 10, maximum = 1000000)]
    frame_rate_hz: Option<f64>,
}

/// A file to inspect, uploaded as a form.
#[derive(Debug, ToSchema)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)] // a schema only: the parts are read by `InspectBody`
pub struct InspectUpload {
    /// The file: C3D or CSV (told apart by content, as for `POST /inverse`).
    #[schema(value_type = String, format = Binary, content_media_type = "application/octet-stream")]
    file: Vec<u8>,
    /// How to read it (optional): a JSON object.
    #[schema(nullable = false)]
    request: Option<InspectRequest>,
}

/// One event of the file.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct InspectEvent {
    /// Its label (`EVENT:LABELS`, or a header event's name).
    pub label: String,
    /// Its context (`EVENT:CONTEXTS`), empty when the file gives none.
    pub context: String,
    /// Its time, s, on `POST /inverse`'s clock: frame `i` at `i / rate_hz`.
    pub t_s: f64,
}

/// The analog data of a C3D file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, ToSchema)]
pub struct InspectAnalog {
    /// Channels.
    pub channels: usize,
    /// Samples per second of each channel, Hz.
    pub rate_hz: f64,
}

/// What a recording file holds.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
#[schema(example = json!({
    "format": "c3d", "processor": "intel", "storage": "float", "scale": 0.1,
    "rate_hz": 1000.0, "frames": 1001, "first_frame": 1, "units": "mm",
    "labels": ["LGRIP", "RGRIP", "HEAD", "STRN"],
    "descriptions": [null, null, null, null],
    "valid_frames": [1001, 1001, 1001, 1001],
    "events": [], "analog": null, "warnings": []
}))]
pub struct InspectResponse {
    /// `c3d` or `csv`.
    pub format: &'static str,
    /// C3D: `intel`, `dec` or `mips` (absent for CSV).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub processor: Option<&'static str>,
    /// C3D: `integer` or `float` (absent for CSV).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub storage: Option<&'static str>,
    /// C3D: the magnitude of `POINT:SCALE` (absent for CSV).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scale: Option<f64>,
    /// Frames per second, Hz (a CSV table's mean rate where it gives times).
    pub rate_hz: f64,
    /// The frames read.
    pub frames: usize,
    /// The file's number for its first frame (1 for an uncut C3D trial; 0 for CSV).
    pub first_frame: u32,
    /// The unit of the coordinates as the file states it (`POINT:UNITS`; `m` for CSV), else
    /// the request's `units`, else `null`.
    pub units: Option<String>,
    /// The labels of the stored points in the file's order (`POINT:LABELS`, then `LABELS2`,
    /// …), trailing blanks trimmed, duplicates kept; `POINT<n>` for a point the file leaves
    /// unlabelled. CSV: `hands`, `head` and `hub` where present.
    pub labels: Vec<String>,
    /// Each label's description (`POINT:DESCRIPTIONS`), `null` where absent.
    pub descriptions: Vec<Option<String>>,
    /// For each label, the frames in which its point is valid.
    pub valid_frames: Vec<usize>,
    /// The file's events.
    pub events: Vec<InspectEvent>,
    /// The analog data, `null` without.
    pub analog: Option<InspectAnalog>,
    /// Every departure from the specification the reader met and what it did.
    pub warnings: Vec<FileWarning>,
    /// With `?points=true`, whose points `points` gives: `labels`, or those of `?labels=`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub points_labels: Option<Vec<String>>,
    /// With `?points=true`: for each of `points_labels`, one entry per frame, `[x, y, z]` in
    /// the file's unit (after `POINT:SCALE`), or `null` where the point is invalid.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<Vec<Vec<Option<Vec<f64>>>>>)]
    pub points: Option<Vec<Vec<Option<Point>>>>,
    /// CSV: the table's own times, s, for the points' table (a C3D file's frame `i` is at
    /// `i / rate_hz`).
    #[serde(skip)]
    #[schema(ignore)]
    pub times_s: Option<Vec<f64>>,
}

/// The body of a request: the file and how to read it.
#[derive(Debug)]
pub(crate) struct InspectBody {
    bytes: Bytes,
    request: InspectRequest,
}

impl<S> FromRequest<S> for InspectBody
where
    S: Send + Sync,
    Arc<AppState>: FromRef<S>,
{
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &S) -> Result<Self, Self::Rejection> {
        let (kind, declared) = body_kind(req.headers());
        let bare = declared
            .as_deref()
            .and_then(|d| MediaType::parse(d).ok())
            .is_some_and(|m| {
                (m.ty == names::APPLICATION && m.subty == names::OCTET_STREAM)
                    || (m.ty == names::TEXT && m.subty == names::CSV)
            });
        match kind {
            _ if bare => Ok(InspectBody {
                bytes: read_limited(req.into_body(), UPLOAD_LIMIT_BYTES).await?,
                request: InspectRequest::default(),
            }),
            BodyKind::Multipart => {
                let multipart = Multipart::from_request(req, state)
                    .await
                    .map_err(multipart_rejection)?;
                read_parts(multipart).await
            }
            _ => Err(ApiError::UnsupportedMediaType {
                found: declared,
                expected: ACCEPTED_TYPES,
            }),
        }
    }
}

/// Reads the `file` and `request` parts; any other part, or one given twice, is refused.
async fn read_parts(multipart: Multipart) -> Result<InspectBody, ApiError> {
    let (bytes, request) = read_file_form::<InspectRequest>(multipart).await?;
    Ok(InspectBody {
        bytes,
        request: request.unwrap_or_default(),
    })
}

/// The query: `points=true`, `labels=A,B`.
#[derive(Debug, Default)]
pub(crate) struct InspectQuery {
    points: bool,
    labels: Option<Vec<String>>,
}

impl InspectQuery {
    fn parse(query: Option<&str>) -> Result<InspectQuery, ApiError> {
        let mut parsed = InspectQuery::default();
        let mut seen: Vec<String> = Vec::new();
        for (key, value) in form_urlencoded::parse(query.unwrap_or_default().as_bytes()) {
            if seen.iter().any(|k| *k == key) {
                return Err(ApiError::invalid(key, "given more than once"));
            }
            seen.push(key.to_string());
            match key.as_ref() {
                "points" => {
                    parsed.points = match value.as_ref() {
                        "true" => true,
                        "false" => false,
                        _ => {
                            return Err(ApiError::invalid(
                                "points",
                                format!("\"{value}\": give true or false"),
                            ))
                        }
                    }
                }
                "labels" => {
                    let labels: Vec<String> = value
                        .split(',')
                        .map(|l| l.trim().to_string())
                        .filter(|l| !l.is_empty())
                        .collect();
                    if labels.is_empty() {
                        return Err(ApiError::invalid(
                            "labels",
                            "names no label: give the file's labels, comma-separated",
                        ));
                    }
                    parsed.labels = Some(labels);
                }
                other => {
                    return Err(ApiError::invalid(
                        other,
                        "unknown query parameter: the route takes `points` and `labels`",
                    ))
                }
            }
        }
        if parsed.labels.is_some() {
            parsed.points = true;
        }
        Ok(parsed)
    }
}

/// What a recording file holds.
///
/// Reads a C3D file or a CSV table exactly as `POST /inverse` reads it and answers what it
/// holds, analysing nothing: its labels (with their descriptions and the frames in which each
/// is valid), rate, frames, units, events and analog data, and every departure from the
/// specification the reader tolerated. `?points=true` adds every point; `?labels=A,B` only
/// those labels' (and implies `points=true`). `Accept: text/csv` gives the points as a table:
/// `frame`, `t_s`, then `<label>_x`, `<label>_y`, `<label>_z`, empty cells where a point is
/// invalid.
#[utoipa::path(
    post,
    path = "/inspect",
    tag = "inverse",
    params(
        ("points" = Option<bool>, Query, description = "Add every point's coordinates (default: false)."),
        ("labels" = Option<String>, Query, description = "Comma-separated labels: only their points (implies `points=true`); at least one.", example = "LGRIP,HEAD", pattern = "[^,\\s]"),
    ),
    request_body(
        description = "The file: as a form (`file`, optional `request`), or as the body itself.",
        content(
            (InspectUpload = "multipart/form-data"),
            (Vec<u8> = "application/octet-stream"),
            (String = "text/csv"),
        ),
    ),
    responses(
        (status = 200, description = "What the file holds, by `Accept`: JSON (the default), or \
            its points as a CSV table",
         content(
            (InspectResponse = "application/json"),
            (String = "text/csv", example = "frame,t_s,LGRIP_x,LGRIP_y,LGRIP_z\n0,0,771.2,-240.5,750.3\n1,0.001,,,\n"),
         )),
        (status = 400, description = "A multipart body that is not a well-formed form", content_type = "application/problem+json", body = Problem),
        (status = 406, description = "`Accept` admits neither JSON nor CSV", content_type = "application/problem+json", body = Problem),
        (status = 413, description = "The body is over 32 MiB", content_type = "application/problem+json", body = Problem),
        (status = 415, description = "The body is not a form, a C3D file or a CSV table", content_type = "application/problem+json", body = Problem),
        (status = 422, description = "A file broken beyond what peer readers tolerate \
            (`unreadable-file`, naming the part: header, parameter section and byte, frame); an \
            option or a label that does not fit the file (`infeasible`); an unknown part or \
            query parameter (`invalid-input`); more frames than `--max-frames` \
            (`limit-exceeded`).", content_type = "application/problem+json", body = Problem),
    )
)]
pub(crate) async fn inspect(
    axum::extract::State(state): axum::extract::State<Arc<AppState>>,
    headers: HeaderMap,
    RawQuery(query): RawQuery,
    body: InspectBody,
) -> Result<Response, ApiError> {
    let choice = negotiate(&headers, None, Offer::Table)?;
    let query = InspectQuery::parse(query.as_deref())?;
    let max_frames = state.config.max_frames;
    run_blocking(move || {
        let csv = !choice.is_json();
        let answer = inspect_bytes(&body.bytes, &body.request, &query, csv, max_frames)?;
        choice.answer_table(&answer, || Ok(points_csv(&answer)))
    })
    .await?
}

/// What `bytes` hold, with the points the query asks for (all of them for a table).
///
/// # Errors
/// As `POST /inverse` reads a file; [`ApiError::Infeasible`] naming `labels` for a label the
/// file lacks, or an option of the other format.
pub(crate) fn inspect_bytes(
    bytes: &[u8],
    request: &InspectRequest,
    query: &InspectQuery,
    table: bool,
    max_frames: usize,
) -> Result<InspectResponse, ApiError> {
    let mut answer = match file_kind(bytes)? {
        FileKind::C3d => {
            if request.frame_rate_hz.is_some() {
                return Err(ApiError::infeasible(
                    "frame_rate_hz",
                    "the file is a C3D file, whose frame rate is its POINT:RATE: leave \
                     `frame_rate_hz` out (it is for a CSV table without a t_s column)",
                ));
            }
            let file = C3dFile::open(bytes, max_frames)?;
            let given = request.units.map(LengthUnit::from);
            if given.is_some() {
                file.unit(given)?;
            }
            c3d_answer(
                &file,
                given,
                request.residuals.unwrap_or_default().into(),
                query,
                table,
            )?
        }
        FileKind::Csv => {
            for (given, field) in [
                (
                    request.units.is_some_and(|u| u != UnitsSpec::Metre),
                    "units",
                ),
                (request.residuals.is_some(), "residuals"),
            ] {
                if given {
                    return Err(ApiError::infeasible(
                        field,
                        format!(
                            "the file is a CSV table (in metres, its empty cells its missing \
                             points): leave `{field}` out (it is for a C3D file)"
                        ),
                    ));
                }
            }
            let options = CsvOptions {
                frame_rate_hz: request.frame_rate_hz,
                max_frames,
            };
            csv_answer(&read_csv(bytes, &options)?, query, table)?
        }
    };
    if !(query.points || table) {
        answer.points = None;
        answer.points_labels = None;
    }
    Ok(answer)
}

/// The columns `query` picks among `labels` (every one without `labels=`).
fn picked(labels: &[String], query: &InspectQuery) -> Result<Vec<usize>, ApiError> {
    let Some(wanted) = &query.labels else {
        return Ok((0..labels.len()).collect());
    };
    wanted
        .iter()
        .map(|w| {
            labels.iter().position(|l| l == w).ok_or_else(|| {
                ApiError::infeasible(
                    "labels",
                    format!(
                        "label \"{w}\" is not in the file; its labels are: {}",
                        nearimpact_recording::list_labels(labels)
                    ),
                )
            })
        })
        .collect()
}

fn c3d_answer(
    file: &C3dFile<'_>,
    given: Option<LengthUnit>,
    residuals: Residuals,
    query: &InspectQuery,
    table: bool,
) -> Result<InspectResponse, ApiError> {
    let info = file.info();
    let labels = file.point_labels();
    let columns = picked(&labels, query)?;
    let (points_labels, points) = if query.points || table {
        (
            Some(columns.iter().map(|&c| labels[c].clone()).collect()),
            Some(
                columns
                    .iter()
                    .map(|&c| {
                        (0..info.frames)
                            .map(|f| file.point(c, f, residuals))
                            .collect()
                    })
                    .collect(),
            ),
        )
    } else {
        (None, None)
    };
    Ok(InspectResponse {
        format: "c3d",
        processor: Some(info.processor.name()),
        storage: Some(info.storage.name()),
        scale: Some(info.storage.scale()),
        rate_hz: info.rate_hz,
        frames: info.frames,
        first_frame: info.first_frame,
        units: info
            .units
            .clone()
            .or_else(|| given.map(|u| u.symbol().to_string())),
        descriptions: file.point_descriptions(),
        valid_frames: file.valid_frames(residuals).to_vec(),
        labels,
        events: info
            .events
            .iter()
            .map(|e| InspectEvent {
                label: e.label.clone(),
                context: e.context.clone(),
                t_s: e.time_s,
            })
            .collect(),
        analog: info.analog.map(|a| InspectAnalog {
            channels: a.channels,
            rate_hz: a.rate_hz,
        }),
        warnings: file.warnings().iter().map(FileWarning::from).collect(),
        points_labels,
        points,
        times_s: None,
    })
}

fn csv_answer(
    rec: &Recording,
    query: &InspectQuery,
    table: bool,
) -> Result<InspectResponse, ApiError> {
    let mut tracks: Vec<(String, &[Option<Point>])> = vec![
        ("hands".to_string(), &rec.hands_m),
        ("head".to_string(), &rec.head_m),
    ];
    if let Some(nearimpact_recording::Hub::PerFrame(hub)) = &rec.hub_m {
        tracks.push(("hub".to_string(), hub));
    }
    let labels: Vec<String> = tracks.iter().map(|(l, _)| l.clone()).collect();
    let columns = picked(&labels, query)?;
    let want = query.points || table;
    Ok(InspectResponse {
        format: "csv",
        processor: None,
        storage: None,
        scale: None,
        rate_hz: rec.frame_rate_hz.unwrap_or_else(|| mean_rate(&rec.t_s)),
        frames: rec.t_s.len(),
        first_frame: 0,
        units: Some("m".to_string()),
        descriptions: vec![None; labels.len()],
        valid_frames: tracks
            .iter()
            .map(|(_, t)| t.iter().flatten().count())
            .collect(),
        events: Vec::new(),
        analog: None,
        warnings: rec.warnings.iter().map(FileWarning::from).collect(),
        points_labels: want.then(|| columns.iter().map(|&c| labels[c].clone()).collect()),
        points: want.then(|| columns.iter().map(|&c| tracks[c].1.to_vec()).collect()),
        times_s: (table && rec.frame_rate_hz.is_none()).then(|| rec.t_s.clone()),
        labels,
    })
}

/// The points as a table: `frame`, `t_s`, then `<label>_x`, `<label>_y`, `<label>_z`.
fn points_csv(answer: &InspectResponse) -> String {
    let labels = answer.points_labels.as_deref().unwrap_or_default();
    let points = answer.points.as_deref().unwrap_or_default();
    let mut out = String::from("frame,t_s");
    for label in labels {
        for axis in ["x", "y", "z"] {
            out.push(',');
            out.push_str(&csv_cell(&format!("{label}_{axis}")));
        }
    }
    out.push('\n');
    for frame in 0..answer.frames {
        let t_s = answer
            .times_s
            .as_ref()
            .and_then(|t| t.get(frame).copied())
            .unwrap_or(frame as f64 / answer.rate_hz);
        let _ = write!(out, "{frame},{t_s}");
        for track in points {
            match track.get(frame).copied().flatten() {
                Some([x, y, z]) => {
                    let _ = write!(out, ",{x},{y},{z}");
                }
                None => out.push_str(",,,"),
            }
        }
        out.push('\n');
    }
    out
}

/// A header cell, quoted where it holds a comma, a quote or a line break.
fn csv_cell(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}
