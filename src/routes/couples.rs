//! `GET /couples` and `POST /couples`: the impact state of one swing or of a batch, as JSON
//! or as a CSV table (one row per swing).

use std::borrow::Cow;
use std::sync::Arc;

use axum::extract::{RawQuery, Request, State};
use axum::http::HeaderMap;
use axum::response::Response;
use nearimpact_render::{csv, RenderError};
use nearimpact_solver::Model;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};
use utoipa::ToSchema;

use crate::error::{both, ApiError, FieldError, Problem};
use crate::extract::{checked, query_pairs, read_query_pairs, Check, Checked, QueryPairs};
use crate::negotiate::{header_only, impact_csv, negotiate, Choice, Offer};
use crate::routes::run_blocking;
use crate::routes::shots::{sensitivity_of, SensitivityAnswer};
use crate::schema::examples;
use crate::schema::golf::Warning;
use crate::schema::impact::impact_state;
use crate::schema::model::model_with_warnings;
use crate::schema::rules::Rule;
use crate::schema::{BatchSwing, ImpactState, ModelSpec, SwingInput, SwingSpec};
use crate::AppState;

/// One swing (`swing`) or a batch of swings (`swings`) under one model. Give exactly one of
/// `swing` and `swings`.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(examples(
    json!({"swing": {"club_speed_mph": 100.0, "delta_m": 0.0784, "xi": 1.0, "y_frac": 0.5}}),
    json!({
        "model": {"club_length_m": 1.092},
        "swings": [
            {"club_speed_mph": 100.0, "xi": 1.0, "y_frac": 0.5},
            {"club_speed_m_s": 52.08, "delta_in": 3.0, "xi": 0.9, "y_frac": 0.25},
            {"club_speed_mph": 100.0, "y_frac": 1.5}
        ]
    })
))]
pub struct CouplesRequest {
    /// The model; omitted parameters take the paper's defaults.
    #[serde(default, deserialize_with = "crate::strict::optional")]
    #[schema(nullable = false)]
    pub model: Option<ModelSpec>,
    /// One swing: the answer is one `ImpactState`.
    #[serde(default, deserialize_with = "crate::strict::optional")]
    #[schema(nullable = false)]
    pub swing: Option<SwingSpec>,
    /// A batch of swings (at most `--max-batch`, 10000 unless the service was started with
    /// another): the answer has one entry per swing, in order.
    #[serde(default, deserialize_with = "crate::strict::optional_list")]
    #[schema(nullable = false, value_type = Vec<BatchSwing>, max_items = 10000)]
    pub swings: Option<Vec<SwingSpec>>,
}

/// The rule between the fields of [`CouplesRequest`].
pub(crate) const COUPLES_RULES: &[Rule] = &[Rule::ExactlyOne(&["swing", "swings"])];

/// A checked `CouplesRequest`: the model, and one swing or a batch.
#[derive(Debug)]
pub struct CouplesInput {
    model: Model,
    swings: Swings,
    /// The model's parameters far outside real clubs.
    warnings: Vec<Warning>,
}

/// One swing, checked, or a batch, whose swings are checked one by one as they are computed.
#[derive(Debug)]
enum Swings {
    One(SwingInput),
    Batch(Vec<SwingSpec>),
}

impl Check for CouplesRequest {
    type Checked = CouplesInput;

    fn check(self) -> Result<CouplesInput, ApiError> {
        let (model, warnings) = model_with_warnings(self.model.as_ref());
        let swings = match (self.swing, self.swings) {
            (Some(spec), None) => SwingInput::try_from(&spec)
                .map(Swings::One)
                .map_err(|e| e.within("swing")),
            (None, Some(specs)) => Ok(Swings::Batch(specs)),
            (Some(_), Some(_)) => Err(ApiError::InvalidInput {
                errors: ["swing", "swings"]
                    .into_iter()
                    .map(|field| {
                        FieldError::new(field, "give either `swing` or `swings`, not both")
                    })
                    .collect(),
            }),
            (None, None) => Err(ApiError::invalid(
                "swing",
                "required: give one swing as `swing` or a batch as `swings`",
            )),
        };
        let (model, swings) = both(model, swings)?;
        Ok(CouplesInput {
            model,
            swings,
            warnings,
        })
    }
}

