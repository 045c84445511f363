//! The model: the pendulum's motion under the fit's unknowns (§3 with couples linear in
//! time), integrated with its variational equations, the residuals against the recorded
//! positions and their Jacobian, and the values at impact in closed form.

use super::frames::{Frames, Start};
use super::{CoupleModel, BLOWN_UP_M, MAX_STEPS, MAX_SUBSTEPS, PINNED_PRIOR_M, STEP_ANGLE_RAD};
use crate::dynamics::{club_force, moment_of_force_n_m, AngularMotion};
use crate::geometry::Pose;
use crate::model::Model;
use nalgebra::{DVector, Dyn, OMatrix, SMatrix, Vector4};

/// How many unknowns the fit has.
pub(super) const UNKNOWNS: usize = 9;
/// The number of unknowns as a dimension of nalgebra's.
pub(super) type U9 = nalgebra::Const<UNKNOWNS>;

/// The unknowns: the state `(θ, φ, θ̇, φ̇)` at the impact frame, the hub's drive
/// `g = (Kθ − Kα) / A` (rad/s²), `Kα` (N m), and `β = A_model / A` at the impact frame, then
/// the rates of change of `g` (rad/s³) and of `Kα` (N m/s) (see [`Drive`]; held at 0 with
/// [`CoupleModel::Constant`]).
pub(super) type Params = SMatrix<f64, UNKNOWNS, 1>;

/// A square matrix over the unknowns.
pub(super) type Square = SMatrix<f64, UNKNOWNS, UNKNOWNS>;

/// The sines and cosines of the arms at angles `θ`, `φ` (the head's position along the line,
/// which only [`crate::impact`] uses, is left at 0).
pub(super) fn pose_at(theta_rad: f64, phi_rad: f64) -> Pose {
    let (sin_theta, cos_theta) = theta_rad.sin_cos();
    let (sin_phi, cos_phi) = phi_rad.sin_cos();
    let (sin_alpha, cos_alpha) = (theta_rad - phi_rad).sin_cos();
    Pose {
        y_m: 0.0,
        sin_theta,
        cos_theta,
        sin_phi,
        cos_phi,
        sin_alpha,
        cos_alpha,
    }
}

/// The least-squares problem: residuals `G_model − G` and `H_model − H`, four per frame,
/// and last the prior's on `β`.
pub(super) struct Problem<'a> {
    /// The model with the recording's lengths.
    pub(super) model: &'a Model,
    pub(super) frames: &'a Frames,
    /// Integration steps for each frame interval `[τᵢ, τᵢ₊₁]`.
    pub(super) substeps: Vec<usize>,
    pub(super) p: Params,
    /// Weight of the prior on `β`: its residual is `prior_m (β − 1)`, m.
    pub(super) prior_m: f64,
    /// Weight of the rows that hold the couples' rates of change at 0, m per rate of its
    /// scale (`scale` of the start): [`PINNED_PRIOR_M`] with [`CoupleModel::Constant`], 0 (free)
    /// with [`CoupleModel::Linear`].
    pub(super) rate_prior_m: f64,
    /// The scales of the two rates, for their rows.
    pub(super) rate_scale: [f64; 2],
    /// The state `(θ, φ, θ̇, φ̇)` at each frame for the current `p`.
    pub(super) states: Vec<Vector4<f64>>,
}

/// The state with its sensitivities: column 0 is `(θ, φ, θ̇, φ̇)`, column `1 + j` its
/// derivative with respect to unknown `j`.
pub(super) type Augmented = SMatrix<f64, 4, { UNKNOWNS + 1 }>;

