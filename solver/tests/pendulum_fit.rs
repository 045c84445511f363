//! The pendulum fit to a recording (`pendulum_fit`), on recordings made from the model's own
//! motion (`recorded::testing`: the solver's simulation sampled at 500, 1000 and 2000 Hz in
//! the model's plane, through impact and cut at it, with and without seeded Gaussian marker
//! noise): the values at impact against the model's, the honesty of the standard errors, the
//! comparison with a local polynomial, the errors, and totality over arbitrary inputs
//! (proptest). The fit inside the recorded-motion pipeline is tested in `recorded.rs`.

use nearimpact_solver::recorded::testing::{
    quantile, relative_error, Embedding, InPlaneRecording, SyntheticHub, SyntheticSwing,
};
use nearimpact_solver::recorded::{
    values_at_impact, EstimatorInput, ImpactEstimator, LocalPolynomial,
};
use nearimpact_solver::Parameter;
use nearimpact_solver::{
    fit_pendulum, Convergence, ImpactState, InPlaneMotion, Model, ModelParams, PendulumFit,
    PendulumOptions, SolverError, MAX_PENDULUM_FRAMES, MAX_PENDULUM_WINDOW_S, MIN_PENDULUM_FRAMES,
};
use proptest::prelude::*;

/// Relative error allowed on noise-free recordings. The targets are 0.5 % through impact
/// and 1 % cut at it; the model is exact for these recordings, so the fit must do far
/// better: what is left is the fixed-step integration's error.
const NOISE_FREE: f64 = 1e-5;
/// Marker noise of the noisy recordings, m (0.2 mm).
const SIGMA_M: f64 = 0.2e-3;

/// The paper's swing recorded in the model's plane at `rate_hz`, 30 ms before impact and as
/// long after it when `through`, without a hub (the fit's origin is the hub).
fn capture(rate_hz: f64, through: bool) -> SyntheticSwing {
    SyntheticSwing {
        rate_hz,
        before_s: 0.03,
        after_s: if through { 0.03 } else { 0.0 },
        embedding: Embedding::model_plane(),
        hub: SyntheticHub::None,
        ..SyntheticSwing::default()
    }
}

/// `swing` with the model's swing of `ξ`, `y / y_max` and speed.
fn with_swing(swing: SyntheticSwing, xi: f64, y_frac: f64, speed: f64) -> SyntheticSwing {
    SyntheticSwing {
        swing: SyntheticSwing::swing(xi, y_frac, speed).swing,
        ..swing
    }
}

/// `swing` with 0.2 mm of noise drawn from `seed`.
fn noisy(swing: SyntheticSwing, seed: u64) -> SyntheticSwing {
    SyntheticSwing {
        noise_m: SIGMA_M,
        seed,
        ..swing
    }
}

/// A recording in the model's plane, and the model's state at its impact frame.
#[derive(Clone)]
struct Recording {
    t_s: Vec<f64>,
    grip_m: Vec<[f64; 2]>,
    head_m: Vec<[f64; 2]>,
    impact_index: usize,
    truth: ImpactState,
}

impl Recording {
    fn motion(&self) -> InPlaneMotion<'_> {
        InPlaneMotion {
            t_s: &self.t_s,
            grip_m: &self.grip_m,
            head_m: &self.head_m,
        }
    }
}

fn record(swing: SyntheticSwing) -> Recording {
    let r = swing.record().expect("the model's swing simulates");
    let InPlaneRecording {
        t_s,
        grip_m,
        head_m,
        impact_index,
    } = r.in_plane(&swing.embedding);
    Recording {
        t_s,
        grip_m,
        head_m,
        impact_index,
        truth: r.truth,
    }
}

fn fit(model: &Model, rec: &Recording) -> PendulumFit {
    fit_pendulum(
        model,
        &rec.motion(),
        rec.impact_index,
        &PendulumOptions::default(),
    )
    .expect("the pendulum fit converges on the model's own motion")
}

fn model_with(params: ModelParams) -> Model {
    Model::new(params).expect("a valid model")
}

