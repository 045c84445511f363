//! `POST /shots`: the couples of each shot a launch monitor measured, from its club-head speed
//! and the golfer's geometry given once in the query (`docs/api.md`, "Launch-monitor shots").
//!
//! Two bodies carry a session: GSPro Open Connect v1 shot messages (JSON, one or an array),
//! and the CSV a launch monitor's app exports (read with the `csv` crate). Each shot is read
//! on its own: a message or row that cannot be answered gets an `error` naming its field, and
//! the others are answered. What refuses the whole request is what no shot could be answered
//! without: a body that is neither, a session with no club-speed column or no unit for it,
//! geometry the model cannot use, more shots than `--max-batch`.

use std::sync::Arc;

use axum::body::Bytes;
use axum::extract::{FromRef, FromRequest, RawQuery, Request, State};
use axum::http::HeaderMap;
use axum::response::Response;
use mediatype::{names, MediaType};
use nearimpact_render::{csv as table, RenderError};
use nearimpact_solver as solver;
use nearimpact_solver::Model;
use rayon::prelude::*;
use serde::de::{DeserializeSeed, Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};
use serde_json::{json, Map, Value};
use utoipa::ToSchema;

use crate::error::{ApiError, FieldError, Problem};
use crate::extract::{body_kind, from_query_str, read_limited, BodyKind};
use crate::negotiate::{negotiate, Offer};
use crate::respond::respond_json_pieces;
use crate::routes::run_on_rayon;
use crate::schema::golf::Warning;
use crate::schema::impact::impact_state;
use crate::schema::rules::Rule;
use crate::schema::swing::M_S_PER_MPH;
use crate::schema::{ImpactState, SwingInput, SwingSpec};
use crate::AppState;

/// What the route reads, as a 415 says it.
const ACCEPTED_TYPES: &str =
    "`application/json` (Open Connect shot messages) or `text/csv` (a session export)";

/// Metres per second in one kilometre per hour (exact).
const M_S_PER_KM_H: f64 = 1.0 / 3.6;

/// The golfer's geometry for every shot, and the unit of a CSV session's speeds where the
/// file states none. Omitted fields take the paper's values (`δ` = 0.0784 m, `ξ` = 1,
/// `y_frac` = 0.5), as in `GET /couples`.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ShotsQuery {
    /// `δ`, m, > 0, as in `SwingSpec` (default: 0.0784). At most one of `delta_m`,
    /// `delta_in`.
    #[serde(default)]
    #[schema(nullable = false, exclusive_minimum = 0, example = 0.0784)]
    pub delta_m: Option<f64>,
    /// `δ`, in, > 0.
    #[serde(default)]
    #[schema(nullable = false, exclusive_minimum = 0, example = 3.0)]
    pub delta_in: Option<f64>,
    /// `ξ`, dimensionless, > 0 (default: 1).
    #[serde(default)]
    #[schema(nullable = false, exclusive_minimum = 0, example = 1.0)]
    pub xi: Option<f64>,
    /// `y`, m, ≥ 0. At most one of `y_m`, `y_in`, `y_frac`.
    #[serde(default)]
    #[schema(nullable = false, minimum = 0, example = 0.1686)]
    pub y_m: Option<f64>,
    /// `y`, in, ≥ 0.
    #[serde(default)]
    #[schema(nullable = false, minimum = 0, example = 6.64)]
    pub y_in: Option<f64>,
    /// `y / y_max`, from 0 to 1 (default: 0.5).
    #[serde(default)]
    #[schema(nullable = false, minimum = 0, maximum = 1, example = 0.5)]
    pub y_frac: Option<f64>,
    /// The unit of a CSV session's club speeds when neither a units row nor the column's name
    /// states it. An Open Connect message's speed is in mph, as its specification says.
    #[serde(default)]
    #[schema(nullable = false)]
    pub speed_unit: Option<SpeedUnit>,
}

/// The rules between the fields of [`ShotsQuery`]: the unit groups of `SwingSpec` but the
/// speed, which each shot gives.
pub(crate) const SHOTS_QUERY_RULES: &[Rule] = &[
    Rule::AtMostOne(&["delta_m", "delta_in"]),
    Rule::AtMostOne(&["y_m", "y_in", "y_frac"]),
];

/// A unit of club-head speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
pub enum SpeedUnit {
    /// Miles per hour (0.44704 m/s).
    #[serde(rename = "mph")]
    Mph,
    /// Kilometres per hour (1/3.6 m/s).
    #[serde(rename = "km/h", alias = "kph", alias = "km_h")]
    KmH,
    /// Metres per second.
    #[serde(rename = "m/s", alias = "m_s", alias = "mps")]
    MS,
}

impl SpeedUnit {
    fn name(self) -> &'static str {
        match self {
            SpeedUnit::Mph => "mph",
            SpeedUnit::KmH => "km/h",
            SpeedUnit::MS => "m/s",
        }
    }

    /// The unit a units-row cell or a name's suffix states (`mph`, `km/h`, `kph`, `m/s`,
    /// `mps`, `ms`), case and spacing aside.
    fn parse(text: &str) -> Option<SpeedUnit> {
        let t: String = text
            .chars()
            .filter(|c| !c.is_whitespace() && *c != '_')
            .flat_map(char::to_lowercase)
            .collect();
        match t.as_str() {
            "mph" | "mi/h" => Some(SpeedUnit::Mph),
            "km/h" | "kph" | "kmh" | "km/hr" => Some(SpeedUnit::KmH),
            "m/s" | "mps" | "ms" | "ms-1" => Some(SpeedUnit::MS),
            _ => None,
        }
    }

    /// `value` in this unit, in m/s.
    fn to_m_s(self, value: f64) -> f64 {
        match self {
            SpeedUnit::Mph => value * M_S_PER_MPH,
            SpeedUnit::KmH => value * M_S_PER_KM_H,
            SpeedUnit::MS => value,
        }
    }
}