impl<'a> Problem<'a> {
    pub(super) fn new(
        model: &'a Model,
        frames: &'a Frames,
        start: &Start,
        (prior_m, couples): (f64, CoupleModel),
    ) -> Problem<'a> {
        let mut substeps: Vec<usize> = frames
            .tau_s
            .windows(2)
            .map(|w| {
                let turn = (w[1] - w[0]) * start.omega_rad_s / STEP_ANGLE_RAD;
                (turn.ceil() as usize).clamp(1, MAX_SUBSTEPS)
            })
            .collect();
        // Past the cap on the whole integration, fewer steps everywhere (one at least).
        let total: usize = substeps.iter().sum();
        if total > MAX_STEPS {
            let keep = MAX_STEPS as f64 / total as f64;
            for m in &mut substeps {
                *m = ((*m as f64 * keep).floor() as usize).max(1);
            }
        }
        let mut problem = Problem {
            model,
            frames,
            substeps,
            p: start.p,
            prior_m,
            rate_prior_m: match couples {
                CoupleModel::Constant => PINNED_PRIOR_M,
                CoupleModel::Linear => 0.0,
            },
            rate_scale: [start.scale[7], start.scale[8]],
            states: Vec::with_capacity(frames.len()),
        };
        problem.integrate_states();
        problem
    }

    pub(super) fn integrate_states(&mut self) {
        let (model, d) = (self.model, Drive::of(self.model, &self.p));
        let y0 = Vector4::new(self.p[0], self.p[1], self.p[2], self.p[3]);
        let mut states = std::mem::take(&mut self.states);
        self.propagate(y0, |tau, y| rate(model, &d.at(tau), y), &mut states);
        self.states = states;
    }

    /// Integrates from the impact frame to every other frame, writing the state at each
    /// frame into `out` in frame order.
    pub(super) fn propagate<T>(&self, x0: T, f: impl Fn(f64, &T) -> T, out: &mut Vec<T>)
    where
        T: Copy + std::ops::Add<Output = T> + std::ops::Mul<f64, Output = T>,
    {
        let (tau, i0) = (&self.frames.tau_s, self.frames.impact);
        out.clear();
        out.resize(tau.len(), x0);
        let advance = |mut x: T, from: f64, to: f64, m: usize| {
            let h = (to - from) / m as f64;
            for k in 0..m {
                x = rk4_step(&f, from + k as f64 * h, x, h);
            }
            x
        };
        // The state is the impact's, at τ = 0, which lies after the impact frame where the
        // impact is between frames: carried back to the frame first.
        if tau[i0] != 0.0 {
            let steps = self
                .substeps
                .get(i0)
                .or(i0.checked_sub(1).and_then(|j| self.substeps.get(j)))
                .copied()
                .unwrap_or(1);
            out[i0] = advance(x0, 0.0, tau[i0], steps);
        }
        for i in i0..tau.len() - 1 {
            out[i + 1] = advance(out[i], tau[i], tau[i + 1], self.substeps[i]);
        }
        for i in (1..=i0).rev() {
            out[i - 1] = advance(out[i], tau[i], tau[i - 1], self.substeps[i - 1]);
        }
    }
}

/// One step of the classical fourth-order Runge–Kutta method from time `tau`.
pub(super) fn rk4_step<T>(f: &impl Fn(f64, &T) -> T, tau: f64, x: T, h: f64) -> T
where
    T: Copy + std::ops::Add<Output = T> + std::ops::Mul<f64, Output = T>,
{
    let k1 = f(tau, &x);
    let k2 = f(tau + 0.5 * h, &(x + k1 * (0.5 * h)));
    let k3 = f(tau + 0.5 * h, &(x + k2 * (0.5 * h)));
    let k4 = f(tau + h, &(x + k3 * h));
    x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}