/// Force, moment of force and couple against the recording's truth, within `tol`.
fn assert_impact_values(fit: &PendulumFit, rec: &Recording, tol: f64, case: &str) {
    let t = &rec.truth;
    for (name, value, exact) in [
        ("force_n", fit.force_n, t.force_n),
        (
            "moment_of_force_n_m",
            fit.moment_of_force_n_m,
            t.moment_of_force_n_m,
        ),
        ("k_alpha_n_m", fit.k_alpha_n_m, t.k_alpha_n_m),
    ] {
        let err = relative_error(value, exact);
        assert!(
            err <= tol,
            "{case}: {name} = {value}, model {exact} (error {err:e})"
        );
    }
}

#[test]
fn noise_free_through_impact_gives_the_models_values_at_every_rate() {
    for rate_hz in [500.0, 1000.0, 2000.0] {
        let rec = record(capture(rate_hz, true));
        let f = fit(&Model::paper(), &rec);
        assert_impact_values(&f, &rec, NOISE_FREE, &format!("{rate_hz} Hz through"));
        let expected_frames = (0.06 * rate_hz) as usize + 1;
        assert_eq!(f.frames_used, expected_frames);
        assert_eq!(f.frames_before, f.frames_after);
    }
}

#[test]
fn noise_free_cut_at_impact_gives_the_models_values_at_every_rate() {
    for rate_hz in [500.0, 1000.0, 2000.0] {
        let rec = record(capture(rate_hz, false));
        let f = fit(&Model::paper(), &rec);
        assert_impact_values(&f, &rec, NOISE_FREE, &format!("{rate_hz} Hz cut"));
        assert_eq!(f.frames_after, 0);
        assert_eq!(f.frames_before, (0.03 * rate_hz) as usize);
    }
}

#[test]
fn noise_free_fit_recovers_the_whole_impact_state() {
    let model = Model::paper();
    let rec = record(SyntheticSwing {
        model,
        ..capture(1000.0, false)
    });
    let f = fit(&model, &rec);
    let t = &rec.truth;
    let close = |value: f64, exact: f64, scale: f64, name: &str| {
        assert!(
            (value - exact).abs() <= NOISE_FREE * scale,
            "{name} = {value}, model {exact}"
        );
    };
    close(
        f.arm_length_m,
        model.params().arm_length_m,
        1.0,
        "arm_length_m",
    );
    close(
        f.club_length_m,
        model.params().club_length_m,
        1.0,
        "club_length_m",
    );
    close(f.theta_rad, t.theta_rad, 1.0, "theta_rad");
    close(f.phi_rad, t.phi_rad, 1.0, "phi_rad");
    close(f.alpha_rad, t.alpha_rad, 1.0, "alpha_rad");
    let rate = t.phi_dot_rad_s.abs();
    close(
        f.theta_dot_rad_s,
        t.theta_dot_rad_s,
        rate,
        "theta_dot_rad_s",
    );
    close(f.phi_dot_rad_s, t.phi_dot_rad_s, rate, "phi_dot_rad_s");
    let acc = t.phi_ddot_rad_s2.abs();
    close(
        f.theta_ddot_rad_s2,
        t.theta_ddot_rad_s2,
        acc,
        "theta_ddot_rad_s2",
    );
    close(f.phi_ddot_rad_s2, t.phi_ddot_rad_s2, acc, "phi_ddot_rad_s2");
    close(f.grip_m[0], t.hands_x_m, 1.0, "grip x");
    close(f.grip_m[1], t.hands_y_m, 1.0, "grip y");
    close(f.head_m[0], t.head_x_m, 1.0, "head x");
    close(f.head_m[1], t.head_y_m, 1.0, "head y");
    // §2: at impact the head moves straight down the line at the swing's speed, ẋ = 0, ẏ = v,
    // on a path of radius ξ x_L, so ẍ = −v²/(ξ x_L) and ÿ = 0.
    let v = t.club_speed_m_s;
    close(f.head_velocity_m_s[0], 0.0, v, "head velocity x");
    close(f.head_velocity_m_s[1], v, v, "head velocity y");
    close(f.club_speed_m_s, v, v, "club_speed_m_s");
    let a = v * v / t.radius_of_curvature_m;
    close(f.head_acceleration_m_s2[0], -a, a, "head acceleration x");
    close(f.head_acceleration_m_s2[1], 0.0, a, "head acceleration y");
    close(
        f.radius_of_curvature_m,
        t.radius_of_curvature_m,
        t.radius_of_curvature_m,
        "radius_of_curvature_m",
    );
    let k_theta = f.k_theta_n_m.expect("the arm's inertia is determined");
    close(k_theta, t.k_theta_n_m, t.k_theta_n_m.abs(), "k_theta_n_m");
    let i1 = f
        .arm_inertia_kg_m2
        .expect("the arm's inertia is determined");
    close(
        i1,
        model.params().arm_inertia_kg_m2,
        10.0,
        "arm_inertia_kg_m2",
    );
    // §4: Tα = Mα + Kα in every frame of reference (Is = 0 here).
    close(
        f.club_torque_n_m,
        f.moment_of_force_n_m + f.k_alpha_n_m,
        1e-6,
        "Tα − Mα − Kα",
    );
    close(f.club_couple_n_m, f.k_alpha_n_m, 1e-6, "club_couple_n_m");
    assert!(f.residual_rms_m < 1e-8, "residual rms {}", f.residual_rms_m);
    assert!(f.evaluations <= nearimpact_solver::pendulum_fit::MAX_EVALUATIONS);
    assert!(matches!(
        f.convergence,
        Convergence::Converged | Convergence::ExactFit
    ));
}