/// One GSPro Open Connect v1 shot message (the fields the service reads; a message may hold
/// more, which are listed in `not_used`).
#[derive(Debug, ToSchema)]
#[schema(example = json!({
    "DeviceID": "Launch monitor", "Units": "Yards", "ShotNumber": 12, "APIversion": "1",
    "BallData": {"Speed": 148.3, "SpinAxis": -4.1, "TotalSpin": 2650.0, "HLA": 1.2, "VLA": 11.8},
    "ClubData": {"Speed": 103.1, "AngleOfAttack": -1.2, "FaceToTarget": 0.8, "Lie": 0.0,
                 "Loft": 12.9, "Path": 2.1, "SpeedAtImpact": 0.0, "VerticalFaceImpact": 0.0,
                 "HorizontalFaceImpact": 0.0, "ClosureRate": 0.0},
    "ShotDataOptions": {"ContainsBallData": true, "ContainsClubData": true,
                        "LaunchMonitorIsReady": true, "IsHeartBeat": false}
}))]
#[allow(dead_code, non_snake_case)] // a schema only: messages are read field by field
#[derive(Serialize)]
pub struct OpenConnectShot {
    /// The sender (text).
    DeviceID: Option<Value>,
    /// The unit of the message's distances, text (speeds are mph whatever it says).
    Units: Option<Value>,
    /// The shot's number in the session, a whole number: the answer's `shot`.
    ShotNumber: Option<Value>,
    /// `"1"`.
    APIversion: Option<Value>,
    /// The ball's flight, an object: not an input of the model (listed in `not_used`).
    BallData: Option<Value>,
    /// The club, an object: `Speed`, the club-head speed in mph, is the model's input; the
    /// rest is listed in `not_used`.
    ClubData: Option<Value>,
    /// An object: `IsHeartBeat: true` marks a heartbeat (counted, not answered);
    /// `ContainsClubData: false` a shot without club data (an `error`, whatever `ClubData`
    /// holds).
    ShotDataOptions: Option<Value>,
}

/// The JSON body of `POST /shots`: one Open Connect message, or an array of them.
///
/// The fields are typed in their descriptions, not in the schema: a message whose field has the
/// wrong type, or an entry of the array that is not a message, is answered as an `error` of
/// its own shot, and the other shots are still answered.
#[derive(Serialize, ToSchema)]
#[serde(untagged)]
#[allow(dead_code, clippy::large_enum_variant)] // a schema only: never built
pub enum OpenConnectBody {
    /// One message.
    One(OpenConnectShot),
    /// A stream of messages, heartbeats among them.
    Many(Vec<Value>),
}

/// The partial derivatives of one output with respect to the swing's inputs, at this swing;
/// exact (complex step over the closed form), not a difference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, ToSchema)]
pub struct PartialsAnswer {
    /// Per m/s of club-head speed.
    pub club_speed_m_s: f64,
    /// Per m of `δ`, the head at the same `y_frac`.
    pub delta_m: f64,
    /// Per unit of `ξ`.
    pub xi: f64,
    /// Per unit of `y_frac` (per whole accessible line).
    pub y_frac: f64,
}

/// How strongly each input moves the couples, the force and its moment: `∂Kα/∂v` is
/// `k_alpha_n_m.club_speed_m_s`, in N m per m/s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, ToSchema)]
#[schema(example = sensitivity_example)]
pub struct SensitivityAnswer {
    /// Of `Kα`, N m per input unit.
    pub k_alpha_n_m: PartialsAnswer,
    /// Of `Kθ`, N m per input unit.
    pub k_theta_n_m: PartialsAnswer,
    /// Of `|F|`, N per input unit.
    pub force_n: PartialsAnswer,
    /// Of `Mα`, N m per input unit.
    pub moment_of_force_n_m: PartialsAnswer,
}

impl From<solver::Partials> for PartialsAnswer {
    fn from(p: solver::Partials) -> Self {
        PartialsAnswer {
            club_speed_m_s: p.club_speed_m_s,
            delta_m: p.delta_m,
            xi: p.xi,
            y_frac: p.y_frac,
        }
    }
}

impl From<solver::Sensitivity> for SensitivityAnswer {
    fn from(s: solver::Sensitivity) -> Self {
        SensitivityAnswer {
            k_alpha_n_m: s.k_alpha_n_m.into(),
            k_theta_n_m: s.k_theta_n_m.into(),
            force_n: s.force_n.into(),
            moment_of_force_n_m: s.moment_of_force_n_m.into(),
        }
    }
}

impl SensitivityAnswer {
    /// The sixteen partials as CSV columns, `sensitivity.k_alpha_n_m.club_speed_m_s` and on.
    pub(crate) fn columns(&self) -> [(String, f64); 16] {
        let blocks = [
            ("k_alpha_n_m", self.k_alpha_n_m),
            ("k_theta_n_m", self.k_theta_n_m),
            ("force_n", self.force_n),
            ("moment_of_force_n_m", self.moment_of_force_n_m),
        ];
        std::array::from_fn(|i| {
            let (name, p) = blocks[i / 4];
            let (input, value) = [
                ("club_speed_m_s", p.club_speed_m_s),
                ("delta_m", p.delta_m),
                ("xi", p.xi),
                ("y_frac", p.y_frac),
            ][i % 4];
            (format!("sensitivity.{name}.{input}"), value)
        })
    }

    /// The CSV column names of [`SensitivityAnswer::columns`].
    pub(crate) fn column_names() -> Vec<String> {
        Self::from(solver::Sensitivity::default())
            .columns()
            .into_iter()
            .map(|(name, _)| name)
            .collect()
    }
}

/// The sensitivity of one swing's impact state, for `/shots` and `/couples?sensitivity=true`.
///
/// # Errors
/// Those of the impact state of the same swing (the solver's sensitivity fails exactly where
/// its impact does), its fields under `swing_path`.
pub(crate) fn sensitivity_of(
    model: &Model,
    swing: &SwingInput,
    swing_path: &str,
) -> Result<SensitivityAnswer, ApiError> {
    solver::sensitivity(model, &swing.swing)
        .map(SensitivityAnswer::from)
        .map_err(|e| match swing_path {
            "" => swing.error(&e),
            path => swing.error(&e).within(path),
        })
}

