//! `POST /simulate`: the motion near impact under constant couples, with the forces recovered
//! from the sampled motion by inverse dynamics.

use std::sync::Arc;

use axum::extract::{RawQuery, State};
use axum::http::HeaderMap;
use axum::response::Response;
use nearimpact_render::{csv, render, Endpoint, FigureData};
use nearimpact_solver::{self as solver, Couples, Parameter, SimOptions, SolverError};
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::error::{both, ApiError, Problem};
use crate::extract::{Check, Checked};
use crate::negotiate::{negotiate, Offer};
use crate::routes::run_blocking;
use crate::schema::golf::Warning;
use crate::schema::impact::{first_non_finite, impact_state, locate};
use crate::schema::model::model_with_warnings;
use crate::schema::{
    described_as, present, required, solver_error_with, solver_record, Bounds, ImpactState,
    ModelSpec, SwingInput, SwingSpec,
};
use crate::AppState;

/// A simulation: a swing, a window of time around impact, and optionally the couples.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({
    "swing": {"club_speed_mph": 100.0, "delta_m": 0.0784, "xi": 1.0, "y_frac": 0.5},
    "t_start_s": -0.01,
    "t_end_s": 0.01,
    "sample_interval_s": 0.0005
}))]
pub struct SimulateRequest {
    /// The model; omitted parameters take the paper's defaults.
    #[serde(default, deserialize_with = "crate::strict::optional")]
    #[schema(nullable = false)]
    pub model: Option<ModelSpec>,
    /// The swing whose impact state the motion passes through at `t = 0`.
    // Optional to serde, required by the document: a missing `swing` is reported with the
    // request's other errors, not alone.
    #[serde(default, deserialize_with = "crate::strict::optional")]
    #[schema(required = true, nullable = false, value_type = SwingSpec)]
    pub swing: Option<SwingSpec>,
    /// Start of the window, s, from −1 to 0 (default: -0.01).
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = -0.01, minimum = -1, maximum = 0)]
    pub t_start_s: Option<f64>,
    /// End of the window, s, from 0 to 1; the window `t_end_s − t_start_s` is at most 1 s
    /// (beyond: `limit-exceeded`) (default: 0.01).
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 0.01, minimum = 0, maximum = 1)]
    pub t_end_s: Option<f64>,
    /// Interval between samples, s, > 0. Samples fall on whole multiples of it, so `t = 0`
    /// is always one; the window holds at most `--max-samples` (default 200000; beyond:
    /// `limit-exceeded`) and at least the 4 the inverse dynamics need (fewer: `infeasible`)
    /// (default: 0.0005).
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 0.0005, exclusive_minimum = 0)]
    pub sample_interval_s: Option<f64>,
    /// Constant couples to use instead of those required at impact (each omitted one keeps
    /// its impact value).
    #[serde(default, deserialize_with = "crate::strict::optional")]
    #[schema(nullable = false)]
    pub couples: Option<CouplesOverride>,
}

/// Couples that override those required at impact.
#[derive(Debug, Clone, Copy, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"k_alpha_n_m": 0.0}))]
pub struct CouplesOverride {
    /// `Kθ`, the constant couple at the hub, N m (default: the value required at impact).
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false)]
    pub k_theta_n_m: Option<f64>,
    /// `Kα`, the constant couple at the hands, N m (default: the value required at impact).
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false)]
    pub k_alpha_n_m: Option<f64>,
}

/// A simulated motion.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[schema(example = crate::schema::examples::simulate_response)]
pub struct SimulateResponse {
    /// The impact state the motion passes through at `t = 0`.
    pub impact: ImpactState,
    /// `Kθ` used throughout, N m.
    pub k_theta_n_m: f64,
    /// `Kα` used throughout, N m.
    pub k_alpha_n_m: f64,
    /// The samples, in time order; the one at `t_s` = 0 is the impact state.
    pub samples: Vec<Sample>,
    /// The inputs far outside real golf (a speed of 1000 mph, a club 5 m long), which are
    /// computed all the same; absent when there are none.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<Warning>,
}

