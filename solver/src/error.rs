//! The one error type of the solver, and the inputs its errors name.

use std::fmt;

/// An input of the solver, as an error names it: a field of [`crate::ModelParams`],
/// [`crate::SwingParams`], [`crate::Measured`], [`crate::FitSearch`], [`crate::SimOptions`], a
/// recording or its analysis options.
///
/// The solver knows nothing of how a client sent the value; a caller maps each parameter to
/// its own name for it. [`Parameter::name`] is the solver's own: the field's name in its type.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Parameter {
    /// [`crate::ModelParams::club_length_m`].
    ClubLength,
    /// [`crate::ModelParams::club_mass_kg`].
    ClubMass,
    /// [`crate::ModelParams::club_cm_distance_m`].
    ClubCmDistance,
    /// [`crate::ModelParams::club_inertia_cm_kg_m2`].
    ClubInertiaCm,
    /// [`crate::ModelParams::arm_length_m`].
    ArmLength,
    /// [`crate::ModelParams::arm_inertia_kg_m2`].
    ArmInertia,
    /// [`crate::ModelParams::squaring_inertia_kg_m2`].
    SquaringInertia,
    /// The club head's speed at impact, m/s.
    ClubSpeed,
    /// The hub's distance from the target line, `δ`, m.
    Delta,
    /// The hinge ratio `ξ`.
    Xi,
    /// The position on the target line, `y`, m.
    LinePosition,
    /// The position on the target line as a fraction of its accessible length.
    LineFraction,
    /// The measured force of the hands at impact, N.
    Force,
    /// The measured moment of the force about the club's centre of mass, N m.
    MomentOfForce,
    /// The couple `Kα` (measured, or given to the hands' sums), N m.
    CoupleAlpha,
    /// The fit search's least `ξ`.
    XiMin,
    /// The fit search's greatest `ξ`.
    XiMax,
    /// The fit search's number of `ξ` steps.
    XiSteps,
    /// The fit search's least `y` fraction.
    LineFractionMin,
    /// The fit search's greatest `y` fraction.
    LineFractionMax,
    /// The fit search's number of `y` steps.
    LineFractionSteps,
    /// The fit search as a whole (its box of cells).
    Search,
    /// The simulation's start, s before impact.
    StartTime,
    /// The simulation's end, s after impact.
    EndTime,
    /// The simulation's sample interval, s.
    SampleInterval,
    /// The integrator's tolerance.
    Tolerance,
    /// The longest simulation window allowed, s.
    MaxWindow,
    /// A simulation's constant couple `Kθ` in place of the model's, N m.
    OverrideCoupleTheta,
    /// A simulation's constant couple `Kα` in place of the model's, N m.
    OverrideCoupleAlpha,
    /// The couple the hands apply, N m.
    GripCouple,
    /// The distance between the hands on the grip, m.
    GripSpacing,
    /// The drag force on the club head, N.
    DragForce,
    /// The club's acceleration relative to the arms, rad/s².
    RelativeAcceleration,
    /// A recording as a whole (its frames).
    Recording,
    /// A recording's frame times, s.
    Times,
    /// A recording's frame rate, Hz.
    FrameRate,
    /// A recording's grip (hands) marker, m.
    HandsPosition,
    /// A recording's club-head marker, m.
    HeadPosition,
    /// A recording's hub (mid-sternum) marker, m.
    HubPosition,
    /// The gravity vector of a recording in the lab, m/s².
    Gravity,
    /// The club as the grip and head markers show it (its length).
    Club,
    /// The time of impact given for a recording, s.
    ImpactTime,
    /// The smoothing filter's cutoff, Hz.
    FilterCutoff,
    /// The longest gap filled, s.
    MaxGap,
    /// The largest range of the grip-to-head distance accepted, m.
    MaxLengthRange,
    /// The window of the swing-plane fit, s.
    PlaneWindow,
    /// The local polynomial's degree.
    EstimatorDegree,
    /// The local polynomial's degree on one side of a contact.
    EstimatorOneSidedDegree,
    /// The local polynomial's span, s.
    EstimatorSpan,
    /// The local polynomial's span on one side of a contact, s.
    EstimatorOneSidedSpan,
    /// The pendulum fit's window, s.
    PendulumWindow,
    /// The hub acceleration up to which the pendulum fit is used, m/s².
    PendulumMaxHubAcceleration,
    /// A synthetic recording's marker noise, m.
    Noise,
    /// A synthetic recording's grip-marker noise, m.
    HandsNoise,
    /// A synthetic recording's hub velocity, m/s.
    HubVelocity,
    /// A synthetic recording's hub acceleration, m/s².
    HubAcceleration,
    /// A synthetic recording's drop of head speed at contact.
    ContactSpeedFactor,
    /// A synthetic recording's change of the couples over the 30 ms before impact.
    CoupleChange,
}