/// One field of a shot that fed the model.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
#[schema(example = json!({"field": "Club Speed", "value": 101.3, "unit": "mph", "unit_from": "units row"}))]
pub struct UsedField {
    /// The field's name in the shot (`ClubData.Speed`, a CSV column's header).
    pub field: String,
    /// The value as sent.
    pub value: f64,
    /// The unit it was read in: `mph`, `km/h` or `m/s`.
    pub unit: &'static str,
    /// Where the unit came from: `Open Connect v1` (its speeds are mph), `units row`, `column
    /// name`, or `speed_unit` (the query).
    pub unit_from: &'static str,
}

/// One shot's answer.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ShotAnswer {
    /// The message's `ShotNumber`, or for a CSV session the shot's row among the shots (1 for
    /// the first row below the header and units row); for a message without `ShotNumber`, its
    /// place in the array (from 1).
    pub shot: u64,
    /// The club-head speed the model was given, m/s; absent when the shot has none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub club_speed_m_s: Option<f64>,
    /// The shot's fields that fed the model, with the unit each was read in.
    pub used: Vec<UsedField>,
    /// The shot's other fields, by name: the model has no input for them.
    pub not_used: Vec<String>,
    /// The impact state, as `GET /couples` gives it for this speed and the query's geometry.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub impact: Option<ImpactState>,
    /// How strongly each input moves `Kα`, `Kθ`, `|F|` and `Mα` at this swing.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensitivity: Option<SensitivityAnswer>,
    /// The shot's inputs far outside golf, computed all the same; absent when there are none.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<Warning>,
    /// Why the shot has no impact state (in place of `impact`), naming the shot's field.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<FieldError>,
}

/// The request example of the OpenAPI document: a shot and a heartbeat.
fn request_example() -> Value {
    json!([
        {"DeviceID": "Launch monitor", "Units": "Yards", "ShotNumber": 12, "APIversion": "1",
         "BallData": {"Speed": 148.3, "VLA": 11.8, "TotalSpin": 2650.0},
         "ClubData": {"Speed": 103.1, "AngleOfAttack": -1.2, "Path": 2.1},
         "ShotDataOptions": {"ContainsBallData": true, "ContainsClubData": true, "IsHeartBeat": false}},
        {"DeviceID": "Launch monitor", "ShotNumber": 12, "APIversion": "1",
         "ShotDataOptions": {"ContainsBallData": false, "ContainsClubData": false, "IsHeartBeat": true}}
    ])
}

/// The service's answer to [`request_example`] (the contract test holds the two together).
fn response_example() -> Value {
    serde_json::from_str(include_str!("../../openapi/examples/shots_response.json"))
        .unwrap_or(Value::Null)
}

/// The sensitivity of [`response_example`]'s shot.
fn sensitivity_example() -> Value {
    response_example()
        .pointer("/shots/0/sensitivity")
        .cloned()
        .unwrap_or(Value::Null)
}

/// The answer: one entry per shot in the order sent, and the number of heartbeats.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[schema(example = response_example)]
pub struct ShotsResponse {
    /// One per shot (heartbeats aside), in order.
    pub shots: Vec<ShotAnswer>,
    /// The heartbeat messages (`ShotDataOptions.IsHeartBeat: true`) counted and not answered.
    pub heartbeats: usize,
}

/// The body as read: JSON or CSV, not yet parsed.
#[derive(Debug)]
pub(crate) enum ShotsBody {
    Json(Bytes),
    Csv(Bytes),
}

impl<S> FromRequest<S> for ShotsBody
where
    S: Send + Sync,
    Arc<AppState>: FromRef<S>,
{
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &S) -> Result<Self, Self::Rejection> {
        let (kind, declared) = body_kind(req.headers());
        let is_json = kind == BodyKind::Json;
        let is_csv = declared
            .as_deref()
            .and_then(|d| MediaType::parse(d).ok())
            .is_some_and(|m| m.ty == names::TEXT && m.subty == names::CSV);
        if !is_json && !is_csv {
            return Err(ApiError::UnsupportedMediaType {
                found: declared,
                expected: ACCEPTED_TYPES,
            });
        }
        let limit_bytes = Arc::<AppState>::from_ref(state).config.body_limit_bytes;
        let bytes = read_limited(req.into_body(), limit_bytes).await?;
        Ok(if is_json {
            ShotsBody::Json(bytes)
        } else {
            ShotsBody::Csv(bytes)
        })
    }
}

/// The CSV example of the OpenAPI document: the header and the start of a row.
const CSV_EXAMPLE: &str = "shot,club_speed_m_s,delta_m,xi,...,error_field,error_message\r\n\
                           1,45.28,0.0784,1,...,,\r\n";

