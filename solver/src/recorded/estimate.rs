//! The values at impact: an estimator of the club's kinematics at the impact frame, and §8's
//! loads computed from them with their standard errors.
//!
//! The impact frame sits at the **end** of a real recording (it is cut at ball contact, and
//! frames after a contact are left out), where filters and one-sided differences are at their
//! worst. An [`ImpactEstimator`] reads the [`ClubKinematics`] at that frame from the raw
//! (gap-filled, projected, unfiltered) paths around it, with their covariance;
//! [`values_at_impact`] turns them into `F`, `Mα`, `Kα`, `Tα`, speed and path radius by §8
//! and propagates the covariance to one standard error for each (the delta method).
//!
//! The estimator here is model-free: [`LocalPolynomial`]. The model-based one, the
//! constant-couple pendulum fitted to the frames around impact, is
//! [`super::PendulumEstimator`] (the default of [`super::analyze`] with a hub); any other
//! plugs in through the same trait ([`super::analyze_with`]).

use super::club::{club_loads, unwrapped_angles, ClubKinematics, ClubLoads};
use super::error::RecordingError;
use super::poly::PolyDesign;
use crate::error::Parameter;
use crate::model::Model;

/// Whether values rest on the recording alone or also on the model's equations of motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case")
)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub enum Basis {
    /// From the recorded positions and rigid-body mechanics alone.
    ModelFree,
    /// Also from the model's equations of motion (e.g. a constant-couple fit).
    ModelBased,
}

impl Basis {
    /// The API's name: `model_free` or `model_based`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Basis::ModelFree => "model_free",
            Basis::ModelBased => "model_based",
        }
    }
}

/// What an estimator is given: the recording's usable frames in the model's in-plane
/// coordinates (hub at impact at the origin, `y` along the head's velocity at impact), gaps
/// filled, not filtered, and ending at a contact if there was one.
#[derive(Debug, Clone, Copy)]
pub struct EstimatorInput<'a> {
    /// Frame times, s, evenly spaced.
    pub t_s: &'a [f64],
    /// The mean frame interval, s.
    pub dt_s: f64,
    /// Grip per frame, m.
    pub grip_m: &'a [[f64; 2]],
    /// Head per frame, m.
    pub head_m: &'a [[f64; 2]],
    /// Hub per frame (constant for a fixed hub), m; `None` without a hub.
    pub hub_m: Option<&'a [[f64; 2]]>,
    /// Where the hub is itself an estimate (the centre of the hands' circle, `hub_m`
    /// constant), not a marker's track: what is known of it beside the motion. The pendulum
    /// fit then refines it from the motion, its position and velocity free beside the
    /// fit's unknowns under this prior, and carries its error into the values.
    pub hub_prior: Option<HubPrior>,
    /// The impact frame, an index into the slices.
    pub impact_index: usize,
    /// Where the impact lies after the impact frame, s, at least 0 and less than the interval
    /// to the next frame (`0` at the frame): an estimator gives its values and their errors
    /// at `t_s[impact_index] + impact_offset_s` (a ball contact between two frames).
    pub impact_offset_s: f64,
    /// The club's (and the arm's) inertial parameters; the lengths come from the recording.
    pub model: &'a Model,
}

/// What is known of an estimated hub beside the motion the pendulum fit refines it from: it
/// is the centre of the grip's circle over the frames of the fit's window before impact
/// (about its own track, so that a drifting hub is the centre of the hands' path less its
/// drift), and its velocity is 0 with a standard deviation of
/// [`HubPrior::velocity_sd_m_s`] in each coordinate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HubPrior {
    /// The velocity's standard deviation in each coordinate, m/s.
    pub velocity_sd_m_s: f64,
}

/// The order of the variables in [`ClubEstimate::covariance`]:
/// `[Gx, Ġx, G̈x, Gy, Ġy, G̈y, φ, φ̇, φ̈]`.
pub const COVARIANCE_ORDER: [&str; 9] = [
    "grip_x_m",
    "grip_vx_m_s",
    "grip_ax_m_s2",
    "grip_y_m",
    "grip_vy_m_s",
    "grip_ay_m_s2",
    "phi_rad",
    "phi_dot_rad_s",
    "phi_ddot_rad_s2",
];

