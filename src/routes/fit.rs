//! `POST /fit`: the impact state that best matches a measured force, moment and couple.

use std::sync::Arc;

use axum::extract::{RawQuery, State};
use axum::http::HeaderMap;
use axum::response::Response;
use nearimpact_render::{csv, render, Endpoint, FigureData};
use nearimpact_solver::{self as solver, FitSearch, Geometry, Measured, Range, SolverError};
use serde::{Deserialize, Serialize};
use utoipa::openapi::{RefOr, Schema};
use utoipa::{PartialSchema, ToSchema};

use crate::error::{ApiError, FieldError, Problem};
use crate::extract::Json;
use crate::negotiate::{negotiate, Offer};
use crate::routes::inverse::response::{Basis, DetectedBy, Uncertainty};
use crate::routes::run_blocking;
use crate::schema::impact::first_non_finite;
use crate::schema::model::{model_from, MODEL_FIELDS};
use crate::schema::rules::Rule;
use crate::schema::swing::one_of;
use crate::schema::{present, whole_number, ImpactState, ModelSpec, M_PER_IN, M_S_PER_MPH};
use crate::AppState;

/// A fit: what was measured at impact, the model, and the box to search.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({
    "measured": {"force_n": 456.0, "moment_of_force_n_m": 55.8, "k_alpha_n_m": -59.1, "club_speed_mph": 116.5},
    "search": {
        "delta_in": [2.0, 3.0, 4.0, 5.0],
        "xi": {"min": 0.6, "max": 1.4, "steps": 81},
        "y_frac": {"min": 0.0, "max": 1.0, "steps": 101}
    },
    "refine": true,
    "realizable_only": false,
    "include_grid": false
}))]
pub struct FitRequest {
    /// The force, moment and couple measured at impact (MacKenzie's golfer in the example).
    #[serde(deserialize_with = "crate::strict::object")]
    pub measured: MeasuredSpec,
    /// The model; omitted parameters take the paper's defaults.
    #[serde(default, deserialize_with = "crate::strict::optional")]
    #[schema(nullable = false)]
    pub model: Option<ModelSpec>,
    /// The box searched over `δ`, `ξ` and `y / y_max` (default: the paper's, below).
    #[serde(default, deserialize_with = "crate::strict::optional")]
    #[schema(nullable = false)]
    pub search: Option<FitSearchSpec>,
    // The flags' defaults are stated in words, not as JSON Schema `default`s, which
    // openapi-typescript reads as "always present" and would make required in requests.
    /// Polish each `δ` panel's best grid cell with a bounded Nelder–Mead search inside the
    /// box (default: true).
    #[serde(default = "default_refine")]
    pub refine: bool,
    /// Keep only realizable states, `θ̈ ≤ 0` and `φ̈ ≥ 0` (default: false).
    #[serde(default)]
    pub realizable_only: bool,
    /// Add the whole error surface, `log10 E` per cell, as in the paper's Fig. 15
    /// (default: false).
    #[serde(default)]
    pub include_grid: bool,
}

fn default_refine() -> bool {
    true
}

