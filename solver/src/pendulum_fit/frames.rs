//! The recording's frames in the fit's window, the lengths measured over them, and the
//! start of the fit read off them.

use super::model::{pose_at, Params};
use super::{
    InPlaneMotion, PendulumOptions, MAX_PENDULUM_FRAMES, MAX_PENDULUM_WINDOW_S,
    MIN_PENDULUM_FRAMES, WINDOW_SLACK,
};
use crate::dynamics::{couples_for, AngularMotion};
use crate::error::{finite, Parameter, Result, SolverError};
use crate::model::{Model, ModelParams};
use nalgebra::{Matrix3, Vector3};

/// The frames of the window, times counted from the impact frame.
pub(super) struct Frames {
    pub(super) t_impact_s: f64,
    pub(super) tau_s: Vec<f64>,
    pub(super) grip: Vec<[f64; 2]>,
    pub(super) head: Vec<[f64; 2]>,
    /// Index of the impact frame in these vectors.
    pub(super) impact: usize,
}

impl Frames {
    /// Validates the recording and options and collects the frames within the window,
    /// looking only at those (and their neighbours), so that the work does not grow with
    /// the length of the recording.
    pub(super) fn select(
        motion: &InPlaneMotion<'_>,
        impact_index: usize,
        opts: &PendulumOptions,
    ) -> Result<Frames> {
        let invalid = |parameter: Parameter, value: f64, reason: String| {
            Err(SolverError::InvalidParameter {
                parameter,
                value,
                reason,
            })
        };
        let window = finite(Parameter::PendulumWindow, opts.window_s)?;
        if window <= 0.0 || window > MAX_PENDULUM_WINDOW_S {
            return invalid(
                Parameter::PendulumWindow,
                window,
                format!("must be greater than 0 and at most {MAX_PENDULUM_WINDOW_S} s"),
            );
        }
        let n = motion.t_s.len();
        for (parameter, len) in [
            (Parameter::HandsPosition, motion.grip_m.len()),
            (Parameter::HeadPosition, motion.head_m.len()),
        ] {
            if len != n {
                return invalid(
                    parameter,
                    len as f64,
                    format!("has {len} frames but t_s has {n}"),
                );
            }
        }
        if impact_index >= n {
            return invalid(
                Parameter::ImpactTime,
                impact_index as f64,
                format!("the impact frame index must be below the {n} frames"),
            );
        }
        let t = motion.t_s;
        let t0 = finite(Parameter::Times, t[impact_index])?;
        let reach = window * (1.0 + WINDOW_SLACK);
        let mut first = impact_index;
        while first > 0 && t0 - t[first - 1] <= reach {
            first -= 1;
        }
        let mut last = impact_index;
        while last + 1 < n && t[last + 1] - t0 <= reach {
            last += 1;
        }
        // A NaN time or a decreasing one stops the walk above; look one frame further to
        // report it instead of silently shortening the window.
        let lo = first.saturating_sub(1);
        let hi = (last + 1).min(n - 1);
        for i in lo..=hi {
            finite(Parameter::Times, t[i])?;
            if i > lo && t[i] <= t[i - 1] {
                return invalid(
                    Parameter::Times,
                    t[i],
                    format!("must increase: frame {i} is not later than frame {}", i - 1),
                );
            }
        }
        let offset = finite(Parameter::ImpactTime, opts.impact_offset_s)?;
        let next = t.get(impact_index + 1).map_or(f64::INFINITY, |t1| t1 - t0);
        if !(0.0..next).contains(&offset) {
            return invalid(
                Parameter::ImpactTime,
                offset,
                format!(
                    "the impact's offset from its frame must be at least 0 and less than the \
                     {next} s to the next frame"
                ),
            );
        }
        let count = last - first + 1;
        if count > MAX_PENDULUM_FRAMES {
            return Err(SolverError::LimitExceeded {
                parameter: Parameter::PendulumWindow,
                what: "frames in the pendulum fit's window",
                limit: MAX_PENDULUM_FRAMES,
                requested: count,
            });
        }
        if count < MIN_PENDULUM_FRAMES {
            return invalid(
                Parameter::PendulumWindow,
                window,
                format!(
                    "the window holds {count} frame(s) around the impact; the pendulum fit \
                     needs at least {MIN_PENDULUM_FRAMES}: widen it or record faster"
                ),
            );
        }
        for (parameter, points) in [
            (Parameter::HandsPosition, motion.grip_m),
            (Parameter::HeadPosition, motion.head_m),
        ] {
            if let Some(i) = (first..=last).find(|&i| !points[i].iter().all(|c| c.is_finite())) {
                return invalid(
                    parameter,
                    f64::NAN,
                    format!("the point of frame {i} is missing or not finite"),
                );
            }
        }
        Ok(Frames {
            t_impact_s: t0 + offset,
            tau_s: t[first..=last]
                .iter()
                .map(|ti| ti - (t0 + offset))
                .collect(),
            grip: motion.grip_m[first..=last].to_vec(),
            head: motion.head_m[first..=last].to_vec(),
            impact: impact_index - first,
        })
    }

    /// The shortest interval between consecutive frames, s.
    pub(super) fn min_interval_s(&self) -> f64 {
        self.tau_s
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min)
    }

    pub(super) fn len(&self) -> usize {
        self.tau_s.len()
    }
}