/// The couples of each shot of a launch-monitor session.
///
/// Takes GSPro Open Connect v1 shot messages (one, or an array) or a session CSV exported by
/// a launch monitor's app (a header row, optionally a units row such as `[mph]`, one shot per
/// row; the club-speed column found by its name: `Club Speed`, `Club Head Speed`,
/// `ClubSpeed`, `Club (mph)`, `club_speed_mph`, `club_speed_m_s`, case and spacing aside),
/// and answers for each shot the impact state of its club-head speed under the golfer's
/// geometry (the query, else the paper's), and how strongly each input moves the couples.
/// A heartbeat is counted, not answered; a shot without club data (`ContainsClubData: false`,
/// no speed, a speed padded with 0) gets an `error` naming its field, as does any shot that
/// cannot be answered, while the others are. `Accept: text/csv` gives one row per shot.
#[utoipa::path(
    post,
    path = "/shots",
    operation_id = "shots",
    tag = "shots",
    request_body(
        description = "Open Connect v1 shot messages (one or an array), or a session CSV",
        content(
            (OpenConnectBody = "application/json", example = request_example),
            (String = "text/csv", example = json!("Date,Club,Club Speed,Ball Speed\r\n,,[mph],[mph]\r\n2026-05-02 10:01,Driver,101.3,148.0\r\n")),
        )
    ),
    params(
        ("geometry" = ShotsQuery, Query, style = Form, explode,
         description = "The geometry for every shot (`delta_in=3&xi=1.1&y_frac=0.4`), as `GET /couples` \
            takes it, and `speed_unit` for a CSV whose speeds state no unit"),
    ),
    responses(
        (status = 200, description = "By `Accept`: JSON (the default), or a CSV table, one row per shot: \
            `shot`, the `ImpactState` fields, the sixteen `sensitivity.<output>.<input>` partials, \
            `error_field`, `error_message`",
         content(
            (ShotsResponse = "application/json"),
            (String = "text/csv", example = json!(CSV_EXAMPLE)),
         )),
        (status = 400, description = "The body is not JSON, or not CSV", content_type = "application/problem+json", body = Problem),
        (status = 406, description = "`Accept` admits neither JSON nor CSV", content_type = "application/problem+json", body = Problem),
        (status = 413, description = "The body is over 8 MiB", content_type = "application/problem+json", body = Problem),
        (status = 415, description = "The body is neither `application/json` nor `text/csv`", content_type = "application/problem+json", body = Problem),
        (status = 422, description = "A query parameter that is invalid or geometry the model cannot use; \
            JSON that is not shot messages; a CSV with no club-speed column or no unit for it; \
            more shots than `--max-batch` (`limit-exceeded`). Each offending field is named. \
            A shot that cannot be answered gets an `error` entry instead.",
         content_type = "application/problem+json", body = Problem),
    )
)]
pub(crate) async fn shots(
    State(state): State<Arc<AppState>>,
    headers: HeaderMap,
    RawQuery(query): RawQuery,
    body: ShotsBody,
) -> Result<Response, ApiError> {
    let query = from_query_str::<ShotsQuery>(query.as_deref().unwrap_or_default());
    let choice = negotiate(&headers, None, Offer::Table);
    let (query, choice) = crate::error::both(query, choice)?;
    let model = Model::paper();
    // Geometry the model cannot use is the same for every shot: refuse it once, by the names
    // the query gave, checked at the paper's speed (feasibility does not depend on speed).
    let reference = SwingInput::try_from(&query.swing(Speed::paper()))?;
    impact_state(&model, &reference, "")?;
    let max_batch = state.config.max_batch;
    run_on_rayon(move || {
        let session = match body {
            ShotsBody::Json(bytes) => read_messages(&bytes, max_batch)?,
            ShotsBody::Csv(bytes) => read_session(&bytes, query.speed_unit, max_batch)?,
        };
        let shots: Vec<ShotAnswer> = session
            .shots
            .into_par_iter()
            .with_min_len(SHOTS_PER_PIECE)
            .map(|shot| answer(&model, &query, shot))
            .collect();
        let heartbeats = session.heartbeats;
        choice.answer_with(
            || respond_json_pieces(json_pieces(&shots, heartbeats)),
            || shots_csv(&shots),
            |figure, _, _| {
                // `negotiate` offers no image for this route.
                Err(RenderError::Drawing(format!(
                    "figure `{figure}` asked of a route that draws none"
                )))
            },
        )
    })
    .await?
}

/// Shots answered and written as one piece of the answer on one of rayon's threads: a session
/// of 1,000 shots is four pieces, so that both cores of a small machine write its 1.7 MB of
/// JSON (bench/shots.sh; the writing of the numbers is most of the time).
const SHOTS_PER_PIECE: usize = 250;

/// [`ShotsResponse`]'s JSON, in pieces written in parallel: `{"shots":[`, the shots
/// [`SHOTS_PER_PIECE`] at a time, and `],"heartbeats":n}`.
fn json_pieces(shots: &[ShotAnswer], heartbeats: usize) -> Result<Vec<Vec<u8>>, serde_json::Error> {
    // About 1.8 kB per shot: one allocation for each piece.
    const BYTES_PER_SHOT: usize = 2048;
    let body: Vec<Result<Vec<u8>, serde_json::Error>> = shots
        .par_chunks(SHOTS_PER_PIECE)
        .enumerate()
        .map(|(i, chunk)| {
            let mut piece = Vec::with_capacity(BYTES_PER_SHOT * chunk.len() + 16);
            piece.extend_from_slice(if i == 0 { b"{\"shots\":[" } else { b"," });
            for (j, shot) in chunk.iter().enumerate() {
                if j > 0 {
                    piece.push(b',');
                }
                serde_json::to_writer(&mut piece, shot)?;
            }
            Ok(piece)
        })
        .collect();
    let mut pieces = body.into_iter().collect::<Result<Vec<_>, _>>()?;
    let head = if pieces.is_empty() {
        "{\"shots\":["
    } else {
        ""
    };
    pieces.push(format!("{head}],\"heartbeats\":{heartbeats}}}").into_bytes());
    Ok(pieces)
}

/// A club speed as a shot sent it.
#[derive(Debug, Clone, PartialEq)]
struct Speed {
    field: String,
    value: f64,
    unit: SpeedUnit,
    unit_from: &'static str,
}

impl Speed {
    /// The paper's 100 mph, to check the query's geometry.
    fn paper() -> Speed {
        Speed {
            field: String::new(),
            value: 100.0,
            unit: SpeedUnit::Mph,
            unit_from: "",
        }
    }
}

impl ShotsQuery {
    /// The swing of a shot at `speed`: mph and m/s as sent, so that messages show the value
    /// as sent; km/h in m/s.
    fn swing(&self, speed: Speed) -> SwingSpec {
        let (m_s, mph) = match speed.unit {
            SpeedUnit::Mph => (None, Some(speed.value)),
            SpeedUnit::MS => (Some(speed.value), None),
            SpeedUnit::KmH => (Some(SpeedUnit::KmH.to_m_s(speed.value)), None),
        };
        SwingSpec {
            club_speed_m_s: m_s,
            club_speed_mph: mph,
            delta_m: self.delta_m,
            delta_in: self.delta_in,
            xi: self.xi,
            y_m: self.y_m,
            y_in: self.y_in,
            y_frac: self.y_frac,
        }
    }
}

/// One shot as read: its number, its speed or why it has none, and its other fields.
#[derive(Debug)]
struct Shot {
    number: u64,
    speed: Result<Speed, FieldError>,
    not_used: Vec<String>,
}

/// The shots of a body, and the heartbeats among its messages.
#[derive(Debug, Default)]
struct Session {
    shots: Vec<Shot>,
    heartbeats: usize,
}

