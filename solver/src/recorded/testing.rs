//! Recordings made from the model's own motion (feature `testing`), for tests, examples and
//! benches of the recorded-motion pipeline and of the pendulum fit alike: [`crate::simulate()`]
//! sampled at a frame rate, embedded in a tilted lab frame with the hub away from the origin
//! (or in a plane, rotated and optionally mirrored), with seeded Gaussian marker noise (one
//! level for every marker, or another for the grip), through impact or cut at it, optionally
//! with a ball contact or a hub moving at a constant velocity; and read back in the model's
//! own plane ([`SyntheticRecording::in_plane`]) for [`crate::fit_pendulum`].
//!
//! ```
//! use nearimpact_solver::recorded::testing::SyntheticSwing;
//! let rec = SyntheticSwing { noise_m: 2e-4, ..SyntheticSwing::default() }.record()?;
//! assert_eq!(rec.recording.t_s.len(), 101); // −50 ms to +50 ms at 1000 Hz
//! assert_eq!(rec.recording.t_s[rec.impact_index], 0.0);
//! # Ok::<(), nearimpact_solver::SolverError>(())
//! ```

use crate::error::Parameter;
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

use crate::dynamics::{accelerations, Couples};
use crate::error::{Result, SolverError};
use crate::impact::{ImpactState, LinePosition, Swing, SwingParams};
use crate::model::Model;
use crate::pendulum_fit::InPlaneMotion;
use crate::simulate::{simulate, Sample, SimOptions, DEFAULT_MAX_SAMPLES};

use nearimpact_recording::{Dimensions, Hub, Point, Recording, UnitsSource};

use super::input::Vector;

/// Where the model's plane is put.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Embedding {
    /// In the lab: a model point `(x, y)` goes to `hub_m + rotation · (x, y, 0)`.
    Lab {
        /// A rotation matrix (rows), orthonormal with determinant 1.
        rotation: [[f64; 3]; 3],
        /// Where the hub is, m.
        hub_m: [f64; 3],
    },
    /// In a plane: rotated by `angle_rad`, mirrored in the x axis first if asked, shifted.
    Plane {
        /// Rotation, rad.
        angle_rad: f64,
        /// Mirror `y → −y` before rotating (a left-handed golfer, or left-handed axes).
        mirrored: bool,
        /// Where the hub is, m.
        hub_m: [f64; 2],
    },
}

impl Embedding {
    /// A swing plane tilted 55° from the horizontal and turned 20° about the vertical (z up),
    /// with the hub at (0.35, −0.2, 1.25) m.
    pub fn tilted_lab() -> Embedding {
        let (a, b) = (55f64.to_radians(), 20f64.to_radians());
        let (sa, ca) = a.sin_cos();
        let (sb, cb) = b.sin_cos();
        // Rz(b) · Rx(a)
        let rotation = [
            [cb, -sb * ca, sb * sa],
            [sb, cb * ca, -cb * sa],
            [0.0, sa, ca],
        ];
        Embedding::Lab {
            rotation,
            hub_m: [0.35, -0.2, 1.25],
        }
    }

    /// The model's own plane: a model point `(x, y)` is the planar point `(x, y)`.
    pub fn model_plane() -> Embedding {
        Embedding::Plane {
            angle_rad: 0.0,
            mirrored: false,
            hub_m: [0.0, 0.0],
        }
    }

    /// The model-plane coordinates of a point placed by [`Self::place`] (of a lab point, its
    /// projection onto the plane: what is out of it is dropped).
    pub fn model_point(&self, q: Point) -> [f64; 2] {
        match *self {
            Embedding::Lab { rotation: r, hub_m } => {
                let d = [q[0] - hub_m[0], q[1] - hub_m[1], q[2] - hub_m[2]];
                // The rotation's inverse is its transpose.
                [0, 1].map(|j| r[0][j] * d[0] + r[1][j] * d[1] + r[2][j] * d[2])
            }
            Embedding::Plane {
                angle_rad,
                mirrored,
                hub_m,
            } => {
                let (s, c) = angle_rad.sin_cos();
                let (dx, dy) = (q[0] - hub_m[0], q[1] - hub_m[1]);
                let (x, y) = (c * dx + s * dy, -s * dx + c * dy);
                [x, if mirrored { -y } else { y }]
            }
        }
    }

