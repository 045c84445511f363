//! The state of the club at impact (model.md §2–4): kinematics, couples, force, torques.

use crate::dynamics::{club_force, couples_for, moment_of_force_n_m, AngularMotion};
use crate::error::Parameter;
use crate::error::{finite, positive, Result, SolverError};
use crate::geometry::{Geometry, Pose};
use crate::model::Model;

/// Where the head is on the target line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LinePosition {
    /// Distance `y` along the line from its start, m.
    Metres(f64),
    /// `y / y_max`, 0 at the start of the accessible line and 1 at its end.
    Fraction(f64),
}

/// The swing at impact, as a caller states it.
///
/// # Example
/// ```
/// use nearimpact_solver::{LinePosition, Swing, SwingParams};
/// let s = Swing::new(SwingParams { xi: 1.2, ..SwingParams::default() }).unwrap();
/// assert_eq!(s.params().position, LinePosition::Fraction(0.5));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwingParams {
    /// `v`, club-head speed at impact, m/s (default: `44.704`, 100 mph).
    pub club_speed_m_s: f64,
    /// `δ`, how far inside full extension the target line lies, m (default: `0.0784`).
    pub delta_m: f64,
    /// `ξ = R_c / x_L`, the path's radius of curvature in units of the hub-to-line distance;
    /// 1 is a circle about the hub (default: `1.0`).
    pub xi: f64,
    /// Where the head meets the ball (default: `Fraction(0.5)`).
    pub position: LinePosition,
}

impl Default for SwingParams {
    /// The paper's section VII case: 100 mph, `δ = 7.84 cm`, `ξ = 1`, `y = 0.5 y_max`.
    fn default() -> Self {
        SwingParams {
            club_speed_m_s: 44.704,
            delta_m: 0.0784,
            xi: 1.0,
            position: LinePosition::Fraction(0.5),
        }
    }
}

/// A validated swing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Swing {
    p: SwingParams,
}

impl Swing {
    /// Validates a swing on its own terms (the model-dependent checks happen in [`impact`]).
    ///
    /// # Errors
    /// [`SolverError::InvalidParameter`] naming `club_speed_m_s`, `delta_m`, `xi`, `y_m` or
    /// `y_frac` when a value is NaN or infinite, a speed, `δ` or `ξ` is not positive,
    /// `y_m < 0`, or `y_frac` is outside `[0, 1]`.
    ///
    /// # Example
    /// ```
    /// use nearimpact_solver::{Parameter, Swing, SwingParams};
    /// let err = Swing::new(SwingParams { xi: -1.0, ..SwingParams::default() }).unwrap_err();
    /// assert_eq!(err.parameter(), Parameter::Xi);
    /// ```
    pub fn new(p: SwingParams) -> Result<Swing> {
        positive(Parameter::ClubSpeed, p.club_speed_m_s)?;
        positive(Parameter::Delta, p.delta_m)?;
        positive(Parameter::Xi, p.xi)?;
        match p.position {
            LinePosition::Metres(y) => {
                if finite(Parameter::LinePosition, y)? < 0.0 {
                    return Err(SolverError::InvalidParameter {
                        parameter: Parameter::LinePosition,
                        value: y,
                        reason: "must be 0 or greater: the accessible line starts at y = 0".into(),
                    });
                }
            }
            LinePosition::Fraction(f) => {
                if !(0.0..=1.0).contains(&finite(Parameter::LineFraction, f)?) {
                    return Err(SolverError::InvalidParameter {
                        parameter: Parameter::LineFraction,
                        value: f,
                        reason: "must be between 0 and 1 (y / y_max)".into(),
                    });
                }
            }
        }
        Ok(Swing { p })
    }

    /// The parameters this swing was built from.
    pub fn params(&self) -> &SwingParams {
        &self.p
    }
}