/// The drive of the pendulum in the fit's unknowns, at one time (its couples change
/// linearly in time: [`Drive::at`]).
///
/// §3's equations of motion with `θ`'s divided by `A`:
///
/// ```text
/// (1 + Is/A) θ̈ + (C cos α − Is)/A · φ̈ = g − C sin α φ̇² / A,     g = (Kθ − Kα) / A
/// (C cos α − Is) θ̈ + (B + Is) φ̈       = Kα + C sin α θ̇²
/// ```
///
/// Written in `1/A` rather than `A`, the arm's inertia has no boundary to run away to: a
/// recording that cannot tell it apart from infinity (`θ̈` driven by the hub alone) fits
/// with `1/A` near 0 instead of sending `A` and `Kθ` to infinity together.
#[derive(Debug, Clone, Copy)]
pub(super) struct Drive {
    /// `g = (Kθ − Kα) / A`, rad/s².
    pub(super) g_rad_s2: f64,
    /// `Kα`, N m.
    pub(super) k_alpha_n_m: f64,
    /// `1/A`, 1/(kg m²).
    pub(super) inv_a: f64,
    /// `ġ`, rad/s³.
    pub(super) g_rate_rad_s3: f64,
    /// `K̇α`, N m/s.
    pub(super) k_alpha_rate_n_m_s: f64,
}

impl Drive {
    /// At the impact frame.
    pub(super) fn of(model: &Model, p: &Params) -> Drive {
        Drive {
            g_rad_s2: p[4],
            k_alpha_n_m: p[5],
            inv_a: p[6] / model.a_kg_m2(),
            g_rate_rad_s3: p[7],
            k_alpha_rate_n_m_s: p[8],
        }
    }

    /// At `tau` from the impact frame: `g + ġ τ`, `Kα + K̇α τ`.
    pub(super) fn at(&self, tau: f64) -> Drive {
        Drive {
            g_rad_s2: self.g_rad_s2 + self.g_rate_rad_s3 * tau,
            k_alpha_n_m: self.k_alpha_n_m + self.k_alpha_rate_n_m_s * tau,
            ..*self
        }
    }
}

/// The matrix `N` of [`Drive`]'s equations at release angle `α`, as a solver of `N x = v`.
/// Its determinant is `det M / A > 0` for any `A > 0`; past that (`1/A < 0`, which only a
/// noisy fit can try) it may vanish, and the results are then not finite.
pub(super) fn drive_matrix(
    model: &Model,
    d: &Drive,
    cos_alpha: f64,
) -> impl Fn(f64, f64) -> (f64, f64) {
    let is = model.params().squaring_inertia_kg_m2;
    let m12 = model.c_kg_m2() * cos_alpha - is;
    let m22 = model.b_kg_m2() + is;
    let (n11, n12) = (1.0 + is * d.inv_a, d.inv_a * m12);
    let det = n11 * m22 - n12 * m12;
    move |v0: f64, v1: f64| ((m22 * v0 - n12 * v1) / det, (n11 * v1 - m12 * v0) / det)
}

/// `(θ̈, φ̈)` under the constant drive `d` (§3, as [`Drive`] writes it).
pub(super) fn drive_accelerations(
    model: &Model,
    d: &Drive,
    (sin_alpha, cos_alpha): (f64, f64),
    (theta_dot, phi_dot): (f64, f64),
) -> (f64, f64) {
    let cs = model.c_kg_m2() * sin_alpha;
    drive_matrix(model, d, cos_alpha)(
        d.g_rad_s2 - d.inv_a * cs * phi_dot * phi_dot,
        d.k_alpha_n_m + cs * theta_dot * theta_dot,
    )
}

/// `d/dt (θ, φ, θ̇, φ̇)` under the constant drive `d`.
pub(super) fn rate(model: &Model, d: &Drive, y: &Vector4<f64>) -> Vector4<f64> {
    let (tdd, pdd) = drive_accelerations(model, d, (y[0] - y[1]).sin_cos(), (y[2], y[3]));
    Vector4::new(y[2], y[3], tdd, pdd)
}