/// An estimator's answer: the kinematics at the impact frame and their covariance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClubEstimate {
    /// The kinematics at impact.
    pub kinematics: ClubKinematics,
    /// Their covariance from the recording's noise, in the order of [`COVARIANCE_ORDER`]
    /// (the club length is taken as exact: it enters only the head's speed and path).
    pub covariance: [[f64; 9]; 9],
    /// First frame used (index into the input's slices).
    pub first_frame: usize,
    /// Last frame used.
    pub last_frame: usize,
    /// RMS of the fit's residuals per coordinate, m (the noise the errors are built on).
    pub residual_rms_m: f64,
}

/// An estimator of the club's kinematics at impact. `Sync`: the analysis may run it
/// on another thread ([`super::analyze_alongside`]).
pub trait ImpactEstimator: Sync {
    /// A short name for the report, e.g. `local_polynomial`.
    fn name(&self) -> &'static str;
    /// Whether it uses the model's equations of motion.
    fn basis(&self) -> Basis;
    /// The kinematics at impact: at `input.impact_index`, `input.impact_offset_s` after it.
    ///
    /// # Errors
    /// Whatever makes the estimate impossible, as a [`RecordingError`] naming the input.
    fn estimate(&self, input: &EstimatorInput<'_>) -> Result<ClubEstimate, RecordingError>;
}

/// A least-squares polynomial in time, fitted to the frames around impact — to the grip's two
/// coordinates and to the shaft angle `φ` of `H − G`, unwrapped (or, with
/// [`ShaftFit::Cartesian`], to the head's coordinates) — and differentiated at the impact
/// frame. Model-free: it assumes only a rigid club and smooth motion.
///
/// **Window.** Up to `span_s` either side of impact where frames exist; after a contact none
/// do, so a recording cut at impact gets a one-sided window of up to `one_sided_span_s`. A
/// window is widened to `degree + 1 +` [`MIN_RESIDUAL_DOF`] frames when it holds fewer and the
/// recording has them; fewer than `degree + 3` is an error.
///
/// **Span.** With `adaptive` (the default) the span is chosen from the data by the
/// intersection of confidence intervals (Goldenshluger & Nemirovski 1997; Katkovnik 1999):
/// the fit is made over the spans [`ADAPTIVE_SPAN_FRACTIONS`] of the longest, shortest
/// first, and the longest span is kept whose intervals `value ± ADAPTIVE_KAPPA · SE` of
/// `|F|`, `Mα` and `Kα` still overlap those of every shorter span. Short spans have little
/// bias and much noise, long ones the reverse; the first span whose estimate leaves the
/// others' intervals is where bias has begun to show. Noise-free data keep a short span
/// (the residuals, and so the intervals, are tiny), noisy data a long one. What the estimate
/// changed from the span before the chosen one is added to its covariance as a bias term
/// (`C + δδᵀ`), so that the standard errors own up to the bias the search let through.
///
/// **Errors.** The noise is the residuals' covariance over the fitted series (grip x, grip y
/// and `φ`, or the head's x and y), and the coefficients' covariance is that times
/// `(XᵀX)⁻¹`, as for any linear least-squares fit with white noise; the residuals of a
/// window too long for the motion grow with the misfit, which widens the errors with the
/// bias. Noise that the recording system has already filtered is not white, and the errors
/// are then too small.
///
/// The defaults come from the accuracy study (`docs/recorded-accuracy.md`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalPolynomial {
    /// What is fitted for the shaft (default: [`ShaftFit::Angle`]).
    pub shaft: ShaftFit,
    /// Degree with frames on both sides of impact (default: `6`).
    pub degree: usize,
    /// Half-width of the window with frames on both sides, s (default: `0.03`).
    pub span_s: f64,
    /// Degree when the window ends at impact (default: `6`).
    pub one_sided_degree: usize,
    /// Length of the window when it ends at impact, s (default: `0.1`).
    pub one_sided_span_s: f64,
    /// Choose the span from the data, up to the spans above (default: `true`).
    pub adaptive: bool,
}

/// Fewest residual degrees of freedom a [`LocalPolynomial`] window is widened to, where the
/// recording allows: `8` (with 2 the noise estimate is off by a factor of 2 one time in 5).
pub const MIN_RESIDUAL_DOF: usize = 8;

/// The candidate spans of an adaptive [`LocalPolynomial`], as fractions of its longest.
pub const ADAPTIVE_SPAN_FRACTIONS: [f64; 6] = [0.15, 0.22, 0.33, 0.5, 0.7, 1.0];
/// The half-width of the confidence intervals an adaptive [`LocalPolynomial`] intersects, in
/// standard errors: `3` (at 2 noise stops the search too early; at 4 and above bias slips
/// through on the model's more violent swings; the accuracy study).
pub const ADAPTIVE_KAPPA: f64 = 3.0;

