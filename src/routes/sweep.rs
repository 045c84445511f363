//! `POST /couples/sweep`: the impact state along the target line for several `ξ`, the curves
//! of the paper's Figs. 4–9, as JSON rows, a CSV table or one of those figures.

use std::sync::Arc;

use axum::extract::{RawQuery, State};
use axum::http::HeaderMap;
use axum::response::Response;
use nearimpact_render::{render, Endpoint, FigureData};
use nearimpact_solver::{self as solver, Geometry, LinePosition, Model, Range, Swing, SwingParams};
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::error::{both, readable, ApiError, FieldError, Problem};
use crate::extract::{Check, Checked};
use crate::negotiate::{impact_csv, negotiate, Offer};
use crate::routes::fit::{FractionRange, RangeSpec};
use crate::routes::run_blocking;
use crate::schema::golf::{self, Warning};
use crate::schema::impact::{locate, solver_impact_state};
use crate::schema::model::model_with_warnings;
use crate::schema::rules::Rule;
use crate::schema::{
    describe, described_as, optional_numbers, or_stand_in, present, required, with_groups,
    ImpactState, ModelSpec, SwingInput, SwingSpec,
};
use crate::AppState;

/// A sweep: one speed and one `δ`, a list of `ξ`, and the points along the target line.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({
    "swing": {"club_speed_mph": 100.0, "delta_m": 0.0784},
    "xi": [0.8, 1.0, 1.2],
    "y_frac": {"min": 0.0, "max": 1.0, "steps": 51}
}))]
pub struct SweepRequest {
    /// The model; omitted parameters take the paper's defaults.
    #[serde(default, deserialize_with = "crate::strict::optional")]
    #[schema(nullable = false)]
    pub model: Option<ModelSpec>,
    /// The speed and `δ` shared by every point.
    // Optional to serde, required by the document: a missing `swing` is reported with the
    // request's other errors, not alone.
    #[serde(default, deserialize_with = "crate::strict::optional")]
    #[schema(required = true, nullable = false, value_type = SweepSwingSpec)]
    pub swing: Option<SweepSwingSpec>,
    /// The `ξ` of each curve, dimensionless, each > 0; at least one, and `xi` values ×
    /// `y_frac.steps` at most `--max-batch` (default 10000). Real golf: about 0.5–2 (the
    /// paper's figures span 0.6–1.4).
    #[serde(default, deserialize_with = "optional_numbers")]
    #[schema(required = true, nullable = false, value_type = Vec<f64>,
             example = json!([0.8, 1.0, 1.2]), min_items = 1, max_items = 10000, exclusive_minimum = 0)]
    pub xi: Option<Vec<f64>>,
    /// The points along the accessible line, `y / y_max` within [0, 1] (default: 0 to 1 in
    /// 101 steps). `xi` values × `steps` is at most `--max-batch` (default 10000).
    #[serde(default, deserialize_with = "crate::strict::optional")]
    #[schema(nullable = false, value_type = FractionRange)]
    pub y_frac: Option<RangeSpec>,
    /// One swing to mark on the figures, at the sweep's speed and `δ`: its impact state is
    /// answered as `mark`, and the `couples` and `angular_accelerations` figures draw it as a
    /// dot on each panel, named in the legend (the other figures do not show it).
    #[serde(default, deserialize_with = "crate::strict::optional")]
    #[schema(nullable = false)]
    pub mark: Option<SweepMark>,
}

/// A swing to mark among a sweep's curves: where along the line, on which path.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"xi": 1.1, "y_frac": 0.3}))]
pub struct SweepMark {
    /// The swing's `ξ`, dimensionless, > 0; it need not be one of the sweep's.
    #[serde(default, deserialize_with = "present")]
    #[schema(
        required = true,
        nullable = false,
        value_type = f64,
        example = 1.1,
        exclusive_minimum = 0
    )]
    pub xi: Option<f64>,
    /// The swing's `y / y_max`, dimensionless, from 0 to 1.
    #[serde(default, deserialize_with = "present")]
    #[schema(
        required = true,
        nullable = false,
        value_type = f64,
        example = 0.3,
        minimum = 0,
        maximum = 1
    )]
    pub y_frac: Option<f64>,
}

