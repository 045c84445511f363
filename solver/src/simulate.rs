//! Simulating the motion near impact under constant couples (model.md §5), with the
//! inverse-dynamics recovery of the forces from the sampled motion alone.
//!
//! [`simulate`] starts from the impact state of a swing, holds `Kθ` and `Kα` constant (the
//! values required at impact, or the caller's), and integrates the equations of motion of §3
//! (with the `Is` extension) backwards and forwards in time with the 8th-order Dormand–Prince
//! method (`ode_solvers::Dop853`) and its 7th-order dense output. The motion is sampled at
//! whole multiples of [`SimOptions::sample_interval_s`], so `t = 0` is always a sample and is
//! the impact state itself.
//!
//! Each [`Sample`] carries the state, the positions, the theory of §4 (force, moment of
//! force, club torque) and the conserved energy, and the **inverse dynamics**: the same
//! quantities recovered from the sampled positions alone by finite differences, the way
//! motion-capture studies (MacKenzie, Kwon, Nesbit) recover them. The two must agree: that
//! is the paper's check of section VII.
//!
//! The work is bounded whatever the input: the window and the number of samples are capped
//! ([`SimOptions::max_window_s`], [`SimOptions::max_samples`]), checked before anything is
//! allocated, and the integrator gives up after [`MAX_INTEGRATION_STEPS`] steps in all
//! (caller-supplied couples can make the motion arbitrarily fast).
//!
//! ```
//! use nearimpact_solver::{simulate, Model, SimOptions, Swing, SwingParams};
//! let swing = Swing::new(SwingParams::default())?;
//! let sim = simulate(&Model::paper(), &swing, &SimOptions::default())?;
//! assert_eq!(sim.samples.len(), 41); // -10 ms to +10 ms every 0.5 ms
//! let at_impact = &sim.samples[20];
//! assert_eq!(at_impact.t_s, 0.0);
//! assert_eq!(at_impact.phi_ddot_rad_s2, sim.impact.phi_ddot_rad_s2);
//! // Inverse dynamics recover the couple held constant, MacKenzie's negative couple.
//! assert!((at_impact.inv_k_alpha_n_m - sim.couples.k_alpha_n_m).abs() < 0.1);
//! # Ok::<(), nearimpact_solver::SolverError>(())
//! ```

use crate::error::Parameter;
use ode_solvers::dop_shared::IntegrationError;
use ode_solvers::{Dop853, OutputType, System, Vector4};

use crate::dynamics::{
    accelerations, club_force, energy_j, moment_of_force_n_m, AngularMotion, Couples,
};
use crate::error::{finite, Result, SolverError};
use crate::geometry::Pose;
use crate::impact::{impact, ImpactState, Swing};
use crate::model::Model;

/// Options of a simulation.
///
/// # Example
/// ```
/// use nearimpact_solver::SimOptions;
/// // 2 ms either side of impact, every 0.1 ms.
/// let opts = SimOptions { t_start_s: -0.002, t_end_s: 0.002, sample_interval_s: 1e-4,
///                         ..SimOptions::default() };
/// assert_eq!(opts.tolerance, 1e-10);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimOptions {
    /// Start of the window, s, `≤ 0` (default: `-0.01`).
    pub t_start_s: f64,
    /// End of the window, s, `≥ 0` (default: `0.01`).
    pub t_end_s: f64,
    /// Interval between samples, s, `> 0`; samples fall on whole multiples of it, so `t = 0`
    /// is always one (default: `0.0005`).
    pub sample_interval_s: f64,
    /// The constant couples; `None` uses the values required at impact (default: `None`).
    pub couples: Option<Couples>,
    /// Relative and absolute tolerance of the adaptive integrator, between [`MIN_TOLERANCE`]
    /// and [`MAX_TOLERANCE`] (default: `1e-10`).
    pub tolerance: f64,
    /// Most samples a simulation may produce (default: [`DEFAULT_MAX_SAMPLES`]).
    pub max_samples: usize,
    /// Longest window `t_end_s − t_start_s` allowed, s (default: [`DEFAULT_MAX_WINDOW_S`]).
    pub max_window_s: f64,
}