impl Parameter {
    /// The solver's own name of the parameter: its field's name in the solver's type.
    ///
    /// # Example
    /// ```
    /// use nearimpact_solver::error::Parameter;
    /// assert_eq!(Parameter::ClubLength.name(), "club_length_m");
    /// assert_eq!(Parameter::HubPosition.name(), "hub_m");
    /// ```
    pub fn name(self) -> &'static str {
        use Parameter as P;
        match self {
            P::ClubLength => "club_length_m",
            P::ClubMass => "club_mass_kg",
            P::ClubCmDistance => "club_cm_distance_m",
            P::ClubInertiaCm => "club_inertia_cm_kg_m2",
            P::ArmLength => "arm_length_m",
            P::ArmInertia => "arm_inertia_kg_m2",
            P::SquaringInertia => "squaring_inertia_kg_m2",
            P::ClubSpeed => "club_speed_m_s",
            P::Delta => "delta_m",
            P::Xi => "xi",
            P::LinePosition => "y_m",
            P::LineFraction => "y_frac",
            P::Force => "force_n",
            P::MomentOfForce => "moment_of_force_n_m",
            P::CoupleAlpha => "k_alpha_n_m",
            P::XiMin => "xi_min",
            P::XiMax => "xi_max",
            P::XiSteps => "xi_steps",
            P::LineFractionMin => "y_frac_min",
            P::LineFractionMax => "y_frac_max",
            P::LineFractionSteps => "y_frac_steps",
            P::Search => "search",
            P::StartTime => "t_start_s",
            P::EndTime => "t_end_s",
            P::SampleInterval => "sample_interval_s",
            P::Tolerance => "tolerance",
            P::MaxWindow => "max_window_s",
            P::OverrideCoupleTheta => "k_theta_n_m",
            P::OverrideCoupleAlpha => "k_alpha_n_m",
            P::GripCouple => "couple_n_m",
            P::GripSpacing => "grip_spacing_m",
            P::DragForce => "drag_force_n",
            P::RelativeAcceleration => "relative_acceleration_rad_s2",
            P::Recording => "recording",
            P::Times => "t_s",
            P::FrameRate => "frame_rate_hz",
            P::HandsPosition => "hands_m",
            P::HeadPosition => "head_m",
            P::HubPosition => "hub_m",
            P::Gravity => "gravity_m_s2",
            P::Club => "club",
            P::ImpactTime => "impact_t_s",
            P::FilterCutoff => "cutoff_hz",
            P::MaxGap => "max_gap_s",
            P::MaxLengthRange => "max_length_range_m",
            P::PlaneWindow => "plane_window_s",
            P::EstimatorDegree => "degree",
            P::EstimatorOneSidedDegree => "one_sided_degree",
            P::EstimatorSpan => "span_s",
            P::EstimatorOneSidedSpan => "one_sided_span_s",
            P::PendulumWindow => "window_s",
            P::PendulumMaxHubAcceleration => "max_hub_acceleration_m_s2",
            P::Noise => "noise_m",
            P::HandsNoise => "hands_noise_m",
            P::HubVelocity => "hub_velocity_m_s",
            P::HubAcceleration => "hub_acceleration_m_s2",
            P::ContactSpeedFactor => "contact_speed_factor",
            P::CoupleChange => "couple_change",
        }
    }

    /// Whether the parameter is one of [`crate::ModelParams`]'.
    pub fn is_model(self) -> bool {
        use Parameter as P;
        matches!(
            self,
            P::ClubLength
                | P::ClubMass
                | P::ClubCmDistance
                | P::ClubInertiaCm
                | P::ArmLength
                | P::ArmInertia
                | P::SquaringInertia
        )
    }
}