#[test]
fn other_swings_are_fitted_exactly_too() {
    let model = Model::paper();
    for (xi, y_frac, speed) in [(0.8, 0.2, 40.0), (1.3, 0.9, 52.0), (1.0, 0.0, 35.0)] {
        for through in [false, true] {
            let rec = record(with_swing(
                SyntheticSwing {
                    model,
                    ..capture(1000.0, through)
                },
                xi,
                y_frac,
                speed,
            ));
            let f = fit(&model, &rec);
            let case = format!("ξ {xi}, y_frac {y_frac}, {speed} m/s, through {through}");
            assert_impact_values(&f, &rec, NOISE_FREE, &case);
        }
    }
}

/// The printed `I1` is "a stab in the dark": a recording of arms three times heavier, fitted
/// with the printed value, still gives the club's values, and the arms' own inertia.
#[test]
fn a_wrong_arm_inertia_in_the_model_does_not_bias_the_club() {
    let heavy = model_with(ModelParams {
        arm_inertia_kg_m2: 0.71,
        ..ModelParams::default()
    });
    for through in [false, true] {
        let rec = record(with_swing(
            SyntheticSwing {
                model: heavy,
                ..capture(1000.0, through)
            },
            0.8,
            0.2,
            40.0,
        ));
        let f = fit(&Model::paper(), &rec);
        assert_impact_values(&f, &rec, NOISE_FREE, &format!("through {through}"));
        let i1 = f
            .arm_inertia_kg_m2
            .expect("determined by a noise-free recording");
        assert!((i1 - 0.71).abs() < 1e-3, "I1 = {i1}");
        let k_theta = f.k_theta_n_m.expect("determined by a noise-free recording");
        assert!(relative_error(k_theta, rec.truth.k_theta_n_m) < 1e-4);
    }
}

/// With the face-squaring inertia of section IX.C the model's `Kα` and the couple the club
/// feels, `Tα − Mα = Kα − Is (φ̈ − θ̈)`, differ; the fit gives both.
#[test]
fn a_squaring_inertia_separates_the_models_couple_from_the_clubs() {
    let model = model_with(ModelParams {
        squaring_inertia_kg_m2: 0.1,
        ..ModelParams::default()
    });
    let rec = record(SyntheticSwing {
        model,
        ..capture(1000.0, false)
    });
    let f = fit(&model, &rec);
    let t = &rec.truth;
    assert!(relative_error(f.force_n, t.force_n) < NOISE_FREE);
    assert!(relative_error(f.moment_of_force_n_m, t.moment_of_force_n_m) < NOISE_FREE);
    // Kα is small here (Is = 0.1 supplies most of the negative couple): absolute tolerance.
    assert!((f.k_alpha_n_m - t.k_alpha_n_m).abs() < NOISE_FREE * t.moment_of_force_n_m);
    let club = t.club_torque_n_m - t.moment_of_force_n_m;
    assert!(relative_error(f.club_couple_n_m, club) < NOISE_FREE);
    let squaring = 0.1 * (t.phi_ddot_rad_s2 - t.theta_ddot_rad_s2);
    assert!((f.k_alpha_n_m - f.club_couple_n_m - squaring).abs() < 1e-3);
}