/// Default cap on samples per simulation: `200_000`.
pub const DEFAULT_MAX_SAMPLES: usize = 200_000;
/// Default cap on the simulated window, s: `1.0`.
pub const DEFAULT_MAX_WINDOW_S: f64 = 1.0;
/// Smallest accepted [`SimOptions::tolerance`]: `1e-14`, a few hundred times the machine
/// epsilon, below which the error estimate is mostly rounding noise.
pub const MIN_TOLERANCE: f64 = 1e-14;
/// Largest accepted [`SimOptions::tolerance`]: `1e-3`, beyond which the samples are too
/// coarse for the inverse dynamics to mean anything.
pub const MAX_TOLERANCE: f64 = 1e-3;
/// Fewest samples a simulation needs: the one-sided second difference at each end of the
/// window uses four samples.
pub const MIN_SAMPLES: usize = 4;
/// Most steps (accepted and rejected) the integrator may take in one simulation, backwards
/// and forwards together: `50_000`.
///
/// The paper's swing needs 5 steps each way for ±10 ms at tolerance `1e-10`, and about 250
/// (650 at tolerance `1e-14`) for a 1 s window; constant couples of 1000 N m held for 1 s
/// need about 17,500. The cap only stops motions that caller-supplied couples have made
/// violently fast, and keeps such a request to some tens of milliseconds of work.
pub const MAX_INTEGRATION_STEPS: u32 = 50_000;

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            t_start_s: -0.01,
            t_end_s: 0.01,
            sample_interval_s: 0.0005,
            couples: None,
            tolerance: 1e-10,
            max_samples: DEFAULT_MAX_SAMPLES,
            max_window_s: DEFAULT_MAX_WINDOW_S,
        }
    }
}

/// One sample of a simulation.
///
/// The `inv_*` fields come from the sampled positions alone: second differences over the
/// neighbouring samples (central in the interior, the second-order one-sided
/// `(2f₀ − 5f₁ + 4f₂ − f₃)/h²` at the two ends of the window), as motion capture recovers them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time from impact, s.
    pub t_s: f64,
    /// `θ`, rad.
    pub theta_rad: f64,
    /// `φ`, rad.
    pub phi_rad: f64,
    /// `α = θ − φ`, rad.
    pub alpha_rad: f64,
    /// `θ̇`, rad/s.
    pub theta_dot_rad_s: f64,
    /// `φ̇`, rad/s.
    pub phi_dot_rad_s: f64,
    /// `θ̈` from the equations of motion, rad/s².
    pub theta_ddot_rad_s2: f64,
    /// `φ̈` from the equations of motion, rad/s².
    pub phi_ddot_rad_s2: f64,
    /// Hands, x, m.
    pub hands_x_m: f64,
    /// Hands, y, m.
    pub hands_y_m: f64,
    /// Club head, x, m.
    pub head_x_m: f64,
    /// Club head, y, m.
    pub head_y_m: f64,
    /// Club centre of mass, x, m.
    pub cm_x_m: f64,
    /// Club centre of mass, y, m.
    pub cm_y_m: f64,
    /// Speed of the club head, m/s.
    pub head_speed_m_s: f64,
    /// `head_x_m − x_L`: how far the head is off the target line (negative = inside), m.
    pub head_offset_m: f64,
    /// Theory (eqs. 52–55): force on the club at the hands, x, N.
    pub force_x_n: f64,
    /// Theory: force, y, N.
    pub force_y_n: f64,
    /// Theory: `|F|`, N.
    pub force_n: f64,
    /// Theory: `Mα`, N m.
    pub moment_of_force_n_m: f64,
    /// Theory: `Tα = I2,cm φ̈`, N m.
    pub club_torque_n_m: f64,
    /// Conserved energy `KE − Kθ θ + Kα α`, J.
    pub energy_j: f64,
    /// Inverse dynamics: `M2 r̈_cm`, x, from finite differences of the sampled positions, N.
    pub inv_force_x_n: f64,
    /// Inverse dynamics: force, y, N.
    pub inv_force_y_n: f64,
    /// Inverse dynamics: `Mα` from the recovered force and the sampled shaft, N m.
    pub inv_moment_of_force_n_m: f64,
    /// Inverse dynamics: `Tα = I2,cm φ̈` with `φ̈` from finite differences, N m.
    pub inv_club_torque_n_m: f64,
    /// Inverse dynamics: `Kα = Tα − Mα`, N m. With `Is > 0` this is the couple the club
    /// feels, `Kα − Is (φ̈ − θ̈)`: motion capture cannot tell the two apart.
    pub inv_k_alpha_n_m: f64,
}

