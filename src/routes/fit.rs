//! `POST /fit`: the impact state that best matches a measured force, moment and couple.

use std::sync::Arc;

use axum::extract::{RawQuery, State};
use axum::http::HeaderMap;
use axum::response::Response;
use nearimpact_render::{csv, render, Endpoint, FigureData};
use nearimpact_solver::{
    self as solver, FitSearch, Geometry, Measured, Parameter, Range, SolverError,
};
use serde::{Deserialize, Serialize};
use utoipa::openapi::{RefOr, Schema};
use utoipa::{PartialSchema, ToSchema};

use crate::error::readable_numbers;
use crate::error::{both, ApiError, FieldError, Problem};
use crate::extract::{Check, Checked};
use crate::negotiate::{negotiate, Offer};
use crate::routes::inverse::response::{Basis, DetectedBy, Uncertainty};
use crate::routes::run_blocking;
use crate::schema::golf::{self, Warning};
use crate::schema::impact::first_non_finite;
use crate::schema::model::{model_bounds, model_field, model_with_warnings};
use crate::schema::rules::Rule;
use crate::schema::swing::one_of;
use crate::schema::{
    converted_message, described_as, every_error, is_infeasible, optional_numbers,
    optional_whole_number, or_stand_in, present, required, solver_error, solver_error_with,
    with_groups, Bounds, ImpactState, ModelSpec, M_PER_IN, M_S_PER_MPH,
};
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
    // Optional to serde, required by the document: a missing `measured` is reported with the
    // request's other errors, not alone.
    #[serde(default, deserialize_with = "crate::strict::optional")]
    #[schema(required = true, nullable = false, value_type = MeasuredSpec)]
    pub measured: Option<MeasuredSpec>,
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
    // The three are optional to serde, required by the document: each one missing is
    // reported, with the request's other errors.
    /// `F0`, the magnitude of the force on the club at the hands, N, > 0.
    #[serde(default, deserialize_with = "present")]
    #[schema(required = true, nullable = false, value_type = f64, example = 456.0, exclusive_minimum = 0)]
    pub force_n: Option<f64>,
    /// `M0`, the moment of that force about the club's centre of mass, N m, ≠ 0.
    #[serde(default, deserialize_with = "present")]
    #[schema(required = true, nullable = false, value_type = f64, example = 55.8)]
    pub moment_of_force_n_m: Option<f64>,
    /// `K0`, the couple at the hands, N m, ≠ 0.
    #[serde(default, deserialize_with = "present")]
    #[schema(required = true, nullable = false, value_type = f64, example = -59.1)]
    pub k_alpha_n_m: Option<f64>,
    /// Club-head speed at impact, m/s, > 0. Exactly one of `club_speed_m_s` and
    /// `club_speed_mph` is required. Real golf: about 20–70 m/s (45–157 mph); a speed
    /// outside that is computed all the same, with a warning.
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 52.08, exclusive_minimum = 0)]
    pub club_speed_m_s: Option<f64>,
    /// Club-head speed at impact, mph (1 mph = 0.44704 m/s exactly), > 0, instead of
    /// `club_speed_m_s`. Real golf: about 20–70 m/s (45–157 mph).
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 116.5, exclusive_minimum = 0)]
    pub club_speed_mph: Option<f64>,
    /// From `POST /inverse`: the impact's time on the recording's clock, s (not used by the
    /// fit).
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false)]
    pub t_s: Option<f64>,
    /// From `POST /inverse`: how the impact was found (not used by the fit).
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
    /// `delta_in`, `delta_m`. Real golf: about 0.01–0.2 m (0.4–8 in).
    #[serde(default, deserialize_with = "optional_numbers")]
    #[schema(nullable = false, example = json!([2.0, 3.0, 4.0, 5.0]), min_items = 1,
             max_items = 4000000, exclusive_minimum = 0)]
    pub delta_in: Option<Vec<f64>>,
    /// The `δ` panels, m, each > 0, instead of `delta_in`. Real golf: about 0.01–0.2 m
    /// (0.4–8 in).
    #[serde(default, deserialize_with = "optional_numbers")]
    #[schema(nullable = false, example = json!([0.0508, 0.0762]), min_items = 1,
             max_items = 4000000, exclusive_minimum = 0)]
    pub delta_m: Option<Vec<f64>>,
    /// `ξ` values searched, dimensionless, > 0 (default: 0.6 to 1.4 in 81 steps). Real golf:
    /// about 0.5–2.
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
/// [`XiRange`] and [`FractionRange`], by what it ranges over. The three are required; serde
/// reads them as optional, so that each one missing is reported with the request's other
/// errors.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RangeSpec {
    /// The first value.
    #[serde(default, deserialize_with = "present")]
    pub min: Option<f64>,
    /// The last value, ≥ `min`.
    #[serde(default, deserialize_with = "present")]
    pub max: Option<f64>,
    /// How many values, ≥ 1 (1 only when `min` = `max`).
    #[serde(default, deserialize_with = "optional_whole_number")]
    pub steps: Option<usize>,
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

