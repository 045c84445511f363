//! The Lagrangian of the double pendulum (model.md §3) and the force it implies on the club (§4).
//!
//! `KE = ½ A θ̇² + ½ B φ̇² + C θ̇ φ̇ cos α + ½ Is α̇²`, `PE = −Kθ θ + Kα (θ − φ)`.
//! Everything that needs the equations of motion — the couples required at impact, the
//! accelerations during a simulation, the conserved energy, the force at the hands — is here.

use crate::geometry::Pose;
use crate::model::Model;

/// The two constant couples of the model, N m.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Couples {
    /// `Kθ`, the couple at the hub that increases `θ`, N m.
    pub k_theta_n_m: f64,
    /// `Kα`, the couple at the hands that increases `φ` relative to `θ` (MacKenzie's couple), N m.
    pub k_alpha_n_m: f64,
}

/// Angular speeds and accelerations of the two arms.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AngularMotion {
    /// `θ̇`, rad/s.
    pub theta_dot_rad_s: f64,
    /// `φ̇`, rad/s.
    pub phi_dot_rad_s: f64,
    /// `θ̈`, rad/s².
    pub theta_ddot_rad_s2: f64,
    /// `φ̈`, rad/s².
    pub phi_ddot_rad_s2: f64,
}

/// The force on the club at the hands, N, as `(F_x, F_y)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Force {
    /// `F_x`, N.
    pub x_n: f64,
    /// `F_y`, N.
    pub y_n: f64,
}

impl Force {
    /// `|F|`, N.
    pub fn magnitude_n(&self) -> f64 {
        // Plain sqrt rather than `hypot`, which costs several times as much: this overflows
        // only past 1e154 N, and `impact` reports any non-finite result as an error.
        (self.x_n * self.x_n + self.y_n * self.y_n).sqrt()
    }
}

/// The couples that produce the given motion (§3, "Solved for the couples").
///
/// `Kθ = (A + C cos α) θ̈ + (B + C cos α) φ̈ + C sin α (φ̇² − θ̇²)`,
/// `Kα = C cos α θ̈ + B φ̈ − C sin α θ̇² + Is (φ̈ − θ̈)`.
///
/// # Example
/// ```
/// use nearimpact_solver::{couples_for, AngularMotion, Model, Pose};
/// let pose = Pose { y_m: 0.0, sin_theta: 0.0, cos_theta: 1.0, sin_phi: -0.6, cos_phi: 0.8,
///                   sin_alpha: 0.6, cos_alpha: 0.8 };
/// let still = couples_for(&Model::paper(), &pose, &AngularMotion::default());
/// assert_eq!(still.k_alpha_n_m, 0.0);
/// ```
pub fn couples_for(model: &Model, pose: &Pose, m: &AngularMotion) -> Couples {
    let (a, b, c) = (model.a_kg_m2(), model.b_kg_m2(), model.c_kg_m2());
    let is = model.params().squaring_inertia_kg_m2;
    let (td, pd) = (m.theta_dot_rad_s, m.phi_dot_rad_s);
    let (tdd, pdd) = (m.theta_ddot_rad_s2, m.phi_ddot_rad_s2);
    let c_cos = c * pose.cos_alpha;
    let c_sin = c * pose.sin_alpha;
    Couples {
        k_theta_n_m: (a + c_cos) * tdd + (b + c_cos) * pdd + c_sin * (pd * pd - td * td),
        k_alpha_n_m: c_cos * tdd + b * pdd - c_sin * td * td + is * (pdd - tdd),
    }
}