/// The result of [`simulate`].
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// The impact state the simulation starts from.
    pub impact: ImpactState,
    /// The constant couples used.
    pub couples: Couples,
    /// The samples, in time order.
    pub samples: Vec<Sample>,
}

/// Integrates the equations of motion (§3) backwards and forwards from the impact state of
/// `swing` under constant couples, and samples the motion (§5).
///
/// The samples fall at `t = k · sample_interval_s` for every integer `k` with
/// `t_start_s ≤ t ≤ t_end_s` (with a relative slack of `1e-9`, so that `0.01 / 0.0005` counts
/// as 20 whatever the rounding). The sample at `t = 0` is the impact state: the same angles,
/// rates, positions and, under the impact couples, the same accelerations, force and moments.
/// Each direction is integrated a thousandth of a sample interval past its last sample, so
/// that the last sample comes from the integrator's dense output like every other one.
///
/// # Errors
/// * Those of [`crate::impact()`] for a swing the model cannot make.
/// * [`SolverError::InvalidParameter`] naming the option (`t_start_s`, `t_end_s`,
///   `sample_interval_s`, `tolerance`, `couples.k_theta_n_m`, `couples.k_alpha_n_m`,
///   `max_window_s`) when a value is not finite; when `t_start_s > 0` or `t_end_s < 0`; when
///   the interval is not positive; when the tolerance is outside
///   [[`MIN_TOLERANCE`], [`MAX_TOLERANCE`]]; and on `sample_interval_s` when the window holds
///   fewer than [`MIN_SAMPLES`] samples, too few for the inverse dynamics.
/// * [`SolverError::LimitExceeded`] when the window is longer than `max_window_s` (counted in
///   microseconds) or would hold more than `max_samples` samples. Both are checked before
///   anything is allocated.
/// * [`SolverError::Integration`] when the integrator fails: more than
///   [`MAX_INTEGRATION_STEPS`] steps in all, a step size underflow, or a state that
///   is no longer finite (all of which only very large caller-supplied couples can cause).
///
/// # Example
/// ```
/// use nearimpact_solver::{simulate, Couples, Model, Parameter, SimOptions, Swing, SwingParams};
/// let swing = Swing::new(SwingParams::default())?;
/// // The 5 ms before impact, with the hands' couple switched off.
/// let opts = SimOptions {
///     t_start_s: -0.005,
///     t_end_s: 0.0,
///     couples: Some(Couples { k_theta_n_m: 300.0, k_alpha_n_m: 0.0 }),
///     ..SimOptions::default()
/// };
/// let sim = simulate(&Model::paper(), &swing, &opts)?;
/// assert_eq!(sim.samples.len(), 11);
/// assert_eq!(sim.samples.last().unwrap().t_s, 0.0);
///
/// let too_coarse = SimOptions { sample_interval_s: 0.01, ..SimOptions::default() };
/// let err = simulate(&Model::paper(), &swing, &too_coarse).unwrap_err();
/// assert_eq!(err.parameter(), Parameter::SampleInterval);
/// # Ok::<(), nearimpact_solver::SolverError>(())
/// ```
pub fn simulate(model: &Model, swing: &Swing, opts: &SimOptions) -> Result<Simulation> {
    let window = Window::new(opts)?;
    let impact = impact(model, swing)?;
    let impact_couples = Couples {
        k_theta_n_m: impact.k_theta_n_m,
        k_alpha_n_m: impact.k_alpha_n_m,
    };
    let couples = opts.couples.unwrap_or(impact_couples);
    let y0 = Vector4::new(
        impact.theta_rad,
        impact.phi_rad,
        impact.theta_dot_rad_s,
        impact.phi_dot_rad_s,
    );
    let h = window.interval_s;
    let steps = MAX_INTEGRATION_STEPS;
    let (backward, used) = integrate(
        model,
        &couples,
        (y0, -h),
        window.before,
        (opts.tolerance, steps),
    )?;
    let (forward, _) = integrate(
        model,
        &couples,
        (y0, h),
        window.after,
        (opts.tolerance, steps - used),
    )?;
    let (backward, forward) = (dense_states(&backward), dense_states(&forward));

    let sampler = Sampler {
        model,
        couples,
        hub_to_line_m: impact.hub_to_line_m,
    };
    let mut samples = Vec::with_capacity(window.count());
    // The integrators' first output is the initial state itself; t = 0 comes from `impact`.
    for (k, y) in backward.iter().enumerate().skip(1).rev() {
        samples.push(sampler.sample(-(k as f64) * h, y));
    }
    samples.push(sampler.at_impact(&impact, couples == impact_couples));
    for (k, y) in forward.iter().enumerate().skip(1) {
        samples.push(sampler.sample(k as f64 * h, y));
    }
    inverse_dynamics(model, &mut samples, h);

    if let Some(bad) = samples.iter().find(|s| !is_finite(s)) {
        return Err(SolverError::Integration {
            t_s: bad.t_s,
            reason: "the motion is no longer finite (are the couples too large?)".into(),
        });
    }
    Ok(Simulation {
        impact,
        couples,
        samples,
    })
}