    /// Whether the embedding's points have 2 coordinates or 3.
    pub fn dimensions(&self) -> Dimensions {
        match self {
            Embedding::Lab { .. } => Dimensions::Three,
            Embedding::Plane { .. } => Dimensions::Two,
        }
    }

    /// The lab (or plane, `z = 0`) coordinates of a model point.
    pub fn place(&self, p: [f64; 2]) -> Point {
        match *self {
            Embedding::Lab { rotation: r, hub_m } => {
                [0, 1, 2].map(|i| hub_m[i] + r[i][0] * p[0] + r[i][1] * p[1])
            }
            Embedding::Plane {
                angle_rad,
                mirrored,
                hub_m,
            } => {
                let y = if mirrored { -p[1] } else { p[1] };
                let (s, c) = angle_rad.sin_cos();
                [
                    hub_m[0] + c * p[0] - s * y,
                    hub_m[1] + s * p[0] + c * y,
                    0.0,
                ]
            }
        }
    }

    /// Gravity `g` (model-plane components) in the embedding's coordinates.
    pub fn place_vector(&self, v: [f64; 2]) -> Vector {
        match *self {
            Embedding::Lab { rotation: r, .. } => {
                Vector::lab([0, 1, 2].map(|i| r[i][0] * v[0] + r[i][1] * v[1]))
            }
            Embedding::Plane {
                angle_rad,
                mirrored,
                ..
            } => {
                let y = if mirrored { -v[1] } else { v[1] };
                let (s, c) = angle_rad.sin_cos();
                Vector::plane([c * v[0] - s * y, s * v[0] + c * y])
            }
        }
    }
}

/// Which hub the recording carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SyntheticHub {
    /// None.
    None,
    /// One fixed point (exact, no noise).
    Fixed,
    /// A point per frame, with the markers' noise.
    PerFrame,
}

/// How to make a recording of the model's motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SyntheticSwing {
    /// The model (default: the paper's).
    pub model: Model,
    /// The swing (default: the paper's section VII case).
    pub swing: SwingParams,
    /// Frame rate, Hz (default: `1000`).
    pub rate_hz: f64,
    /// Recorded time before impact, s (default: `0.05`).
    pub before_s: f64,
    /// Recorded time after impact, s; 0 cuts the recording at impact (default: `0.05`).
    pub after_s: f64,
    /// RMS Gaussian noise per coordinate of every marker, m (default: `0`).
    pub noise_m: f64,
    /// RMS Gaussian noise per coordinate of the grip marker, m, where it differs from
    /// `noise_m` (default: `None`, the grip as noisy as the others).
    pub hands_noise_m: Option<f64>,
    /// Seed of the noise (default: `1`).
    pub seed: u64,
    /// Where the plane goes (default: [`Embedding::tilted_lab`]).
    pub embedding: Embedding,
    /// The hub (default: [`SyntheticHub::PerFrame`]).
    pub hub: SyntheticHub,
    /// A ball contact at impact: after `t = 0` the motion runs at this fraction of its speed
    /// (the model's motion at time `c t`) (default: `None`).
    pub contact_speed_factor: Option<f64>,
    /// The hub, and with it the arms and the club, moves at this velocity at impact in the
    /// model's plane, m/s (default: `[0, 0]`): every point at time `t` is the model's plus
    /// `v t + ½ a t²` (with [`Self::hub_acceleration_m_s2`]). A uniform motion changes no
    /// force or torque (the frame stays inertial), so the model's loads stay the truth; the
    /// truth's speeds, angles and path radius are those about the moving hub, not the lab's.
    pub hub_velocity_m_s: [f64; 2],
    /// The hub's constant acceleration in the model's plane, m/s² (default: `[0, 0]`). The
    /// motion about the hub stays the model's, so the lab's loads differ from the model's by
    /// the club's share of the hub's acceleration, and the truth's loads are the lab's: `F`
    /// plus `M2 a`, `Mα` plus its moment `−⟨R2⟩ u × M2 a`, `Kα` minus that moment (`Tα` is
    /// unchanged; model.md §8). The [`SyntheticRecording::samples`] stay the model's.
    pub hub_acceleration_m_s2: [f64; 2],
    /// A departure from the model's constant couples: both change linearly in time, by this
    /// fraction of their values at impact over [`COUPLE_CHANGE_SPAN_S`] (default: `0`, the
    /// model's constant couples). `K(t) = K(0) (1 + couple_change · t / 0.03 s)`: with `0.2`
    /// the couples 30 ms before impact are 80 % of those at impact. The motion is integrated
    /// from the model's state at impact under those couples (classical Runge–Kutta, 32 steps
    /// per frame), so the state, the couples and the loads at impact — the truth — stay the
    /// model's while the motion around it departs from any constant-couple pendulum. The
    /// [`SyntheticRecording::samples`] then hold the new motion's angles, rates and
    /// positions; their other fields stay the constant-couple motion's.
    pub couple_change: f64,
}