impl fmt::Display for Parameter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A caller's names of the parameters, for the wording of an error: `name(parameter)` is
/// what the message calls it.
pub type Names<'a> = &'a dyn Fn(Parameter) -> String;

/// The solver's own names ([`Parameter::name`]).
pub fn own_names(parameter: Parameter) -> String {
    parameter.name().to_string()
}

/// Everything that can go wrong in the solver.
///
/// Each variant names the offending input as a [`Parameter`], with the value and the limit it
/// broke, so a caller can point the user at the input it took the value from.
/// [`SolverError::message`] words it with the caller's names; `Display` with the solver's.
#[derive(Debug, Clone, PartialEq)]
pub enum SolverError {
    /// A parameter is not finite, out of its allowed range, or inconsistent with another.
    InvalidParameter {
        /// The parameter.
        parameter: Parameter,
        /// The value given.
        value: f64,
        /// Why it was rejected: the rule it breaks, with its limit.
        reason: String,
    },
    /// A range whose end is below its start.
    RangeReversed {
        /// The range's end.
        max: Parameter,
        /// Its value.
        value: f64,
        /// The range's start.
        min: Parameter,
        /// Its value, the least the end may be.
        min_value: f64,
    },
    /// A range of one step whose ends differ: one step samples one value.
    SingleStep {
        /// The range's number of steps (1).
        steps: Parameter,
        /// The range's end.
        max: Parameter,
        /// The range's start, the value the end must have for one step.
        min_value: f64,
    },
    /// The requested position is not on the accessible part of the target line, `[0, y_max]`.
    OffTargetLine {
        /// The position asked for, m.
        y_m: f64,
        /// The end of the accessible line, m.
        y_max_m: f64,
    },
    /// The arms are (nearly) aligned, `sin α ≈ 0`: the Jacobian of eq. 14 cannot be inverted.
    Singular {
        /// The value of `sin α` found.
        sin_alpha: f64,
    },
    /// A request would do more work than the stated limit allows.
    LimitExceeded {
        /// The input that sets the amount of work.
        parameter: Parameter,
        /// What was counted, e.g. `fit grid cells`.
        what: &'static str,
        /// The limit.
        limit: usize,
        /// What was asked for.
        requested: usize,
    },
    /// The inputs are valid numbers but so extreme that a result overflows to infinity.
    Overflow {
        /// What overflowed, naming the inputs.
        reason: String,
    },
    /// A fit panel has no cell that meets the search's conditions (e.g. `realizable_only`).
    NoFeasibleCell {
        /// The panel's `δ`, m.
        delta_m: f64,
        /// Why every cell was excluded.
        reason: String,
    },
    /// The ODE integrator failed (step size underflow or too many steps).
    Integration {
        /// Time reached when the integrator gave up, s.
        t_s: f64,
        /// The integrator's reason.
        reason: String,
    },
    /// A fit to a recording did not converge, or its result is not determined or not finite.
    NotConverged {
        /// Evaluations of the residuals made before giving up.
        evaluations: usize,
        /// Why the fit failed.
        reason: String,
    },
}