/// The sample grid of a validated [`SimOptions`]: samples at `k h` for `−before ≤ k ≤ after`.
struct Window {
    interval_s: f64,
    before: usize,
    after: usize,
}

/// Relative slack on the window's ends, so that a ratio computed as `19.999999999999996`
/// still counts 20 intervals.
const WINDOW_SLACK: f64 = 1e-9;

impl Window {
    /// Validates the options and counts the samples, without allocating.
    fn new(opts: &SimOptions) -> Result<Window> {
        let t_start = finite(Parameter::StartTime, opts.t_start_s)?;
        let t_end = finite(Parameter::EndTime, opts.t_end_s)?;
        let h = finite(Parameter::SampleInterval, opts.sample_interval_s)?;
        let tol = finite(Parameter::Tolerance, opts.tolerance)?;
        if let Some(k) = &opts.couples {
            finite(Parameter::OverrideCoupleTheta, k.k_theta_n_m)?;
            finite(Parameter::OverrideCoupleAlpha, k.k_alpha_n_m)?;
        }
        let invalid = |parameter: Parameter, value: f64, reason: &str| {
            Err(SolverError::InvalidParameter {
                parameter,
                value,
                reason: reason.into(),
            })
        };
        if t_start > 0.0 {
            return invalid(
                Parameter::StartTime,
                t_start,
                "must be 0 or less: the window starts at or before impact",
            );
        }
        if t_end < 0.0 {
            return invalid(
                Parameter::EndTime,
                t_end,
                "must be 0 or greater: the window ends at or after impact",
            );
        }
        if h <= 0.0 {
            return invalid(Parameter::SampleInterval, h, "must be greater than 0");
        }
        if !(MIN_TOLERANCE..=MAX_TOLERANCE).contains(&tol) {
            let reason = format!("must be between {MIN_TOLERANCE:e} and {MAX_TOLERANCE:e}");
            return invalid(Parameter::Tolerance, tol, &reason);
        }
        if opts.max_window_s.is_nan() || opts.max_window_s < 0.0 {
            return invalid(
                Parameter::MaxWindow,
                opts.max_window_s,
                "must be 0 or greater",
            );
        }

        let window_s = t_end - t_start;
        if window_s > opts.max_window_s {
            // The error counts in whole units: microseconds keep the message exact enough.
            let limit = (opts.max_window_s * 1e6).floor() as usize;
            let requested = ((window_s * 1e6).ceil() as usize).max(limit.saturating_add(1));
            return Err(SolverError::LimitExceeded {
                parameter: Parameter::EndTime,
                what: "simulation window in microseconds (t_end_s - t_start_s)",
                limit,
                requested,
            });
        }
        // Counted in f64 first: a tiny interval makes these ratios too large for any integer.
        let before = (-t_start / h * (1.0 + WINDOW_SLACK)).floor();
        let after = (t_end / h * (1.0 + WINDOW_SLACK)).floor();
        let count = before + after + 1.0;
        if count > opts.max_samples as f64 {
            return Err(SolverError::LimitExceeded {
                parameter: Parameter::SampleInterval,
                what: "simulation samples",
                limit: opts.max_samples,
                // `as` saturates, so an astronomically large count still reads as huge.
                requested: count as usize,
            });
        }
        if count < MIN_SAMPLES as f64 {
            let reason = format!(
                "the window holds {count} sample(s); the inverse dynamics need at least \
                 {MIN_SAMPLES}: shorten the interval or widen the window"
            );
            return invalid(Parameter::SampleInterval, h, &reason);
        }
        Ok(Window {
            interval_s: h,
            before: before as usize,
            after: after as usize,
        })
    }