/// The answer to `POST /couples`: an `ImpactAnswer` for `swing`, a `CouplesBatch` for
/// `swings`.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[serde(untagged)]
#[schema(example = examples::impact_state)]
// Built once per request and serialised at once: boxing would only add an allocation.
#[allow(clippy::large_enum_variant)]
pub enum CouplesResponse {
    /// The impact state of `swing`.
    Single(ImpactAnswer),
    /// The results of `swings`.
    Batch(CouplesBatch),
}

/// The impact state of one swing, with the warnings of its inputs far outside golf.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[schema(example = examples::impact_state)]
pub struct ImpactAnswer {
    /// The swing's impact state.
    #[serde(flatten)]
    pub state: ImpactState,
    /// With `?sensitivity=true`: how strongly each input moves `Kα`, `Kθ`, `|F|` and `Mα` at
    /// this swing (exact partial derivatives); absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensitivity: Option<SensitivityAnswer>,
    /// The inputs far outside real golf (a speed of 1000 mph, a club 5 m long), which are
    /// computed all the same; absent when there are none.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<Warning>,
}

/// The results of a batch, one per swing in the order given.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[schema(example = examples::couples_batch)]
pub struct CouplesBatch {
    /// One entry per swing: its impact state, or the error that made it infeasible.
    pub results: Vec<BatchEntry>,
    /// The inputs far outside real golf, the model's and each swing's with a state
    /// (`swings[3].club_speed_mph`), which are computed all the same; absent when there are
    /// none.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<Warning>,
}

/// What `GET` and `POST /couples` say of `?figure=`, `?width=` and `?height=`, which the routes
/// that draw take.
const DRAWS_NO_FIGURES: &str =
    "this route draws no figures: it answers JSON or a CSV table, by `Accept`";

/// The query parameters of the routes that draw figures.
const PICTURE_PARAMETERS: [&str; 3] = ["figure", "width", "height"];

/// `query`'s picture parameters, refused with the same words by `GET` and `POST` (this route
/// draws nothing), and the rest of it ([`query_pairs`]), for the route's own reading.
fn without_picture_parameters(query: &str) -> (Result<(), ApiError>, QueryPairs, Vec<FieldError>) {
    let (pairs, repeated) = query_pairs(query);
    let is_picture = |name: &str| PICTURE_PARAMETERS.contains(&name);
    let (pictures, rest): (Vec<_>, Vec<_>) = pairs.into_iter().partition(|(n, _)| is_picture(n));
    let repeated = repeated
        .into_iter()
        .filter(|e| !is_picture(&e.field))
        .collect();
    let refused = match pictures.is_empty() {
        true => Ok(()),
        false => Err(ApiError::InvalidInput {
            errors: pictures
                .into_iter()
                .map(|(name, _)| FieldError::new(name, DRAWS_NO_FIGURES))
                .collect(),
        }),
    };
    (refused, rest, repeated)
}

/// The query parameter that adds the sensitivity block.
const SENSITIVITY: &str = "sensitivity";

/// `?sensitivity=true|false` read (default: false), and the rest of `query`, for the route's
/// own reading.
fn sensitivity_parameter(query: &str) -> (Result<bool, ApiError>, Cow<'_, str>) {
    if !query.contains(SENSITIVITY) {
        return (Ok(false), Cow::Borrowed(query));
    }
    let mut value: Option<Result<bool, ApiError>> = None;
    let mut rest = form_urlencoded::Serializer::new(String::new());
    for (name, sent) in form_urlencoded::parse(query.as_bytes()) {
        if name != SENSITIVITY {
            rest.append_pair(&name, &sent);
            continue;
        }
        value = Some(match (&value, sent.as_ref()) {
            (Some(_), _) => Err(ApiError::invalid(
                SENSITIVITY,
                "given twice: give `sensitivity` once",
            )),
            (None, "true") => Ok(true),
            (None, "false") => Ok(false),
            (None, other) => Err(ApiError::invalid(
                SENSITIVITY,
                format!("`{other}`: must be `true` or `false`"),
            )),
        });
    }
    (value.unwrap_or(Ok(false)), Cow::Owned(rest.finish()))
}