/// The span over which [`SyntheticSwing::couple_change`] is the couples' change, s: `0.03`.
pub const COUPLE_CHANGE_SPAN_S: f64 = 0.03;

/// Integration steps per frame interval for [`SyntheticSwing::couple_change`]: `32`.
const RAMP_SUBSTEPS: usize = 32;

impl Default for SyntheticSwing {
    fn default() -> Self {
        SyntheticSwing {
            model: Model::paper(),
            swing: SwingParams::default(),
            rate_hz: 1000.0,
            before_s: 0.05,
            after_s: 0.05,
            noise_m: 0.0,
            seed: 1,
            embedding: Embedding::tilted_lab(),
            hub: SyntheticHub::PerFrame,
            contact_speed_factor: None,
            hands_noise_m: None,
            hub_velocity_m_s: [0.0, 0.0],
            hub_acceleration_m_s2: [0.0, 0.0],
            couple_change: 0.0,
        }
    }
}

/// A recording of the model's motion, with the truth it was made from.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticRecording {
    /// The recording, as [`super::analyze`] takes it: frame times, s (impact at 0, given
    /// frame by frame), the grip and the head per frame, and the hub ([`SyntheticHub`]), in
    /// metres.
    pub recording: Recording,
    /// The model's impact state: the truth at `t = 0`.
    pub truth: ImpactState,
    /// The frame at `t = 0`.
    pub impact_index: usize,
    /// The noise-free samples, frame by frame (after a contact, those of the slowed motion,
    /// with its times).
    pub samples: Vec<Sample>,
}

/// A recording in the model's plane and axes (hub at impact at the origin, `y` along the
/// head's velocity at impact), as [`crate::fit_pendulum`] takes it.
#[derive(Debug, Clone, PartialEq)]
pub struct InPlaneRecording {
    /// Frame times, s.
    pub t_s: Vec<f64>,
    /// Grip per frame, m.
    pub grip_m: Vec<[f64; 2]>,
    /// Head per frame, m.
    pub head_m: Vec<[f64; 2]>,
    /// The impact frame.
    pub impact_index: usize,
}

impl InPlaneRecording {
    /// The recording as [`crate::fit_pendulum`] takes it.
    pub fn motion(&self) -> InPlaneMotion<'_> {
        InPlaneMotion {
            t_s: &self.t_s,
            grip_m: &self.grip_m,
            head_m: &self.head_m,
        }
    }
}

impl SyntheticRecording {
    /// The markers in the model's plane and axes: each point taken back through the
    /// embedding (a lab point's component out of the plane, noise included, is dropped).
    pub fn in_plane(&self, embedding: &Embedding) -> InPlaneRecording {
        let back = |points: &[Option<Point>]| -> Vec<[f64; 2]> {
            points
                .iter()
                .map(|p| p.map_or([f64::NAN; 2], |p| embedding.model_point(p)))
                .collect()
        };
        InPlaneRecording {
            t_s: self.recording.t_s.clone(),
            grip_m: back(&self.recording.hands_m),
            head_m: back(&self.recording.head_m),
            impact_index: self.impact_index,
        }
    }
}

/// A rate, a window after impact and a noise: what the accuracy study varies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capture {
    /// Frame rate, Hz.
    pub rate_hz: f64,
    /// Recorded time after impact, s (0: cut at impact).
    pub after_s: f64,
    /// RMS marker noise per coordinate, m.
    pub noise_m: f64,
    /// Seed of the noise.
    pub seed: u64,
}