    fn count(&self) -> usize {
        self.before + self.after + 1
    }
}

/// The state `(θ, φ, θ̇, φ̇)`.
type State = Vector4<f64>;

/// The equations of motion under constant couples, in the integration variable
/// `τ = t / (±h)`: one unit of `τ` is one sample interval, forwards or backwards.
///
/// Integrating in units of samples makes the sample times whole numbers, which `Dop853`'s
/// dense output, stepping from 0 by 1, then hits exactly instead of accumulating rounding;
/// and a negative `h` turns the backward integration into a forward one.
struct Motion<'a> {
    model: &'a Model,
    couples: Couples,
    /// `dt/dτ = ±h`, s.
    dt_dtau_s: f64,
}

impl System<f64, State> for Motion<'_> {
    fn system(&self, _tau: f64, y: &State, dy: &mut State) {
        let (sin_alpha, cos_alpha) = (y[0] - y[1]).sin_cos();
        // §3, equations of motion with the `Is` extension
        let (theta_ddot, phi_ddot) = accelerations(
            self.model,
            &self.couples,
            (sin_alpha, cos_alpha),
            (y[2], y[3]),
        );
        let s = self.dt_dtau_s;
        dy[0] = s * y[2];
        dy[1] = s * y[3];
        dy[2] = s * theta_ddot;
        dy[3] = s * phi_ddot;
    }
}

/// How far past the last sample each integration runs, in sample intervals.
///
/// `Dop853` (0.6) emits a dense-output point at its end time as soon as the next pending
/// sample is within `1e-9` of that time, even when the step just taken ended short of it,
/// i.e. by extrapolating. Ending a fraction of an interval past the last sample keeps every
/// sample an interpolation within the step that contains it.
const OVERSHOOT_SAMPLES: f64 = 1.0 / 1024.0;

/// The integrator after a successful run; `None` when there was nothing to integrate.
type Integrated<'a> = Option<Dop853<f64, State, Motion<'a>>>;