/// One swing's answer in the chosen representation: its JSON (with its sensitivity and its
/// warnings), or a one-row table.
fn answer_one(
    choice: Choice,
    state: ImpactState,
    sensitivity: Option<SensitivityAnswer>,
    warnings: Vec<Warning>,
) -> Result<Response, ApiError> {
    if warnings.is_empty() && sensitivity.is_none() {
        return choice.answer_state(&state);
    }
    let answer = ImpactAnswer {
        state,
        sensitivity,
        warnings,
    };
    choice.answer_table(&answer, || match &answer.sensitivity {
        None => impact_csv(std::slice::from_ref(&answer.state)),
        Some(sensitivity) => csv::to_csv([Value::Object(state_record(
            0,
            &answer.state,
            Some(sensitivity),
        )?)]),
    })
}

/// One swing's CSV record: the `ImpactState` fields, then with a sensitivity its sixteen
/// partials (`sensitivity.k_alpha_n_m.club_speed_m_s`, …).
fn state_record(
    row: usize,
    state: &ImpactState,
    sensitivity: Option<&SensitivityAnswer>,
) -> Result<Map<String, Value>, RenderError> {
    let mut record = match serde_json::to_value(state) {
        Ok(Value::Object(fields)) => fields,
        // An ImpactState is a struct of numbers and a boolean; this is a bug.
        Ok(_) | Err(_) => {
            return Err(RenderError::Serialize {
                row,
                reason: "an impact state did not serialise to an object".into(),
            })
        }
    };
    if let Some(sensitivity) = sensitivity {
        for (name, value) in sensitivity.columns() {
            record.insert(name, Value::from(value));
        }
    }
    Ok(record)
}

/// The impact state of one swing of a batch, or why there is none.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[serde(untagged)]
#[schema(example = examples::batch_entry)]
// Most entries of a batch are states: boxing them would allocate once per swing.
#[allow(clippy::large_enum_variant)]
pub enum BatchEntry {
    /// The swing's impact state (with `?sensitivity=true`, and its sensitivity). One variant
    /// for both: an impact state with a `sensitivity` would also be an impact state, and the
    /// document's `oneOf` must tell the entries apart.
    State(StateWithSensitivity),
    /// The swing is invalid or infeasible.
    Error(BatchError),
}

/// A swing's impact state and, with `?sensitivity=true`, how strongly each input moves its
/// couples, force and moment.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct StateWithSensitivity {
    /// The swing's impact state.
    #[serde(flatten)]
    pub state: ImpactState,
    /// With `?sensitivity=true`: the exact partial derivatives of `Kα`, `Kθ`, `|F|` and `Mα`;
    /// absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub sensitivity: Option<SensitivityAnswer>,
}

/// Why one swing of a batch has no impact state.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[schema(example = json!({"error": {"field": "swings[2].y_frac", "message": "y_frac = 1.5: must be between 0 and 1 (y / y_max)"}}))]
pub struct BatchError {
    /// The offending input, with its path in the request (`swings[3].y_frac`).
    pub error: FieldError,
}

/// The CSV example of the OpenAPI document: the header and the start of a row.
const CSV_EXAMPLE: &str =
    "club_speed_m_s,delta_m,xi,y_m,y_frac,...\r\n44.704,0.0784,1,0.1686055752340355,0.5,...\r\n";

/// One swing's impact state, from query parameters.
///
/// The impact state of one swing under the default model, the swing's fields given as query
/// parameters: `GET /couples?club_speed_mph=100&xi=1&y_frac=0.5`. `Accept: text/csv` gives it
/// as a one-row table.
#[utoipa::path(
    get,
    path = "/couples",
    operation_id = "get_couples",
    tag = "couples",
    params(
        ("swing" = SwingSpec, Query, style = Form, explode,
         description = "The swing, its fields as query parameters (`club_speed_mph=100&xi=1&y_frac=0.5`), \
            under the same rules as a `SwingSpec` in a body"),
        ("sensitivity" = Option<bool>, Query,
         description = "`true` adds `sensitivity`: the exact partial derivatives of `Kα`, `Kθ`, `|F|` and `Mα` \
            with respect to the speed, `δ`, `ξ` and `y_frac` (default: false)"),
    ),
    responses(
        (status = 200, description = "The impact state, by `Accept`: JSON (the default) or a one-row CSV \
            table with the JSON field names as header",
         content(
            (ImpactAnswer = "application/json"),
            (String = "text/csv", example = json!(CSV_EXAMPLE)),
         )),
        (status = 406, description = "`Accept` admits neither JSON nor CSV", content_type = "application/problem+json", body = Problem),
        (status = 422, description = "Invalid or infeasible swing; each offending parameter is named",
         content_type = "application/problem+json", body = Problem),
    )
)]
pub(crate) async fn get_couples(request: Request) -> Result<Response, ApiError> {
    // The request is taken whole rather than through extractors, which would copy its
    // headers. The query string is the swing: there are no picture parameters to read.
    let (with_sensitivity, query) =
        sensitivity_parameter(request.uri().query().unwrap_or_default());
    let swing = match SwingSpec::from_simple_query(&query) {
        Some(spec) => SwingInput::try_from(&spec),
        None => {
            let (refused, rest, repeated) = without_picture_parameters(&query);
            let read = read_query_pairs::<SwingSpec>(rest, repeated, query.len());
            both(refused, checked(read)).map(|((), swing)| swing)
        }
    };
    let choice = negotiate(request.headers(), None, Offer::Table);
    let ((swing, choice), with_sensitivity) = both(both(swing, choice), with_sensitivity)?;
    let model = Model::paper();
    let state = impact_state(&model, &swing, "")?;
    let sensitivity = match with_sensitivity {
        true => Some(sensitivity_of(&model, &swing, "")?),
        false => None,
    };
    answer_one(choice, state, sensitivity, swing.warnings(""))
}