#[test]
fn unevenly_spaced_frames_are_integrated_at_their_own_times() {
    let model = Model::paper();
    let full = record(SyntheticSwing {
        model,
        ..capture(2000.0, false)
    });
    // Drop every third frame: intervals of 0.5 and 1 ms alternate.
    let keep: Vec<usize> = (0..full.t_s.len()).filter(|i| i % 3 != 1).collect();
    let last = *keep.last().unwrap();
    assert_eq!(last, full.impact_index);
    let rec = Recording {
        t_s: keep.iter().map(|&i| full.t_s[i]).collect(),
        grip_m: keep.iter().map(|&i| full.grip_m[i]).collect(),
        head_m: keep.iter().map(|&i| full.head_m[i]).collect(),
        impact_index: keep.len() - 1,
        truth: full.truth,
    };
    assert_impact_values(&fit(&model, &rec), &rec, NOISE_FREE, "uneven");
}

#[test]
fn points_outside_the_window_do_not_matter() {
    let model = Model::paper();
    let mut rec = record(SyntheticSwing {
        before_s: 0.05,
        ..capture(1000.0, false)
    });
    // A gap and garbage 40 ms before impact, outside the default 30 ms window.
    rec.grip_m[5] = [f64::NAN, f64::NAN];
    rec.head_m[6] = [1e9, -1e9];
    assert_impact_values(&fit(&model, &rec), &rec, NOISE_FREE, "garbage outside");
}

/// The grip's and the shaft's kinematics at impact, in `PENDULUM_KINEMATICS_ORDER`.
fn kinematics(f: &PendulumFit) -> [f64; 9] {
    [
        f.grip_m[0],
        f.grip_velocity_m_s[0],
        f.grip_acceleration_m_s2[0],
        f.grip_m[1],
        f.grip_velocity_m_s[1],
        f.grip_acceleration_m_s2[1],
        f.phi_rad,
        f.phi_dot_rad_s,
        f.phi_ddot_rad_s2,
    ]
}

#[test]
fn the_translation_response_is_what_a_refit_of_the_translated_points_gives() {
    // Every point moved by s₀ + ṡ τ + ½ s̈ τ² along x and along y (a hub track's error of
    // 0.3–0.5 mm, 1–2 cm/s and 0.5–1 m/s²), fitted again: the change in the kinematics at
    // impact is the response times the translation, to first order.
    let model = Model::paper();
    let rec = record(noisy(capture(1000.0, true), 3));
    let before = fit(&model, &rec);
    let shift = [5e-4, 0.02, 1.0, -3e-4, 0.01, -0.5];
    let t0 = rec.t_s[rec.impact_index];
    let mut moved = rec.clone();
    for ((t, g), h) in rec.t_s.iter().zip(&mut moved.grip_m).zip(&mut moved.head_m) {
        let tau = t - t0;
        for axis in 0..2 {
            let [s0, v, a] = [0, 1, 2].map(|k| shift[3 * axis + k]);
            let s = s0 + v * tau + 0.5 * a * tau * tau;
            g[axis] += s;
            h[axis] += s;
        }
    }
    let after = fit(&model, &moved);
    let (k0, k1) = (kinematics(&before), kinematics(&after));
    for (i, row) in before.translation_response.iter().enumerate() {
        let predicted: f64 = row.iter().zip(&shift).map(|(r, s)| r * s).sum();
        let change = k1[i] - k0[i];
        let scale = before.kinematics_covariance[i][i].sqrt();
        assert!(
            (change - predicted).abs() <= 0.02 * change.abs() + 1e-3 * scale,
            "{}: refitted change {change:e}, response {predicted:e}",
            nearimpact_solver::PENDULUM_KINEMATICS_ORDER[i]
        );
    }
}