/// Integrates from `y0` over `samples` sample intervals of signed length `dt_s`, under
/// `tolerance` in at most `max_steps` steps. The integrator's dense output then holds the
/// state at each of the `samples + 1` sample times, starting with `y0` itself. Also returns
/// the number of steps taken.
fn integrate<'a>(
    model: &'a Model,
    couples: &Couples,
    (y0, dt_s): (State, f64),
    samples: usize,
    (tolerance, max_steps): (f64, u32),
) -> Result<(Integrated<'a>, u32)> {
    if samples == 0 {
        return Ok((None, 0));
    }
    let motion = Motion {
        model,
        couples: *couples,
        dt_dtau_s: dt_s,
    };
    let tau_end = samples as f64 + OVERSHOOT_SAMPLES;
    let mut stepper = Dop853::from_param(
        motion,
        0.0,
        tau_end,
        1.0,
        y0,
        tolerance,
        tolerance,
        0.9,     // safety factor (Hairer's default)
        0.0,     // β of the PI controller (Hairer's default for DOP853)
        0.333,   // smallest step-size ratio
        6.0,     // largest step-size ratio
        tau_end, // largest step: the whole range
        0.0,     // initial step: chosen by the integrator
        max_steps,
        1000, // stiffness test every 1000 steps
        OutputType::Dense,
    );
    let stats = stepper.integrate().map_err(|e| {
        let tau = match e {
            IntegrationError::MaxNumStepReached { x, .. }
            | IntegrationError::StepSizeUnderflow { x }
            | IntegrationError::StiffnessDetected { x } => x,
        };
        SolverError::Integration {
            t_s: tau * dt_s,
            reason: e.to_string(),
        }
    })?;
    let produced = stepper.y_out().len();
    if produced != samples + 1 {
        // Dense output that skipped or repeated a sample time; not expected from a run that
        // succeeded, but a wrong count would silently misplace every later sample.
        return Err(SolverError::Integration {
            t_s: stepper.x_out().last().copied().unwrap_or(0.0) * dt_s,
            reason: format!(
                "the integrator produced {produced} of {} samples",
                samples + 1
            ),
        });
    }
    let used = stats.accepted_steps + stats.rejected_steps;
    Ok((Some(stepper), used.min(max_steps)))
}

/// The states at the sample times of one direction, `[y0, y(±h), y(±2h), ...]`.
fn dense_states<'s>(run: &'s Integrated<'_>) -> &'s [State] {
    run.as_ref()
        .map_or(&[], |stepper| stepper.y_out().as_slice())
}

/// Turns states into samples: the kinematics, the theory of §4 and the energy.
struct Sampler<'a> {
    model: &'a Model,
    couples: Couples,
    hub_to_line_m: f64,
}

