//! Recordings made from the model's own motion, for the pendulum fit's tests, example and
//! bench (included by `#[path]`): the solver's simulation sampled at a frame rate, in the
//! plane, through impact or cut at it, with seeded Gaussian marker noise; and the local
//! polynomial estimate the pendulum fit is measured against.

#![allow(dead_code)] // each includer uses part of it

use nalgebra::{DMatrix, DVector};
use nearimpact_solver::{
    simulate, ImpactState, InPlaneMotion, LinePosition, Model, SimOptions, Swing, SwingParams,
};
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

/// How a recording is taken.
#[derive(Debug, Clone, Copy)]
pub struct Capture {
    /// Frame rate, Hz.
    pub rate_hz: f64,
    /// Frames this far before impact, s; as far after it when `through`.
    pub span_s: f64,
    /// Frames on both sides of impact (else the recording ends at impact).
    pub through: bool,
}

/// A noise-free recording and the model's values at its impact frame.
#[derive(Debug, Clone)]
pub struct Recording {
    pub t_s: Vec<f64>,
    pub grip_m: Vec<[f64; 2]>,
    pub head_m: Vec<[f64; 2]>,
    pub impact_index: usize,
    pub truth: ImpactState,
}

impl Recording {
    pub fn motion(&self) -> InPlaneMotion<'_> {
        InPlaneMotion {
            t_s: &self.t_s,
            grip_m: &self.grip_m,
            head_m: &self.head_m,
        }
    }

    /// A copy with independent Gaussian errors of `sigma_m` on every coordinate.
    pub fn noisy(&self, sigma_m: f64, rng: &mut StdRng) -> Recording {
        let normal = Normal::new(0.0, sigma_m).expect("a valid standard deviation");
        let mut jitter = |p: &[f64; 2]| [p[0] + normal.sample(rng), p[1] + normal.sample(rng)];
        Recording {
            grip_m: self.grip_m.iter().map(&mut jitter).collect(),
            head_m: self.head_m.iter().map(&mut jitter).collect(),
            ..self.clone()
        }
    }
}

/// The paper's section VII swing with another `ξ`, `y_frac` and speed.
pub fn swing(xi: f64, y_frac: f64, club_speed_m_s: f64) -> Swing {
    Swing::new(SwingParams {
        xi,
        position: LinePosition::Fraction(y_frac),
        club_speed_m_s,
        ..SwingParams::default()
    })
    .expect("a valid swing")
}

/// The paper's case: 100 mph, `ξ = 1`, `y = 0.5 y_max`.
pub fn paper_swing() -> Swing {
    swing(1.0, 0.5, 44.704)
}

/// The motion of `swing` under `model` sampled as `capture` says, in the model's plane.
pub fn record(model: &Model, swing: &Swing, capture: Capture) -> Recording {
    let opts = SimOptions {
        t_start_s: -capture.span_s,
        t_end_s: if capture.through { capture.span_s } else { 0.0 },
        sample_interval_s: 1.0 / capture.rate_hz,
        tolerance: 1e-13,
        ..SimOptions::default()
    };
    let sim = simulate(model, swing, &opts).expect("the model's swing simulates");
    Recording {
        t_s: sim.samples.iter().map(|s| s.t_s).collect(),
        grip_m: sim
            .samples
            .iter()
            .map(|s| [s.hands_x_m, s.hands_y_m])
            .collect(),
        head_m: sim
            .samples
            .iter()
            .map(|s| [s.head_x_m, s.head_y_m])
            .collect(),
        impact_index: sim
            .samples
            .iter()
            .position(|s| s.t_s == 0.0)
            .expect("t = 0 is a sample"),
        truth: sim.impact,
    }
}

/// A seeded generator, so that every run sees the same noise.
pub fn rng(seed: u64) -> StdRng {
    StdRng::seed_from_u64(seed)
}