/// `d/dt` of the state and of its sensitivities (the variational equations of [`Drive`]'s
/// equations of motion).
///
/// With `a = (θ̈, φ̈) = N⁻¹ r`, `b = 1/A`, `r = (g − b C sin α φ̇², Kα + C sin α θ̇²)`:
/// `∂a/∂α = N⁻¹ (∂r/∂α − ∂N/∂α a)`, and `∂/∂θ = ∂/∂α = −∂/∂φ`; `∂a/∂θ̇ = N⁻¹ (0,
/// 2 C sin α θ̇)`; `∂a/∂φ̇ = N⁻¹ (−2 b C sin α φ̇, 0)`; `∂a/∂g = N⁻¹ (1, 0)`; `∂a/∂Kα =
/// N⁻¹ (0, 1)`; `∂a/∂b = N⁻¹ (−C sin α φ̇² − Is θ̈ − (C cos α − Is) φ̈, 0)`, and
/// `∂b/∂β = 1/A_model`; `∂a/∂ġ = τ ∂a/∂g`, `∂a/∂K̇α = τ ∂a/∂Kα`. `d` is the drive at `tau`.
pub(super) fn rate_augmented(model: &Model, d: &Drive, tau: f64, x: &Augmented) -> Augmented {
    let y = Vector4::new(x[(0, 0)], x[(1, 0)], x[(2, 0)], x[(3, 0)]);
    let (sin_alpha, cos_alpha) = (y[0] - y[1]).sin_cos();
    let (tdd, pdd) = drive_accelerations(model, d, (sin_alpha, cos_alpha), (y[2], y[3]));
    let solve = drive_matrix(model, d, cos_alpha);
    let c = model.c_kg_m2();
    let is = model.params().squaring_inertia_kg_m2;
    let (cs, cc, b) = (c * sin_alpha, c * cos_alpha, d.inv_a);
    let d_alpha = solve(
        b * (-cc * y[3] * y[3] + cs * pdd),
        cc * y[2] * y[2] + cs * tdd,
    );
    let d_theta_dot = solve(0.0, 2.0 * cs * y[2]);
    let d_phi_dot = solve(-2.0 * b * cs * y[3], 0.0);
    // Constant in time: the columns of g, Kα and β.
    let d_g = solve(1.0, 0.0);
    let d_k_alpha = solve(0.0, 1.0);
    let d_b = solve(-cs * y[3] * y[3] - is * tdd - (cc - is) * pdd, 0.0);
    let d_beta = (d_b.0 / model.a_kg_m2(), d_b.1 / model.a_kg_m2());
    // ∂a/∂(θ, φ, θ̇, φ̇), rows θ̈ and φ̈
    let jac = [
        [d_alpha.0, -d_alpha.0, d_theta_dot.0, d_phi_dot.0],
        [d_alpha.1, -d_alpha.1, d_theta_dot.1, d_phi_dot.1],
    ];
    let mut out = Augmented::zeros();
    out[(0, 0)] = y[2];
    out[(1, 0)] = y[3];
    out[(2, 0)] = tdd;
    out[(3, 0)] = pdd;
    for j in 1..=UNKNOWNS {
        out[(0, j)] = x[(2, j)];
        out[(1, j)] = x[(3, j)];
        for (row, dj) in jac.iter().enumerate() {
            out[(2 + row, j)] = (0..4).map(|l| dj[l] * x[(l, j)]).sum::<f64>();
        }
    }
    let d_g_rate = (tau * d_g.0, tau * d_g.1);
    let d_k_alpha_rate = (tau * d_k_alpha.0, tau * d_k_alpha.1);
    for (col, direct) in [
        (5, d_g),
        (6, d_k_alpha),
        (7, d_beta),
        (8, d_g_rate),
        (9, d_k_alpha_rate),
    ] {
        out[(2, col)] += direct.0;
        out[(3, col)] += direct.1;
    }
    out
}

/// The grip and the head for the state `y`, with the lengths of `model`.
pub(super) fn positions(model: &Model, y: &Vector4<f64>) -> ([f64; 2], [f64; 2]) {
    let p = model.params();
    let (st, ct) = y[0].sin_cos();
    let (sp, cp) = y[1].sin_cos();
    let grip = [p.arm_length_m * ct, p.arm_length_m * st];
    (
        grip,
        [
            grip[0] + p.club_length_m * cp,
            grip[1] + p.club_length_m * sp,
        ],
    )
}