impl SyntheticSwing {
    /// The accuracy study's recording: the paper's swing in the tilted lab with a hub per
    /// frame, 100 ms before impact, captured as `capture` says.
    ///
    /// # Example
    /// ```
    /// use nearimpact_solver::recorded::testing::{Capture, SyntheticSwing};
    /// let capture = Capture { rate_hz: 500.0, after_s: 0.0, noise_m: 0.0, seed: 0 };
    /// assert_eq!(SyntheticSwing::study(capture).record()?.recording.t_s.len(), 51);
    /// # Ok::<(), nearimpact_solver::SolverError>(())
    /// ```
    pub fn study(capture: Capture) -> SyntheticSwing {
        SyntheticSwing {
            rate_hz: capture.rate_hz,
            before_s: 0.1,
            after_s: capture.after_s,
            noise_m: capture.noise_m,
            seed: capture.seed,
            ..SyntheticSwing::default()
        }
    }

    /// The paper's section VII swing with another `ξ`, `y / y_max` and speed, the rest
    /// [`SyntheticSwing::default`].
    ///
    /// # Example
    /// ```
    /// use nearimpact_solver::recorded::testing::SyntheticSwing;
    /// let rec = SyntheticSwing::swing(0.8, 0.2, 40.0).record()?;
    /// assert!((rec.truth.club_speed_m_s - 40.0).abs() < 1e-12);
    /// # Ok::<(), nearimpact_solver::SolverError>(())
    /// ```
    pub fn swing(xi: f64, y_frac: f64, club_speed_m_s: f64) -> SyntheticSwing {
        SyntheticSwing {
            swing: SwingParams {
                xi,
                position: LinePosition::Fraction(y_frac),
                club_speed_m_s,
                ..SwingParams::default()
            },
            ..SyntheticSwing::default()
        }
    }