/// The targets with 0.2 mm of noise at 1000 Hz: median `Kα` error over 20
/// recordings at most 2 % through impact and 5 % cut at it.
#[test]
fn noisy_recordings_meet_the_median_targets() {
    let model = Model::paper();
    for (through, target) in [(true, 0.02), (false, 0.05)] {
        let errors: Vec<f64> = (0..20)
            .map(|seed| {
                let rec = record(noisy(capture(1000.0, through), 20 + seed));
                relative_error(fit(&model, &rec).k_alpha_n_m, rec.truth.k_alpha_n_m)
            })
            .collect();
        let median = quantile(&errors, 0.5);
        assert!(
            median <= target,
            "through {through}: median Kα error {median}"
        );
    }
}

/// Of `n` noisy recordings of `swing` (seeds 80, 81, …), the share whose true force, moment
/// of force and `Kα` lie within two standard errors of the fit.
fn coverage(swing: SyntheticSwing, n: u64) -> [f64; 3] {
    let mut within = [0usize; 3];
    for seed in 80..80 + n {
        let rec = record(SyntheticSwing { seed, ..swing });
        let f = fit(&swing.model, &rec);
        let t = &rec.truth;
        let u = &f.uncertainty;
        for (k, (value, se, exact)) in [
            (f.force_n, u.force_n, t.force_n),
            (
                f.moment_of_force_n_m,
                u.moment_of_force_n_m,
                t.moment_of_force_n_m,
            ),
            (f.k_alpha_n_m, u.k_alpha_n_m, t.k_alpha_n_m),
        ]
        .into_iter()
        .enumerate()
        {
            assert!(se > 0.0 && se.is_finite(), "standard error {se}");
            if (value - exact).abs() <= 2.0 * se {
                within[k] += 1;
            }
        }
    }
    within.map(|w| w as f64 / n as f64)
}

/// Honest standard errors: on repeated noisy recordings of one swing the true values lie
/// within two standard errors in at least 80 % of them (95 % for a normal error).
#[test]
fn two_standard_errors_cover_the_truth_in_at_least_80_percent() {
    for through in [true, false] {
        let share = coverage(noisy(capture(1000.0, through), 0), 60);
        for (name, s) in ["force_n", "moment_of_force_n_m", "k_alpha_n_m"]
            .iter()
            .zip(share)
        {
            assert!(s >= 0.8, "through {through}: {name} covered in {s}");
        }
    }
}

/// The grip marker three times noisier than the head's: the standard errors use each
/// marker's own noise.
#[test]
fn unequal_marker_noise_keeps_the_standard_errors_honest() {
    let swing = SyntheticSwing {
        hands_noise_m: Some(3.0 * SIGMA_M),
        ..noisy(with_swing(capture(1000.0, false), 0.8, 0.2, 40.0), 0)
    };
    let share = coverage(swing, 60);
    assert!(share.iter().all(|s| *s >= 0.8), "coverage {share:?}");
}

#[test]
fn the_fit_reads_the_noise_off_the_residuals() {
    let model = Model::paper();
    let f = fit(&model, &record(noisy(capture(2000.0, true), 3)));
    // 121 frames, 484 coordinates: the residual rms is σ to within a few percent.
    assert!(
        relative_error(f.residual_rms_m, SIGMA_M) < 0.1,
        "{}",
        f.residual_rms_m
    );
    assert!(relative_error(f.grip_residual_rms_m, SIGMA_M) < 0.15);
    assert!(relative_error(f.head_residual_rms_m, SIGMA_M) < 0.15);
}

/// `Kα` at impact from the recorded-motion pipeline's local quartic over the last 20 ms
/// (model-free: polynomials in time through the grip and the shaft angle, model.md §8).
fn local_quartic(model: &Model, rec: &Recording) -> f64 {
    let quartic = LocalPolynomial {
        degree: 4,
        one_sided_degree: 4,
        one_sided_span_s: 0.02,
        adaptive: false,
        ..LocalPolynomial::default()
    };
    let input = EstimatorInput {
        t_s: &rec.t_s,
        dt_s: rec.t_s[1] - rec.t_s[0],
        grip_m: &rec.grip_m,
        head_m: &rec.head_m,
        hub_m: None,
        impact_index: rec.impact_index,
        impact_offset_s: 0.0,
        hub_prior: None,
        model,
    };
    let estimate = quartic.estimate(&input).expect("21 frames for a quartic");
    values_at_impact(&estimate, model, [0.0, 0.0]).0.k_alpha_n_m
}