/// The angular accelerations the equations of motion (§3) give under constant couples.
///
/// Solves `(A + Is) θ̈ + (C cos α − Is) φ̈ = Kθ − Kα − C sin α φ̇²` and
/// `(C cos α − Is) θ̈ + (B + Is) φ̈ = Kα + C sin α θ̇²`. The determinant is at least
/// `I1 B + M2 R1² I2,cm > 0` for a valid [`Model`], so this never divides by zero.
///
/// # Example
/// ```
/// use nearimpact_solver::{accelerations, Couples, Model};
/// let (tdd, pdd) = accelerations(&Model::paper(), &Couples::default(), (0.6, 0.8), (0.0, 0.0));
/// assert_eq!((tdd, pdd), (0.0, 0.0));
/// ```
pub fn accelerations(
    model: &Model,
    k: &Couples,
    (sin_alpha, cos_alpha): (f64, f64),
    (theta_dot, phi_dot): (f64, f64),
) -> (f64, f64) {
    let (a, b, c) = (model.a_kg_m2(), model.b_kg_m2(), model.c_kg_m2());
    let is = model.params().squaring_inertia_kg_m2;
    let m11 = a + is;
    let m12 = c * cos_alpha - is;
    let m22 = b + is;
    let r1 = k.k_theta_n_m - k.k_alpha_n_m - c * sin_alpha * phi_dot * phi_dot;
    let r2 = k.k_alpha_n_m + c * sin_alpha * theta_dot * theta_dot;
    let det = m11 * m22 - m12 * m12;
    ((m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det)
}

/// The conserved energy `KE + PE = KE − Kθ θ + Kα α` (§3), J.
///
/// # Example
/// ```
/// use nearimpact_solver::{energy_j, Couples, Model};
/// let e = energy_j(&Model::paper(), &Couples::default(), (0.5, 0.1), (0.0, 0.0));
/// assert_eq!(e, 0.0);
/// ```
pub fn energy_j(
    model: &Model,
    k: &Couples,
    (theta_rad, phi_rad): (f64, f64),
    (theta_dot, phi_dot): (f64, f64),
) -> f64 {
    let (a, b, c) = (model.a_kg_m2(), model.b_kg_m2(), model.c_kg_m2());
    let is = model.params().squaring_inertia_kg_m2;
    let alpha = theta_rad - phi_rad;
    let alpha_dot = theta_dot - phi_dot;
    let ke = 0.5 * a * theta_dot * theta_dot
        + 0.5 * b * phi_dot * phi_dot
        + c * theta_dot * phi_dot * alpha.cos()
        + 0.5 * is * alpha_dot * alpha_dot;
    ke - k.k_theta_n_m * theta_rad + k.k_alpha_n_m * alpha
}

/// The force the golfer applies to the club at the hands, `F = M2 a_cm` (eqs. 52–55).
///
/// # Example
/// ```
/// use nearimpact_solver::{club_force, AngularMotion, Model, Pose};
/// let pose = Pose { y_m: 0.0, sin_theta: 0.0, cos_theta: 1.0, sin_phi: 0.0, cos_phi: 1.0,
///                   sin_alpha: 0.0, cos_alpha: 1.0 };
/// let f = club_force(&Model::paper(), &pose, &AngularMotion::default());
/// assert_eq!(f.magnitude_n(), 0.0);
/// ```
pub fn club_force(model: &Model, pose: &Pose, m: &AngularMotion) -> Force {
    let p = model.params();
    let arm = p.club_mass_kg * p.arm_length_m;
    let club = p.club_mass_kg * p.club_cm_distance_m;
    let (st, ct, sp, cp) = (pose.sin_theta, pose.cos_theta, pose.sin_phi, pose.cos_phi);
    let (td2, pd2) = (
        m.theta_dot_rad_s * m.theta_dot_rad_s,
        m.phi_dot_rad_s * m.phi_dot_rad_s,
    );
    let (tdd, pdd) = (m.theta_ddot_rad_s2, m.phi_ddot_rad_s2);
    // eq. 52 + eq. 53 + eq. 54 + eq. 55
    Force {
        x_n: arm * (-tdd * st - td2 * ct) + club * (-pdd * sp - pd2 * cp),
        y_n: arm * (tdd * ct - td2 * st) + club * (pdd * cp - pd2 * sp),
    }
}

/// `Mα`, the moment of the hands' force about the club's centre of mass (§4), N m:
/// `Mα = r_x F_y − r_y F_x` with `r = −⟨R2⟩ (cos φ, sin φ)`.
///
/// # Example
/// ```
/// use nearimpact_solver::{moment_of_force_n_m, Force, Model};
/// // A force along the shaft has no moment.
/// let m = moment_of_force_n_m(&Model::paper(), (0.0, 1.0), &Force { x_n: -100.0, y_n: 0.0 });
/// assert_eq!(m, 0.0);
/// ```
pub fn moment_of_force_n_m(model: &Model, (sin_phi, cos_phi): (f64, f64), f: &Force) -> f64 {
    let l = model.params().club_cm_distance_m;
    let (rx, ry) = (-l * cos_phi, -l * sin_phi);
    rx * f.y_n - ry * f.x_n
}