    /// Makes the recording.
    ///
    /// # Errors
    /// Those of [`crate::simulate()`]; [`SolverError::InvalidParameter`] on `noise_m` or
    /// `hands_noise_m` when it is negative or not finite, on `contact_speed_factor` outside
    /// `(0, 1]`, and on `hub_velocity_m_s` or `hub_acceleration_m_s2` when not finite.
    pub fn record(&self) -> Result<SyntheticRecording> {
        let swing = Swing::new(self.swing)?;
        let h = 1.0 / self.rate_hz;
        let run = |t_start_s: f64, t_end_s: f64, interval: f64| {
            simulate(
                &self.model,
                &swing,
                &SimOptions {
                    t_start_s,
                    t_end_s,
                    sample_interval_s: interval,
                    tolerance: 1e-12,
                    max_samples: DEFAULT_MAX_SAMPLES,
                    ..SimOptions::default()
                },
            )
        };
        let normal = |parameter: Parameter, sigma: f64| {
            Normal::new(0.0, sigma)
                .ok()
                .filter(|_| sigma.is_finite())
                .ok_or_else(|| SolverError::InvalidParameter {
                    parameter,
                    value: sigma,
                    reason: "must be a finite number, 0 or more".into(),
                })
        };
        let noise = normal(Parameter::Noise, self.noise_m)?;
        let hands_noise = normal(
            Parameter::HandsNoise,
            self.hands_noise_m.unwrap_or(self.noise_m),
        )?;
        for (parameter, v) in [
            (Parameter::HubVelocity, self.hub_velocity_m_s),
            (Parameter::HubAcceleration, self.hub_acceleration_m_s2),
        ] {
            if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                return Err(SolverError::InvalidParameter {
                    parameter,
                    value: *x,
                    reason: "must be finite".into(),
                });
            }
        }
        // A window of at least the 4 samples the simulation needs, cut back afterwards.
        let sim = run(-self.before_s, self.after_s.max(4.0 * h), h)?;
        let mut samples: Vec<Sample> = sim
            .samples
            .iter()
            .filter(|s| s.t_s <= self.after_s * (1.0 + 1e-9) + 1e-12)
            .copied()
            .collect();
        if let Some(c) = self.contact_speed_factor {
            if !(c > 0.0 && c <= 1.0) {
                return Err(SolverError::InvalidParameter {
                    parameter: Parameter::ContactSpeedFactor,
                    value: c,
                    reason: "must be greater than 0 and at most 1".into(),
                });
            }
            let slow = run(0.0, (self.after_s * c).max(4.0 * c * h), c * h)?;
            samples.retain(|s| s.t_s <= 0.0);
            let after = slow
                .samples
                .iter()
                .skip(1)
                .take_while(|s| s.t_s <= self.after_s * c * (1.0 + 1e-9) + 1e-12);
            samples.extend(after.map(|s| Sample {
                t_s: s.t_s / c,
                ..*s
            }));
        }
        if self.couple_change != 0.0 {
            if !self.couple_change.is_finite() || self.contact_speed_factor.is_some() {
                return Err(SolverError::InvalidParameter {
                    parameter: Parameter::CoupleChange,
                    value: self.couple_change,
                    reason: "must be finite, and without a contact_speed_factor".into(),
                });
            }
            ramp_couples(
                &self.model,
                &sim.impact,
                self.couple_change,
                h,
                &mut samples,
            );
        }
        let impact_index = samples.iter().position(|s| s.t_s == 0.0).unwrap_or(0);
        let mut rng = StdRng::seed_from_u64(self.seed);
        let dimensions = self.embedding.dimensions();
        let mut jitter = |p: [f64; 2], t: f64, noise: &Normal<f64>| -> Point {
            let ([vx, vy], [ax, ay]) = (self.hub_velocity_m_s, self.hub_acceleration_m_s2);
            let drift = |v: f64, a: f64| v * t + 0.5 * a * t * t;
            let placed = self
                .embedding
                .place([p[0] + drift(vx, ax), p[1] + drift(vy, ay)]);
            if noise.std_dev() == 0.0 {
                return placed;
            }
            let [x, y, z] = placed;
            let mut noisy = |v: f64| v + noise.sample(&mut rng);
            match dimensions {
                Dimensions::Three => [x, y, z].map(noisy),
                Dimensions::Two => [noisy(x), noisy(y), 0.0],
            }
        };
        let mut hands_m = Vec::with_capacity(samples.len());
        let mut head_m = Vec::with_capacity(samples.len());
        let mut hub = Vec::with_capacity(samples.len());
        for s in &samples {
            hands_m.push(Some(jitter(
                [s.hands_x_m, s.hands_y_m],
                s.t_s,
                &hands_noise,
            )));
            head_m.push(Some(jitter([s.head_x_m, s.head_y_m], s.t_s, &noise)));
            if self.hub == SyntheticHub::PerFrame {
                hub.push(Some(jitter([0.0, 0.0], s.t_s, &noise)));
            }
        }
        let hub_m = match self.hub {
            SyntheticHub::None => None,
            SyntheticHub::Fixed => Some(Hub::Fixed(self.embedding.place([0.0, 0.0]))),
            SyntheticHub::PerFrame => Some(Hub::PerFrame(hub)),
        };
        Ok(SyntheticRecording {
            recording: Recording {
                t_s: samples.iter().map(|s| s.t_s).collect(),
                frame_rate_hz: None,
                dimensions,
                hands_m,
                head_m,
                hub_m,
                labels: Vec::new(),
                events: Vec::new(),
                units_source: UnitsSource::Metres,
                warnings: Vec::new(),
            },
            truth: self.lab_truth(sim.impact),
            impact_index,
            samples,
        })
    }

    /// The model's impact state with the loads the lab sees under the hub's acceleration
    /// (model.md §8: `F = M2 a_C`, `Mα = (G − C) × F`, `Kα = Tα − Mα`).
    fn lab_truth(&self, mut s: ImpactState) -> ImpactState {
        let [ax, ay] = self.hub_acceleration_m_s2;
        let p = self.model.params();
        let (fx, fy) = (p.club_mass_kg * ax, p.club_mass_kg * ay);
        let (sin, cos) = s.phi_rad.sin_cos();
        // G − C = −⟨R2⟩ u
        let moment = -p.club_cm_distance_m * (cos * fy - sin * fx);
        s.force_x_n += fx;
        s.force_y_n += fy;
        s.force_n = s.force_x_n.hypot(s.force_y_n);
        s.moment_of_force_n_m += moment;
        // Tα is unchanged, so Kα = Tα − Mα takes the opposite of the moment's change.
        s.k_alpha_n_m -= moment;
        s
    }
}