/// Everything the model says about the club at impact: one flat record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpactState {
    /// `v`, club-head speed, m/s.
    pub club_speed_m_s: f64,
    /// `δ`, m.
    pub delta_m: f64,
    /// `ξ`, dimensionless.
    pub xi: f64,
    /// `y`, head position along the target line, m.
    pub y_m: f64,
    /// `y / y_max`.
    pub y_frac: f64,
    /// `y_max`, end of the accessible line, m.
    pub y_max_m: f64,
    /// `x_L`, hub to target line, m.
    pub hub_to_line_m: f64,
    /// `R_c = ξ x_L`, radius of curvature of the head's path, m.
    pub radius_of_curvature_m: f64,
    /// `θ`, proximal arm angle from the x axis, rad.
    pub theta_rad: f64,
    /// `φ`, club angle from the x axis, rad.
    pub phi_rad: f64,
    /// `α = θ − φ`, release angle, rad.
    pub alpha_rad: f64,
    /// `θ̇`, rad/s.
    pub theta_dot_rad_s: f64,
    /// `φ̇`, rad/s.
    pub phi_dot_rad_s: f64,
    /// `θ̈`, rad/s².
    pub theta_ddot_rad_s2: f64,
    /// `φ̈`, rad/s².
    pub phi_ddot_rad_s2: f64,
    /// `Kθ`, couple at the hub, N m.
    pub k_theta_n_m: f64,
    /// `Kα`, couple at the hands, N m.
    pub k_alpha_n_m: f64,
    /// `F_x`, force on the club at the hands, N.
    pub force_x_n: f64,
    /// `F_y`, N.
    pub force_y_n: f64,
    /// `|F|`, N.
    pub force_n: f64,
    /// `Mα`, moment of the force about the club's centre of mass, N m.
    pub moment_of_force_n_m: f64,
    /// `Tα = I2,cm φ̈`, the club's total torque about its centre of mass, N m.
    pub club_torque_n_m: f64,
    /// `−C cos α θ̈`, the Euler torque in the hands' frame (eq. 51), N m.
    pub euler_torque_n_m: f64,
    /// `C sin α θ̇²`, the centrifugal torque in the hands' frame (eq. 51), N m.
    pub centrifugal_torque_n_m: f64,
    /// `−Is (φ̈ − θ̈)`, the face-squaring torque of section IX.C (0 when `Is = 0`), N m.
    pub squaring_torque_n_m: f64,
    /// Hands (the hinge), x, m.
    pub hands_x_m: f64,
    /// Hands, y, m.
    pub hands_y_m: f64,
    /// Club head, x, m (equals `hub_to_line_m`).
    pub head_x_m: f64,
    /// Club head, y, m (equals `y_m`).
    pub head_y_m: f64,
    /// Club centre of mass, x, m.
    pub cm_x_m: f64,
    /// Club centre of mass, y, m.
    pub cm_y_m: f64,
    /// `θ̈ ≤ 0` and `φ̈ ≥ 0`: the arms slow while the club speeds up, as golfers can do.
    pub realizable: bool,
}

/// Relative tolerance on the realizable test, so that `θ̈ = 0` at `y = 0` computed as
/// `±1e-13` does not flip the flag: `θ̈ ≤ ε v² / R1` and `φ̈ ≥ −ε v² / R2`. The fit's fast
/// per-cell test uses the same constant.
pub(crate) const REALIZABLE_TOL: f64 = 1e-9;

/// The impact state of `swing` under `model`.
///
/// # Errors
/// * [`SolverError::InvalidParameter`] on `delta_m` when `δ ≥ 2 R1` or the line is out of reach;
/// * [`SolverError::OffTargetLine`] when `y_m > y_max`;
/// * [`SolverError::Singular`] when `sin α ≈ 0`;
/// * [`SolverError::Overflow`] when the inputs are so extreme that a result is not finite.
///
/// # Example
/// ```
/// use nearimpact_solver::{impact, Model, Swing, SwingParams};
/// let s = impact(&Model::paper(), &Swing::new(SwingParams::default()).unwrap()).unwrap();
/// assert!((s.k_alpha_n_m + 43.39).abs() < 0.01); // the paper's section VII value
/// ```
pub fn impact(model: &Model, swing: &Swing) -> Result<ImpactState> {
    let p = swing.params();
    let geometry = Geometry::new(model, p.delta_m)?;
    let y_m = match p.position {
        LinePosition::Metres(y) => y,
        LinePosition::Fraction(f) => f * geometry.y_max_m(),
    };
    let pose = geometry.pose(y_m)?;
    let state = impact_at(model, &geometry, &pose, p.club_speed_m_s, p.xi);
    // The inputs are finite, but extreme ones (v = 1e200 m/s, ξ = 1e-300) overflow. Every
    // output is a finite combination of these, so one sum catches any infinity or NaN.
    let check = state.k_theta_n_m
        + state.k_alpha_n_m
        + state.force_x_n
        + state.force_y_n
        + state.force_n
        + state.moment_of_force_n_m
        + state.centrifugal_torque_n_m
        + state.euler_torque_n_m
        + state.squaring_torque_n_m;
    if !check.is_finite() {
        return Err(SolverError::Overflow {
            reason: format!(
                "the impact state overflows for club_speed_m_s = {}, xi = {}: \
                 use physical values",
                p.club_speed_m_s, p.xi
            ),
        });
    }
    Ok(state)
}