/// What was measured at impact. Exactly one speed.
///
/// `POST /inverse`'s `impact` block is a measurement too and is accepted as it is: its
/// other fields (`t_s`, `detected_by`, `radius_of_curvature_m`, `club_torque_n_m`,
/// `uncertainty`, `estimator`, `basis`) are read, checked for their type and left out of the
/// fit, which uses force, moment, couple and speed.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"force_n": 456.0, "moment_of_force_n_m": 55.8, "k_alpha_n_m": -59.1, "club_speed_mph": 116.5}))]
pub struct MeasuredSpec {
    /// `F0`, the magnitude of the force on the club at the hands, N, > 0.
    #[schema(example = 456.0, exclusive_minimum = 0)]
    pub force_n: f64,
    /// `M0`, the moment of that force about the club's centre of mass, N m, ≠ 0.
    #[schema(example = 55.8)]
    pub moment_of_force_n_m: f64,
    /// `K0`, the couple at the hands, N m, ≠ 0.
    #[schema(example = -59.1)]
    pub k_alpha_n_m: f64,
    /// Club-head speed at impact, m/s, > 0. Exactly one of `club_speed_m_s` and
    /// `club_speed_mph` is required.
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 52.08, exclusive_minimum = 0)]
    pub club_speed_m_s: Option<f64>,
    /// Club-head speed at impact, mph (1 mph = 0.44704 m/s exactly), > 0, instead of
    /// `club_speed_m_s`.
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 116.5, exclusive_minimum = 0)]
    pub club_speed_mph: Option<f64>,
    /// From `POST /inverse`: the impact frame's time on the recording's clock, s (not used by
    /// the fit).
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false)]
    pub t_s: Option<f64>,
    /// From `POST /inverse`: how the impact frame was found (not used by the fit).
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false)]
    pub detected_by: Option<DetectedBy>,
    /// From `POST /inverse`: the radius of curvature of the head's path at impact, m (not
    /// used by the fit, which searches over `ξ`).
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false)]
    pub radius_of_curvature_m: Option<f64>,
    /// From `POST /inverse`: `Tα`, the club's torque about its centre of mass, N m (not used
    /// by the fit: it is `Mα + Kα`).
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false)]
    pub club_torque_n_m: Option<f64>,
    /// From `POST /inverse`: one standard error of each value (not used by the fit).
    #[serde(default, deserialize_with = "crate::strict::optional")]
    #[schema(nullable = false)]
    pub uncertainty: Option<Uncertainty>,
    /// From `POST /inverse`: the estimator of the values at impact (not used by the fit).
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false)]
    pub estimator: Option<String>,
    /// From `POST /inverse`: whether the values are model-free or model-based (not used by
    /// the fit).
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false)]
    pub basis: Option<Basis>,
}

/// The rules of [`MeasuredSpec`]: one speed, and a moment and couple the fractional errors
/// can divide by.
pub(crate) const MEASURED_RULES: &[Rule] = &[
    Rule::ExactlyOne(&["club_speed_m_s", "club_speed_mph"]),
    Rule::NotZero("moment_of_force_n_m"),
    Rule::NotZero("k_alpha_n_m"),
];

/// The search box. Each omitted part takes the paper's value. The grid, `δ` values × `ξ`
/// steps × `y` steps, has at most `--max-fit-cells` cells (default 4000000).
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({
    "delta_in": [2.0, 3.0, 4.0, 5.0],
    "xi": {"min": 0.6, "max": 1.4, "steps": 81},
    "y_frac": {"min": 0.0, "max": 1.0, "steps": 101}
}))]
pub struct FitSearchSpec {
    /// The `δ` panels, in inches, each > 0 (default: 2, 3, 4, 5). At most one of
    /// `delta_in`, `delta_m`.
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = json!([2.0, 3.0, 4.0, 5.0]), min_items = 1,
             max_items = 4000000, exclusive_minimum = 0)]
    pub delta_in: Option<Vec<f64>>,
    /// The `δ` panels, m, each > 0, instead of `delta_in`.
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = json!([0.0508, 0.0762]), min_items = 1,
             max_items = 4000000, exclusive_minimum = 0)]
    pub delta_m: Option<Vec<f64>>,
    /// `ξ` values searched, dimensionless, > 0 (default: 0.6 to 1.4 in 81 steps).
    #[serde(default, deserialize_with = "crate::strict::optional")]
    #[schema(nullable = false, value_type = XiRange)]
    pub xi: Option<RangeSpec>,
    /// `y / y_max` values searched, dimensionless, within [0, 1] (default: 0 to 1 in 101
    /// steps).
    #[serde(default, deserialize_with = "crate::strict::optional")]
    #[schema(nullable = false, value_type = FractionRange)]
    pub y_frac: Option<RangeSpec>,
}

/// The rule between the fields of [`FitSearchSpec`].
pub(crate) const FIT_SEARCH_RULES: &[Rule] = &[Rule::AtMostOne(&["delta_in", "delta_m"])];