/// A checked `SimulateRequest`.
#[derive(Debug)]
pub struct SimulateInput {
    model: solver::Model,
    swing: SwingInput,
    t_start_s: Option<f64>,
    t_end_s: Option<f64>,
    sample_interval_s: Option<f64>,
    couples: Option<CouplesOverride>,
    warnings: Vec<Warning>,
}

impl Check for SimulateRequest {
    type Checked = SimulateInput;

    fn check(self) -> Result<SimulateInput, ApiError> {
        let (model, mut warnings) = model_with_warnings(self.model.as_ref());
        let swing = required(self.swing, "swing", "the swing as `swing`")
            .and_then(|spec| SwingInput::try_from(&spec).map_err(|e| e.within("swing")));
        let (model, swing) = both(model, swing)?;
        warnings.extend(swing.warnings("swing"));
        Ok(SimulateInput {
            model,
            swing,
            t_start_s: self.t_start_s,
            t_end_s: self.t_end_s,
            sample_interval_s: self.sample_interval_s,
            couples: self.couples,
            warnings,
        })
    }
}

solver_record! {
    /// The club at one instant of a simulation: the theory's values, and the inverse-dynamics
    /// recovery (`inv_*`) computed from the sampled motion alone, as from motion capture.
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, ToSchema)]
    #[schema(example = crate::schema::examples::sample)]
    pub struct Sample from solver::Sample {
        /// Time from impact, s.
        t_s,
        /// `θ`, the proximal arm's angle from the x axis, rad.
        theta_rad,
        /// `φ`, the club's angle from the x axis, rad.
        phi_rad,
        /// `α = θ − φ`, the release angle, rad.
        alpha_rad,
        /// `θ̇`, rad/s.
        theta_dot_rad_s,
        /// `φ̇`, rad/s.
        phi_dot_rad_s,
        /// `θ̈` from the equations of motion, rad/s².
        theta_ddot_rad_s2,
        /// `φ̈` from the equations of motion, rad/s².
        phi_ddot_rad_s2,
        /// The hands, x, m.
        hands_x_m,
        /// The hands, y, m.
        hands_y_m,
        /// The club head, x, m.
        head_x_m,
        /// The club head, y, m.
        head_y_m,
        /// The club's centre of mass, x, m.
        cm_x_m,
        /// The club's centre of mass, y, m.
        cm_y_m,
        /// The club head's speed, m/s.
        head_speed_m_s,
        /// `head_x_m − hub_to_line_m`: how far the head is off the target line, m (negative =
        /// on the hub's side).
        head_offset_m,
        /// Theory (eqs. 52–55): the force on the club at the hands, x, N.
        force_x_n,
        /// Theory: the force at the hands, y, N.
        force_y_n,
        /// Theory: `|F|`, N.
        force_n,
        /// Theory: `Mα`, the moment of the force about the club's centre of mass, N m.
        moment_of_force_n_m,
        /// Theory: `Tα = I2,cm φ̈`, the club's total torque about its centre of mass, N m.
        club_torque_n_m,
        /// The conserved energy `KE − Kθ θ + Kα α`, J: constant along an exact motion.
        energy_j,
        /// Inverse dynamics: `M2 r̈_cm`, x, from finite differences of the sampled centre of
        /// mass, N.
        inv_force_x_n,
        /// Inverse dynamics: the force, y, N.
        inv_force_y_n,
        /// Inverse dynamics: `Mα` from the recovered force and the sampled shaft, N m.
        inv_moment_of_force_n_m,
        /// Inverse dynamics: `Tα = I2,cm φ̈` with `φ̈` from finite differences, N m.
        inv_club_torque_n_m,
        /// Inverse dynamics: `Kα = Tα − Mα`, N m.
        inv_k_alpha_n_m,
    }
}