/// The speed and `δ` of a sweep, in the units of `swing` elsewhere; `ξ` and `y` are the
/// sweep's own axes. Exactly one speed; at most one `δ`.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"club_speed_mph": 100.0, "delta_m": 0.0784}))]
pub struct SweepSwingSpec {
    /// `v`, club-head speed at impact, m/s, > 0. Exactly one of `club_speed_m_s` and
    /// `club_speed_mph` is required. Real golf: about 20–70 m/s (45–157 mph); a speed
    /// outside that is computed all the same, with a warning.
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 44.704, exclusive_minimum = 0)]
    pub club_speed_m_s: Option<f64>,
    /// `v`, club-head speed at impact, mph (1 mph = 0.44704 m/s exactly), > 0, instead of
    /// `club_speed_m_s`. Real golf: about 20–70 m/s (45–157 mph).
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 100.0, exclusive_minimum = 0)]
    pub club_speed_mph: Option<f64>,
    /// `δ`, how far inside full extension the target line lies, m, > 0 and less than `2 R1`
    /// (default: 0.0784). At most one of `delta_m`, `delta_in`. Real golf: about 0.01–0.2 m
    /// (0.4–8 in); the paper fits 2–5 in.
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 0.0784, exclusive_minimum = 0)]
    pub delta_m: Option<f64>,
    /// `δ` in inches (1 in = 0.0254 m exactly), > 0, instead of `delta_m`. Real golf: about
    /// 0.01–0.2 m (0.4–8 in).
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 3.0, exclusive_minimum = 0)]
    pub delta_in: Option<f64>,
}

/// The rules between the fields of [`SweepSwingSpec`]: its two unit groups.
pub(crate) const SWEEP_SWING_RULES: &[Rule] = &[
    Rule::ExactlyOne(&["club_speed_m_s", "club_speed_mph"]),
    Rule::AtMostOne(&["delta_m", "delta_in"]),
];

impl From<&SweepSwingSpec> for SwingSpec {
    fn from(s: &SweepSwingSpec) -> Self {
        SwingSpec {
            club_speed_m_s: s.club_speed_m_s,
            club_speed_mph: s.club_speed_mph,
            delta_m: s.delta_m,
            delta_in: s.delta_in,
            ..SwingSpec::default()
        }
    }
}

/// A checked `SweepRequest`.
#[derive(Debug)]
pub struct SweepInput {
    model: Model,
    swing: SwingInput,
    /// The swing of each curve, at the start of the line.
    curves: Vec<SwingParams>,
    y_frac: Range,
    mark: Option<SwingInput>,
    warnings: Vec<Warning>,
}

/// The mark's fields that are the sweep's swing's: their errors are the swing's, named there.
const MARK_FROM_SWING: [&str; 4] = [
    "mark.club_speed_m_s",
    "mark.club_speed_mph",
    "mark.delta_m",
    "mark.delta_in",
];

impl Check for SweepRequest {
    type Checked = SweepInput;