/// The answer for one shot: its impact state and sensitivity, or its error.
fn answer(model: &Model, query: &ShotsQuery, shot: Shot) -> ShotAnswer {
    let mut out = ShotAnswer {
        shot: shot.number,
        club_speed_m_s: None,
        used: Vec::new(),
        not_used: shot.not_used,
        impact: None,
        sensitivity: None,
        warnings: Vec::new(),
        error: None,
    };
    let speed = match shot.speed {
        Ok(speed) => speed,
        Err(error) => {
            out.error = Some(error);
            return out;
        }
    };
    out.used.push(UsedField {
        field: speed.field.clone(),
        value: speed.value,
        unit: speed.unit.name(),
        unit_from: speed.unit_from,
    });
    let field = speed.field.clone();
    // The swing's own name for the speed (`club_speed_mph`) is the shot's field.
    let rename = |mut e: FieldError| {
        if e.field.starts_with("club_speed") {
            e.field.clone_from(&field);
        }
        e
    };
    let result = SwingInput::try_from(&query.swing(speed)).and_then(|swing| {
        let state = impact_state(model, &swing, "")?;
        let sensitivity = sensitivity_of(model, &swing, "")?;
        Ok((swing, state, sensitivity))
    });
    match result {
        Ok((swing, state, sensitivity)) => {
            out.club_speed_m_s = Some(state.club_speed_m_s);
            out.impact = Some(state);
            out.sensitivity = Some(sensitivity);
            // The speed's under the shot's name, the geometry's under the query's.
            out.warnings = swing
                .warnings("")
                .into_iter()
                .map(|w| {
                    let e = rename(FieldError::new(w.field, w.message));
                    Warning {
                        field: e.field,
                        message: e.message,
                    }
                })
                .collect();
        }
        Err(err) => {
            let problem = err.problem();
            let first = problem
                .errors
                .into_iter()
                .next()
                .unwrap_or_else(|| FieldError::new(field.clone(), problem.detail));
            out.error = Some(rename(first));
        }
    }
    out
}

/// The keys of an Open Connect message that are its envelope, not measurements: neither
/// used nor listed as not used.
const ENVELOPE: [&str; 5] = [
    "DeviceID",
    "Units",
    "ShotNumber",
    "APIversion",
    "ShotDataOptions",
];

/// Open Connect v1 messages: one object or an array of them.
///
/// # Errors
/// [`ApiError::MalformedJson`] for a body that is not JSON; [`ApiError::InvalidInput`] on
/// `(body)` for JSON that is neither an object nor an array; [`ApiError::LimitExceeded`] for
/// more messages than `max_batch`.
fn read_messages(bytes: &[u8], max_batch: usize) -> Result<Session, ApiError> {
    // Not `from_json_slice`, which takes an object only: a stream of messages is an array.
    // `Body` takes any JSON value, so the only error is the syntax's.
    let body: Body = serde_json::from_slice(bytes).map_err(|err| ApiError::MalformedJson {
        detail: err.to_string(),
    })?;
    let messages = match body {
        Body::Many(messages) => messages,
        Body::One(message) => vec![*message],
        Body::Neither(sent) => {
            return Err(ApiError::invalid(
                "(body)",
                format!(
                    "{sent}: must be an Open Connect shot message (an object) or an array of them"
                ),
            ))
        }
    };
    over_batch(messages.len(), max_batch, "messages")?;
    let mut session = Session::default();
    for (i, message) in messages.into_iter().enumerate() {
        match read_message(i, message) {
            Some(shot) => session.shots.push(shot),
            None => session.heartbeats += 1,
        }
    }
    Ok(session)
}

/// A body of Open Connect messages, read in one pass without a tree of the whole (which cost
/// a third of a 1,000-message request: bench/shots.sh).
enum Body {
    One(Box<Message>),
    Many(Vec<Message>),
    /// Neither an object nor an array: how it was sent.
    Neither(String),
}

/// One message as the answer needs it: the values it reads, and the names of the others.
#[derive(Debug, Default)]
struct Message {
    /// Not an object: how it was sent.
    not_object: Option<String>,
    shot_number: Option<Value>,
    options: Option<Value>,
    /// `ClubData`: `None` when absent or null.
    club: Option<Nested>,
    /// `BallData.…`, `ClubData.…` but `Speed`, and any other key outside the envelope.
    not_used: Vec<String>,
}

/// `ClubData` as read: its `Speed` (`None` when it has none), or how it was sent when it is
/// not an object.
#[derive(Debug)]
enum Nested {
    Object(Option<Value>),
    NotObject(String),
}

/// A value that is not an object, as a message shows it (shortened past 40 characters).
fn sent_as<T: Serialize>(value: T) -> String {
    shown(&serde_json::to_value(value).unwrap_or(Value::Null))
}

/// The visitor methods of the values that are not objects: `self.other(text)` with the value
/// as sent.
macro_rules! not_an_object {
    () => {
        fn visit_bool<E: serde::de::Error>(self, v: bool) -> Result<Self::Value, E> {
            Ok(self.other(sent_as(v)))
        }
        fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Self::Value, E> {
            Ok(self.other(sent_as(v)))
        }
        fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Self::Value, E> {
            Ok(self.other(sent_as(v)))
        }
        fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Self::Value, E> {
            Ok(self.other(sent_as(v)))
        }
        fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Self::Value, E> {
            Ok(self.other(sent_as(v)))
        }
        fn visit_unit<E: serde::de::Error>(self) -> Result<Self::Value, E> {
            Ok(self.other("null".into()))
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
            while seq.next_element::<IgnoredAny>()?.is_some() {}
            Ok(self.other("an array".into()))
        }
    };
}