/// Force, moment of force and couple at impact.
#[derive(Debug, Clone, Copy)]
pub struct Estimate {
    pub force_n: f64,
    pub moment_of_force_n_m: f64,
    pub k_alpha_n_m: f64,
}

/// The model-free estimate the pendulum fit improves on: a local polynomial of `degree` in
/// time fitted by least squares to the club's angle `φ` (unwrapped) and to its centre of
/// mass `C = G + ⟨R2⟩ u` over the frames within `span_s` of impact (the last `span_s` cut
/// at impact, `± span_s / 2` through it), differentiated at impact; then model.md §8:
/// `F = M2 C̈`, `Mα = (G − C) × F`, `Tα = I2,cm φ̈`, `Kα = Tα − Mα`.
pub fn local_polynomial(model: &Model, rec: &Recording, degree: usize, span_s: f64) -> Estimate {
    let p = model.params();
    let t0 = rec.t_s[rec.impact_index];
    let through = rec.impact_index + 1 < rec.t_s.len();
    let reach = if through { span_s / 2.0 } else { span_s } * (1.0 + 1e-9);
    let frames: Vec<usize> = (0..rec.t_s.len())
        .filter(|&i| (rec.t_s[i] - t0).abs() <= reach)
        .collect();
    let shaft = |i: usize| {
        let (g, h) = (rec.grip_m[i], rec.head_m[i]);
        let (dx, dy) = (h[0] - g[0], h[1] - g[1]);
        let len = dx.hypot(dy);
        [dx / len, dy / len]
    };
    // φ unwrapped from the impact frame outwards, each turn in (−π, π].
    let u0 = shaft(rec.impact_index);
    let phi: Vec<f64> = frames
        .iter()
        .map(|&i| {
            let u = shaft(i);
            u0[1].atan2(u0[0]) + (u0[0] * u[1] - u0[1] * u[0]).atan2(u0[0] * u[0] + u0[1] * u[1])
        })
        .collect();
    let cm: Vec<[f64; 2]> = frames
        .iter()
        .map(|&i| {
            let (g, u) = (rec.grip_m[i], shaft(i));
            [
                g[0] + p.club_cm_distance_m * u[0],
                g[1] + p.club_cm_distance_m * u[1],
            ]
        })
        .collect();
    // Time in units of the span, for a well-conditioned basis.
    let s: Vec<f64> = frames.iter().map(|&i| (rec.t_s[i] - t0) / span_s).collect();
    let second_derivative = |values: &[f64]| {
        let basis = DMatrix::from_fn(s.len(), degree + 1, |r, c| s[r].powi(c as i32));
        let coeffs = basis
            .svd(true, true)
            .solve(&DVector::from_column_slice(values), 1e-14)
            .expect("a least-squares polynomial");
        2.0 * coeffs[2] / (span_s * span_s)
    };
    let phi_ddot = second_derivative(&phi);
    let cx: Vec<f64> = cm.iter().map(|c| c[0]).collect();
    let cy: Vec<f64> = cm.iter().map(|c| c[1]).collect();
    let (fx, fy) = (
        p.club_mass_kg * second_derivative(&cx),
        p.club_mass_kg * second_derivative(&cy),
    );
    let u = shaft(rec.impact_index);
    // G − C = −⟨R2⟩ u at the impact frame
    let (rx, ry) = (-p.club_cm_distance_m * u[0], -p.club_cm_distance_m * u[1]);
    let moment = rx * fy - ry * fx;
    Estimate {
        force_n: fx.hypot(fy),
        moment_of_force_n_m: moment,
        k_alpha_n_m: p.club_inertia_cm_kg_m2 * phi_ddot - moment,
    }
}

/// `|estimate / truth − 1|`.
pub fn relative_error(estimate: f64, truth: f64) -> f64 {
    (estimate / truth - 1.0).abs()
}

/// The `q`-quantile (0 to 1) of `values`, by the nearest rank.
pub fn quantile(values: &[f64], q: f64) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let rank = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[rank - 1]
}