/// The field of the request that gives the solver's `parameter` of the simulation's own.
fn option_field(parameter: Parameter) -> Option<&'static str> {
    use Parameter as P;
    Some(match parameter {
        P::StartTime => "t_start_s",
        P::EndTime => "t_end_s",
        P::SampleInterval => "sample_interval_s",
        P::OverrideCoupleTheta => "couples.k_theta_n_m",
        P::OverrideCoupleAlpha => "couples.k_alpha_n_m",
        _ => return None,
    })
}

/// The motion near impact under constant couples, with inverse dynamics.
///
/// Integrates the equations of motion backwards and forwards from the impact state under
/// constant couples (the ones required at impact unless overridden), samples the motion, and
/// recovers force, moment and couple from the samples alone by inverse dynamics.
/// `Accept: text/csv` gives the samples as a table; `image/svg+xml` or `image/png` draws the
/// figure `?figure=` names.
#[utoipa::path(
    post,
    path = "/simulate",
    operation_id = "simulate",
    tag = "simulate",
    request_body = SimulateRequest,
    params(
        ("figure" = inline(Option<SimulateFigure>), Query,
         description = "The figure drawn for `Accept: image/svg+xml` or `image/png` (default: `path`)"),
        ("width" = Option<u32>, Query, minimum = 200, maximum = 4000,
         description = "Image width, px, 200–4000 (default: 1000)"),
        ("height" = Option<u32>, Query, minimum = 200, maximum = 4000,
         description = "Image height, px, 200–4000 (default: 700)"),
    ),
    responses(
        (status = 200, description = "The sampled motion, by `Accept`: JSON (the default), a CSV table of the \
            samples with the JSON field names of `Sample` as header, or the figure",
         content(
            (SimulateResponse = "application/json"),
            (String = "text/csv", example = "t_s,theta_rad,phi_rad,...\r\n-0.01,0.26089346882562997,-0.4450362300387889,...\r\n"),
            (String = "image/svg+xml"),
            ("image/png"),
         )),
        (status = 400, description = "The body is not JSON", content_type = "application/problem+json", body = Problem),
        (status = 406, description = "`Accept` admits none of JSON, CSV, SVG, PNG", content_type = "application/problem+json", body = Problem),
        (status = 413, description = "The body is over 8 MiB", content_type = "application/problem+json", body = Problem),
        (status = 415, description = "The body is not `application/json`", content_type = "application/problem+json", body = Problem),
        (status = 422, description = "Invalid or infeasible input, a window over 1 s, more samples than `--max-samples`, \
            an unknown figure or a size out of bounds; each offending field is named",
         content_type = "application/problem+json", body = Problem),
    )
)]
pub(crate) async fn simulate(
    State(state): State<Arc<AppState>>,
    headers: HeaderMap,
    RawQuery(query): RawQuery,
    request: Result<Checked<SimulateRequest>, ApiError>,
) -> Result<Response, ApiError> {
    let choice = negotiate(
        &headers,
        query.as_deref(),
        Offer::Figures(Endpoint::Simulate),
    );
    let (Checked(request), choice) = both(request, choice)?;
    let SimulateInput {
        model,
        swing,
        t_start_s,
        t_end_s,
        sample_interval_s,
        couples,
        warnings,
    } = request;
    let defaults = SimOptions::default();
    let couples = match couples {
        None => None,
        Some(CouplesOverride {
            k_theta_n_m: Some(k_theta_n_m),
            k_alpha_n_m: Some(k_alpha_n_m),
        }) => Some(Couples {
            k_theta_n_m,
            k_alpha_n_m,
        }),
        Some(partial) => {
            // One couple given: the other keeps the value required at impact.
            let at_impact = impact_state(&model, &swing, "swing")?;
            Some(Couples {
                k_theta_n_m: partial.k_theta_n_m.unwrap_or(at_impact.k_theta_n_m),
                k_alpha_n_m: partial.k_alpha_n_m.unwrap_or(at_impact.k_alpha_n_m),
            })
        }
    };
    let options = SimOptions {
        t_start_s: t_start_s.unwrap_or(defaults.t_start_s),
        t_end_s: t_end_s.unwrap_or(defaults.t_end_s),
        sample_interval_s: sample_interval_s.unwrap_or(defaults.sample_interval_s),
        couples,
        max_samples: state.config.max_samples,
        ..defaults
    };
    run_blocking(move || {
        let simulation = solver::simulate(&model, &swing.swing, &options)
            .map_err(|err| locate_simulation_error(&err, &swing, &options))?;
        let response = simulate_response(&simulation, warnings)?;
        choice.answer(
            &response,
            || csv::to_csv(&response.samples),
            |figure, format, size| {
                render(figure, FigureData::Simulation(&simulation), format, size)
            },
        )
    })
    .await?
}