impl<'de> Deserialize<'de> for Body {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Top;
        impl Top {
            fn other(self, sent: String) -> Body {
                Body::Neither(sent)
            }
        }
        impl<'de> Visitor<'de> for Top {
            type Value = Body;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("Open Connect shot messages")
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Body, A::Error> {
                MessageVisitor
                    .visit_map(map)
                    .map(|m| Body::One(Box::new(m)))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Body, A::Error> {
                let mut messages = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(4096));
                while let Some(message) = seq.next_element::<Message>()? {
                    messages.push(message);
                }
                Ok(Body::Many(messages))
            }
            fn visit_bool<E: serde::de::Error>(self, v: bool) -> Result<Body, E> {
                Ok(self.other(sent_as(v)))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Body, E> {
                Ok(self.other(sent_as(v)))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Body, E> {
                Ok(self.other(sent_as(v)))
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Body, E> {
                Ok(self.other(sent_as(v)))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Body, E> {
                Ok(self.other(sent_as(v)))
            }
            fn visit_unit<E: serde::de::Error>(self) -> Result<Body, E> {
                Ok(self.other("null".into()))
            }
        }
        d.deserialize_any(Top)
    }
}

impl<'de> Deserialize<'de> for Message {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(MessageVisitor)
    }
}

struct MessageVisitor;

impl MessageVisitor {
    fn other(self, sent: String) -> Message {
        Message {
            not_object: Some(sent),
            ..Message::default()
        }
    }
}

impl<'de> Visitor<'de> for MessageVisitor {
    type Value = Message;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("an Open Connect shot message")
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Message, A::Error> {
        let mut m = Message::default();
        while let Some(key) = map.next_key::<String>()? {
            match key.as_str() {
                "ShotNumber" => m.shot_number = Some(map.next_value()?),
                "ShotDataOptions" => m.options = Some(map.next_value()?),
                "ClubData" | "BallData" => {
                    let seed = NestedSeed {
                        name: if key == "ClubData" {
                            "ClubData"
                        } else {
                            "BallData"
                        },
                        not_used: &mut m.not_used,
                    };
                    let read = map.next_value_seed(seed)?;
                    if key == "ClubData" {
                        m.club = read;
                    } else if let Some(Nested::NotObject(_)) = read {
                        m.not_used.push(key);
                    }
                }
                k if ENVELOPE.contains(&k) => {
                    map.next_value::<IgnoredAny>()?;
                }
                _ => {
                    map.next_value::<IgnoredAny>()?;
                    m.not_used.push(key);
                }
            }
        }
        Ok(m)
    }
    not_an_object!();
}

/// `ClubData` or `BallData`: `Speed` kept for the first, the other keys' names added to
/// `not_used` as `ClubData.Loft`; `None` for a null.
struct NestedSeed<'a> {
    name: &'static str,
    not_used: &'a mut Vec<String>,
}

impl NestedSeed<'_> {
    fn other(self, sent: String) -> Option<Nested> {
        (sent != "null").then_some(Nested::NotObject(sent))
    }
}

impl<'de> DeserializeSeed<'de> for NestedSeed<'_> {
    type Value = Option<Nested>;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for NestedSeed<'_> {
    type Value = Option<Nested>;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "{}", self.name)
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let mut speed = None;
        while let Some(key) = map.next_key::<String>()? {
            if self.name == "ClubData" && key == "Speed" {
                speed = Some(map.next_value::<Value>()?);
            } else {
                map.next_value::<IgnoredAny>()?;
                self.not_used.push(format!("{}.{key}", self.name));
            }
        }
        Ok(Some(Nested::Object(speed)))
    }
    not_an_object!();
}

/// A 422 for a session of `n` shots over `max_batch`.
fn over_batch(n: usize, max_batch: usize, what: &str) -> Result<(), ApiError> {
    if n > max_batch {
        return Err(ApiError::LimitExceeded {
            field: "(body)".into(),
            limit: format!("max_batch = {max_batch}"),
            requested: format!("{n} {what}"),
        });
    }
    Ok(())
}

/// A JSON value as a message shows it, shortened past 40 characters.
fn shown(value: &Value) -> String {
    let text = value.to_string();
    match text.char_indices().nth(40) {
        Some((at, _)) => format!("{}…", &text[..at]),
        None => text,
    }
}

/// `value` read as a `T`, or at `field` that it must be `what`.
fn typed<T: serde::de::DeserializeOwned>(
    field: &str,
    value: &Value,
    what: &str,
) -> Result<T, FieldError> {
    T::deserialize(value)
        .map_err(|_| FieldError::new(field, format!("{field} = {}: must be {what}", shown(value))))
}

/// One message: `None` for a heartbeat, else the shot.
fn read_message(index: usize, message: Message) -> Option<Shot> {
    let position = index as u64 + 1;
    if let Some(sent) = message.not_object {
        return Some(Shot {
            number: position,
            speed: Err(FieldError::new(
                format!("[{index}]"),
                format!("{sent}: must be an Open Connect shot message (an object)"),
            )),
            not_used: Vec::new(),
        });
    }
    let mut errors: Vec<FieldError> = Vec::new();
    let number = match &message.shot_number {
        None | Some(Value::Null) => position,
        Some(n) => typed::<u64>("ShotNumber", n, "a whole number, 0 or more").unwrap_or_else(|e| {
            errors.push(e);
            position
        }),
    };
    let mut flag = |name: &str| -> Option<bool> {
        let options = message.options.as_ref()?;
        let Value::Object(options) = options else {
            if !options.is_null() {
                errors.push(FieldError::new(
                    "ShotDataOptions",
                    format!("{}: must be an object", shown(options)),
                ));
            }
            return None;
        };
        let field = format!("ShotDataOptions.{name}");
        match options.get(name)? {
            Value::Null => None,
            v => typed::<bool>(&field, v, "true or false")
                .map_err(|e| errors.push(e))
                .ok(),
        }
    };
    let heartbeat = flag("IsHeartBeat");
    let contains_club_data = flag("ContainsClubData");
    if heartbeat == Some(true) {
        return None;
    }
    let speed = club_speed(message.club, contains_club_data);
    let speed = match (errors.into_iter().next(), speed) {
        (Some(e), _) => Err(e),
        (None, speed) => speed,
    };
    Some(Shot {
        number,
        speed,
        not_used: message.not_used,
    })
}

/// What the messages of a shot without club data say.
const NO_CLUB_DATA: &str = "a shot without club data: the couples need the club-head speed, \
                            which the launch monitor did not measure for this shot";