impl SolverError {
    /// The input this error is about.
    ///
    /// # Example
    /// ```
    /// use nearimpact_solver::{error::Parameter, Swing, SwingParams};
    /// let err = Swing::new(SwingParams { xi: f64::NAN, ..SwingParams::default() }).unwrap_err();
    /// assert_eq!(err.parameter(), Parameter::Xi);
    /// ```
    pub fn parameter(&self) -> Parameter {
        match self {
            SolverError::InvalidParameter { parameter, .. }
            | SolverError::LimitExceeded { parameter, .. } => *parameter,
            SolverError::RangeReversed { max, .. } => *max,
            SolverError::SingleStep { steps, .. } => *steps,
            SolverError::OffTargetLine { .. } => Parameter::LinePosition,
            SolverError::Singular { .. } => Parameter::Delta,
            // The run that failed: backwards towards the start or forwards towards the end.
            SolverError::Integration { t_s, .. } if *t_s < 0.0 => Parameter::StartTime,
            SolverError::Integration { .. } => Parameter::EndTime,
            SolverError::NoFeasibleCell { .. } => Parameter::Search,
            SolverError::Overflow { .. } => Parameter::ClubSpeed,
            SolverError::NotConverged { .. } => Parameter::Recording,
        }
    }

    /// The error in words, each parameter called by `name`.
    ///
    /// # Example
    /// ```
    /// use nearimpact_solver::{Swing, SwingParams};
    /// let err = Swing::new(SwingParams { xi: -1.0, ..SwingParams::default() }).unwrap_err();
    /// let named = err.message(&|p| format!("the swing's {p}"));
    /// assert_eq!(named, "the swing's xi = -1: must be greater than 0");
    /// ```
    pub fn message(&self, name: Names<'_>) -> String {
        match self {
            SolverError::InvalidParameter {
                parameter,
                value,
                reason,
            } => format!("{} = {value}: {reason}", name(*parameter)),
            SolverError::RangeReversed {
                max,
                value,
                min,
                min_value,
            } => format!(
                "{} = {value}: must be at least {} = {min_value}",
                name(*max),
                name(*min)
            ),
            SolverError::SingleStep {
                steps,
                max,
                min_value,
            } => format!(
                "{} = 1: a single step samples one value: give {} = {min_value} (or at least 2 \
                 steps)",
                name(*steps),
                name(*max)
            ),
            SolverError::OffTargetLine { y_m, y_max_m } => {
                format!("y = {y_m} m is off the accessible target line [0, {y_max_m}] m")
            }
            SolverError::Singular { sin_alpha } => format!(
                "the arms are aligned (sin α = {sin_alpha:e}): the impact kinematics are singular"
            ),
            SolverError::LimitExceeded {
                what,
                limit,
                requested,
                ..
            } => format!("{what} = {requested} exceeds the limit of {limit}"),
            SolverError::Overflow { reason } => reason.clone(),
            SolverError::NoFeasibleCell { delta_m, reason } => {
                format!("no feasible cell for delta = {delta_m} m: {reason}")
            }
            SolverError::Integration { t_s, reason } => {
                format!("integration failed at t = {t_s} s: {reason}")
            }
            SolverError::NotConverged {
                evaluations,
                reason,
            } => format!(
                "{}: {reason} (after {evaluations} evaluations)",
                name(Parameter::Recording)
            ),
        }
    }
}

impl fmt::Display for SolverError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message(&own_names))
    }
}

impl std::error::Error for SolverError {}

/// Shorthand for solver results.
pub type Result<T> = std::result::Result<T, SolverError>;

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(parameter: Parameter, value: f64) -> Result<f64> {
    if !value.is_finite() {
        return Err(SolverError::InvalidParameter {
            parameter,
            value,
            reason: "must be a finite number".into(),
        });
    }
    if value <= 0.0 {
        return Err(SolverError::InvalidParameter {
            parameter,
            value,
            reason: "must be greater than 0".into(),
        });
    }
    Ok(value)
}

/// Checks that `value` is finite.
pub(crate) fn finite(parameter: Parameter, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(SolverError::InvalidParameter {
            parameter,
            value,
            reason: "must be a finite number".into(),
        })
    }
}
