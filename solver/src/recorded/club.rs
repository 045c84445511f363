//! Rigid-club inverse dynamics in the swing plane (model.md §8), for one state and for every
//! frame of a recording.
//!
//! A state of the club is the grip `G` with its velocity and acceleration, and the shaft
//! angle `φ` with its rates (a [`ClubKinematics`]); everything else follows from §8:
//!
//! * `u = (cos φ, sin φ)`, `u⊥ = (−sin φ, cos φ)`;
//! * centre of mass `C = G + ⟨R2⟩ u`, `a_C = G̈ + ⟨R2⟩ (φ̈ u⊥ − φ̇² u)`;
//! * `F = M2 (a_C − g)`;
//! * `Mα = ((G − C) × F) · n̂ = −⟨R2⟩ (u × F)`;
//! * `Tα = I2,cm φ̈`, `Kα = Tα − Mα`;
//! * head `H = G + R2 u`, `Ḣ = Ġ + R2 φ̇ u⊥`, `Ḧ = G̈ + R2 (φ̈ u⊥ − φ̇² u)`; `v = |Ḣ|`,
//!   `R_c = |Ḣ|³ / |Ḣ × Ḧ|`.

use crate::model::Model;

/// The club's planar motion at one instant: the grip and the shaft angle with their rates.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ClubKinematics {
    /// Grip `G`, m.
    pub grip_m: [f64; 2],
    /// `Ġ`, m/s.
    pub grip_velocity_m_s: [f64; 2],
    /// `G̈`, m/s².
    pub grip_acceleration_m_s2: [f64; 2],
    /// `φ`, the angle of `H − G` from `x` towards `y`, rad.
    pub phi_rad: f64,
    /// `φ̇`, rad/s.
    pub phi_dot_rad_s: f64,
    /// `φ̈`, rad/s².
    pub phi_ddot_rad_s2: f64,
    /// `R2 = |H − G|`, grip to head, m.
    pub club_length_m: f64,
}