/// The improvement over the model-free estimate: a local quartic over the last 20 ms misses
/// `Kα` by a few percent noise-free and by tens of percent with 0.2 mm of noise.
#[test]
fn the_pendulum_fit_beats_a_local_quartic_at_the_end_of_the_data() {
    let model = Model::paper();
    let clean = record(capture(1000.0, false));
    let t = &clean.truth;
    let quartic_error = relative_error(local_quartic(&model, &clean), t.k_alpha_n_m);
    assert!(quartic_error > 1e-3, "the quartic's error {quartic_error}");
    let pendulum_error = relative_error(fit(&model, &clean).k_alpha_n_m, t.k_alpha_n_m);
    assert!(pendulum_error < quartic_error / 100.0);

    let (mut pendulum, mut polynomial) = (vec![], vec![]);
    for seed in 7..27 {
        let rec = record(noisy(capture(1000.0, false), seed));
        pendulum.push(relative_error(fit(&model, &rec).k_alpha_n_m, t.k_alpha_n_m));
        polynomial.push(relative_error(local_quartic(&model, &rec), t.k_alpha_n_m));
    }
    let (p, q) = (quantile(&pendulum, 0.5), quantile(&polynomial, 0.5));
    assert!(p * 10.0 < q, "median Kα error: pendulum {p}, quartic {q}");
}

// ---- errors ----

fn paper_recording() -> Recording {
    record(capture(1000.0, false))
}

fn fit_err(rec: &Recording, impact_index: usize, window_s: f64) -> SolverError {
    fit_pendulum(
        &Model::paper(),
        &rec.motion(),
        impact_index,
        &PendulumOptions {
            window_s,
            ..PendulumOptions::default()
        },
    )
    .expect_err("a bad recording is refused")
}

#[test]
fn too_few_frames_in_the_window_is_an_error_naming_the_window() {
    let rec = paper_recording();
    // 3 ms at 1000 Hz: 4 frames, one fewer than the fit needs.
    let err = fit_err(&rec, rec.impact_index, 0.003);
    assert_eq!(err.parameter(), Parameter::PendulumWindow);
    assert!(
        err.to_string().contains(&MIN_PENDULUM_FRAMES.to_string()),
        "{err}"
    );
}

#[test]
fn a_bad_window_is_an_error() {
    let rec = paper_recording();
    for window in [
        0.0,
        -0.01,
        f64::NAN,
        f64::INFINITY,
        MAX_PENDULUM_WINDOW_S * 1.01,
    ] {
        assert_eq!(
            fit_err(&rec, rec.impact_index, window).parameter(),
            Parameter::PendulumWindow
        );
    }
}

#[test]
fn arrays_of_different_lengths_are_an_error_naming_the_array() {
    let rec = paper_recording();
    let short = &rec.grip_m[1..];
    let motion = InPlaneMotion {
        t_s: &rec.t_s,
        grip_m: short,
        head_m: &rec.head_m,
    };
    let err = fit_pendulum(&Model::paper(), &motion, 3, &PendulumOptions::default());
    assert_eq!(err.unwrap_err().parameter(), Parameter::HandsPosition);
    let motion = InPlaneMotion {
        head_m: &rec.head_m[..5],
        ..rec.motion()
    };
    let err = fit_pendulum(&Model::paper(), &motion, 3, &PendulumOptions::default());
    assert_eq!(err.unwrap_err().parameter(), Parameter::HeadPosition);
}

#[test]
fn an_impact_frame_past_the_end_is_an_error() {
    let rec = paper_recording();
    assert_eq!(
        fit_err(&rec, rec.t_s.len(), 0.03).parameter(),
        Parameter::ImpactTime
    );
}