/// The model with the recording's lengths: `R1` = mean `|G|`, `R2` = mean `|H − G|`.
pub(super) fn measured_model(model: &Model, frames: &Frames) -> Result<Model> {
    let n = frames.len() as f64;
    let r1 = frames.grip.iter().map(|g| g[0].hypot(g[1])).sum::<f64>() / n;
    let r2 = frames
        .grip
        .iter()
        .zip(&frames.head)
        .map(|(g, h)| (h[0] - g[0]).hypot(h[1] - g[1]))
        .sum::<f64>()
        / n;
    Model::new(ModelParams {
        arm_length_m: r1,
        club_length_m: r2,
        ..*model.params()
    })
    .map_err(|e| match e {
        SolverError::InvalidParameter {
            parameter,
            value,
            reason,
        } => SolverError::InvalidParameter {
            parameter,
            value,
            reason: format!("as measured over the pendulum fit's window, {reason}"),
        },
        other => other,
    })
}

/// The starting point of the fit, and the scale of each unknown (for difference steps).
pub(super) struct Start {
    pub(super) p: Params,
    pub(super) scale: Params,
    /// The larger angular speed, rad/s, which sets the integration step.
    pub(super) omega_rad_s: f64,
}

/// Angles unwrapped frame to frame, a quadratic in time fitted to each, and the couples that
/// produce that motion at impact (§3, "Solved for the couples").
pub(super) fn initial_guess(model: &Model, frames: &Frames) -> Start {
    let grip_angle = |i: usize| frames.grip[i];
    let shaft = |i: usize| {
        let (g, h) = (frames.grip[i], frames.head[i]);
        [h[0] - g[0], h[1] - g[1]]
    };
    let theta = quadratic_fit(frames, unwrapped(frames, grip_angle));
    let phi = quadratic_fit(frames, unwrapped(frames, shaft));
    let pose = pose_at(theta[0], phi[0]);
    let motion = AngularMotion {
        theta_dot_rad_s: theta[1],
        phi_dot_rad_s: phi[1],
        theta_ddot_rad_s2: theta[2],
        phi_ddot_rad_s2: phi[2],
    };
    let k = couples_for(model, &pose, &motion);
    let span = frames.tau_s[frames.len() - 1] - frames.tau_s[0];
    let omega = theta[1].abs().max(phi[1].abs()).max(1.0 / span);
    // The drive g = (Kθ − Kα) / A with the model's A; β = 1 is the model's A.
    let g = (k.k_theta_n_m - k.k_alpha_n_m) / model.a_kg_m2();
    let g_scale = g.abs().max(omega * omega);
    let k_scale = k.k_alpha_n_m.abs().max(model.b_kg_m2() * omega * omega);
    Start {
        p: Params::from([
            theta[0],
            phi[0],
            theta[1],
            phi[1],
            g,
            k.k_alpha_n_m,
            1.0,
            0.0,
            0.0,
        ]),
        scale: Params::from([
            1.0,
            1.0,
            omega,
            omega,
            g_scale,
            k_scale,
            1.0,
            g_scale / span,
            k_scale / span,
        ]),
        omega_rad_s: omega,
    }
}

/// The direction angle of `v(i)` at every frame, continuous from frame to frame (each turn
/// taken in `(−π, π]`), starting from its `atan2` at the impact frame.
pub(super) fn unwrapped(frames: &Frames, v: impl Fn(usize) -> [f64; 2]) -> Vec<f64> {
    let turn =
        |a: [f64; 2], b: [f64; 2]| (a[0] * b[1] - a[1] * b[0]).atan2(a[0] * b[0] + a[1] * b[1]);
    let n = frames.len();
    let mut angle = vec![0.0; n];
    let i0 = frames.impact;
    let v0 = v(i0);
    angle[i0] = v0[1].atan2(v0[0]);
    for i in i0 + 1..n {
        angle[i] = angle[i - 1] + turn(v(i - 1), v(i));
    }
    for i in (0..i0).rev() {
        angle[i] = angle[i + 1] - turn(v(i), v(i + 1));
    }
    angle
}

/// Least-squares `f(τ) ≈ c0 + c1 τ + ½ c2 τ²`, returned as `[c0, c1, c2]` (value, rate and
/// acceleration at impact). Falls back to the impact frame's value at rest if the normal
/// equations are singular (they are not for five distinct times).
pub(super) fn quadratic_fit(frames: &Frames, f: Vec<f64>) -> [f64; 3] {
    let span = frames.tau_s[frames.len() - 1] - frames.tau_s[0];
    let mut normal = Matrix3::zeros();
    let mut rhs = Vector3::zeros();
    for (tau, fi) in frames.tau_s.iter().zip(&f) {
        let s = tau / span;
        let basis = Vector3::new(1.0, s, 0.5 * s * s);
        normal += basis * basis.transpose();
        rhs += basis * *fi;
    }
    match normal.cholesky().map(|c| c.solve(&rhs)) {
        Some(c) if c.iter().all(|x| x.is_finite()) => [c[0], c[1] / span, c[2] / (span * span)],
        _ => [f[frames.impact], 0.0, 0.0],
    }
}