    fn check(self) -> Result<SweepInput, ApiError> {
        let (model, mut warnings) = model_with_warnings(self.model.as_ref());
        let swing = required(self.swing, "swing", "the sweep's speed and δ as `swing`");
        // Without a swing (or a speed), the paper's speed stands in, so that the other values
        // are checked.
        let spec = swing.as_ref().map_or_else(
            |_| SwingSpec {
                club_speed_m_s: Some(SwingParams::default().club_speed_m_s),
                ..SwingSpec::default()
            },
            SwingSpec::from,
        );
        let swing = swing.and_then(|_| SwingInput::try_from(&spec).map_err(|e| e.within("swing")));
        let base = swing
            .as_ref()
            .map_or_else(|_| SwingParams::default(), |s| *s.swing.params());
        let y_frac = self
            .y_frac
            .map_or(Ok(DEFAULT_Y_FRAC), |r| {
                Range::try_from(r).map_err(|e| e.within("y_frac"))
            })
            .and_then(|range| check_y_frac(&range).map(|()| range));
        let xi = required(
            self.xi,
            "xi",
            "the `ξ` of each curve as `xi`, a list of numbers",
        );
        if let Ok(xi) = &xi {
            for (i, &value) in xi.iter().enumerate() {
                golf::XI.check(
                    format!("xi[{i}]"),
                    &format!("xi[{i}]"),
                    value,
                    value,
                    &mut warnings,
                );
            }
        }
        let curves = xi.and_then(|xi| check_xi(&xi, &base));
        let mark = self
            .mark
            .map(|mark| {
                let mut missing = Vec::new();
                // A missing value is named, and the paper's stands in, so that the other is
                // checked.
                let xi = or_stand_in(mark.xi, "xi", "the marked swing's `ξ`", 1.0, &mut missing);
                let y_frac = or_stand_in(
                    mark.y_frac,
                    "y_frac",
                    "the marked swing's `y / y_max`",
                    0.5,
                    &mut missing,
                );
                if mark.xi.is_some() {
                    golf::XI.check("mark.xi".into(), "xi", xi, xi, &mut warnings);
                }
                let spec = SwingSpec {
                    xi: Some(xi),
                    y_frac: Some(y_frac),
                    ..spec.clone()
                };
                let checked = with_groups(missing, SwingInput::try_from(&spec));
                match checked.map_err(|e| e.within("mark")) {
                    Ok(input) => Ok(Some(input)),
                    // Errors of the sweep's speed and δ are the swing's, reported there.
                    Err(err) => match err.outside(&MARK_FROM_SWING.map(String::from)) {
                        Some(own) => Err(own),
                        None => Ok(None),
                    },
                }
            })
            .transpose()
            .map(Option::flatten);
        let ((model, swing), ((y_frac, curves), mark)) =
            both(both(model, swing), both(both(y_frac, curves), mark))?;
        warnings.extend(swing.warnings("swing"));
        Ok(SweepInput {
            model,
            swing,
            curves,
            y_frac,
            mark,
            warnings,
        })
    }
}

/// The rows of a sweep.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[schema(example = crate::schema::examples::sweep_response)]
pub struct SweepResponse {
    /// One impact state per (`ξ`, `y`) point, `ξ` in the order given, `y` increasing.
    pub rows: Vec<ImpactState>,
    /// The points that have no impact state (the arms aligned, `sin α ≈ 0`, where the
    /// kinematics are singular; or a result too large for double precision), in the same
    /// order. They are left out of `rows`, of the CSV table and of the figures, so that one
    /// singular point leaves a gap in its curve instead of sinking the sweep; a sweep with
    /// no point left is a 422.
    pub skipped: Vec<SkippedPoint>,
    /// The impact state of the request's `mark`, absent without one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mark: Option<ImpactState>,
    /// The inputs far outside real golf (a speed of 1000 mph, `ξ` = 50), which are computed
    /// all the same; absent when there are none.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<Warning>,
}

/// A point of a sweep with no impact state.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[schema(example = json!({"xi": 1.0, "y_frac": 0.5, "message": "the arms are aligned (sin α = 4e-7): the impact kinematics are singular"}))]
pub struct SkippedPoint {
    /// The point's `ξ`, dimensionless.
    pub xi: f64,
    /// The point's `y / y_max`, dimensionless.
    pub y_frac: f64,
    /// Why it has no impact state.
    pub message: String,
}

/// The default points along the line: 0 to 1 in 101 steps, as the fit's default search.
const DEFAULT_Y_FRAC: Range = Range {
    min: 0.0,
    max: 1.0,
    steps: 101,
};