/// `steps` evenly spaced values from `min` to `max`, both included. Its schema is one of
/// [`XiRange`] and [`FractionRange`], by what it ranges over.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RangeSpec {
    /// The first value.
    pub min: f64,
    /// The last value, ≥ `min`.
    pub max: f64,
    /// How many values, ≥ 1 (1 only when `min` = `max`).
    #[serde(deserialize_with = "whole_number")]
    pub steps: usize,
}

/// The schema of a [`RangeSpec`] whose ends are each within `bounds` (a JSON object of
/// JSON Schema bounds), with `steps` at most the default cell limit of a fit.
fn range_schema(
    description: &str,
    bounds: serde_json::Value,
    example: serde_json::Value,
) -> RefOr<Schema> {
    let number = |what: &str| {
        let mut schema =
            serde_json::json!({"type": "number", "format": "double", "description": what});
        if let (Some(schema), Some(bounds)) = (schema.as_object_mut(), bounds.as_object()) {
            schema.extend(bounds.clone());
        }
        schema
    };
    let schema = serde_json::json!({
        "type": "object",
        "description": description,
        "required": ["min", "max", "steps"],
        "properties": {
            "min": number("The first value."),
            "max": number("The last value, ≥ `min` (below it: `infeasible`)."),
            "steps": {
                "type": "integer",
                "minimum": 1,
                "maximum": crate::config::DEFAULT_MAX_FIT_CELLS,
                "description": "How many values, ≥ 1; 1 only when `min` = `max` (otherwise: \
                    `infeasible`). The request's limit bounds it further (`limit-exceeded`): a \
                    fit's cells (`--max-fit-cells`, default 4000000), a sweep's rows \
                    (`--max-batch`, default 10000)."
            }
        },
        "additionalProperties": false,
        "example": example
    });
    // A literal schema of types, numbers and strings always deserialises.
    serde_json::from_value(schema).unwrap_or_else(|_| RefOr::T(Schema::default()))
}

/// The schema of a range of `ξ`: both ends > 0.
pub struct XiRange;

impl ToSchema for XiRange {}

impl PartialSchema for XiRange {
    fn schema() -> RefOr<Schema> {
        range_schema(
            "`steps` evenly spaced values of `ξ` from `min` to `max`, both included; each > 0.",
            serde_json::json!({"exclusiveMinimum": 0}),
            serde_json::json!({"min": 0.6, "max": 1.4, "steps": 81}),
        )
    }
}

/// The schema of a range of `y / y_max`: both ends within [0, 1].
pub struct FractionRange;

impl ToSchema for FractionRange {}

impl PartialSchema for FractionRange {
    fn schema() -> RefOr<Schema> {
        range_schema(
            "`steps` evenly spaced values of `y / y_max` from `min` to `max`, both included; \
             each within [0, 1].",
            serde_json::json!({"minimum": 0, "maximum": 1}),
            serde_json::json!({"min": 0.0, "max": 1.0, "steps": 101}),
        )
    }
}

impl From<RangeSpec> for Range {
    fn from(r: RangeSpec) -> Range {
        Range {
            min: r.min,
            max: r.max,
            steps: r.steps,
        }
    }
}

/// The result of a fit.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[schema(example = crate::schema::examples::fit_response)]
pub struct FitResponse {
    /// The best fit over all `δ` panels.
    pub best: Fit,
    /// The best fit of each `δ` panel, in the order given.
    pub per_delta: Vec<Fit>,
    /// The error surface of each panel, when `include_grid` is true.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grid: Option<Vec<ErrorGrid>>,
    /// Grid cells evaluated: `δ` values × `ξ` steps × `y` steps (the refinement excluded).
    pub cells_evaluated: usize,
    /// Model evaluations made by the refinement, over all panels (0 without `refine`).
    pub refine_evaluations: usize,
}