#[test]
fn a_missing_point_in_the_window_is_an_error_naming_the_marker() {
    let mut rec = paper_recording();
    let i = rec.impact_index - 4;
    rec.head_m[i] = [f64::NAN, 0.0];
    let err = fit_err(&rec, rec.impact_index, 0.03);
    assert_eq!(err.parameter(), Parameter::HeadPosition);
    assert!(err.to_string().contains(&format!("frame {i}")), "{err}");
    let mut rec = paper_recording();
    rec.grip_m[rec.impact_index] = [0.0, f64::INFINITY];
    assert_eq!(
        fit_err(&rec, rec.impact_index, 0.03).parameter(),
        Parameter::HandsPosition
    );
}

#[test]
fn times_that_are_not_finite_or_do_not_increase_are_an_error() {
    let mut rec = paper_recording();
    let i = rec.impact_index - 3;
    rec.t_s[i] = rec.t_s[i - 1];
    assert_eq!(
        fit_err(&rec, rec.impact_index, 0.03).parameter(),
        Parameter::Times
    );
    let mut rec = paper_recording();
    rec.t_s[rec.impact_index - 10] = f64::NAN;
    assert_eq!(
        fit_err(&rec, rec.impact_index, 0.03).parameter(),
        Parameter::Times
    );
    let mut rec = paper_recording();
    rec.t_s[rec.impact_index] = f64::INFINITY;
    assert_eq!(
        fit_err(&rec, rec.impact_index, 0.03).parameter(),
        Parameter::Times
    );
}

#[test]
fn a_window_with_too_many_frames_is_refused_before_any_work() {
    // 10 kHz through impact: 2001 frames in the largest window.
    let n = 2001;
    let t: Vec<f64> = (0..n).map(|i| (i as f64 - 1000.0) * 1e-4).collect();
    let grip = vec![[0.76, 0.0]; n];
    let head = vec![[1.85, 0.0]; n];
    let motion = InPlaneMotion {
        t_s: &t,
        grip_m: &grip,
        head_m: &head,
    };
    let opts = PendulumOptions {
        window_s: MAX_PENDULUM_WINDOW_S,
        ..PendulumOptions::default()
    };
    let err = fit_pendulum(&Model::paper(), &motion, 1000, &opts).unwrap_err();
    assert!(
        matches!(err, SolverError::LimitExceeded { limit, requested, .. }
            if limit == MAX_PENDULUM_FRAMES && requested == n),
        "{err:?}"
    );
}

#[test]
fn a_club_shorter_than_its_centre_of_mass_distance_is_an_error() {
    let mut rec = paper_recording();
    // The head marker 0.5 m from the grip: shorter than ⟨R2⟩ = 0.661 m.
    for (g, h) in rec.grip_m.iter().zip(rec.head_m.iter_mut()) {
        let (dx, dy) = (h[0] - g[0], h[1] - g[1]);
        let k = 0.5 / dx.hypot(dy);
        *h = [g[0] + k * dx, g[1] + k * dy];
    }
    let err = fit_err(&rec, rec.impact_index, 0.03);
    assert_eq!(err.parameter(), Parameter::ClubCmDistance);
    assert!(err.to_string().contains("measured"), "{err}");
}

#[test]
fn a_grip_at_the_hub_is_an_error() {
    let mut rec = paper_recording();
    rec.grip_m.iter_mut().for_each(|g| *g = [0.0, 0.0]);
    assert_eq!(
        fit_err(&rec, rec.impact_index, 0.03).parameter(),
        Parameter::ArmLength
    );
}

#[test]
fn a_motionless_club_is_fitted_as_at_rest() {
    let n = 31;
    let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
    let grip = vec![[0.76, 0.1]; n];
    let head = vec![[1.8, -0.2]; n];
    let motion = InPlaneMotion {
        t_s: &t,
        grip_m: &grip,
        head_m: &head,
    };
    let f = fit_pendulum(&Model::paper(), &motion, n - 1, &PendulumOptions::default())
        .expect("a club at rest is a pendulum without couples");
    assert!(f.club_speed_m_s < 1e-9, "{}", f.club_speed_m_s);
    assert!(f.force_n < 1e-6 && f.k_alpha_n_m.abs() < 1e-6, "{f:?}");
}