/// The response of a simulation, or an error if a number of it is not finite.
fn simulate_response(
    simulation: &solver::Simulation,
    warnings: Vec<Warning>,
) -> Result<SimulateResponse, ApiError> {
    let impact = ImpactState::from(&simulation.impact);
    let samples: Vec<Sample> = simulation.samples.iter().map(Sample::from).collect();
    let non_finite = impact.non_finite_field().or_else(|| {
        samples
            .iter()
            .find_map(Sample::non_finite_field)
            .or_else(|| {
                first_non_finite([
                    ("k_theta_n_m", simulation.couples.k_theta_n_m),
                    ("k_alpha_n_m", simulation.couples.k_alpha_n_m),
                ])
            })
    });
    if let Some(field) = non_finite {
        return Err(ApiError::infeasible(
            "swing",
            format!(
                "the simulated {field} is not a finite number: the swing, model or couples are \
                 too large for double precision"
            ),
        ));
    }
    Ok(SimulateResponse {
        impact,
        k_theta_n_m: simulation.couples.k_theta_n_m,
        k_alpha_n_m: simulation.couples.k_alpha_n_m,
        samples,
        warnings,
    })
}

/// A solver error of a simulation, located in the request.
fn locate_simulation_error(
    err: &SolverError,
    swing: &SwingInput,
    options: &SimOptions,
) -> ApiError {
    match err {
        SolverError::LimitExceeded {
            parameter: Parameter::SampleInterval,
            requested,
            ..
        } => ApiError::LimitExceeded {
            field: "sample_interval_s".into(),
            limit: format!("max_samples = {}", options.max_samples),
            requested: format!(
                "the window from t_start_s = {} s to t_end_s = {} s every {} s holds {requested} samples",
                options.t_start_s, options.t_end_s, options.sample_interval_s
            ),
        },
        SolverError::LimitExceeded { .. } => ApiError::LimitExceeded {
            field: "t_end_s".into(),
            limit: format!("max_window_s = {} s", options.max_window_s),
            requested: format!(
                "the window t_end_s - t_start_s = {} s",
                options.t_end_s - options.t_start_s
            ),
        },
        _ => match option_field(err.parameter()) {
            Some(field) => {
                let bounds = Bounds::of::<SimulateRequest>(field, &[]);
                solver_error_with(err, field, described_as(err, field), None, bounds)
            }
            None => locate(err, swing, "swing"),
        },
    }
}

/// A figure drawn from the samples of `POST /simulate`.
#[derive(Debug, Clone, Copy, ToSchema)]
#[schema(rename_all = "snake_case")]
#[allow(dead_code)] // a schema only
pub(crate) enum SimulateFigure {
    /// Figs. 10–12: the club's positions with the force arrows at the hands (the default).
    Path,
    /// Fig. 13: force components, theory against inverse dynamics.
    Forces,
    /// Fig. 14: `Mα`, `Kα`, `Tα`.
    Torques,
}