/// The impact state of one swing or of a batch of swings.
///
/// The impact state of one swing (`swing`), or of each swing of a batch (`swings`), under one
/// model: the couples `Kθ` and `Kα`, the force at the hands and its moment, the torques, the
/// angles and rates.
///
/// `Accept: text/csv` gives a table with one row per swing: the `ImpactState` fields, then
/// `error_field` and `error_message`, empty for a swing with a state; a swing of a batch that
/// is invalid or infeasible has its error there and the state's fields empty.
#[utoipa::path(
    post,
    path = "/couples",
    operation_id = "post_couples",
    tag = "couples",
    request_body = CouplesRequest,
    params(
        ("sensitivity" = Option<bool>, Query,
         description = "`true` adds `sensitivity` to the state of `swing` and of each swing of `swings`: the \
            exact partial derivatives of `Kα`, `Kθ`, `|F|` and `Mα` with respect to the speed, `δ`, `ξ` and \
            `y_frac` (default: false)"),
    ),
    responses(
        (status = 200, description = "By `Accept`: JSON (the default), an `ImpactState` for `swing`, \
            `{\"results\": [...]}` for `swings`; or a CSV table, one row per swing, header = the JSON \
            field names of `ImpactState` then `error_field`, `error_message`",
         content(
            (CouplesResponse = "application/json"),
            (String = "text/csv", example = json!(CSV_EXAMPLE)),
         )),
        (status = 400, description = "The body is not JSON", content_type = "application/problem+json", body = Problem),
        (status = 406, description = "`Accept` admits neither JSON nor CSV", content_type = "application/problem+json", body = Problem),
        (status = 413, description = "The body is over 8 MiB", content_type = "application/problem+json", body = Problem),
        (status = 415, description = "The body is not `application/json`", content_type = "application/problem+json", body = Problem),
        (status = 422, description = "Invalid or infeasible input, a batch over `--max-batch`, or a query parameter \
            other than `sensitivity`; each offending field is named. \
            In a batch, a swing that is invalid or infeasible gets an error entry instead.",
         content_type = "application/problem+json", body = Problem),
    )
)]
pub(crate) async fn post_couples(
    State(state): State<Arc<AppState>>,
    headers: HeaderMap,
    RawQuery(query): RawQuery,
    request: Result<Checked<CouplesRequest>, ApiError>,
) -> Result<Response, ApiError> {
    let (with_sensitivity, query) = sensitivity_parameter(query.as_deref().unwrap_or_default());
    let (refused, rest, repeated) = without_picture_parameters(&query);
    let repeated = match repeated.is_empty() {
        true => Ok(()),
        false => Err(ApiError::InvalidInput { errors: repeated }),
    };
    let rest = form_urlencoded::Serializer::new(String::new())
        .extend_pairs(&rest)
        .finish();
    let refused = both(refused, repeated).map(|_| ());
    let choice = both(refused, negotiate(&headers, Some(&rest), Offer::Table));
    let (Checked(request), (((), choice), with_sensitivity)) =
        both(request, both(choice, with_sensitivity))?;
    let CouplesInput {
        model,
        swings,
        mut warnings,
    } = request;
    match swings {
        Swings::One(swing) => {
            let state = impact_state(&model, &swing, "swing")?;
            let sensitivity = match with_sensitivity {
                true => Some(sensitivity_of(&model, &swing, "swing")?),
                false => None,
            };
            warnings.extend(swing.warnings("swing"));
            answer_one(choice, state, sensitivity, warnings)
        }
        Swings::Batch(specs) => {
            let max_batch = state.config.max_batch;
            if specs.len() > max_batch {
                return Err(ApiError::LimitExceeded {
                    field: "swings".into(),
                    limit: format!("max_batch = {max_batch}"),
                    requested: format!("{} swings", specs.len()),
                });
            }
            run_blocking(move || {
                let (results, swing_warnings) = batch(&model, &specs, with_sensitivity);
                warnings.extend(swing_warnings);
                let response = CouplesBatch { results, warnings };
                // A batch serialises as `CouplesResponse::Batch` does: that enum is untagged.
                choice.answer_table(&response, || batch_csv(&response.results, with_sensitivity))
            })
            .await?
        }
    }
}