/// What §8 gives for one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClubLoads {
    /// Centre of mass `C`, m.
    pub cm_m: [f64; 2],
    /// Head `H`, m.
    pub head_m: [f64; 2],
    /// `Ḣ`, m/s.
    pub head_velocity_m_s: [f64; 2],
    /// `Ḧ`, m/s².
    pub head_acceleration_m_s2: [f64; 2],
    /// `v = |Ḣ|`, m/s.
    pub head_speed_m_s: f64,
    /// `R_c = |Ḣ|³ / |Ḣ × Ḧ|`, m; `None` where the path is straight or the head still.
    pub radius_of_curvature_m: Option<f64>,
    /// `F`, force of the hands on the club, N.
    pub force_n: [f64; 2],
    /// `|F|`, N.
    pub force_magnitude_n: f64,
    /// `Mα`, moment of `F` about the centre of mass, N m.
    pub moment_of_force_n_m: f64,
    /// `Tα = I2,cm φ̈`, N m.
    pub club_torque_n_m: f64,
    /// `Kα = Tα − Mα`, N m.
    pub k_alpha_n_m: f64,
}

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// §8 for one state, with the club's mass, centre of mass and inertia from `model` and
/// gravity `g` (in-plane, m/s²; zeros for none).
///
/// Magnitudes use plain square roots rather than `hypot`, which costs several times as much;
/// the recording's checks bound the positions, so the squares cannot overflow.
///
/// # Example
/// ```
/// use nearimpact_solver::recorded::{club_loads, ClubKinematics};
/// use nearimpact_solver::Model;
/// // A club spinning steadily about a fixed grip: the force is centripetal, along the
/// // shaft, so it has no moment, and with no angular acceleration no couple either.
/// let k = ClubKinematics { phi_dot_rad_s: 30.0, club_length_m: 1.092, ..ClubKinematics::default() };
/// let loads = club_loads(&k, &Model::paper(), [0.0, 0.0]);
/// let p = Model::paper().params().clone();
/// assert!((loads.force_n[0] + p.club_mass_kg * p.club_cm_distance_m * 900.0).abs() < 1e-9);
/// assert!(loads.moment_of_force_n_m.abs() < 1e-12 && loads.k_alpha_n_m.abs() < 1e-12);
/// assert!((loads.head_speed_m_s - 30.0 * 1.092).abs() < 1e-12);
/// ```
pub fn club_loads(k: &ClubKinematics, model: &Model, g: [f64; 2]) -> ClubLoads {
    let p = model.params();
    let (s, c) = k.phi_rad.sin_cos();
    let u = [c, s];
    let u_perp = [-s, c];
    let (w, wd) = (k.phi_dot_rad_s, k.phi_ddot_rad_s2);
    let g_ = k.grip_m;
    let ga = k.grip_acceleration_m_s2;
    // The shaft's own acceleration per unit length, φ̈ u⊥ − φ̇² u.
    let turn = [wd * u_perp[0] - w * w * u[0], wd * u_perp[1] - w * w * u[1]];
    let cm = p.club_cm_distance_m;
    let a_cm = [ga[0] + cm * turn[0], ga[1] + cm * turn[1]];
    let force = [
        p.club_mass_kg * (a_cm[0] - g[0]),
        p.club_mass_kg * (a_cm[1] - g[1]),
    ];
    let moment = -cm * cross(u, force);
    let torque = p.club_inertia_cm_kg_m2 * wd;
    let l = k.club_length_m;
    let hv = [
        k.grip_velocity_m_s[0] + l * w * u_perp[0],
        k.grip_velocity_m_s[1] + l * w * u_perp[1],
    ];
    let ha = [ga[0] + l * turn[0], ga[1] + l * turn[1]];
    let speed = (hv[0] * hv[0] + hv[1] * hv[1]).sqrt();
    let bend = cross(hv, ha).abs();
    let radius = speed.powi(3) / bend;
    ClubLoads {
        cm_m: [g_[0] + cm * u[0], g_[1] + cm * u[1]],
        head_m: [g_[0] + l * u[0], g_[1] + l * u[1]],
        head_velocity_m_s: hv,
        head_acceleration_m_s2: ha,
        head_speed_m_s: speed,
        radius_of_curvature_m: (radius.is_finite() && bend > 0.0).then_some(radius),
        force_n: force,
        force_magnitude_n: (force[0] * force[0] + force[1] * force[1]).sqrt(),
        moment_of_force_n_m: moment,
        club_torque_n_m: torque,
        k_alpha_n_m: torque - moment,
    }
}

/// The turn from direction `a` to direction `b`, in `(−π, π]`.
pub(crate) fn turn_rad(a: [f64; 2], b: [f64; 2]) -> f64 {
    cross(a, b).atan2(a[0] * b[0] + a[1] * b[1])
}

/// The angle of each vector from `x`, unwrapped (no jumps of 2π between neighbours), offset by
/// whole turns so that the angle at `anchor` is in `(−π, π]`.
pub(crate) fn unwrapped_angles(v: &[[f64; 2]], anchor: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(v.len());
    if v.is_empty() {
        return out;
    }
    out.push(v[0][1].atan2(v[0][0]));
    for w in v.windows(2) {
        let last = out.last().copied().unwrap_or(0.0);
        out.push(last + turn_rad(w[0], w[1]));
    }
    let at = v[anchor.min(v.len() - 1)];
    let offset = at[1].atan2(at[0]) - out[anchor.min(v.len() - 1)];
    let whole_turns = (offset / std::f64::consts::TAU).round() * std::f64::consts::TAU;
    for a in &mut out {
        *a += whole_turns;
    }
    out
}

/// First and second derivatives of a series sampled every `h` (at least 4 samples):
/// central differences inside, the second-order one-sided formulas at the two ends.
pub(crate) fn differentiate(x: &[f64], h: f64) -> (Vec<f64>, Vec<f64>) {
    let n = x.len();
    let mut d1 = vec![0.0; n];
    let mut d2 = vec![0.0; n];
    if n < 4 {
        return (d1, d2);
    }
    for i in 1..n - 1 {
        d1[i] = (x[i + 1] - x[i - 1]) / (2.0 * h);
        d2[i] = (x[i + 1] - 2.0 * x[i] + x[i - 1]) / (h * h);
    }
    d1[0] = (-3.0 * x[0] + 4.0 * x[1] - x[2]) / (2.0 * h);
    d1[n - 1] = (3.0 * x[n - 1] - 4.0 * x[n - 2] + x[n - 3]) / (2.0 * h);
    d2[0] = (2.0 * x[0] - 5.0 * x[1] + 4.0 * x[2] - x[3]) / (h * h);
    d2[n - 1] = (2.0 * x[n - 1] - 5.0 * x[n - 2] + 4.0 * x[n - 3] - x[n - 4]) / (h * h);
    (d1, d2)
}

