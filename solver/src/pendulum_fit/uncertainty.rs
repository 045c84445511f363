//! The uncertainty: the recording's noise read off the residuals, how the unknowns respond
//! to it (the sandwich covariance), and each value's standard error by the delta method.

use super::defined;
use super::model::{ImpactValues, Params, Problem, Square, U9, UNKNOWNS};
use super::{PendulumUncertainty, TrackEvidence};
use crate::model::{Model, ModelParams};
use nalgebra::{DMatrix, DVector, Dyn, OMatrix};

/// Values given an uncertainty: those of [`PendulumUncertainty`] and [`super::PENDULUM_KINEMATICS_ORDER`].
pub(super) const UNCERTAIN: usize = 11 + 9;

/// The recording's noise, read off the residuals.
pub(super) struct Noise {
    pub(super) rms_m: f64,
    pub(super) grip_rms_m: f64,
    pub(super) head_rms_m: f64,
    /// Variance per coordinate of the grip's and of the head's errors, m².
    pub(super) grip_var_m2: f64,
    pub(super) head_var_m2: f64,
}

/// Unknowns fitted: the pendulum's and the two lengths.
pub(super) const FITTED: usize = UNKNOWNS + 2;

impl Noise {
    /// From the residuals of `n` frames (the prior's, after them, is not noise).
    pub(super) fn from_residuals(r: &DVector<f64>, n: usize) -> Noise {
        let (mut grip, mut head) = (0.0, 0.0);
        for i in 0..n {
            grip += r[4 * i].powi(2) + r[4 * i + 1].powi(2);
            head += r[4 * i + 2].powi(2) + r[4 * i + 3].powi(2);
        }
        // The degrees of freedom of each marker: its 2n coordinates less half the unknowns.
        let dof = (2 * n) as f64 - FITTED as f64 / 2.0;
        Noise {
            rms_m: ((grip + head) / (4 * n) as f64).sqrt(),
            grip_rms_m: (grip / (2 * n) as f64).sqrt(),
            head_rms_m: (head / (2 * n) as f64).sqrt(),
            grip_var_m2: grip / dof,
            head_var_m2: head / dof,
        }
    }

    /// The standard deviation of both markers' errors together, m.
    pub(super) fn pooled_m(&self) -> f64 {
        (0.5 * (self.grip_var_m2 + self.head_var_m2)).sqrt()
    }
}

/// `Σ rᵢ rᵢ₊₁ / Σ rᵢ²` over the frames of each of the four coordinates (0 without residuals).
pub(super) fn autocorrelation(r: &DVector<f64>, n: usize) -> f64 {
    let (mut lagged, mut total) = (0.0, 0.0);
    for i in 0..n {
        for c in 0..4 {
            let x = r[4 * i + c];
            total += x * x;
            if i + 1 < n {
                lagged += x * r[4 * (i + 1) + c];
            }
        }
    }
    if total > 0.0 {
        lagged / total
    } else {
        0.0
    }
}

/// Smallest singular value of the column-scaled Jacobian kept, relative to the largest:
/// `1e-7`, about the square root of the rounding error of the normal equations.
pub(super) const SINGULAR_VALUE_FLOOR: f64 = 1e-7;

/// How the unknowns respond to the recording's errors: the column-scaled Jacobian's
/// singular value decomposition `J D = U S Vᵀ` and each residual's variance.
///
/// The least-squares unknowns move by `δp = −D V S⁻¹ Uᵀ e` for marker errors `e`, so a value
/// with gradient `g` moves by `−hᵀ e` with `h = U S⁻¹ Vᵀ D g`, and its variance is
/// `Σ wᵢ hᵢ²` — the sandwich `gᵀ (JᵀJ)⁻¹ JᵀWJ (JᵀJ)⁻¹ g`, computed so that it cannot come out
/// negative, and equal to `σ² gᵀ (JᵀJ)⁻¹ g` when every `wᵢ = σ²`. A direction the recording
/// (nearly) does not determine keeps a huge variance rather than none: its singular value is
/// floored at [`SINGULAR_VALUE_FLOOR`] of the largest, never dropped, so that a value
/// depending on it gets a huge standard error.
pub(super) struct Sensitivity {
    pub(super) scale: Params,
    pub(super) u: DMatrix<f64>,
    /// `S⁻¹ Vᵀ`.
    pub(super) s_inv_vt: Square,
    pub(super) variance_m2: DVector<f64>,
}