impl Problem<'_> {
    pub(super) fn set_params(&mut self, p: &Params) {
        self.p.copy_from(p);
        self.integrate_states();
    }

    /// The residuals; where the trial unknowns make the motion blow up (not finite), a
    /// vector of [`BLOWN_UP_M`] instead, which the minimiser rejects as a step that made
    /// things worse and retreats from.
    pub(super) fn residuals(&self) -> DVector<f64> {
        let n = self.frames.len();
        let mut r = DVector::zeros(4 * n + PRIOR_ROWS);
        for (i, y) in self.states.iter().enumerate() {
            let (g, h) = positions(self.model, y);
            let (gd, hd) = (self.frames.grip[i], self.frames.head[i]);
            r[4 * i] = g[0] - gd[0];
            r[4 * i + 1] = g[1] - gd[1];
            r[4 * i + 2] = h[0] - hd[0];
            r[4 * i + 3] = h[1] - hd[1];
        }
        r[4 * n] = self.prior_m * (self.p[6] - 1.0);
        r[4 * n + 1] = self.rate_prior_m * self.p[7] / self.rate_scale[0];
        r[4 * n + 2] = self.rate_prior_m * self.p[8] / self.rate_scale[1];
        if !r.iter().all(|x| x.is_finite()) {
            r.fill(BLOWN_UP_M);
        }
        r
    }

    pub(super) fn jacobian(&self) -> Option<OMatrix<f64, Dyn, U9>> {
        let (model, d) = (self.model, Drive::of(self.model, &self.p));
        let mut x0 = Augmented::zeros();
        for i in 0..4 {
            x0[(i, 0)] = self.p[i];
            x0[(i, 1 + i)] = 1.0;
        }
        let mut states = Vec::with_capacity(self.frames.len());
        self.propagate(
            x0,
            |tau, x| rate_augmented(model, &d.at(tau), tau, x),
            &mut states,
        );
        let (r1, r2) = (model.params().arm_length_m, model.params().club_length_m);
        let n = self.frames.len();
        let mut jac = OMatrix::<f64, Dyn, U9>::zeros(4 * n + PRIOR_ROWS);
        jac[(4 * n, 6)] = self.prior_m;
        jac[(4 * n + 1, 7)] = self.rate_prior_m / self.rate_scale[0];
        jac[(4 * n + 2, 8)] = self.rate_prior_m / self.rate_scale[1];
        for (i, x) in states.iter().enumerate() {
            let (st, ct) = x[(0, 0)].sin_cos();
            let (sp, cp) = x[(1, 0)].sin_cos();
            for j in 0..UNKNOWNS {
                let (dt, dp) = (x[(0, 1 + j)], x[(1, 1 + j)]);
                let dg = [-r1 * st * dt, r1 * ct * dt];
                jac[(4 * i, j)] = dg[0];
                jac[(4 * i + 1, j)] = dg[1];
                jac[(4 * i + 2, j)] = dg[0] - r2 * sp * dp;
                jac[(4 * i + 3, j)] = dg[1] + r2 * cp * dp;
            }
        }
        jac.iter().all(|x| x.is_finite()).then_some(jac)
    }
}

/// Rows after the markers' residuals: the priors on `β` and on the two rates.
pub(super) const PRIOR_ROWS: usize = 3;

/// The time derivative at the impact frame of the kinematics of
/// [`super::PENDULUM_KINEMATICS_ORDER`] along the fitted motion: central differences of the
/// closed-form values over `±h`, `h` a tenth of `interval_s` (the shortest frame interval of
/// the window), the state carried there by one Runge–Kutta step under the drive of the
/// unknowns `p` (its couples moved along their lines).
pub(super) fn kinematics_rate(model: &Model, p: &Params, interval_s: f64) -> [f64; 9] {
    let h = 0.1 * interval_s;
    let d = Drive::of(model, p);
    let y0 = Vector4::new(p[0], p[1], p[2], p[3]);
    let at = |tau: f64| {
        let y = rk4_step(
            &|t, y: &Vector4<f64>| rate(model, &d.at(t), y),
            0.0,
            y0,
            tau,
        );
        let mut q = *p;
        for i in 0..4 {
            q[i] = y[i];
        }
        q[4] = p[4] + p[7] * tau;
        q[5] = p[5] + p[8] * tau;
        ImpactValues::at(model, &q).uncertain(&q)
    };
    let (hi, lo) = (at(h), at(-h));
    std::array::from_fn(|i| (hi[11 + i] - lo[11 + i]) / (2.0 * h))
}