/// The per-frame kinematics of a club from in-plane grip and head paths sampled every `h`
/// (at least 4 frames), by differences (see [`differentiate`]); `φ` unwrapped and in
/// `(−π, π]` at frame `anchor`.
pub(crate) fn frame_kinematics(
    grip: &[[f64; 2]],
    head: &[[f64; 2]],
    h: f64,
    anchor: usize,
) -> Vec<ClubKinematics> {
    let shaft: Vec<[f64; 2]> = grip
        .iter()
        .zip(head)
        .map(|(g, hd)| [hd[0] - g[0], hd[1] - g[1]])
        .collect();
    let phi = unwrapped_angles(&shaft, anchor);
    let (phi_d, phi_dd) = differentiate(&phi, h);
    let gx: Vec<f64> = grip.iter().map(|g| g[0]).collect();
    let gy: Vec<f64> = grip.iter().map(|g| g[1]).collect();
    let (gx_d, gx_dd) = differentiate(&gx, h);
    let (gy_d, gy_dd) = differentiate(&gy, h);
    (0..grip.len())
        .map(|i| ClubKinematics {
            grip_m: grip[i],
            grip_velocity_m_s: [gx_d[i], gy_d[i]],
            grip_acceleration_m_s2: [gx_dd[i], gy_dd[i]],
            phi_rad: phi[i],
            phi_dot_rad_s: phi_d[i],
            phi_ddot_rad_s2: phi_dd[i],
            club_length_m: (shaft[i][0] * shaft[i][0] + shaft[i][1] * shaft[i][1]).sqrt(),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn differences_are_exact_on_a_quadratic_including_the_ends() {
        let x: Vec<f64> = (0..6)
            .map(|i| 1.0 + 2.0 * i as f64 - 0.5 * (i * i) as f64)
            .collect();
        let (d1, d2) = differentiate(&x, 1.0);
        for i in 0..6 {
            assert!((d1[i] - (2.0 - i as f64)).abs() < 1e-12);
            assert!((d2[i] + 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn angles_unwrap_through_the_back_and_sit_in_the_principal_range_at_the_anchor() {
        let v: Vec<[f64; 2]> = (0..10)
            .map(|k| {
                let a = 2.5 + 0.3 * k as f64;
                [a.cos(), a.sin()]
            })
            .collect();
        let a = unwrapped_angles(&v, 9);
        for (k, ak) in a.iter().enumerate() {
            assert!((ak - (2.5 + 0.3 * k as f64 - std::f64::consts::TAU)).abs() < 1e-12);
        }
        assert!(a[9] > -std::f64::consts::PI && a[9] <= std::f64::consts::PI);
    }

    #[test]
    fn the_couple_is_the_torque_minus_the_moment_of_force() {
        let k = ClubKinematics {
            grip_m: [0.3, 0.7],
            grip_velocity_m_s: [-5.0, 3.0],
            grip_acceleration_m_s2: [-200.0, -50.0],
            phi_rad: -0.4,
            phi_dot_rad_s: 35.0,
            phi_ddot_rad_s2: 400.0,
            club_length_m: 1.1,
        };
        let model = Model::paper();
        let l = club_loads(&k, &model, [0.0, -9.81]);
        assert!((l.club_torque_n_m - l.moment_of_force_n_m - l.k_alpha_n_m).abs() < 1e-12);
        // Mα from the lever arm G − C directly.
        let r = [k.grip_m[0] - l.cm_m[0], k.grip_m[1] - l.cm_m[1]];
        assert!((cross(r, l.force_n) - l.moment_of_force_n_m).abs() < 1e-9);
    }
}