/// What a [`LocalPolynomial`] fits for the shaft's motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShaftFit {
    /// The shaft angle `φ(t)` of `H − G`, unwrapped.
    Angle,
    /// The head's coordinates `H(t)`, and `φ`, `φ̇`, `φ̈` from `H − G` and its derivatives.
    Cartesian,
}

/// Lowest and highest degree a [`LocalPolynomial`] may have.
pub const POLYNOMIAL_DEGREES: std::ops::RangeInclusive<usize> = 2..=6;
/// Longest span a [`LocalPolynomial`] may have, s: `0.5`.
pub const MAX_SPAN_S: f64 = 0.5;

impl Default for LocalPolynomial {
    fn default() -> Self {
        LocalPolynomial {
            shaft: ShaftFit::Angle,
            degree: 6,
            span_s: 0.03,
            one_sided_degree: 6,
            one_sided_span_s: 0.1,
            adaptive: true,
        }
    }
}

impl LocalPolynomial {
    /// Checks the degrees and spans.
    ///
    /// # Errors
    /// [`RecordingError::InvalidOption`] naming `estimator.degree`, `estimator.span_s`,
    /// `estimator.one_sided_degree` or `estimator.one_sided_span_s` when a degree is outside
    /// [`POLYNOMIAL_DEGREES`] or a span is not in `(0, MAX_SPAN_S]`.
    pub fn check(&self) -> Result<(), RecordingError> {
        for (parameter, d) in [
            (Parameter::EstimatorDegree, self.degree),
            (Parameter::EstimatorOneSidedDegree, self.one_sided_degree),
        ] {
            if !POLYNOMIAL_DEGREES.contains(&d) {
                return Err(RecordingError::InvalidOption {
                    parameter,
                    value: d as f64,
                    reason: format!(
                        "must be from {} to {}",
                        POLYNOMIAL_DEGREES.start(),
                        POLYNOMIAL_DEGREES.end()
                    ),
                });
            }
        }
        for (parameter, s) in [
            (Parameter::EstimatorSpan, self.span_s),
            (Parameter::EstimatorOneSidedSpan, self.one_sided_span_s),
        ] {
            if !(s > 0.0 && s <= MAX_SPAN_S) {
                return Err(RecordingError::InvalidOption {
                    parameter,
                    value: s,
                    reason: format!("must be greater than 0 and at most {MAX_SPAN_S} s"),
                });
            }
        }
        Ok(())
    }

    /// The degree and the longest span for a window around `impact` among `n` frames.
    fn degree_and_span(&self, n: usize, impact: usize) -> (usize, f64) {
        if impact + 1 < n {
            (self.degree, self.span_s)
        } else {
            (self.one_sided_degree, self.one_sided_span_s)
        }
    }

    /// The frames `[first, last]` within `span` of `impact` among `n` frames spaced `dt_s`
    /// (both sides where frames exist), widened to `degree + 1 +` [`MIN_RESIDUAL_DOF`] frames
    /// where there are more.
    pub(crate) fn window(
        n: usize,
        impact: usize,
        dt_s: f64,
        (degree, span): (usize, f64),
    ) -> (usize, usize) {
        let two_sided = impact + 1 < n;
        // Frames within the span (with a little slack for rounding of the times).
        let reach = (span / dt_s * (1.0 + 1e-9)).floor() as usize;
        let mut first = impact.saturating_sub(reach);
        let mut last = if two_sided {
            (impact + reach).min(n - 1)
        } else {
            impact
        };
        // Widen to degree + 1 + MIN_RESIDUAL_DOF frames, so that the noise is measured on
        // enough residuals: on both sides in turn, or backwards only.
        let needed = degree + 1 + MIN_RESIDUAL_DOF;
        if two_sided {
            while last - first + 1 < needed && (first > 0 || last + 1 < n) {
                first = first.saturating_sub(1);
                if last - first + 1 < needed && last + 1 < n {
                    last += 1;
                }
            }
        } else {
            first = first.min(impact.saturating_sub(needed - 1));
        }
        (first, last)
    }
}