/// Each swing's impact state or error, so that one bad shot does not sink a session of shots;
/// and the warnings of the swings with a state.
fn batch(
    model: &Model,
    specs: &[SwingSpec],
    with_sensitivity: bool,
) -> (Vec<BatchEntry>, Vec<Warning>) {
    let mut warnings = Vec::new();
    let results = specs
        .iter()
        .enumerate()
        .map(|(i, spec)| {
            let path = format!("swings[{i}]");
            let state = SwingInput::try_from(spec)
                .map_err(|e| e.within(&path))
                .and_then(|swing| {
                    let state = impact_state(model, &swing, &path)?;
                    let sensitivity = match with_sensitivity {
                        true => Some(sensitivity_of(model, &swing, &path)?),
                        false => None,
                    };
                    let entry = BatchEntry::State(StateWithSensitivity { state, sensitivity });
                    warnings.extend(swing.warnings(&path));
                    Ok(entry)
                });
            match state {
                Ok(entry) => entry,
                Err(err) => BatchEntry::Error(BatchError {
                    error: first_field_error(err, &path),
                }),
            }
        })
        .collect();
    (results, warnings)
}

/// The first offending field of `err` (for two fields of one unit group, whose messages
/// each name both, the first says it all).
fn first_field_error(err: ApiError, path: &str) -> FieldError {
    let problem = err.problem();
    problem
        .errors
        .into_iter()
        .next()
        .unwrap_or_else(|| FieldError::new(path, problem.detail))
}

/// The batch as a CSV table, one row per swing in order: the `ImpactState` fields, with
/// `sensitivity` its sixteen partials, then `error_field` and `error_message`; a swing's state
/// or its error leaves the other empty.
fn batch_csv(results: &[BatchEntry], sensitivity: bool) -> Result<String, RenderError> {
    const ERROR_FIELDS: [&str; 2] = ["error_field", "error_message"];
    let state_fields = ImpactState::FIELD_NAMES;
    let sensitivity_fields = match sensitivity {
        true => SensitivityAnswer::column_names(),
        false => Vec::new(),
    };
    if results.is_empty() {
        let header: Vec<&str> = state_fields
            .into_iter()
            .chain(sensitivity_fields.iter().map(String::as_str))
            .chain(ERROR_FIELDS)
            .collect();
        return Ok(header_only(&header));
    }
    let rows = results.iter().enumerate().map(|(row, entry)| {
        let mut record = match entry {
            BatchEntry::State(s) => state_record(row, &s.state, s.sensitivity.as_ref())?,
            BatchEntry::Error(BatchError { error }) => {
                let mut record = Map::new();
                for name in state_fields {
                    record.insert(name.into(), Value::Null);
                }
                for name in &sensitivity_fields {
                    record.insert(name.clone(), Value::Null);
                }
                record.insert(ERROR_FIELDS[0].into(), Value::String(error.field.clone()));
                record.insert(ERROR_FIELDS[1].into(), Value::String(error.message.clone()));
                return Ok::<_, RenderError>(Value::Object(record));
            }
        };
        for name in ERROR_FIELDS {
            record.insert(name.into(), Value::Null);
        }
        Ok(Value::Object(record))
    });
    csv::to_csv(rows.collect::<Result<Vec<_>, _>>()?)
}