impl Sampler<'_> {
    /// The sample at time `t_s` in state `y`; the inverse dynamics are filled in later.
    fn sample(&self, t_s: f64, y: &State) -> Sample {
        let p = self.model.params();
        let (theta, phi, theta_dot, phi_dot) = (y[0], y[1], y[2], y[3]);
        let (sin_theta, cos_theta) = theta.sin_cos();
        let (sin_phi, cos_phi) = phi.sin_cos();
        let (sin_alpha, cos_alpha) = (theta - phi).sin_cos();
        // §3, equations of motion
        let (theta_ddot, phi_ddot) = accelerations(
            self.model,
            &self.couples,
            (sin_alpha, cos_alpha),
            (theta_dot, phi_dot),
        );
        let (r1, r2, cm) = (p.arm_length_m, p.club_length_m, p.club_cm_distance_m);
        let hands = (r1 * cos_theta, r1 * sin_theta);
        let head = (hands.0 + r2 * cos_phi, hands.1 + r2 * sin_phi);
        // d/dt of the head position: the hands' velocity plus the club's rotation about them
        let head_v = (
            -r1 * sin_theta * theta_dot - r2 * sin_phi * phi_dot,
            r1 * cos_theta * theta_dot + r2 * cos_phi * phi_dot,
        );
        let pose = Pose {
            y_m: head.1,
            sin_theta,
            cos_theta,
            sin_phi,
            cos_phi,
            sin_alpha,
            cos_alpha,
        };
        let motion = AngularMotion {
            theta_dot_rad_s: theta_dot,
            phi_dot_rad_s: phi_dot,
            theta_ddot_rad_s2: theta_ddot,
            phi_ddot_rad_s2: phi_ddot,
        };
        let f = club_force(self.model, &pose, &motion); // eqs. 52–55
        Sample {
            t_s,
            theta_rad: theta,
            phi_rad: phi,
            alpha_rad: theta - phi,
            theta_dot_rad_s: theta_dot,
            phi_dot_rad_s: phi_dot,
            theta_ddot_rad_s2: theta_ddot,
            phi_ddot_rad_s2: phi_ddot,
            hands_x_m: hands.0,
            hands_y_m: hands.1,
            head_x_m: head.0,
            head_y_m: head.1,
            cm_x_m: hands.0 + cm * cos_phi,
            cm_y_m: hands.1 + cm * sin_phi,
            head_speed_m_s: head_v.0.hypot(head_v.1),
            head_offset_m: head.0 - self.hub_to_line_m,
            force_x_n: f.x_n,
            force_y_n: f.y_n,
            force_n: f.magnitude_n(),
            moment_of_force_n_m: moment_of_force_n_m(self.model, (sin_phi, cos_phi), &f),
            club_torque_n_m: p.club_inertia_cm_kg_m2 * phi_ddot,
            energy_j: energy_j(
                self.model,
                &self.couples,
                (theta, phi),
                (theta_dot, phi_dot),
            ),
            inv_force_x_n: 0.0,
            inv_force_y_n: 0.0,
            inv_moment_of_force_n_m: 0.0,
            inv_club_torque_n_m: 0.0,
            inv_k_alpha_n_m: 0.0,
        }
    }

    /// The sample at `t = 0`, copied from the impact state so that it equals it exactly
    /// rather than to rounding (the impact state's sines and cosines are algebraic, §1).
    ///
    /// Under other couples than the impact ones only the state and the positions are the
    /// impact state's: the accelerations, force and torques follow from the couples used.
    fn at_impact(&self, s: &ImpactState, impact_couples: bool) -> Sample {
        let y = Vector4::new(s.theta_rad, s.phi_rad, s.theta_dot_rad_s, s.phi_dot_rad_s);
        let mut sample = self.sample(0.0, &y);
        sample.hands_x_m = s.hands_x_m;
        sample.hands_y_m = s.hands_y_m;
        sample.head_x_m = s.head_x_m;
        sample.head_y_m = s.head_y_m;
        sample.cm_x_m = s.cm_x_m;
        sample.cm_y_m = s.cm_y_m;
        sample.head_speed_m_s = s.club_speed_m_s;
        sample.head_offset_m = s.head_x_m - s.hub_to_line_m;
        if impact_couples {
            sample.theta_ddot_rad_s2 = s.theta_ddot_rad_s2;
            sample.phi_ddot_rad_s2 = s.phi_ddot_rad_s2;
            sample.force_x_n = s.force_x_n;
            sample.force_y_n = s.force_y_n;
            sample.force_n = s.force_n;
            sample.moment_of_force_n_m = s.moment_of_force_n_m;
            sample.club_torque_n_m = s.club_torque_n_m;
        }
        sample
    }
}