/// The impact state along the target line for several `ξ`: the paper's Figs. 4–9.
///
/// The impact state at each point of a grid of `ξ` and `y / y_max` at one speed and `δ`: the
/// curves of the paper's Figs. 4–9. `Accept: text/csv` gives the rows as a table;
/// `image/svg+xml` or `image/png` draws the figure `?figure=` names.
#[utoipa::path(
    post,
    path = "/couples/sweep",
    operation_id = "sweep_couples",
    tag = "couples",
    request_body = SweepRequest,
    params(
        ("figure" = inline(Option<SweepFigure>), Query,
         description = "The figure drawn for `Accept: image/svg+xml` or `image/png` (default: `couples`)"),
        ("width" = Option<u32>, Query, minimum = 200, maximum = 4000,
         description = "Image width, px, 200–4000 (default: 1000)"),
        ("height" = Option<u32>, Query, minimum = 200, maximum = 4000,
         description = "Image height, px, 200–4000 (default: 700)"),
    ),
    responses(
        (status = 200, description = "The rows, by `Accept`: JSON (the default), a CSV table of the \
            rows with the JSON field names as header, or the figure",
         content(
            (SweepResponse = "application/json"),
            (String = "text/csv", example = "club_speed_m_s,delta_m,xi,y_m,y_frac,...\r\n44.704,0.0784,0.8,0,0,...\r\n"),
            (String = "image/svg+xml"),
            ("image/png"),
         )),
        (status = 400, description = "The body is not JSON", content_type = "application/problem+json", body = Problem),
        (status = 406, description = "`Accept` admits none of JSON, CSV, SVG, PNG", content_type = "application/problem+json", body = Problem),
        (status = 413, description = "The body is over 8 MiB", content_type = "application/problem+json", body = Problem),
        (status = 415, description = "The body is not `application/json`", content_type = "application/problem+json", body = Problem),
        (status = 422, description = "Invalid input, more rows than `--max-batch`, an unknown figure or a size out of \
            bounds; each offending field is named", content_type = "application/problem+json", body = Problem),
    )
)]
pub(crate) async fn sweep(
    State(state): State<Arc<AppState>>,
    headers: HeaderMap,
    RawQuery(query): RawQuery,
    request: Result<Checked<SweepRequest>, ApiError>,
) -> Result<Response, ApiError> {
    let choice = negotiate(&headers, query.as_deref(), Offer::Figures(Endpoint::Sweep));
    let (Checked(request), choice) = both(request, choice)?;
    let SweepInput {
        model,
        swing,
        curves,
        y_frac,
        mark,
        warnings,
    } = request;
    let max_rows = state.config.max_batch;
    let rows = curves.len().checked_mul(y_frac.steps);
    if rows.is_none_or(|rows| rows > max_rows) {
        return Err(ApiError::LimitExceeded {
            field: "y_frac.steps".into(),
            limit: format!("max_batch = {max_rows}"),
            requested: format!(
                "{} ξ values × {} y steps = {} rows",
                curves.len(),
                y_frac.steps,
                rows.map_or_else(|| "too many".to_string(), |r| r.to_string())
            ),
        });
    }
    // The line itself depends on the model and δ alone: a δ the model cannot reach is an
    // error of the request, not a gap in every curve.
    let delta_m = swing.swing.params().delta_m;
    Geometry::new(&model, delta_m).map_err(|err| locate(&err, &swing, "swing"))?;
    let mark = mark
        .map(|input| solver_impact_state(&model, &input, "mark"))
        .transpose()?;

    run_blocking(move || {
        let (states, skipped) = compute(&model, &curves, &y_frac.values());
        if let (true, Some(first)) = (states.is_empty(), skipped.first()) {
            return Err(ApiError::infeasible(
                "swing",
                format!(
                    "no point of the sweep has an impact state: {}",
                    first.message
                ),
            ));
        }
        let rows: Vec<ImpactState> = states.iter().map(ImpactState::from).collect();
        let (mark, reported_mark) = mark.unzip();
        let response = SweepResponse {
            rows,
            skipped,
            mark: reported_mark,
            warnings,
        };
        choice.answer(
            &response,
            || impact_csv(&response.rows),
            |figure, format, size| {
                let data = FigureData::Sweep {
                    model: &model,
                    rows: &states,
                    mark: mark.as_ref(),
                };
                render(figure, data, format, size)
            },
        )
    })
    .await?
}