/// One fitted impact state and how far it is from the measurement.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, ToSchema)]
#[schema(example = crate::schema::examples::fit)]
pub struct Fit {
    /// The model's impact state at the fitted `δ`, `ξ`, `y`.
    #[serde(flatten)]
    pub state: ImpactState,
    /// `E`, the root-mean-square of the three fractional errors below; dimensionless
    /// (0.039 is 3.9 %).
    pub error: f64,
    /// `(F − F0) / F0`, dimensionless.
    pub force_error: f64,
    /// `(m − m0) / m0` with `m = Mα / |F|` and `m0 = M0 / F0`, dimensionless.
    pub moment_ratio_error: f64,
    /// `(K − K0) / K0` with `K = Kα`, dimensionless.
    pub couple_error: f64,
}

impl From<&solver::Fit> for Fit {
    fn from(f: &solver::Fit) -> Self {
        Fit {
            state: ImpactState::from(&f.state),
            error: f.error,
            force_error: f.force_error,
            moment_ratio_error: f.moment_ratio_error,
            couple_error: f.couple_error,
        }
    }
}

impl Fit {
    fn non_finite_field(&self) -> Option<&'static str> {
        self.state.non_finite_field().or_else(|| {
            first_non_finite([
                ("error", self.error),
                ("force_error", self.force_error),
                ("moment_ratio_error", self.moment_ratio_error),
                ("couple_error", self.couple_error),
            ])
        })
    }
}

/// The error surface of one `δ` panel (one panel of the paper's Fig. 15).
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
#[schema(example = crate::schema::examples::error_grid)]
pub struct ErrorGrid {
    /// The panel's `δ`, m.
    pub delta_m: f64,
    /// The `ξ` values, one per row of `log10_error`; dimensionless.
    pub xi: Vec<f64>,
    /// The `y / y_max` values, one per column of `log10_error`; dimensionless.
    pub y_frac: Vec<f64>,
    /// `log10 E` per cell, dimensionless: one row per `ξ` value, one column per `y_frac`
    /// value; `null` where the cell is excluded (singular, or unrealizable under
    /// `realizable_only`).
    pub log10_error: Vec<Vec<Option<f64>>>,
}

impl From<&solver::ErrorGrid> for ErrorGrid {
    fn from(g: &solver::ErrorGrid) -> Self {
        let columns = g.y_frac.len().max(1);
        ErrorGrid {
            delta_m: g.delta_m,
            xi: g.xi.clone(),
            y_frac: g.y_frac.clone(),
            log10_error: g
                .log10_error
                .chunks(columns)
                .map(|row| {
                    // A non-finite cell has no error to report: it is excluded like a singular one.
                    row.iter()
                        .map(|cell| cell.filter(|v| v.is_finite()))
                        .collect()
                })
                .collect(),
        }
    }
}

/// The request's names for the inputs the solver may complain about.
struct FitNames {
    speed: &'static str,
    delta: &'static str,
}