/// The values at impact that follow from the unknowns in closed form (§2–4, §8).
pub(super) struct ImpactValues {
    /// `Kθ`, N m; NaN where the fitted `1/A ≤ 0`.
    pub(super) k_theta_n_m: f64,
    /// `I1`, kg m²; NaN where the fitted `A ≤ M2 R1²` or `1/A ≤ 0`.
    pub(super) arm_inertia_kg_m2: f64,
    pub(super) theta_ddot_rad_s2: f64,
    pub(super) phi_ddot_rad_s2: f64,
    /// Position, velocity, acceleration.
    pub(super) grip: [[f64; 2]; 3],
    pub(super) head: [[f64; 2]; 3],
    pub(super) force_x_n: f64,
    pub(super) force_y_n: f64,
    pub(super) force_n: f64,
    pub(super) moment_of_force_n_m: f64,
    pub(super) club_torque_n_m: f64,
    pub(super) club_speed_m_s: f64,
    pub(super) radius_of_curvature_m: f64,
}

impl ImpactValues {
    /// The values for the unknowns `p`.
    pub(super) fn at(model: &Model, p: &Params) -> ImpactValues {
        let mp = model.params();
        let d = Drive::of(model, p);
        let (td, pd) = (p[2], p[3]);
        let pose = pose_at(p[0], p[1]);
        let (tdd, pdd) = drive_accelerations(model, &d, (pose.sin_alpha, pose.cos_alpha), (td, pd));
        // Kθ = Kα + g A and I1 = A − M2 R1², where A = 1/(1/A) is positive and finite.
        let a_kg_m2 = if d.inv_a > 0.0 {
            1.0 / d.inv_a
        } else {
            f64::NAN
        };
        let i1 = a_kg_m2 - mp.club_mass_kg * mp.arm_length_m * mp.arm_length_m;
        let (st, ct, sp, cp) = (pose.sin_theta, pose.cos_theta, pose.sin_phi, pose.cos_phi);
        let (r1, r2) = (mp.arm_length_m, mp.club_length_m);
        // A point at distance `r` along a unit vector at angle `(s, c)` turning at `w`, `dw`.
        let arm = |r: f64, (s, c): (f64, f64), w: f64, dw: f64| {
            [
                [r * c, r * s],
                [-r * s * w, r * c * w],
                [-r * (s * dw + c * w * w), r * (c * dw - s * w * w)],
            ]
        };
        let grip = arm(r1, (st, ct), td, tdd);
        let club = arm(r2, (sp, cp), pd, pdd);
        let head: [[f64; 2]; 3] =
            std::array::from_fn(|i| [grip[i][0] + club[i][0], grip[i][1] + club[i][1]]);
        let motion = AngularMotion {
            theta_dot_rad_s: td,
            phi_dot_rad_s: pd,
            theta_ddot_rad_s2: tdd,
            phi_ddot_rad_s2: pdd,
        };
        let f = club_force(model, &pose, &motion); // eqs. 52–55
        let [_, v, a] = head;
        let speed = v[0].hypot(v[1]);
        let cross = (v[0] * a[1] - v[1] * a[0]).abs();
        ImpactValues {
            k_theta_n_m: d.k_alpha_n_m + d.g_rad_s2 * a_kg_m2,
            arm_inertia_kg_m2: if i1 > 0.0 { i1 } else { f64::NAN },
            theta_ddot_rad_s2: tdd,
            phi_ddot_rad_s2: pdd,
            grip,
            head,
            force_x_n: f.x_n,
            force_y_n: f.y_n,
            force_n: f.magnitude_n(),
            moment_of_force_n_m: moment_of_force_n_m(model, (sp, cp), &f),
            club_torque_n_m: mp.club_inertia_cm_kg_m2 * pdd,
            club_speed_m_s: speed,
            // §8: R_c = |Ḣ|³ / |Ḣ × Ḧ|
            radius_of_curvature_m: if cross > 0.0 {
                speed.powi(3) / cross
            } else {
                f64::INFINITY
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ModelParams;

    /// Twenty-one frames 1 ms apart ending at impact (the positions do not enter the
    /// Jacobian).
    fn frames() -> Frames {
        let tau_s: Vec<f64> = (0..=20).map(|i| -0.02 + 0.001 * i as f64).collect();
        let n = tau_s.len();
        Frames {
            t_impact_s: 0.0,
            tau_s,
            grip: vec![[0.7, 0.1]; n],
            head: vec![[1.7, 0.1]; n],
            impact: n - 1,
        }
    }

    /// The equations of motion in `1/A` are §3's: the same accelerations as
    /// `dynamics::accelerations` for `g = (Kθ − Kα)/A`, with and without `Is`.
    #[test]
    fn the_drive_form_is_the_models_equations_of_motion() {
        use crate::dynamics::{accelerations, Couples};
        for is in [0.0, 0.1] {
            let model = Model::new(ModelParams {
                squaring_inertia_kg_m2: is,
                ..ModelParams::default()
            })
            .unwrap();
            let k = Couples {
                k_theta_n_m: 250.0,
                k_alpha_n_m: -45.0,
            };
            let a = model.a_kg_m2();
            let d = Drive {
                g_rad_s2: (k.k_theta_n_m - k.k_alpha_n_m) / a,
                k_alpha_n_m: k.k_alpha_n_m,
                inv_a: 1.0 / a,
                g_rate_rad_s3: 0.0,
                k_alpha_rate_n_m_s: 0.0,
            };
            let angles = 0.7f64.sin_cos();
            let (t, p) = accelerations(&model, &k, angles, (21.0, 43.0));
            let (td, pd) = drive_accelerations(&model, &d, angles, (21.0, 43.0));
            assert!((t - td).abs() < 1e-9 * t.abs().max(1.0), "{t} vs {td}");
            assert!((p - pd).abs() < 1e-9 * p.abs().max(1.0), "{p} vs {pd}");
        }
    }

    /// The variational equations against central differences of the plain integration.
    #[test]
    fn jacobian_matches_differences_of_the_residuals() {
        for is in [0.0, 0.1] {
            let model = Model::new(ModelParams {
                squaring_inertia_kg_m2: is,
                ..ModelParams::default()
            })
            .unwrap();
            let frames = frames();
            let start = Start {
                p: Params::from([0.15, -0.3, 20.0, 45.0, 200.0, -40.0, 0.3, 3000.0, -500.0]),
                scale: Params::from([1.0, 1.0, 45.0, 45.0, 200.0, 200.0, 1.0, 10000.0, 10000.0]),
                omega_rad_s: 45.0,
            };
            let mut problem = Problem::new(&model, &frames, &start, (0.3, CoupleModel::Constant));
            let jac = problem.jacobian().unwrap();
            for j in 0..UNKNOWNS {
                let h = 1e-6 * start.scale[j];
                let mut up = start.p;
                up[j] += h;
                problem.set_params(&up);
                let r_up = problem.residuals();
                let mut down = start.p;
                down[j] -= h;
                problem.set_params(&down);
                let r_down = problem.residuals();
                for i in 0..r_up.len() {
                    let numeric = (r_up[i] - r_down[i]) / (2.0 * h);
                    let tol = 1e-6 * jac.column(j).amax().max(1e-12);
                    assert!(
                        (numeric - jac[(i, j)]).abs() <= tol,
                        "row {i}, column {j}: {numeric} vs {}",
                        jac[(i, j)]
                    );
                }
            }
        }
    }
}