/// Re-integrates `samples` (1/`h` apart, `t = 0` among them) from the impact state under
/// couples changing linearly in time (see [`SyntheticSwing::couple_change`]), and puts the
/// new motion's angles, rates and positions in them.
fn ramp_couples(model: &Model, at: &ImpactState, change: f64, h: f64, samples: &mut [Sample]) {
    let p = model.params();
    let (r1, r2, r2cm) = (p.arm_length_m, p.club_length_m, p.club_cm_distance_m);
    let couples = |t: f64| {
        let f = 1.0 + change * t / COUPLE_CHANGE_SPAN_S;
        Couples {
            k_theta_n_m: at.k_theta_n_m * f,
            k_alpha_n_m: at.k_alpha_n_m * f,
        }
    };
    // State (θ, φ, θ̇, φ̇); its rate under the couples at time t.
    let rate = |t: f64, y: [f64; 4]| -> [f64; 4] {
        let alpha = y[0] - y[1];
        let (tdd, pdd) = accelerations(model, &couples(t), alpha.sin_cos(), (y[2], y[3]));
        [y[2], y[3], tdd, pdd]
    };
    let step = |t: f64, y: [f64; 4], dt: f64| -> [f64; 4] {
        let add = |a: [f64; 4], b: [f64; 4], c: f64| [0, 1, 2, 3].map(|i| a[i] + c * b[i]);
        let k1 = rate(t, y);
        let k2 = rate(t + 0.5 * dt, add(y, k1, 0.5 * dt));
        let k3 = rate(t + 0.5 * dt, add(y, k2, 0.5 * dt));
        let k4 = rate(t + dt, add(y, k3, dt));
        [0, 1, 2, 3].map(|i| y[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
    };
    let start = [
        at.theta_rad,
        at.phi_rad,
        at.theta_dot_rad_s,
        at.phi_dot_rad_s,
    ];
    let Some(i0) = samples.iter().position(|s| s.t_s == 0.0) else {
        return;
    };
    let put = |s: &mut Sample, y: [f64; 4]| {
        let (tdd, pdd) = {
            let r = rate(s.t_s, y);
            (r[2], r[3])
        };
        let (st, ct) = y[0].sin_cos();
        let (sp, cp) = y[1].sin_cos();
        s.theta_rad = y[0];
        s.phi_rad = y[1];
        s.alpha_rad = y[0] - y[1];
        s.theta_dot_rad_s = y[2];
        s.phi_dot_rad_s = y[3];
        s.theta_ddot_rad_s2 = tdd;
        s.phi_ddot_rad_s2 = pdd;
        s.hands_x_m = r1 * ct;
        s.hands_y_m = r1 * st;
        s.head_x_m = r1 * ct + r2 * cp;
        s.head_y_m = r1 * st + r2 * sp;
        s.cm_x_m = r1 * ct + r2cm * cp;
        s.cm_y_m = r1 * st + r2cm * sp;
    };
    for direction in [1.0, -1.0] {
        let (mut t, mut y) = (0.0, start);
        let dt = direction * h / RAMP_SUBSTEPS as f64;
        let range: Vec<usize> = if direction > 0.0 {
            (i0 + 1..samples.len()).collect()
        } else {
            (0..i0).rev().collect()
        };
        for i in range {
            for _ in 0..RAMP_SUBSTEPS {
                y = step(t, y, dt);
                t += dt;
            }
            put(&mut samples[i], y);
        }
    }
}

/// `|estimate / truth − 1|`.
pub fn relative_error(estimate: f64, truth: f64) -> f64 {
    (estimate / truth - 1.0).abs()
}

/// The `q`-quantile (0 to 1) of `values` by the nearest rank (the median of 20 is the 10th
/// smallest); NaN for no values.
///
/// # Example
/// ```
/// use nearimpact_solver::recorded::testing::quantile;
/// assert_eq!(quantile(&[3.0, 1.0, 2.0, 4.0], 0.5), 2.0);
/// assert_eq!(quantile(&[3.0, 1.0, 2.0, 4.0], 0.9), 4.0);
/// ```
pub fn quantile(values: &[f64], q: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let rank = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[rank - 1]
}