impl Sensitivity {
    pub(super) fn new(jac: &OMatrix<f64, Dyn, U9>, noise: &Noise) -> Option<Sensitivity> {
        let mut scaled = DMatrix::from_fn(jac.nrows(), UNKNOWNS, |i, j| jac[(i, j)]);
        let mut scale = Params::zeros();
        for j in 0..UNKNOWNS {
            let norm = scaled.column(j).norm();
            if !(norm > 0.0 && norm.is_finite()) {
                return None; // an unknown the residuals do not depend on at all
            }
            scale[j] = 1.0 / norm;
            scaled.column_mut(j).scale_mut(scale[j]);
        }
        let svd = scaled.svd(true, true);
        let (u, vt) = (svd.u?, svd.v_t?);
        let largest = svd.singular_values.max();
        let floor = SINGULAR_VALUE_FLOOR * largest;
        let s_inv_vt = Square::from_fn(|i, j| vt[(i, j)] / svd.singular_values[i].max(floor));
        // The priors' rows, last, weigh like measurements as noisy as the markers.
        let frames = jac.nrows() / 4;
        let variance_m2 = DVector::from_fn(jac.nrows(), |i, _| match i % 4 {
            _ if i >= 4 * frames => noise.pooled_m().powi(2),
            0 | 1 => noise.grip_var_m2,
            _ => noise.head_var_m2,
        });
        Some(Sensitivity {
            scale,
            u,
            s_inv_vt,
            variance_m2,
        })
    }

    /// One standard error of a value whose gradient with respect to the unknowns is `g`.
    pub(super) fn standard_error(&self, g: &Params) -> f64 {
        let h = self.influence(g);
        self.covariance(&h, &h).sqrt()
    }

    /// `h = U S⁻¹ Vᵀ D g`: how much each residual moves the value of gradient `g`.
    pub(super) fn influence(&self, g: &Params) -> DVector<f64> {
        let t = self.s_inv_vt * g.component_mul(&self.scale);
        &self.u * DVector::from_column_slice(t.as_slice())
    }

    /// The covariance `Σ wᵢ hᵢ kᵢ` of two values with influences `h` and `k`.
    pub(super) fn covariance(&self, h: &DVector<f64>, k: &DVector<f64>) -> f64 {
        // On the slices: nalgebra's element iterators cost several times as much here.
        h.as_slice()
            .iter()
            .zip(k.as_slice())
            .zip(self.variance_m2.as_slice())
            .map(|((hi, ki), w)| w * hi * ki)
            .sum()
    }
}

impl ImpactValues {
    /// The values that get a standard error, in [`PendulumUncertainty`]'s order, then those
    /// of [`super::PendulumFit::kinematics_covariance`] in [`super::PENDULUM_KINEMATICS_ORDER`].
    pub(super) fn uncertain(&self, p: &Params) -> [f64; UNCERTAIN] {
        let [g, v, a] = self.grip;
        [
            self.force_n,
            self.moment_of_force_n_m,
            p[5],
            self.k_theta_n_m,
            self.arm_inertia_kg_m2,
            self.club_torque_n_m,
            self.club_torque_n_m - self.moment_of_force_n_m,
            self.theta_ddot_rad_s2,
            self.phi_ddot_rad_s2,
            self.club_speed_m_s,
            self.radius_of_curvature_m,
            g[0],
            v[0],
            a[0],
            g[1],
            v[1],
            a[1],
            p[1],
            p[3],
            self.phi_ddot_rad_s2,
        ]
    }
}

/// A translation's three shapes at time `tau_s` from impact, `1`, `τ`, `½ τ²`: its position,
/// velocity and acceleration at impact each move every point by this much per unit.
fn translation_basis(tau_s: f64) -> [f64; 3] {
    [1.0, tau_s, 0.5 * tau_s * tau_s]
}

/// The rows of frame `i`'s grip and head coordinates along `axis` (0: x, 1: y) among the
/// residuals: a translation moves both alike.
fn rows_along(i: usize, axis: usize) -> [usize; 2] {
    [4 * i + axis, 4 * i + 2 + axis]
}