/// The second derivative at sample `i` of `n ≥ 4` samples spaced `h` apart, from the first
/// differences `d(j) = f(j+1) − f(j)`: central `f(i−1) − 2f(i) + f(i+1)` in the interior, the
/// second-order one-sided `2f(0) − 5f(1) + 4f(2) − f(3)` (and its mirror image) at the ends.
///
/// Working from differences lets an angle be differentiated through its ±π wrap: each
/// difference is taken in `(−π, π]` on its own, which is what unwrapping the series does.
fn second_derivative(i: usize, n: usize, h: f64, d: impl Fn(usize) -> f64) -> f64 {
    let numerator = if i == 0 {
        -2.0 * d(0) + 3.0 * d(1) - d(2)
    } else if i == n - 1 {
        2.0 * d(n - 2) - 3.0 * d(n - 3) + d(n - 4)
    } else {
        d(i) - d(i - 1)
    };
    numerator / (h * h)
}

/// Fills the `inv_*` fields from the sampled positions alone (§5): `F = M2 r̈_cm`, `φ` from
/// the hands→head direction, `Tα = I2,cm φ̈`, `Mα = r × F` with `r` = hands − cm, and
/// `Kα = Tα − Mα`. Needs at least [`MIN_SAMPLES`] samples, which [`Window::new`] ensures.
///
/// `φ` is recovered only modulo a turn per interval: a club turning more than half a turn
/// between samples aliases, as it would for a camera.
fn inverse_dynamics(model: &Model, samples: &mut [Sample], h: f64) {
    let n = samples.len();
    if n < MIN_SAMPLES {
        return;
    }
    let p = model.params();
    for i in 0..n {
        let s = &*samples;
        let ax = second_derivative(i, n, h, |j| s[j + 1].cm_x_m - s[j].cm_x_m);
        let ay = second_derivative(i, n, h, |j| s[j + 1].cm_y_m - s[j].cm_y_m);
        let shaft = |j: usize| {
            (
                s[j].head_x_m - s[j].hands_x_m,
                s[j].head_y_m - s[j].hands_y_m,
            )
        };
        // The turn of the hands→head direction from sample j to j+1, in (−π, π]: the
        // difference of the unwrapped angles, from one atan2 of the cross and dot products.
        let turn = |j: usize| {
            let (u, w) = (shaft(j), shaft(j + 1));
            (u.0 * w.1 - u.1 * w.0).atan2(u.0 * w.0 + u.1 * w.1)
        };
        let phi_ddot = second_derivative(i, n, h, turn);
        let (fx, fy) = (p.club_mass_kg * ax, p.club_mass_kg * ay);
        let (rx, ry) = (s[i].hands_x_m - s[i].cm_x_m, s[i].hands_y_m - s[i].cm_y_m);
        let moment = rx * fy - ry * fx;
        let torque = p.club_inertia_cm_kg_m2 * phi_ddot;
        let out = &mut samples[i];
        out.inv_force_x_n = fx;
        out.inv_force_y_n = fy;
        out.inv_moment_of_force_n_m = moment;
        out.inv_club_torque_n_m = torque;
        out.inv_k_alpha_n_m = torque - moment;
    }
}

/// Whether every number in the sample is finite.
fn is_finite(s: &Sample) -> bool {
    [
        s.t_s,
        s.theta_rad,
        s.phi_rad,
        s.alpha_rad,
        s.theta_dot_rad_s,
        s.phi_dot_rad_s,
        s.theta_ddot_rad_s2,
        s.phi_ddot_rad_s2,
        s.hands_x_m,
        s.hands_y_m,
        s.head_x_m,
        s.head_y_m,
        s.cm_x_m,
        s.cm_y_m,
        s.head_speed_m_s,
        s.head_offset_m,
        s.force_x_n,
        s.force_y_n,
        s.force_n,
        s.moment_of_force_n_m,
        s.club_torque_n_m,
        s.energy_j,
        s.inv_force_x_n,
        s.inv_force_y_n,
        s.inv_moment_of_force_n_m,
        s.inv_club_torque_n_m,
        s.inv_k_alpha_n_m,
    ]
    .iter()
    .all(|x| x.is_finite())
}