impl ImpactEstimator for LocalPolynomial {
    fn name(&self) -> &'static str {
        "local_polynomial"
    }

    fn basis(&self) -> Basis {
        Basis::ModelFree
    }

    fn estimate(&self, input: &EstimatorInput<'_>) -> Result<ClubEstimate, RecordingError> {
        let n = input.t_s.len();
        let i0 = input.impact_index;
        let (degree, span) = self.degree_and_span(n, i0);
        if !self.adaptive {
            let (first, last) = Self::window(n, i0, input.dt_s, (degree, span));
            return self.fit_window(input, degree, (first, last));
        }
        // Intersection of confidence intervals over the candidate spans, shortest first.
        let mut windows: Vec<(usize, usize)> = ADAPTIVE_SPAN_FRACTIONS
            .iter()
            .map(|f| Self::window(n, i0, input.dt_s, (degree, f * span)))
            .collect();
        windows.dedup();
        let mut chosen: Option<ClubEstimate> = None;
        let mut previous: Option<ClubEstimate> = None;
        let mut failure = None;
        let mut bounds = [(f64::NEG_INFINITY, f64::INFINITY); 3];
        for w in windows {
            // A short window may hold too few frames where a longer one does not.
            let est = match self.fit_window(input, degree, w) {
                Ok(e) => e,
                Err(e) => {
                    failure = Some(e);
                    continue;
                }
            };
            let (loads, se) = values_at_impact(&est, input.model, [0.0, 0.0]);
            let values = [
                (loads.force_magnitude_n, se.force_n),
                (loads.moment_of_force_n_m, se.moment_of_force_n_m),
                (loads.k_alpha_n_m, se.k_alpha_n_m),
            ];
            let mut next = bounds;
            for (b, (v, e)) in next.iter_mut().zip(values) {
                *b = (
                    b.0.max(v - ADAPTIVE_KAPPA * e),
                    b.1.min(v + ADAPTIVE_KAPPA * e),
                );
            }
            if chosen.is_some() && next.iter().any(|(lo, hi)| lo > hi) {
                break;
            }
            bounds = next;
            previous = chosen.replace(est);
        }
        let Some(mut est) = chosen else {
            return Err(failure.unwrap_or_else(|| RecordingError::Degenerate {
                parameter: Parameter::Recording,
                reason: "no window around impact could be fitted".into(),
            }));
        };
        // The bias the chosen span may carry: what changed from the span before it, added to
        // the covariance as one more (systematic) term.
        if let Some(p) = previous {
            let (a, b) = (to_vector(&est.kinematics), to_vector(&p.kinematics));
            let d: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x - y).collect();
            for (i, row) in est.covariance.iter_mut().enumerate() {
                for (j, v) in row.iter_mut().enumerate() {
                    *v += d[i] * d[j];
                }
            }
        }
        Ok(est)
    }
}