/// `ClubData.Speed`, in mph, or why the message has no club speed.
fn club_speed(club: Option<Nested>, contains: Option<bool>) -> Result<Speed, FieldError> {
    const FIELD: &str = "ClubData.Speed";
    if contains == Some(false) {
        return Err(FieldError::new(
            "ShotDataOptions.ContainsClubData",
            format!("false: {NO_CLUB_DATA} (any values in ClubData are padding)"),
        ));
    }
    let speed = match club {
        None => {
            return Err(FieldError::new(
                "ClubData",
                format!("missing: {NO_CLUB_DATA}"),
            ))
        }
        Some(Nested::NotObject(sent)) => {
            return Err(FieldError::new(
                "ClubData",
                format!("{sent}: must be an object"),
            ))
        }
        Some(Nested::Object(speed)) => speed,
    };
    let value = match speed {
        None | Some(Value::Null) => {
            return Err(FieldError::new(FIELD, format!("missing: {NO_CLUB_DATA}")))
        }
        Some(v) => typed::<f64>(FIELD, &v, "a number (mph), written without quotes")?,
    };
    speed_value(FIELD, value, SpeedUnit::Mph, "Open Connect v1")
}

/// A speed as read, checked to be a measurement: a 0 is a field padded for a shot without
/// club data, a negative one no speed at all.
fn speed_value(
    field: &str,
    value: f64,
    unit: SpeedUnit,
    unit_from: &'static str,
) -> Result<Speed, FieldError> {
    if value == 0.0 {
        return Err(FieldError::new(field, format!("0: {NO_CLUB_DATA}")));
    }
    // A NaN (a CSV may say `NaN`) is not finite.
    if value < 0.0 || !value.is_finite() {
        return Err(FieldError::new(
            field,
            format!(
                "{}: must be a club-head speed, a number greater than 0",
                crate::error::readable(value)
            ),
        ));
    }
    Ok(Speed {
        field: field.to_string(),
        value,
        unit,
        unit_from,
    })
}

/// A club-speed column's name, read: whether it is one, and the unit it states.
fn speed_column(header: &str) -> Option<Option<SpeedUnit>> {
    let header = header.trim().trim_start_matches('\u{feff}');
    // A unit in brackets at the end: `Club Speed (mph)`, `Club Speed [km/h]`.
    let (name, unit) = match header.rfind(['(', '[']) {
        Some(at) if header.ends_with([')', ']']) => {
            let unit = SpeedUnit::parse(&header[at + 1..header.len() - 1]);
            (&header[..at], Some(unit?))
        }
        _ => (header, None),
    };
    let key: String = name
        .chars()
        .filter(|c| c.is_alphanumeric())
        .flat_map(char::to_lowercase)
        .collect();
    match (key.as_str(), unit) {
        ("clubspeed" | "clubheadspeed", unit) => Some(unit),
        // `Club (mph)`: a bare "Club" is the club's name, a speed only with its unit.
        ("club", Some(unit)) => Some(Some(unit)),
        ("clubspeedmph" | "clubheadspeedmph", None) => Some(Some(SpeedUnit::Mph)),
        ("clubspeedms" | "clubheadspeedms", None) => Some(Some(SpeedUnit::MS)),
        ("clubspeedkmh" | "clubheadspeedkmh", None) => Some(Some(SpeedUnit::KmH)),
        _ => None,
    }
}

/// Whether a record is a units row: every cell empty or in brackets (`[mph]`, `[deg]`), at
/// least one in brackets.
fn is_units_row(record: &csv::StringRecord) -> bool {
    let bracketed = |c: &str| c.starts_with('[') && c.ends_with(']');
    record.iter().any(|c| bracketed(c.trim()))
        && record
            .iter()
            .all(|c| c.trim().is_empty() || bracketed(c.trim()))
}

/// The delimiter of a session: a comma, or the semicolon or tab of the header line where it
/// has more of those (spreadsheets in locales with a decimal comma write `;`).
fn delimiter(bytes: &[u8]) -> u8 {
    let line = bytes.split(|&b| b == b'\n').next().unwrap_or_default();
    let count = |d: u8| line.iter().filter(|&&b| b == d).count();
    [b';', b'\t']
        .into_iter()
        .find(|&d| count(d) > count(b','))
        .unwrap_or(b',')
}