/// Checks the points along the line: each end within [0, 1] and at least one step (the
/// document's bounds: `invalid-input`); then `min ≤ max` and a single step only for a single
/// value (what the document cannot state: `infeasible`).
fn check_y_frac(range: &Range) -> Result<(), ApiError> {
    let mut errors = Vec::new();
    for (name, value) in [("y_frac.min", range.min), ("y_frac.max", range.max)] {
        if !(0.0..=1.0).contains(&value) {
            errors.push(FieldError::new(
                name,
                format!(
                    "{name} = {}: must be between 0 and 1 (y / y_max)",
                    readable(value)
                ),
            ));
        }
    }
    if range.steps == 0 {
        errors.push(FieldError::new(
            "y_frac.steps",
            "y_frac.steps = 0: must be 1 or more",
        ));
    }
    if !errors.is_empty() {
        return Err(ApiError::InvalidInput { errors });
    }
    if range.min > range.max {
        return Err(ApiError::infeasible(
            "y_frac.max",
            format!(
                "y_frac.max = {} is below y_frac.min = {}: give min ≤ max",
                readable(range.max),
                readable(range.min)
            ),
        ));
    }
    if range.steps == 1 && range.min != range.max {
        return Err(ApiError::infeasible(
            "y_frac.steps",
            "y_frac.steps = 1 gives one point: give min = max, or 2 steps or more",
        ));
    }
    Ok(())
}

/// The swing of each curve, checked by the solver's constructor at the start of the line.
fn check_xi(xi: &[f64], base: &SwingParams) -> Result<Vec<SwingParams>, ApiError> {
    if xi.is_empty() {
        return Err(ApiError::invalid(
            "xi",
            "give at least one ξ: each one is a curve",
        ));
    }
    let mut errors = Vec::new();
    let mut curves = Vec::with_capacity(xi.len());
    for (i, &xi) in xi.iter().enumerate() {
        let params = SwingParams { xi, ..*base };
        match Swing::new(params) {
            Ok(_) => curves.push(params),
            Err(err) => {
                let name = format!("xi[{i}]");
                let message = described_as(&err, &name);
                errors.push(FieldError::new(name, message));
            }
        }
    }
    match errors.is_empty() {
        true => Ok(curves),
        false => Err(ApiError::InvalidInput { errors }),
    }
}

/// The impact state at each point, ξ outer, y inner; the points without one, with why.
fn compute(
    model: &Model,
    curves: &[SwingParams],
    y_fracs: &[f64],
) -> (Vec<solver::ImpactState>, Vec<SkippedPoint>) {
    let mut states = Vec::with_capacity(curves.len() * y_fracs.len());
    let mut skipped = Vec::new();
    for curve in curves {
        for &y_frac in y_fracs {
            let params = SwingParams {
                position: LinePosition::Fraction(y_frac),
                ..*curve
            };
            let state = Swing::new(params).and_then(|swing| solver::impact(model, &swing));
            let outcome = match state {
                Ok(state) => match ImpactState::from(&state).non_finite_field() {
                    None => Ok(state),
                    Some(field) => Err(format!(
                        "the model's {field} is not a finite number at this point: the \
                         inputs are too large or too small for double precision"
                    )),
                },
                Err(err) => Err(describe(&err)),
            };
            match outcome {
                Ok(state) => states.push(state),
                Err(message) => skipped.push(SkippedPoint {
                    xi: curve.xi,
                    y_frac,
                    message,
                }),
            }
        }
    }
    (states, skipped)
}

/// A figure drawn from the rows of `POST /couples/sweep`.
#[derive(Debug, Clone, Copy, ToSchema)]
#[schema(rename_all = "snake_case")]
#[allow(dead_code)] // a schema only: the names are parsed by `Figure::parse`
pub(crate) enum SweepFigure {
    /// Figs. 7–8: `Kα` and `Kθ` per `ξ`, unrealizable parts dashed (the default).
    Couples,
    /// Fig. 3: the poses of the double pendulum with the head on the target line.
    Geometry,
    /// Fig. 4: `θ̇` and `φ̇` against `y / y_max`.
    AngularSpeeds,
    /// Figs. 5–6: `φ̈` and `θ̈` per `ξ`, unrealizable parts dashed.
    AngularAccelerations,
    /// Fig. 9: the torques in the frame of the hands (eq. 51).
    HandleTorques,
}