impl LocalPolynomial {
    /// The fit over the frames `first..=last`.
    fn fit_window(
        &self,
        input: &EstimatorInput<'_>,
        degree: usize,
        (first, last): (usize, usize),
    ) -> Result<ClubEstimate, RecordingError> {
        let i0 = input.impact_index;
        let frames = last - first + 1;
        if frames < degree + 3 {
            return Err(RecordingError::TooFewFrames {
                parameter: Parameter::Recording,
                frames,
                needed: degree + 3,
                reason: format!(
                    "the degree-{degree} polynomial at impact needs this many frames up to the \
                     impact (or the contact)"
                ),
            });
        }
        let t0 = input.t_s[i0] + input.impact_offset_s;
        let offsets: Vec<f64> = input.t_s[first..=last].iter().map(|t| t - t0).collect();
        let design =
            PolyDesign::new(&offsets, degree).ok_or_else(|| RecordingError::Degenerate {
                parameter: Parameter::Times,
                reason: "the frames around impact do not determine the polynomial".into(),
            })?;
        let grip = &input.grip_m[first..=last];
        let head = &input.head_m[first..=last];
        let shaft: Vec<[f64; 2]> = grip
            .iter()
            .zip(head)
            .map(|(g, h)| [h[0] - g[0], h[1] - g[1]])
            .collect();
        let club_length_m = shaft.iter().map(|s| s[0].hypot(s[1])).sum::<f64>() / frames as f64;
        let mut series: Vec<Vec<f64>> = vec![
            grip.iter().map(|g| g[0]).collect(),
            grip.iter().map(|g| g[1]).collect(),
        ];
        match self.shaft {
            ShaftFit::Angle => series.push(unwrapped_angles(&shaft, i0 - first)),
            ShaftFit::Cartesian => {
                series.push(head.iter().map(|h| h[0]).collect());
                series.push(head.iter().map(|h| h[1]).collect());
            }
        }
        let fits: Vec<_> = series.iter().map(|y| design.fit(y)).collect();
        // Value, rate and acceleration of each series, one after the other.
        let values: Vec<f64> = fits
            .iter()
            .flat_map(|(c, _)| design.derivatives_at_origin(c))
            .collect();
        // The noise: the residuals' covariance over the series, times the design's.
        let dof = (frames - design.terms()) as f64;
        let unit = design.derivative_covariance();
        let s = series.len();
        let mut cov = vec![vec![0.0; 3 * s]; 3 * s];
        for a in 0..s {
            for b in 0..s {
                let sigma_ab = fits[a].1.dot(&fits[b].1) / dof;
                for j in 0..3 {
                    for k in 0..3 {
                        cov[3 * a + j][3 * b + k] = sigma_ab * unit[j][k];
                    }
                }
            }
        }
        let noise_m2 = |a: usize| fits[a].1.norm_squared() / dof;
        let (vector, covariance, residual_rms_m) = match self.shaft {
            ShaftFit::Angle => {
                let mut v = [0.0; 9];
                v.copy_from_slice(&values);
                let mut c9 = [[0.0; 9]; 9];
                for (row, src) in c9.iter_mut().zip(&cov) {
                    row.copy_from_slice(src);
                }
                let rms = ((noise_m2(0) + noise_m2(1) + noise_m2(2) * club_length_m.powi(2)) / 3.0)
                    .sqrt();
                (v, c9, rms)
            }
            ShaftFit::Cartesian => {
                let mut v12 = [0.0; 12];
                v12.copy_from_slice(&values);
                let (v, c9) = propagate(&shaft_angle_from_head, &v12, &cov);
                let rms = ((noise_m2(0) + noise_m2(1) + noise_m2(2) + noise_m2(3)) / 4.0).sqrt();
                (v, c9, rms)
            }
        };
        Ok(ClubEstimate {
            kinematics: from_vector(&vector, club_length_m),
            covariance,
            first_frame: first,
            last_frame: last,
            residual_rms_m,
        })
    }
}

/// The kinematics vector of [`COVARIANCE_ORDER`] from the grip's and the head's values,
/// rates and accelerations `[Gx, Ġx, G̈x, Gy, Ġy, G̈y, Hx, Ḣx, Ḧx, Hy, Ḣy, Ḧy]`: with
/// `d = H − G`, `φ = atan2(d)`, `φ̇ = (d × ḋ) / |d|²`,
/// `φ̈ = (d × d̈) / |d|² − 2 (d · ḋ)(d × ḋ) / |d|⁴`.
fn shaft_angle_from_head(v: &[f64; 12]) -> [f64; 9] {
    let d = [v[6] - v[0], v[9] - v[3]];
    let dd = [v[7] - v[1], v[10] - v[4]];
    let ddd = [v[8] - v[2], v[11] - v[5]];
    let l2 = d[0] * d[0] + d[1] * d[1];
    let cross = |a: [f64; 2], b: [f64; 2]| a[0] * b[1] - a[1] * b[0];
    let dot = d[0] * dd[0] + d[1] * dd[1];
    let w = cross(d, dd) / l2;
    [
        v[0],
        v[1],
        v[2],
        v[3],
        v[4],
        v[5],
        d[1].atan2(d[0]),
        w,
        cross(d, ddd) / l2 - 2.0 * dot * w / l2,
    ]
}

/// `f(x)` and its covariance `J C Jᵀ`, with the Jacobian `J` by central differences (steps of
/// a thousandth of each input's standard error; inputs known exactly do not vary).
fn propagate<const N: usize, const M: usize>(
    f: &dyn Fn(&[f64; N]) -> [f64; M],
    x: &[f64; N],
    cov: &[Vec<f64>],
) -> ([f64; M], [[f64; M]; M]) {
    let y = f(x);
    let mut jac = [[0.0; N]; M];
    for i in 0..N {
        let sd = cov[i][i].max(0.0).sqrt();
        if !(sd > 0.0 && sd.is_finite()) {
            continue;
        }
        let h = 1e-3 * sd;
        let (mut up, mut down) = (*x, *x);
        up[i] += h;
        down[i] -= h;
        let (fu, fd) = (f(&up), f(&down));
        for (row, (a, b)) in jac.iter_mut().zip(fu.iter().zip(&fd)) {
            row[i] = (a - b) / (2.0 * h);
        }
    }
    let mut out = [[0.0; M]; M];
    for (p, out_row) in out.iter_mut().enumerate() {
        for (q, v) in out_row.iter_mut().enumerate() {
            let mut sum = 0.0;
            for i in 0..N {
                if jac[p][i] == 0.0 {
                    continue;
                }
                for j in 0..N {
                    sum += jac[p][i] * cov[i][j] * jac[q][j];
                }
            }
            *v = sum;
        }
    }
    (y, out)
}