/// Errors a fit may return on arbitrary input, by the field they name.
const FIELDS: [&str; 9] = [
    "t_s",
    "hands_m",
    "head_m",
    "impact_t_s",
    "window_s",
    "arm_length_m",
    "club_length_m",
    "club_cm_distance_m",
    "club_inertia_cm_kg_m2",
];

fn point() -> impl Strategy<Value = [f64; 2]> {
    prop_oneof![
        8 => [-3.0..3.0f64, -3.0..3.0f64],
        1 => Just([f64::NAN, 0.0]),
        1 => [-1e6..1e6f64, -1e6..1e6f64],
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Whatever the recording, the fit returns finite values or a typed error, and stops.
    #[test]
    fn any_recording_gives_finite_values_or_a_typed_error(
        steps in prop::collection::vec(prop_oneof![9 => 1e-4..5e-3f64, 1 => -1e-3..1e-3f64], 1..40),
        grip in prop::collection::vec(point(), 40),
        head in prop::collection::vec(point(), 40),
        impact in 0usize..45,
        window_s in prop_oneof![0.001..0.12f64, Just(f64::NAN)],
    ) {
        let mut t = vec![0.0];
        for s in &steps {
            t.push(t.last().unwrap() + s);
        }
        let n = t.len();
        let motion = InPlaneMotion { t_s: &t, grip_m: &grip[..n], head_m: &head[..n] };
        match fit_pendulum(&Model::paper(), &motion, impact, &PendulumOptions { window_s, ..PendulumOptions::default() }) {
            Ok(f) => {
                let u = f.uncertainty;
                for x in [f.force_n, f.moment_of_force_n_m, f.k_alpha_n_m, f.club_speed_m_s,
                          f.residual_rms_m, u.force_n, u.moment_of_force_n_m, u.k_alpha_n_m] {
                    prop_assert!(x.is_finite());
                }
                prop_assert!(!f.radius_of_curvature_m.is_nan());
            }
            Err(e @ SolverError::NotConverged { .. }) => {
                prop_assert_eq!(e.parameter(), Parameter::Recording)
            }
            Err(SolverError::LimitExceeded { .. }) => {}
            Err(e) => prop_assert!(FIELDS.contains(&e.parameter().name()), "{:?}", e),
        }
    }

    /// A swing the model makes, anywhere on the line, through or cut at impact: a fit
    /// that converges to the model's values.
    #[test]
    fn any_model_swing_is_fitted(
        xi in 0.7..1.4f64,
        y_frac in 0.0..1.0f64,
        speed in 30.0..55.0f64,
        through: bool,
    ) {
        let model = Model::paper();
        let rec = record(with_swing(SyntheticSwing { model, ..capture(1000.0, through) }, xi, y_frac, speed));
        let f = fit(&model, &rec);
        prop_assert!(relative_error(f.force_n, rec.truth.force_n) < 1e-4);
        prop_assert!(relative_error(f.k_alpha_n_m, rec.truth.k_alpha_n_m) < 1e-4);
    }
}

/// The kinematics' covariance agrees with the standard errors given for the same values,
/// and is symmetric.
#[test]
fn the_kinematics_covariance_matches_the_standard_errors() {
    let model = Model::paper();
    let f = fit(&model, &record(noisy(capture(1000.0, false), 5)));
    let c = f.kinematics_covariance;
    assert_eq!(
        nearimpact_solver::PENDULUM_KINEMATICS_ORDER[8],
        "phi_ddot_rad_s2"
    );
    let se = f.uncertainty.phi_ddot_rad_s2;
    assert!(
        relative_error(c[8][8].sqrt(), se) < 1e-9,
        "{} vs {se}",
        c[8][8].sqrt()
    );
    for a in 0..9 {
        assert!(c[a][a] > 0.0);
        for b in 0..9 {
            assert!((c[a][b] - c[b][a]).abs() <= 1e-12 * (c[a][a] * c[b][b]).sqrt());
            // Cauchy–Schwarz: a correlation is at most 1.
            assert!(c[a][b].abs() <= (1.0 + 1e-9) * (c[a][a] * c[b][b]).sqrt());
        }
    }
}