/// The arm's length `R1 = mean |G|`, measured off the window's grip points rather than
/// fitted: how it moves the residuals at the fitted unknowns (per m), how it moves the
/// kinematics at impact at those unknowns (per m, in [`super::PENDULUM_KINEMATICS_ORDER`]),
/// and how a translation of every point moves it (per unit of each of the six columns of
/// [`uncertainty`]'s translation: `mean ĝᵢ b(τᵢ)`, `ĝᵢ` the grip's direction from the hub).
/// The club's length, `mean |H − G|`, does not move with a translation.
pub(super) struct ArmLength {
    pub(super) residual_rate: DVector<f64>,
    pub(super) value_rate: [f64; 9],
    pub(super) translation: [f64; 6],
}

impl ArmLength {
    /// By central differences at a step of `1e-6` of the length; `None` where the model does
    /// not take the lengths either side.
    pub(super) fn of(model: &Model, problem: &Problem<'_>) -> Option<ArmLength> {
        let r1 = model.params().arm_length_m;
        let h = 1e-6 * r1;
        let at = |length: f64| -> Option<(DVector<f64>, [f64; UNCERTAIN])> {
            let moved = Model::new(ModelParams {
                arm_length_m: length,
                ..*model.params()
            })
            .ok()?;
            let mut other = Problem {
                model: &moved,
                frames: problem.frames,
                substeps: problem.substeps.clone(),
                p: problem.p,
                prior_m: problem.prior_m,
                rate_prior_m: problem.rate_prior_m,
                rate_scale: problem.rate_scale,
                states: Vec::with_capacity(problem.frames.len()),
            };
            other.integrate_states();
            let values = ImpactValues::at(&moved, &problem.p).uncertain(&problem.p);
            Some((other.residuals(), values))
        };
        let ((r_up, v_up), (r_down, v_down)) = (at(r1 + h)?, at(r1 - h)?);
        let residual_rate = (r_up - r_down) / (2.0 * h);
        let value_rate = std::array::from_fn(|a| (v_up[11 + a] - v_down[11 + a]) / (2.0 * h));
        let frames = problem.frames;
        let mut translation = [0.0; 6];
        for (g, &tau) in frames.grip.iter().zip(&frames.tau_s) {
            let distance = g[0].hypot(g[1]);
            for axis in 0..2 {
                let direction = g[axis] / distance;
                for (k, b) in translation_basis(tau).iter().enumerate() {
                    translation[3 * axis + k] += direction * b / frames.len() as f64;
                }
            }
        }
        Some(ArmLength {
            residual_rate,
            value_rate,
            translation,
        })
    }
}

/// What the residuals say about the track of a hub that is itself an estimate, its
/// position and velocity free beside the fit's unknowns (a uniformly moving hub changes no
/// dynamics): a track moved by `s = (x, ẋ, y, ẏ)` at impact moves the points about it by
/// `−s` and the arm's length with them, so the residuals by `T s`; with the unknowns
/// refitted, only `T⊥`, the part of `T` they cannot take up, is left, and the sum of squared
/// residuals changes by `2 gᵀ s + sᵀ N s` with `g = T⊥ᵀ r` and `N = T⊥ᵀ T⊥` (from the
/// fitted unknowns, where the residuals are orthogonal to the Jacobian's columns).
pub(super) fn track_evidence(
    sensitivity: &Sensitivity,
    residuals: &DVector<f64>,
    tau_s: &[f64],
    arm: &ArmLength,
    variance_m2: f64,
) -> Option<TrackEvidence> {
    // Position and velocity along x, then along y: columns 0, 1, 3, 4 of the six.
    const FREE: [usize; 4] = [0, 1, 3, 4];
    let rows = residuals.len();
    let mut t = DMatrix::<f64>::zeros(rows, FREE.len());
    for (j, &c) in FREE.iter().enumerate() {
        let (axis, shape) = (c / 3, c % 3);
        for (i, &tau) in tau_s.iter().enumerate() {
            for row in rows_along(i, axis) {
                t[(row, j)] = translation_basis(tau)[shape];
            }
        }
        let through_arm = arm.translation[c];
        for i in 0..rows {
            t[(i, j)] -= arm.residual_rate[i] * through_arm;
        }
    }
    let u = &sensitivity.u;
    let perp = &t - u * (u.transpose() * &t);
    let normal = perp.transpose() * &perp;
    let gradient = perp.transpose() * residuals;
    let evidence = TrackEvidence {
        normal: std::array::from_fn(|i| std::array::from_fn(|j| normal[(i, j)])),
        gradient: std::array::from_fn(|i| gradient[i]),
        variance_m2,
    };
    let finite = evidence
        .normal
        .iter()
        .flatten()
        .chain(&evidence.gradient)
        .chain([&variance_m2])
        .all(|x| x.is_finite());
    finite.then_some(evidence)
}