/// The kinematics at impact (§2) for a head moving at `v` along the line on a path of
/// curvature radius `ξ x_L`: `ẋ = 0`, `ẏ = v`, `ÿ = 0`, `ẍ = −v² / (ξ x_L)`.
///
/// This is the closed-form core of [`impact`], for callers that evaluate many speeds or
/// curvatures at one pose: no trigonometric function is called. `(v, xi)` must be finite and
/// positive (as [`Swing::new`] ensures); the result is then finite unless the inputs are
/// extreme enough to overflow, which [`impact`] reports as an error.
///
/// # Example
/// ```
/// use nearimpact_solver::{impact_kinematics, Geometry, Model};
/// let model = Model::paper();
/// let g = Geometry::new(&model, 0.0784).unwrap();
/// let m = impact_kinematics(&model, &g, &g.pose(0.0).unwrap(), (44.704, 1.0));
/// // y = 0, ξ = 1: a rigid rotation about the hub at v / x_L.
/// assert!((m.theta_dot_rad_s - 44.704 / g.hub_to_line_m()).abs() < 1e-9);
/// ```
pub fn impact_kinematics(
    model: &Model,
    geometry: &Geometry,
    pose: &Pose,
    (v, xi): (f64, f64),
) -> AngularMotion {
    let r1 = model.params().arm_length_m;
    let r2 = model.params().club_length_m;
    let inv_sin = 1.0 / pose.sin_alpha;
    // eq. 15: R1 θ̇ = −v sin φ / sin α, R2 φ̇ = v sin θ / sin α
    let r1_td = -v * pose.sin_phi * inv_sin;
    let r2_pd = v * pose.sin_theta * inv_sin;
    let td = r1_td / r1;
    let pd = r2_pd / r2;
    let x_ddot = -v * v / (xi * geometry.hub_to_line_m());
    let c1 = r1 * td * td; // R1 θ̇²
    let c2 = r2 * pd * pd; // R2 φ̇²
                           // §2 accelerations, with ÿ = 0
    let r1_tdd = (-pose.cos_phi * x_ddot - pose.cos_alpha * c1 - c2) * inv_sin;
    let r2_pdd = (pose.cos_theta * x_ddot + c1 + pose.cos_alpha * c2) * inv_sin;
    AngularMotion {
        theta_dot_rad_s: td,
        phi_dot_rad_s: pd,
        theta_ddot_rad_s2: r1_tdd / r1,
        phi_ddot_rad_s2: r2_pdd / r2,
    }
}

/// The impact state at a pose already found, for callers that evaluate many speeds or
/// curvatures at one point of the line (the fit).
pub(crate) fn impact_at(
    model: &Model,
    geometry: &Geometry,
    pose: &Pose,
    club_speed_m_s: f64,
    xi: f64,
) -> ImpactState {
    let p = model.params();
    let m = impact_kinematics(model, geometry, pose, (club_speed_m_s, xi));
    let k = couples_for(model, pose, &m);
    let f = club_force(model, pose, &m);
    let moment = moment_of_force_n_m(model, (pose.sin_phi, pose.cos_phi), &f);
    let c = model.c_kg_m2();
    let (r1, r2, cm) = (p.arm_length_m, p.club_length_m, p.club_cm_distance_m);
    let hands = (r1 * pose.cos_theta, r1 * pose.sin_theta);
    let v2 = club_speed_m_s * club_speed_m_s;
    let y_max = geometry.y_max_m();
    let theta = pose.theta_rad();
    let phi = pose.phi_rad();
    ImpactState {
        club_speed_m_s,
        delta_m: geometry.delta_m(),
        xi,
        y_m: pose.y_m,
        y_frac: if y_max > 0.0 { pose.y_m / y_max } else { 0.0 },
        y_max_m: y_max,
        hub_to_line_m: geometry.hub_to_line_m(),
        radius_of_curvature_m: xi * geometry.hub_to_line_m(),
        theta_rad: theta,
        phi_rad: phi,
        alpha_rad: theta - phi,
        theta_dot_rad_s: m.theta_dot_rad_s,
        phi_dot_rad_s: m.phi_dot_rad_s,
        theta_ddot_rad_s2: m.theta_ddot_rad_s2,
        phi_ddot_rad_s2: m.phi_ddot_rad_s2,
        k_theta_n_m: k.k_theta_n_m,
        k_alpha_n_m: k.k_alpha_n_m,
        force_x_n: f.x_n,
        force_y_n: f.y_n,
        force_n: f.magnitude_n(),
        moment_of_force_n_m: moment,
        club_torque_n_m: p.club_inertia_cm_kg_m2 * m.phi_ddot_rad_s2,
        // eq. 51
        euler_torque_n_m: -c * pose.cos_alpha * m.theta_ddot_rad_s2,
        centrifugal_torque_n_m: c * pose.sin_alpha * m.theta_dot_rad_s * m.theta_dot_rad_s,
        // `+ 0.0` turns the −0 of `Is = 0` into a plain 0 for clients that print it.
        squaring_torque_n_m: p.squaring_inertia_kg_m2 * (m.theta_ddot_rad_s2 - m.phi_ddot_rad_s2)
            + 0.0,
        hands_x_m: hands.0,
        hands_y_m: hands.1,
        head_x_m: hands.0 + r2 * pose.cos_phi,
        head_y_m: hands.1 + r2 * pose.sin_phi,
        cm_x_m: hands.0 + cm * pose.cos_phi,
        cm_y_m: hands.1 + cm * pose.sin_phi,
        realizable: m.theta_ddot_rad_s2 <= REALIZABLE_TOL * v2 / r1
            && m.phi_ddot_rad_s2 >= -REALIZABLE_TOL * v2 / r2,
    }
}