impl TryFrom<RangeSpec> for Range {
    type Error = ApiError;

    /// The range, each of its three parts required (field paths relative to the range).
    fn try_from(r: RangeSpec) -> Result<Range, ApiError> {
        let min = required(r.min, "min", "the first value as `min`");
        let max = required(r.max, "max", "the last value as `max`");
        let steps = required(r.steps, "steps", "how many values as `steps`");
        let ((min, max), steps) = both(both(min, max), steps)?;
        Ok(Range { min, max, steps })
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
    /// The inputs far outside real golf (a measured speed of 1000 mph, a `δ` of 1 m), which
    /// are computed all the same; absent when there are none.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<Warning>,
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
#[derive(Debug)]
struct FitNames {
    speed: &'static str,
    delta: &'static str,
}

/// A checked `FitRequest`: everything of the fit but the limit on its cells.
#[derive(Debug)]
pub struct FitInput {
    model: solver::Model,
    measured: Measured,
    names: FitNames,
    delta_m: Vec<f64>,
    xi: Range,
    y_frac: Range,
    refine: bool,
    realizable_only: bool,
    include_grid: bool,
    warnings: Vec<Warning>,
}

impl Check for FitRequest {
    type Checked = FitInput;

    fn check(self) -> Result<FitInput, ApiError> {
        let (model, mut warnings) = model_with_warnings(self.model.as_ref());
        let measured = required(
            self.measured,
            "measured",
            "what was measured as `measured`: `force_n`, `moment_of_force_n_m`, `k_alpha_n_m` \
             and a speed",
        )
        .and_then(|spec| measured_from(&spec, &mut warnings).map_err(|e| e.within("measured")));
        let spec = self.search.unwrap_or_default();
        let defaults = FitSearch::default();
        let deltas = deltas(&spec, model.as_ref().ok(), &mut warnings);
        let xi = spec.xi.map_or(Ok(defaults.xi), |r| {
            Range::try_from(r).map_err(|e| e.within("search.xi"))
        });
        let y_frac = spec.y_frac.map_or(Ok(defaults.y_frac), |r| {
            Range::try_from(r).map_err(|e| e.within("search.y_frac"))
        });
        if let Ok(xi) = &xi {
            for (name, value) in [("min", xi.min), ("max", xi.max)] {
                let field = format!("search.xi.{name}");
                golf::XI.check(field, &format!("xi.{name}"), value, value, &mut warnings);
            }
        }
        let ((model, (measured, speed)), ((delta_name, delta_m), (xi, y_frac))) =
            both(both(model, measured), both(deltas, both(xi, y_frac)))?;
        Ok(FitInput {
            model,
            measured,
            names: FitNames {
                speed,
                delta: delta_name,
            },
            delta_m,
            xi,
            y_frac,
            refine: self.refine,
            realizable_only: self.realizable_only,
            include_grid: self.include_grid,
            warnings,
        })
    }
}

/// The `δ` panels of a search, in metres, and the name the request gave them: each checked
/// by the constructor the fit uses, where its index in the list is known, against the
/// request's `model` (or, when that is in error, the paper's: then only the errors of a `δ`
/// alone are kept); and the warnings of those far outside golf.
fn deltas(
    spec: &FitSearchSpec,
    model: Option<&solver::Model>,
    warnings: &mut Vec<Warning>,
) -> Result<(&'static str, Vec<f64>), ApiError> {
    let (name, sent, scale) = match (&spec.delta_in, &spec.delta_m) {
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
        (Some(inches), None) => ("delta_in", inches.clone(), M_PER_IN),
        (None, Some(metres)) => ("delta_m", metres.clone(), 1.0),
        (None, None) => return Ok(("delta_in", FitSearch::default().delta_m)),
    };
    let paper = solver::Model::paper();
    let mut errors = Vec::new();
    let delta_m: Vec<f64> = sent.iter().map(|d| d * scale).collect();
    for (i, (&d, &sent)) in delta_m.iter().zip(&sent).enumerate() {
        let field = format!("search.{name}[{i}]");
        let leaf = format!("{name}[{i}]");
        golf::DELTA.check(field.clone(), &leaf, sent, d, warnings);
        let Err(err) = Geometry::new(model.unwrap_or(&paper), d) else {
            continue;
        };
        // The document's bound is on the value sent, which may be in inches.
        let sent = (scale != 1.0).then_some(sent);
        let bounds = Bounds::of::<FitSearchSpec>(name, FIT_SEARCH_RULES);
        if model.is_none() && is_infeasible(&err, sent, bounds) {
            continue;
        }
        let message = match sent {
            Some(sent) => converted_message(&err, &leaf, sent),
            None => described_as(&err, &leaf),
        };
        errors.push(solver_error_with(&err, field, message, sent, bounds));
    }
    match errors.into_iter().reduce(ApiError::and) {
        None => Ok((name, delta_m)),
        Some(err) => Err(err),
    }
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
    request: Result<Checked<FitRequest>, ApiError>,
) -> Result<Response, ApiError> {
    let choice = negotiate(&headers, query.as_deref(), Offer::Figures(Endpoint::Fit));
    let (Checked(request), choice) = both(request, choice)?;
    let FitInput {
        model,
        measured,
        names,
        delta_m,
        xi,
        y_frac,
        refine,
        realizable_only,
        include_grid,
        warnings,
    } = request;
    let search = FitSearch {
        delta_m,
        xi,
        y_frac,
        refine,
        realizable_only,
        include_grid: include_grid || !choice.is_json(),
        max_cells: state.config.max_fit_cells,
    };
    let ops = Arc::clone(&state.ops);
    run_blocking(move || {
        let result = solver::fit(&model, &measured, &search)
            .map_err(|err| locate_fit_error(&err, &names, &search))?;
        ops.metrics.count_fit_cells(result.cells_evaluated);
        // Only JSON shows the surface as nested lists; the table and the map read the
        // solver's own.
        let response = fit_response(&result, include_grid && choice.is_json(), warnings)?;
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
fn fit_response(
    result: &solver::FitResult,
    with_grid: bool,
    warnings: Vec<Warning>,
) -> Result<FitResponse, ApiError> {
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
        warnings,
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

/// The solver's measurement, and the name of the speed field the request used; with the
/// warning of a speed far outside golf.
fn measured_from(
    spec: &MeasuredSpec,
    warnings: &mut Vec<Warning>,
) -> Result<(Measured, &'static str), ApiError> {
    let mut errors = Vec::new();
    let speed = one_of(
        &[
            ("club_speed_m_s", spec.club_speed_m_s, 1.0),
            ("club_speed_mph", spec.club_speed_mph, M_S_PER_MPH),
        ],
        &mut errors,
    );
    if speed.is_none() {
        errors.push(FieldError::new(
            "club_speed_m_s",
            "required: give the club-head speed as `club_speed_m_s` or `club_speed_mph`",
        ));
    }
    let mackenzie = Measured::MACKENZIE;
    // A missing value is named, and MacKenzie's stands in, so that the others are checked.
    let measured = Measured {
        force_n: or_stand_in(
            spec.force_n,
            "force_n",
            "the measured force, N,",
            mackenzie.force_n,
            &mut errors,
        ),
        moment_of_force_n_m: or_stand_in(
            spec.moment_of_force_n_m,
            "moment_of_force_n_m",
            "the measured moment of force, N m,",
            mackenzie.moment_of_force_n_m,
            &mut errors,
        ),
        k_alpha_n_m: or_stand_in(
            spec.k_alpha_n_m,
            "k_alpha_n_m",
            "the measured couple, N m,",
            mackenzie.k_alpha_n_m,
            &mut errors,
        ),
        club_speed_m_s: speed.map_or(mackenzie.club_speed_m_s, |(_, _, si)| si),
    };
    let (speed_name, speed_sent) = speed.map_or(("club_speed_m_s", None), |(name, sent, _)| {
        (name, (name != "club_speed_m_s").then_some(sent))
    });
    if let Some((name, sent, si)) = speed {
        golf::CLUB_SPEED.check(golf::path("measured", name), name, sent, si, warnings);
    }
    let sent_of =
        |err: &SolverError| speed_sent.filter(|_| err.parameter() == Parameter::ClubSpeed);
    // The field as sent: the speed in the unit the request chose.
    let sent_field = |err: &SolverError| match err.parameter() {
        Parameter::ClubSpeed => Some(speed_name),
        other => measured_field(other),
    };
    let bounds_of =
        |err: &SolverError| sent_field(err).map_or_else(Bounds::default, measured_bounds);
    let checked = every_error(
        measured,
        |m: Measured| m.validate().map(|()| m),
        reset_measured,
        |err| !is_infeasible(err, sent_of(err), bounds_of(err)),
        |err| match (sent_field(err), sent_of(err)) {
            (Some(_), Some(sent)) => solver_error_with(
                err,
                speed_name,
                converted_message(err, speed_name, sent),
                Some(sent),
                bounds_of(err),
            ),
            (field, _) => {
                solver_error(err, field.unwrap_or(err.parameter().name()), bounds_of(err))
            }
        },
    );
    with_groups(errors, checked).map(|measured| (measured, speed_name))
}

/// The measurement's field `field` back to MacKenzie's value, for [`every_error`].
fn reset_measured(measured: &mut Measured, parameter: Parameter) -> bool {
    let m = Measured::MACKENZIE;
    match parameter {
        Parameter::Force => measured.force_n = m.force_n,
        Parameter::MomentOfForce => measured.moment_of_force_n_m = m.moment_of_force_n_m,
        Parameter::CoupleAlpha => measured.k_alpha_n_m = m.k_alpha_n_m,
        Parameter::ClubSpeed => measured.club_speed_m_s = m.club_speed_m_s,
        _ => return false,
    }
    true
}

/// The field of the `measured` object that gives the solver's `parameter` (the speed in SI;
/// [`FitNames`] has the unit the request chose).
fn measured_field(parameter: Parameter) -> Option<&'static str> {
    Some(match parameter {
        Parameter::Force => "force_n",
        Parameter::MomentOfForce => "moment_of_force_n_m",
        Parameter::CoupleAlpha => "k_alpha_n_m",
        Parameter::ClubSpeed => "club_speed_m_s",
        _ => return None,
    })
}

/// The bounds the document states for the `measured` object's field `field`.
fn measured_bounds(field: &str) -> Bounds {
    Bounds::of::<MeasuredSpec>(field, MEASURED_RULES)
}

/// The bounds the document states for the `search` object's field `field` (`xi.min`).
fn search_bounds(field: &str) -> Bounds {
    match field.split_once('.') {
        Some(("xi", part)) => Bounds::of::<XiRange>(part, &[]),
        Some(("y_frac", part)) => Bounds::of::<FractionRange>(part, &[]),
        _ => Bounds::of::<FitSearchSpec>(field, FIT_SEARCH_RULES),
    }
}

/// The field of the `search` object that gives the solver's `parameter` (`δ` in metres;
/// [`FitNames`] has the unit the request chose), or `""` for the search as a whole.
fn search_field(parameter: Parameter) -> Option<&'static str> {
    use Parameter as P;
    Some(match parameter {
        P::Delta => "delta_m",
        P::XiMin => "xi.min",
        P::XiMax => "xi.max",
        P::XiSteps => "xi.steps",
        P::LineFractionMin => "y_frac.min",
        P::LineFractionMax => "y_frac.max",
        P::LineFractionSteps => "y_frac.steps",
        P::Search => "",
        _ => return None,
    })
}

/// A solver error of a fit, located in the request.
fn locate_fit_error(err: &SolverError, names: &FitNames, search: &FitSearch) -> ApiError {
    let parameter = err.parameter();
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
        _ if parameter == Parameter::ClubSpeed => solver_error(
            err,
            format!("measured.{}", names.speed),
            measured_bounds(names.speed),
        ),
        _ if parameter == Parameter::Delta => solver_error(
            err,
            format!("search.{}", names.delta),
            Bounds::of::<FitSearchSpec>(names.delta, FIT_SEARCH_RULES),
        ),
        _ => match (
            measured_field(parameter),
            model_field(parameter),
            search_field(parameter),
        ) {
            (Some(field), _, _) => {
                solver_error(err, format!("measured.{field}"), measured_bounds(field))
            }
            (_, Some(field), _) => {
                solver_error(err, format!("model.{field}"), model_bounds(parameter))
            }
            (_, _, Some("")) | (None, None, None) => solver_error(err, "search", Bounds::default()),
            (_, _, Some(field)) => {
                let message = readable_numbers(
                    &err.message(&|p| search_field(p).unwrap_or(p.name()).to_string()),
                );
                let bounds = search_bounds(field);
                solver_error_with(err, format!("search.{field}"), message, None, bounds)
            }
        },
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