/// One standard error of each value, by the delta method: `sqrt(gᵀ Σ g)` with `g` the
/// value's gradient, by central differences at steps `1e-6` of each unknown's scale.
///
/// Also the kinematics' response to a translation of every recorded point (grip and head
/// alike) by `s(τ) = s₀ + ṡ τ + ½ s̈ τ²` along x or y, `τ` the frames' times from impact
/// (`tau_s`), the columns `s₀`, `ṡ`, `s̈` along x, then along y: the least-squares unknowns
/// move by `D V S⁻¹ Uᵀ e` for a change `e` of the recorded positions (the residuals are
/// model less recording), so a value of influence `h` by `hᵀ e`; and the arm's length,
/// measured off the same points, by `arm.translation`, which moves the value by its own
/// rate and through the unknowns' refit ([`ArmLength`]).
pub(super) fn uncertainty(
    model: &Model,
    p: &Params,
    sensitivity: &Sensitivity,
    scale: &Params,
    tau_s: &[f64],
    arm: &ArmLength,
) -> (PendulumUncertainty, [[f64; 9]; 9], [[f64; 6]; 9]) {
    let mut grad = [[0.0; UNKNOWNS]; UNCERTAIN];
    for j in 0..UNKNOWNS {
        let h = 1e-6 * scale[j];
        let (mut up, mut down) = (*p, *p);
        up[j] += h;
        down[j] -= h;
        let values = |q: &Params| ImpactValues::at(model, q).uncertain(q);
        let (hi, lo) = (values(&up), values(&down));
        for (g, (a, b)) in grad.iter_mut().zip(hi.iter().zip(&lo)) {
            g[j] = (a - b) / (2.0 * h);
        }
    }
    let se: [f64; 11] = std::array::from_fn(|i| sensitivity.standard_error(&Params::from(grad[i])));
    let influence: Vec<DVector<f64>> = grad[11..]
        .iter()
        .map(|g| sensitivity.influence(&Params::from(*g)))
        .collect();
    // Symmetric: each pair once.
    let mut kinematics = [[0.0; 9]; 9];
    for a in 0..9 {
        for b in a..9 {
            let c = sensitivity.covariance(&influence[a], &influence[b]);
            kinematics[a][b] = c;
            kinematics[b][a] = c;
        }
    }
    let mut translation = [[0.0; 6]; 9];
    for (a, (row, influence)) in translation.iter_mut().zip(&influence).enumerate() {
        let through_arm = arm.value_rate[a] - influence.dot(&arm.residual_rate);
        for (r, t) in row.iter_mut().zip(&arm.translation) {
            *r += through_arm * t;
        }
        let h = influence.as_slice();
        for (i, &tau) in tau_s.iter().enumerate() {
            for axis in 0..2 {
                let moved: f64 = rows_along(i, axis).iter().map(|&r| h[r]).sum();
                for (k, b) in translation_basis(tau).iter().enumerate() {
                    row[3 * axis + k] += moved * b;
                }
            }
        }
    }
    let uncertainty = PendulumUncertainty {
        force_n: se[0],
        moment_of_force_n_m: se[1],
        k_alpha_n_m: se[2],
        k_theta_n_m: defined(se[3]),
        arm_inertia_kg_m2: defined(se[4]),
        club_torque_n_m: se[5],
        club_couple_n_m: se[6],
        theta_ddot_rad_s2: se[7],
        phi_ddot_rad_s2: se[8],
        club_speed_m_s: se[9],
        radius_of_curvature_m: se[10],
    };
    (uncertainty, kinematics, translation)
}