/// The impact state that best matches a measured force, moment and couple.
///
/// Searches the box for the impact state whose force, moment of force and couple best match
/// the measurement, by the root-mean-square fractional error `E` of the paper's section VIII
/// (model.md §6), and reports the best cell of each `δ` panel.
///
/// `Accept: text/csv` gives the error surface as a table, `delta_m,xi,y_frac,log10_error`,
/// one row per grid cell (panel by panel, `ξ` rows of `y` cells; `log10_error` empty where a
/// cell is excluded); `image/svg+xml` or `image/png` draws the error map. Both need the
/// surface, so it is computed for them whatever `include_grid` says (it only shapes the JSON).
#[utoipa::path(
    post,
    path = "/fit",
    operation_id = "fit",
    tag = "fit",
    request_body = FitRequest,
    params(
        ("figure" = inline(Option<FitFigure>), Query,
         description = "The figure drawn for `Accept: image/svg+xml` or `image/png` (default: `error_map`)"),
        ("width" = Option<u32>, Query, minimum = 200, maximum = 4000,
         description = "Image width, px, 200–4000 (default: 1000)"),
        ("height" = Option<u32>, Query, minimum = 200, maximum = 4000,
         description = "Image height, px, 200–4000 (default: 700)"),
    ),
    responses(
        (status = 200, description = "The best fits, by `Accept`: JSON (the default), a CSV table of the grid \
            cells, or the error map",
         content(
            (FitResponse = "application/json"),
            (String = "text/csv", example = "delta_m,xi,y_frac,log10_error\r\n0.0508,0.6,0,0.06899833355088282\r\n"),
            (String = "image/svg+xml"),
            ("image/png"),
         )),
        (status = 400, description = "The body is not JSON", content_type = "application/problem+json", body = Problem),
        (status = 406, description = "`Accept` admits none of JSON, CSV, SVG, PNG", content_type = "application/problem+json", body = Problem),
        (status = 413, description = "The body is over 8 MiB", content_type = "application/problem+json", body = Problem),
        (status = 415, description = "The body is not `application/json`", content_type = "application/problem+json", body = Problem),
        (status = 422, description = "Invalid input, a panel with no admissible cell, more grid cells than \
            `--max-fit-cells`, an unknown figure or a size out of bounds; each offending field is named",
         content_type = "application/problem+json", body = Problem),
    )
)]
pub(crate) async fn fit(
    State(state): State<Arc<AppState>>,
    headers: HeaderMap,
    RawQuery(query): RawQuery,
    Json(request): Json<FitRequest>,
) -> Result<Response, ApiError> {
    let choice = negotiate(&headers, query.as_deref(), Offer::Figures(Endpoint::Fit))?;
    let model = model_from(request.model.as_ref())?;
    let (measured, speed) = measured_from(&request.measured).map_err(|e| e.within("measured"))?;
    let spec = request.search.unwrap_or_default();
    let defaults = FitSearch::default();
    let (delta_name, delta_m) = match (&spec.delta_in, &spec.delta_m) {
        (Some(_), Some(_)) => {
            return Err(ApiError::InvalidInput {
                errors: ["search.delta_in", "search.delta_m"]
                    .into_iter()
                    .map(|field| {
                        FieldError::new(
                            field,
                            "give only one of `delta_in`, `delta_m`: they are the same \
                             quantity in other units",
                        )
                    })
                    .collect(),
            })
        }
        (Some(inches), None) => ("delta_in", inches.iter().map(|d| d * M_PER_IN).collect()),
        (None, Some(metres)) => ("delta_m", metres.clone()),
        (None, None) => ("delta_in", defaults.delta_m.clone()),
    };
    // Each δ is checked here, where its index in the list is known, by the same
    // constructor the fit uses.
    for (i, &d) in delta_m.iter().enumerate() {
        // The document's bound is on the value sent, which may be in inches.
        let sent = spec
            .delta_in
            .as_ref()
            .and_then(|inches| inches.get(i).copied());
        Geometry::new(&model, d).map_err(|err| {
            let field = format!("search.{delta_name}[{i}]");
            ApiError::from_solver_with(&err, field, err.to_string(), sent)
        })?;
    }
    let search = FitSearch {
        delta_m,
        xi: spec.xi.map_or(defaults.xi, Range::from),
        y_frac: spec.y_frac.map_or(defaults.y_frac, Range::from),
        refine: request.refine,
        realizable_only: request.realizable_only,
        include_grid: request.include_grid || !choice.is_json(),
        max_cells: state.config.max_fit_cells,
    };
    let include_grid = request.include_grid;
    let names = FitNames {
        speed,
        delta: delta_name,
    };
    let ops = Arc::clone(&state.ops);
    run_blocking(move || {
        let result = solver::fit(&model, &measured, &search)
            .map_err(|err| locate_fit_error(&err, &names, &search))?;
        ops.metrics.count_fit_cells(result.cells_evaluated);
        // Only JSON shows the surface as nested lists; the table and the map read the
        // solver's own.
        let response = fit_response(&result, include_grid && choice.is_json())?;
        choice.answer(
            &response,
            || csv::grid_csv(result.grid.as_deref().unwrap_or_default()),
            |figure, format, size| {
                let data = FigureData::Fit {
                    measured: &measured,
                    result: &result,
                };
                render(figure, data, format, size)
            },
        )
    })
    .await?
}