/// A session CSV: its club-speed column, the unit of its speeds, and one shot per row.
///
/// # Errors
/// [`ApiError::MalformedBody`] for a body that is not CSV text; [`ApiError::UnreadableFile`]
/// for one that is not a session (the document types the body as text, so what is wrong
/// inside it is the file's): no rows, no club-speed column (on `(header)`), speeds that state
/// no unit (on `speed_unit`) or an unknown one (on the column); [`ApiError::LimitExceeded`] for
/// more rows than `max_batch`.
fn read_session(
    bytes: &[u8],
    query_unit: Option<SpeedUnit>,
    max_batch: usize,
) -> Result<Session, ApiError> {
    let text = std::str::from_utf8(bytes).map_err(|e| ApiError::MalformedBody {
        detail: format!(
            "the body is not CSV text: it is not UTF-8 (byte {})",
            e.valid_up_to()
        ),
    })?;
    let text = text.trim_start_matches('\u{feff}');
    let delimiter = delimiter(text.as_bytes());
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .delimiter(delimiter)
        .from_reader(text.as_bytes());
    let mut records = reader.records();
    let csv_error = |e: csv::Error| ApiError::MalformedBody {
        detail: format!("the body is not CSV: {e}"),
    };
    let header = match records.next() {
        Some(record) => record.map_err(csv_error)?,
        None => {
            return Err(ApiError::unreadable(
                "(body)",
                "empty: a session CSV needs a header row and one row per shot",
            ))
        }
    };
    let names: Vec<String> = header.iter().map(|h| h.trim().to_string()).collect();
    let Some((column, name_unit)) = names
        .iter()
        .enumerate()
        .find_map(|(i, n)| speed_column(n).map(|u| (i, u)))
    else {
        return Err(ApiError::unreadable(
            "(header)",
            format!(
                "no club-speed column among {}: name it `Club Speed`, `Club Head Speed`, \
                 `ClubSpeed`, `Club (mph)`, `club_speed_mph` or `club_speed_m_s`",
                names
                    .iter()
                    .map(|n| format!("`{n}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ));
    };
    let field = names[column].clone();
    let mut rows = Vec::new();
    let mut row_unit = None;
    for (i, record) in records.enumerate() {
        let record = record.map_err(csv_error)?;
        if i == 0 && is_units_row(&record) {
            let cell = record.get(column).unwrap_or_default().trim();
            if !cell.is_empty() {
                let unit = SpeedUnit::parse(&cell[1..cell.len() - 1]).ok_or_else(|| {
                    ApiError::unreadable(
                        field.as_str(),
                        format!(
                            "the units row gives `{cell}`: a club speed is read in [mph], \
                             [km/h] or [m/s]"
                        ),
                    )
                })?;
                row_unit = Some(unit);
            }
            continue;
        }
        // Blank lines between and after the shots are not shots.
        if record.iter().all(|c| c.trim().is_empty()) {
            continue;
        }
        rows.push(record);
        over_batch(rows.len(), max_batch, "rows or more")?;
    }
    let (unit, unit_from) = match (row_unit, name_unit, query_unit) {
        (Some(u), ..) => (u, "units row"),
        (None, Some(u), _) => (u, "column name"),
        (None, None, Some(u)) => (u, "speed_unit"),
        (None, None, None) => {
            return Err(ApiError::unreadable(
                "speed_unit",
                format!(
                    "required: the column `{field}` states no unit (no units row, none in its \
                     name); give ?speed_unit=mph, km/h or m/s"
                ),
            ))
        }
    };
    let decimal_comma = delimiter != b',';
    let shots = rows
        .iter()
        .enumerate()
        .map(|(i, record)| {
            let cell = record.get(column).unwrap_or_default().trim();
            let not_used = names
                .iter()
                .enumerate()
                .filter(|&(j, n)| {
                    j != column
                        && !n.is_empty()
                        && record.get(j).is_some_and(|c| !c.trim().is_empty())
                })
                .map(|(_, n)| n.clone())
                .collect();
            let speed = if cell.is_empty() {
                Err(FieldError::new(
                    field.as_str(),
                    format!("empty: {NO_CLUB_DATA}"),
                ))
            } else {
                let number = match decimal_comma {
                    true => cell.replace(',', "."),
                    false => cell.to_string(),
                };
                match number.parse::<f64>() {
                    Ok(v) => speed_value(&field, v, unit, unit_from),
                    Err(_) => Err(FieldError::new(
                        field.as_str(),
                        format!("`{cell}`: must be a number"),
                    )),
                }
            };
            Shot {
                number: i as u64 + 1,
                speed,
                not_used,
            }
        })
        .collect();
    Ok(Session {
        shots,
        heartbeats: 0,
    })
}

/// The shots as a CSV table, one row per shot: `shot`, the `ImpactState` fields, the
/// sixteen partials, `error_field` and `error_message`; a shot's state or its error leaves
/// the other empty.
fn shots_csv(shots: &[ShotAnswer]) -> Result<String, RenderError> {
    const ERROR_FIELDS: [&str; 2] = ["error_field", "error_message"];
    let sensitivity_fields = SensitivityAnswer::column_names();
    if shots.is_empty() {
        let mut header: Vec<&str> = vec!["shot"];
        header.extend(ImpactState::FIELD_NAMES);
        header.extend(sensitivity_fields.iter().map(String::as_str));
        header.extend(ERROR_FIELDS);
        return Ok(crate::negotiate::header_only(&header));
    }
    let rows = shots.iter().enumerate().map(|(row, shot)| {
        let mut record = Map::new();
        record.insert("shot".into(), json!(shot.shot));
        match (&shot.impact, &shot.sensitivity) {
            (Some(state), Some(sensitivity)) => {
                let Ok(Value::Object(fields)) = serde_json::to_value(state) else {
                    // An ImpactState is a struct of numbers and a boolean; this is a bug.
                    return Err(RenderError::Serialize {
                        row,
                        reason: "an impact state did not serialise to an object".into(),
                    });
                };
                record.extend(fields);
                for (name, value) in sensitivity.columns() {
                    record.insert(name, json!(value));
                }
            }
            _ => {
                for name in ImpactState::FIELD_NAMES {
                    record.insert(name.into(), Value::Null);
                }
                if let Some(v) = shot.club_speed_m_s {
                    record.insert("club_speed_m_s".into(), json!(v));
                }
                for name in &sensitivity_fields {
                    record.insert(name.clone(), Value::Null);
                }
            }
        }
        let (field, message) = match &shot.error {
            Some(e) => (json!(e.field), json!(e.message)),
            None => (Value::Null, Value::Null),
        };
        record.insert(ERROR_FIELDS[0].into(), field);
        record.insert(ERROR_FIELDS[1].into(), message);
        Ok(Value::Object(record))
    });
    table::to_csv(rows.collect::<Result<Vec<_>, _>>()?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn club_speed_columns_are_found_by_name_case_and_spacing_aside() {
        assert_eq!(speed_column("Club Speed"), Some(None));
        assert_eq!(speed_column("club head speed"), Some(None));
        assert_eq!(speed_column("ClubSpeed"), Some(None));
        assert_eq!(speed_column("CLUB  SPEED"), Some(None));
        assert_eq!(speed_column("Club (mph)"), Some(Some(SpeedUnit::Mph)));
        assert_eq!(
            speed_column("Club Speed (km/h)"),
            Some(Some(SpeedUnit::KmH))
        );
        assert_eq!(speed_column("Club Speed [m/s]"), Some(Some(SpeedUnit::MS)));
        assert_eq!(speed_column("club_speed_mph"), Some(Some(SpeedUnit::Mph)));
        assert_eq!(speed_column("club_speed_m_s"), Some(Some(SpeedUnit::MS)));
        // The club's name, a ball speed, and a club speed in a unit the service does not read.
        assert_eq!(speed_column("Club"), None);
        assert_eq!(speed_column("Ball Speed"), None);
        assert_eq!(speed_column("Club Speed (ft/s)"), None);
    }

    #[test]
    fn a_units_row_is_cells_in_brackets() {
        let row = csv::StringRecord::from(vec!["", "[mph]", "[deg]"]);
        assert!(is_units_row(&row));
        let shot = csv::StringRecord::from(vec!["Driver", "101.3", "12.1"]);
        assert!(!is_units_row(&shot));
    }
}