/// One standard error of the values at impact, from the recording's noise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Uncertainty {
    /// Of `|F|`, N.
    pub force_n: f64,
    /// Of `Mα`, N m.
    pub moment_of_force_n_m: f64,
    /// Of `Kα`, N m.
    pub k_alpha_n_m: f64,
    /// Of `Tα`, N m.
    pub club_torque_n_m: f64,
    /// Of the head speed, m/s.
    pub club_speed_m_s: f64,
}

/// The kinematics as the vector of [`COVARIANCE_ORDER`].
pub(crate) fn to_vector(k: &ClubKinematics) -> [f64; 9] {
    [
        k.grip_m[0],
        k.grip_velocity_m_s[0],
        k.grip_acceleration_m_s2[0],
        k.grip_m[1],
        k.grip_velocity_m_s[1],
        k.grip_acceleration_m_s2[1],
        k.phi_rad,
        k.phi_dot_rad_s,
        k.phi_ddot_rad_s2,
    ]
}

fn from_vector(v: &[f64; 9], club_length_m: f64) -> ClubKinematics {
    ClubKinematics {
        grip_m: [v[0], v[3]],
        grip_velocity_m_s: [v[1], v[4]],
        grip_acceleration_m_s2: [v[2], v[5]],
        phi_rad: v[6],
        phi_dot_rad_s: v[7],
        phi_ddot_rad_s2: v[8],
        club_length_m,
    }
}

/// The five values that get a standard error, in the order of [`Uncertainty`].
fn uncertain_values(l: &ClubLoads) -> [f64; 5] {
    [
        l.force_magnitude_n,
        l.moment_of_force_n_m,
        l.k_alpha_n_m,
        l.club_torque_n_m,
        l.head_speed_m_s,
    ]
}

/// §8's loads at impact from an estimate, and their standard errors by the delta method: the
/// Jacobian of the loads with respect to the nine kinematic variables (central differences,
/// steps of a thousandth of each variable's own standard error) sandwiching the covariance.
///
/// # Example
/// ```
/// use nearimpact_solver::recorded::{values_at_impact, ClubEstimate, ClubKinematics};
/// use nearimpact_solver::Model;
/// let mut covariance = [[0.0; 9]; 9];
/// covariance[8][8] = 4.0; // φ̈ known to ±2 rad/s²
/// let est = ClubEstimate {
///     kinematics: ClubKinematics { phi_dot_rad_s: 40.0, phi_ddot_rad_s2: 500.0, club_length_m: 1.092,
///                                  ..ClubKinematics::default() },
///     covariance, first_frame: 0, last_frame: 20, residual_rms_m: 1e-4,
/// };
/// let (loads, se) = values_at_impact(&est, &Model::paper(), [0.0, 0.0]);
/// // Kα = B φ̈ + M2 ⟨R2⟩ (u × G̈): its error is B times φ̈'s.
/// assert!((se.k_alpha_n_m - 2.0 * Model::paper().b_kg_m2()).abs() < 1e-6);
/// assert!((se.club_torque_n_m - 2.0 * 0.071).abs() < 1e-9);
/// # let _ = loads;
/// ```
pub fn values_at_impact(
    est: &ClubEstimate,
    model: &Model,
    gravity_m_s2: [f64; 2],
) -> (ClubLoads, Uncertainty) {
    let k = est.kinematics;
    let loads = club_loads(&k, model, gravity_m_s2);
    let cov: Vec<Vec<f64>> = est.covariance.iter().map(|r| r.to_vec()).collect();
    let values = |v: &[f64; 9]| {
        uncertain_values(&club_loads(
            &from_vector(v, k.club_length_m),
            model,
            gravity_m_s2,
        ))
    };
    let (_, var) = propagate(&values, &to_vector(&k), &cov);
    let se = |i: usize| var[i][i].max(0.0).sqrt();
    (
        loads,
        Uncertainty {
            force_n: se(0),
            moment_of_force_n_m: se(1),
            k_alpha_n_m: se(2),
            club_torque_n_m: se(3),
            club_speed_m_s: se(4),
        },
    )
}