/// The response of a fit, with its error surface if `with_grid`, or an error if a number of
/// it is not finite.
fn fit_response(result: &solver::FitResult, with_grid: bool) -> Result<FitResponse, ApiError> {
    let response = FitResponse {
        best: Fit::from(&result.best),
        per_delta: result.per_delta.iter().map(Fit::from).collect(),
        grid: result
            .grid
            .as_ref()
            .filter(|_| with_grid)
            .map(|panels| panels.iter().map(ErrorGrid::from).collect()),
        cells_evaluated: result.cells_evaluated,
        refine_evaluations: result.refine_evaluations,
    };
    let all_fits = std::iter::once(&response.best).chain(&response.per_delta);
    if let Some(field) = all_fits.into_iter().find_map(Fit::non_finite_field) {
        return Err(ApiError::infeasible(
            "measured",
            format!(
                "the fitted {field} is not a finite number: the measurement or model is too \
                 extreme for double precision"
            ),
        ));
    }
    Ok(response)
}

/// The solver's measurement, and the name of the speed field the request used.
fn measured_from(spec: &MeasuredSpec) -> Result<(Measured, &'static str), ApiError> {
    let mut errors = Vec::new();
    let speed = one_of(
        &[
            ("club_speed_m_s", spec.club_speed_m_s, 1.0),
            ("club_speed_mph", spec.club_speed_mph, M_S_PER_MPH),
        ],
        &mut errors,
    );
    let Some((speed_name, speed_sent, club_speed_m_s)) = speed else {
        if errors.is_empty() {
            errors.push(FieldError::new(
                "club_speed_m_s",
                "required: give the club-head speed as `club_speed_m_s` or `club_speed_mph`",
            ));
        }
        return Err(ApiError::InvalidInput { errors });
    };
    let measured = Measured {
        force_n: spec.force_n,
        moment_of_force_n_m: spec.moment_of_force_n_m,
        k_alpha_n_m: spec.k_alpha_n_m,
        club_speed_m_s,
    };
    let located = |err: SolverError| {
        if err.field() == "club_speed_m_s" {
            ApiError::from_solver_with(&err, speed_name, err.to_string(), Some(speed_sent))
        } else {
            ApiError::from_solver(&err, err.field())
        }
    };
    measured.validate().map_err(located)?;
    Ok((measured, speed_name))
}

/// The measurement's fields, as the solver names them.
const MEASURED_FIELDS: [&str; 4] = [
    "force_n",
    "moment_of_force_n_m",
    "k_alpha_n_m",
    "club_speed_m_s",
];

/// A solver error of a fit, located in the request.
fn locate_fit_error(err: &SolverError, names: &FitNames, search: &FitSearch) -> ApiError {
    let field = err.field();
    match err {
        SolverError::LimitExceeded { requested, .. } => ApiError::LimitExceeded {
            field: "search".into(),
            limit: format!("max_fit_cells = {}", search.max_cells),
            requested: format!(
                "{} δ values × {} ξ steps × {} y steps = {requested} cells",
                search.delta_m.len(),
                search.xi.steps,
                search.y_frac.steps
            ),
        },
        _ if field == "club_speed_m_s" => {
            ApiError::from_solver(err, format!("measured.{}", names.speed))
        }
        _ if MEASURED_FIELDS.contains(&field) => {
            ApiError::from_solver(err, format!("measured.{field}"))
        }
        _ if MODEL_FIELDS.contains(&field) => ApiError::from_solver(err, format!("model.{field}")),
        _ if field == "delta_m" => ApiError::from_solver(err, format!("search.{}", names.delta)),
        _ if field == "search" => ApiError::from_solver(err, "search"),
        _ => ApiError::from_solver(err, format!("search.{field}")),
    }
}

/// A figure drawn from the error surface of `POST /fit`.
#[derive(Debug, Clone, Copy, ToSchema)]
#[schema(rename_all = "snake_case")]
#[allow(dead_code)] // a schema only
pub(crate) enum FitFigure {
    /// Fig. 15: `log10 E` per `δ` panel, best cell marked (the default).
    ErrorMap,
}
