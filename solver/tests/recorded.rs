//! Recorded motion (model.md §8) on recordings made from the model's own motion: the
//! solver's simulation sampled at 500, 1000 and 2000 Hz, embedded in a tilted lab frame with
//! the hub away from the origin (or in a rotated, mirrored plane), with and without seeded
//! Gaussian marker noise, through impact and cut at impact. The truth is the model's impact
//! state (§2–4); every expectation below comes from it, from the simulation's samples, or from
//! an identity.

use nearimpact_solver::recorded::testing::{Capture, Embedding, SyntheticHub, SyntheticSwing};
use nearimpact_solver::recorded::{
    analyze, analyze_alongside, analyze_with, refuse_odd_point, Analysis, Basis, ClubEstimate,
    ClubKinematics, CutoffSource, DetectedBy, Dimensions, EstimatorChoice, EstimatorInput,
    FilterChoice, Hub, ImpactEstimator, InverseOptions, OddPoint, PendulumEstimator, Point,
    Recording, RecordingError, UnitsSource, Vector, CLUB_LENGTH_SPREAD, CONTACT_ELSEWHERE,
    LABELS_SWAPPED,
};
use nearimpact_solver::Parameter;
use nearimpact_solver::{ImpactState, LinePosition, Model, SwingParams};
use proptest::prelude::*;

const RATES_HZ: [f64; 3] = [500.0, 1000.0, 2000.0];

/// The paper's swing at `rate_hz`, in the tilted lab with a hub per frame, 100 ms before
/// impact and `after_s` after it (the accuracy study's recordings).
fn lab(rate_hz: f64, after_s: f64, noise_m: f64, seed: u64) -> SyntheticSwing {
    SyntheticSwing::study(Capture {
        rate_hz,
        after_s,
        noise_m,
        seed,
    })
}

/// The analysis with the impact given at `t = 0`.
fn at_zero(swing: &SyntheticSwing) -> (Analysis, ImpactState) {
    let rec = swing.record().unwrap();
    let opts = InverseOptions {
        impact_t_s: Some(0.0),
        ..InverseOptions::default()
    };
    (analyze(&rec.recording, &opts).unwrap(), rec.truth)
}

fn rel(measured: f64, truth: f64) -> f64 {
    (measured / truth - 1.0).abs()
}

/// The fractional errors of `|F|`, `Mα`, `Kα` at impact.
fn errors(a: &Analysis, truth: &ImpactState) -> [f64; 3] {
    [
        rel(a.impact.force_n, truth.force_n),
        rel(a.impact.moment_of_force_n_m, truth.moment_of_force_n_m),
        rel(a.impact.k_alpha_n_m, truth.k_alpha_n_m),
    ]
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

// ---------------------------------------------------------------- accuracy at impact
//
// The targets, through `analyze` with its default estimator: the pendulum fit when the
// recording has a hub (the study's recordings carry one per frame, as noisy as the other
// markers), the local polynomial without one. The targets: F, Mα and Kα within 0.5 %
// noise-free through impact and 1 % cut at it; δ, ξ, y within 0.5 %; with 0.2 mm of noise at
// 1000 Hz a median Kα error over 20 recordings of at most 2 % through impact and 5 % cut at
// it; two standard errors covering the truth in at least 80 % of noisy recordings.

/// With a hub (the default: the pendulum fit) or without (the default: the local polynomial).
const HUBS: [SyntheticHub; 2] = [SyntheticHub::PerFrame, SyntheticHub::None];

fn with_hub(swing: SyntheticSwing, hub: SyntheticHub) -> SyntheticSwing {
    SyntheticSwing { hub, ..swing }
}

/// The estimator the default analysis uses for this hub, and its basis.
fn default_estimator(_hub: SyntheticHub) -> (&'static str, Basis) {
    // Without a hub the pendulum swings about the hub estimated from the hands.
    ("pendulum_fit", Basis::ModelBased)
}

#[test]
fn work_alongside_sees_the_analysis_frames_and_changes_nothing() {
    for hub in [SyntheticHub::PerFrame, SyntheticHub::None] {
        let rec = with_hub(lab(1000.0, 0.01, 2e-4, 3), hub).record().unwrap();
        let opts = InverseOptions::default();
        let plain = analyze(&rec.recording, &opts).unwrap();
        let (beside, seen) = analyze_alongside(&rec.recording, &opts, <[_]>::to_vec).unwrap();
        assert_eq!(beside, plain);
        assert_eq!(seen, plain.frames);
    }
    // Where the analysis fails, so does the whole, whatever the work beside it gave.
    let rec = lab(1000.0, 0.01, 0.0, 0).record().unwrap();
    let opts = InverseOptions {
        impact_t_s: Some(10.0),
        ..InverseOptions::default()
    };
    let err = analyze_alongside(&rec.recording, &opts, |f| f.len()).unwrap_err();
    assert_eq!(err, analyze(&rec.recording, &opts).unwrap_err());
}

#[test]
fn noise_free_through_impact_is_within_half_a_percent_at_every_rate() {
    for hub in HUBS {
        for rate in RATES_HZ {
            let (a, truth) = at_zero(&with_hub(lab(rate, 0.05, 0.0, 0), hub));
            for (name, e) in ["F", "M", "K"].iter().zip(errors(&a, &truth)) {
                assert!(e < 0.005, "{hub:?}, {rate} Hz: {name} off by {e:e}");
            }
            assert_eq!((a.impact.estimator, a.impact.basis), default_estimator(hub));
            assert_eq!(a.provenance.fallback, None);
        }
    }
}

#[test]
fn noise_free_cut_at_impact_is_within_one_percent_at_every_rate() {
    for hub in HUBS {
        for rate in RATES_HZ {
            let (a, truth) = at_zero(&with_hub(lab(rate, 0.0, 0.0, 0), hub));
            assert_eq!(a.frames.len(), (0.1 * rate) as usize + 1);
            assert_eq!(a.frames.last().unwrap().t_s, 0.0);
            for (name, e) in ["F", "M", "K"].iter().zip(errors(&a, &truth)) {
                assert!(e < 0.01, "{hub:?}, {rate} Hz: {name} off by {e:e}");
            }
            assert_eq!((a.impact.estimator, a.impact.basis), default_estimator(hub));
        }
    }
}

/// The model describes its own motion exactly, so the pendulum fit does far better than
/// the targets: what is left is its fixed-step integration's error (`pendulum_fit`'s
/// `STEP_ANGLE_RAD`), and the identified swing comes from the same kinematics.
#[test]
fn noise_free_the_pendulum_fit_gives_back_the_models_values_and_swing() {
    for after in [0.05, 0.0] {
        for rate in RATES_HZ {
            let (a, truth) = at_zero(&lab(rate, after, 0.0, 0));
            for (name, e) in ["F", "M", "K"].iter().zip(errors(&a, &truth)) {
                assert!(e < 1e-6, "{rate} Hz, {after} s after: {name} off by {e:e}");
            }
            let id = a.identification.unwrap().identified;
            for (name, got, want) in [
                ("δ", id.delta_m, truth.delta_m),
                ("ξ", id.xi.unwrap(), truth.xi),
                ("y", id.y_m, truth.y_m),
            ] {
                assert!(rel(got, want) < 1e-6, "{rate} Hz: {name} {got} vs {want}");
            }
            // Kθ and the arm's inertia, which only the pendulum's equations give.
            let p = a.pendulum.expect("the pendulum fit gave the values");
            assert!(rel(p.k_theta_n_m.unwrap(), truth.k_theta_n_m) < 1e-4);
            assert!((p.arm_inertia_kg_m2.unwrap() - 0.213).abs() < 1e-4);
            assert!(rel(p.theta_ddot_rad_s2, truth.theta_ddot_rad_s2) < 1e-5);
        }
    }
}

#[test]
fn the_identified_delta_xi_and_y_are_within_half_a_percent() {
    for hub in HUBS {
        for after in [0.05, 0.0] {
            for rate in RATES_HZ {
                let (a, truth) = at_zero(&with_hub(lab(rate, after, 0.0, 0), hub));
                let Some(identification) = a.identification else {
                    // Without a hub nothing is identified: the model's inputs need one.
                    assert_eq!(hub, SyntheticHub::None);
                    continue;
                };
                let id = identification.identified;
                let case = format!("{rate} Hz, {} ms after", after * 1e3);
                assert!(
                    rel(id.delta_m, truth.delta_m) < 0.005,
                    "{case}: δ {}",
                    id.delta_m
                );
                assert!(
                    rel(id.xi.unwrap(), truth.xi) < 0.005,
                    "{case}: ξ {:?}",
                    id.xi
                );
                assert!(rel(id.y_m, truth.y_m) < 0.005, "{case}: y {}", id.y_m);
                assert!(
                    rel(id.arm_length_m, 0.7644) < 1e-4,
                    "{case}: R1 {}",
                    id.arm_length_m
                );
                assert!(
                    rel(id.club_length_m, 1.092) < 1e-6,
                    "{case}: R2 {}",
                    id.club_length_m
                );
                assert!(rel(id.club_speed_m_s, truth.club_speed_m_s) < 1e-3);
            }
        }
    }
}

#[test]
fn the_model_rebuilt_from_the_identified_swing_agrees_with_the_recording() {
    let (a, truth) = at_zero(&lab(1000.0, 0.05, 0.0, 0));
    let cmp = a.identification.unwrap().model.unwrap();
    assert!(cmp.agreement.error < 0.005, "E = {}", cmp.agreement.error);
    assert!(rel(cmp.state.k_alpha_n_m, truth.k_alpha_n_m) < 0.005);
    assert!(rel(cmp.state.force_n, truth.force_n) < 0.005);
    // E is the root mean square of the three fractional errors it is made of.
    let g = cmp.agreement;
    let e = ((g.force_error.powi(2) + g.moment_ratio_error.powi(2) + g.couple_error.powi(2)) / 3.0)
        .sqrt();
    assert!((g.error - e).abs() < 1e-15);
}

/// The median `Kα` error over 20 recordings at 1000 Hz with 0.2 mm of noise.
fn median_couple_error(after_s: f64, hub: SyntheticHub) -> f64 {
    median(
        (0..20)
            .map(|seed| {
                let (a, truth) = at_zero(&with_hub(lab(1000.0, after_s, 2e-4, seed), hub));
                assert_eq!(a.impact.estimator, default_estimator(hub).0);
                errors(&a, &truth)[2]
            })
            .collect(),
    )
}

#[test]
fn with_0_2_mm_noise_at_1000_hz_the_median_couple_error_through_impact_is_below_2_percent() {
    for hub in HUBS {
        let m = median_couple_error(0.05, hub);
        assert!(m <= 0.02, "{hub:?}: median Kα error {:.2} %", 100.0 * m);
    }
}

#[test]
fn with_0_2_mm_noise_at_1000_hz_the_median_couple_error_cut_at_impact_is_below_5_percent() {
    let m = median_couple_error(0.0, SyntheticHub::PerFrame);
    assert!(m <= 0.05, "median Kα error {:.2} %", 100.0 * m);
}

/// Cut at impact without a hub: the pendulum about the hub estimated from the hands (the
/// accuracy study: about 0.5 % at 0.2 mm and 1000 Hz, where the model-free local polynomial
/// at the end of the data reaches about 8 %).
#[test]
fn with_0_2_mm_noise_cut_at_impact_without_a_hub_the_median_couple_error_is_below_2_percent() {
    let m = median_couple_error(0.0, SyntheticHub::None);
    assert!(m <= 0.02, "median Kα error {:.2} %", 100.0 * m);
}

#[test]
fn two_standard_errors_cover_the_truth_in_at_least_80_percent_of_noisy_recordings() {
    for hub in HUBS {
        for after in [0.05, 0.0] {
            let mut covered = [0usize; 3];
            let runs = 50;
            for seed in 0..runs {
                let (a, t) = at_zero(&with_hub(lab(1000.0, after, 2e-4, 100 + seed), hub));
                let (i, u) = (a.impact, a.impact.uncertainty);
                for (c, (value, truth, se)) in covered.iter_mut().zip([
                    (i.force_n, t.force_n, u.force_n),
                    (
                        i.moment_of_force_n_m,
                        t.moment_of_force_n_m,
                        u.moment_of_force_n_m,
                    ),
                    (i.k_alpha_n_m, t.k_alpha_n_m, u.k_alpha_n_m),
                ]) {
                    assert!(se > 0.0 && se.is_finite());
                    *c += usize::from((value - truth).abs() <= 2.0 * se);
                }
            }
            for (name, c) in ["F", "M", "K"].iter().zip(covered) {
                assert!(
                    c * 100 >= 80 * runs as usize,
                    "{hub:?}, {after}: {name} covered {c} of {runs}"
                );
            }
        }
    }
}

#[test]
fn a_plugged_in_estimator_is_used_and_reported() {
    /// Returns the model's own kinematics at impact, exactly, as a perfect estimator would.
    struct Oracle(ImpactState);
    impl ImpactEstimator for Oracle {
        fn name(&self) -> &'static str {
            "oracle"
        }
        fn basis(&self) -> Basis {
            Basis::ModelBased
        }
        fn estimate(&self, input: &EstimatorInput<'_>) -> Result<ClubEstimate, RecordingError> {
            let s = &self.0;
            let (r1, (st, ct)) = (0.7644, s.theta_rad.sin_cos());
            let (td, tdd) = (s.theta_dot_rad_s, s.theta_ddot_rad_s2);
            Ok(ClubEstimate {
                kinematics: ClubKinematics {
                    grip_m: [r1 * ct, r1 * st],
                    grip_velocity_m_s: [-r1 * st * td, r1 * ct * td],
                    grip_acceleration_m_s2: [
                        r1 * (-st * tdd - ct * td * td),
                        r1 * (ct * tdd - st * td * td),
                    ],
                    phi_rad: s.phi_rad,
                    phi_dot_rad_s: s.phi_dot_rad_s,
                    phi_ddot_rad_s2: s.phi_ddot_rad_s2,
                    club_length_m: 1.092,
                },
                covariance: [[0.0; 9]; 9],
                first_frame: input.impact_index,
                last_frame: input.impact_index,
                residual_rms_m: 0.0,
            })
        }
    }
    let rec = lab(1000.0, 0.0, 0.0, 0).record().unwrap();
    let opts = InverseOptions {
        impact_t_s: Some(0.0),
        ..InverseOptions::default()
    };
    let a = analyze_with(&rec.recording, &opts, &Oracle(rec.truth)).unwrap();
    assert_eq!(
        (a.impact.estimator, a.impact.basis),
        ("oracle", Basis::ModelBased)
    );
    // §8 on the model's exact kinematics gives back §4's force, moment and couple.
    let t = rec.truth;
    assert!(rel(a.impact.force_n, t.force_n) < 1e-12);
    assert!(rel(a.impact.moment_of_force_n_m, t.moment_of_force_n_m) < 1e-12);
    assert!(rel(a.impact.k_alpha_n_m, t.k_alpha_n_m) < 1e-12);
    assert!(
        rel(
            a.impact.radius_of_curvature_m.unwrap(),
            t.radius_of_curvature_m
        ) < 1e-12
    );
    assert_eq!(a.impact.uncertainty.k_alpha_n_m, 0.0);
}

// ---------------------------------------------------------------- the estimators

#[test]
fn the_analysis_says_which_values_are_model_based() {
    let rec = lab(1000.0, 0.0, 0.0, 0).record().unwrap();
    let opts = InverseOptions {
        impact_t_s: Some(0.0),
        ..InverseOptions::default()
    };
    let a = analyze(&rec.recording, &opts).unwrap();
    let p = &a.provenance;
    assert_eq!(
        (p.estimator, p.impact, p.identified),
        ("pendulum_fit", Basis::ModelBased, Basis::ModelBased)
    );
    assert!(a.pendulum.is_some() && a.hub_motion.is_some());

    let chosen = InverseOptions {
        impact_estimator: EstimatorChoice::LocalPolynomial,
        ..opts
    };
    let b = analyze(&rec.recording, &chosen).unwrap();
    assert_eq!(
        (
            b.provenance.estimator,
            b.provenance.impact,
            b.provenance.identified
        ),
        ("local_polynomial", Basis::ModelFree, Basis::ModelFree)
    );
    assert!(b.pendulum.is_none() && b.provenance.fallback.is_none());
    // The hub's motion is measured whichever estimator is used: it is model-free.
    assert_eq!(a.hub_motion, b.hub_motion);

    let no_hub = SyntheticSwing {
        hub: SyntheticHub::None,
        ..lab(1000.0, 0.0, 0.0, 0)
    }
    .record()
    .unwrap();
    let c = analyze(&no_hub.recording, &opts).unwrap();
    // Without a hub, the default swings the pendulum about the hub estimated from the hands.
    assert_eq!(c.provenance.estimator, "pendulum_fit");
    assert!(c.provenance.hands_hub.unwrap().used && c.provenance.fallback.is_none());
    let free = InverseOptions {
        impact_estimator: EstimatorChoice::LocalPolynomial,
        ..opts
    };
    let d = analyze(&no_hub.recording, &free).unwrap();
    assert_eq!(d.provenance.estimator, "local_polynomial");
    assert!(d.pendulum.is_none() && d.hub_motion.is_none() && d.provenance.fallback.is_none());
    assert!(d.identification.is_none() && !d.provenance.hands_hub.unwrap().used);
    // Asked for by name, the pendulum fit wants a recorded hub.
    let forced = InverseOptions {
        impact_estimator: EstimatorChoice::PendulumFit,
        ..opts
    };
    let err = analyze(&no_hub.recording, &forced).unwrap_err();
    assert_eq!(err.parameter(), Parameter::HubPosition);
}

/// The values at impact come from the pendulum's kinematics through §8, and so do their
/// standard errors (the delta method on the kinematics' covariance): with a fixed hub, which
/// adds no uncertainty of its own, they are the fit's own values and errors.
#[test]
fn the_pendulums_kinematics_give_its_own_loads_and_standard_errors() {
    let rec = SyntheticSwing {
        hub: SyntheticHub::Fixed,
        ..lab(1000.0, 0.0, 2e-4, 4)
    }
    .record()
    .unwrap();
    let opts = InverseOptions {
        impact_t_s: Some(0.0),
        ..InverseOptions::default()
    };
    let a = analyze(&rec.recording, &opts).unwrap();
    let (i, p) = (a.impact, a.pendulum.unwrap());
    assert_eq!(a.hub_motion.unwrap().speed_m_s, 0.0);
    for (name, got, want) in [
        ("F", i.force_n, p.force_n),
        ("Mα", i.moment_of_force_n_m, p.moment_of_force_n_m),
        ("Kα", i.k_alpha_n_m, p.club_couple_n_m),
        ("Tα", i.club_torque_n_m, p.club_torque_n_m),
        ("v", i.club_speed_m_s, p.club_speed_m_s),
        ("SE F", i.uncertainty.force_n, p.uncertainty.force_n),
        (
            "SE Mα",
            i.uncertainty.moment_of_force_n_m,
            p.uncertainty.moment_of_force_n_m,
        ),
        (
            "SE Kα",
            i.uncertainty.k_alpha_n_m,
            p.uncertainty.club_couple_n_m,
        ),
    ] {
        assert!(rel(got, want) < 1e-5, "{name}: {got} vs {want}");
    }
    assert_eq!(
        (a.estimate.first_frame, a.estimate.last_frame),
        (rec.impact_index - 45, rec.impact_index)
    );
}

/// A hub that moves: the fit is made about its fitted track, so the model's motion about a
/// hub drifting at 1 m/s or accelerating at 9 m/s² gives back the lab's loads (those of the
/// drifting model's motion: the model's plus the club's share of the hub's acceleration),
/// and the hub's motion is reported.
#[test]
fn a_moving_hub_is_followed_and_reported() {
    for (v, acc) in [([1.0, 0.0], [0.0, 0.0]), ([0.3, -0.8], [0.0, 9.0])] {
        for after in [0.05, 0.0] {
            let (a, truth) = at_zero(&SyntheticSwing {
                hub_velocity_m_s: v,
                hub_acceleration_m_s2: acc,
                ..lab(1000.0, after, 0.0, 0)
            });
            assert_eq!(a.provenance.estimator, "pendulum_fit");
            for (name, e) in ["F", "M", "K"].iter().zip(errors(&a, &truth)) {
                assert!(e < 1e-6, "{v:?}, {acc:?}: {name} off by {e:e}");
            }
            let hub = a.hub_motion.unwrap();
            assert!((hub.speed_m_s - v[0].hypot(v[1])).abs() < 1e-6, "{hub:?}");
            let a_hub = hub.acceleration_magnitude_m_s2();
            assert!((a_hub - acc[0].hypot(acc[1])).abs() < 1e-6, "{hub:?}");
        }
    }
    // Held fixed at its position at impact instead, the 1 m/s drift biases Kα by percents:
    // following the track is what removes it.
    let (a, truth) = at_zero(&SyntheticSwing {
        hub: SyntheticHub::Fixed,
        hub_velocity_m_s: [1.0, 0.0],
        ..lab(1000.0, 0.0, 0.0, 0)
    });
    assert!(errors(&a, &truth)[2] > 0.05, "{:?}", errors(&a, &truth));
}

#[test]
fn a_hub_accelerating_beyond_one_g_falls_back_to_the_local_polynomial() {
    let swing = SyntheticSwing {
        hub_acceleration_m_s2: [20.0, 0.0],
        ..lab(1000.0, 0.0, 0.0, 0)
    };
    let (a, truth) = at_zero(&swing);
    let fallback = a
        .provenance
        .fallback
        .clone()
        .expect("the pendulum is refused");
    assert_eq!(
        (fallback.from, fallback.error.parameter()),
        ("pendulum_fit", Parameter::HubPosition)
    );
    assert!(
        fallback.error.to_string().contains("accelerates"),
        "{}",
        fallback.error
    );
    assert_eq!(
        (a.impact.estimator, a.provenance.impact),
        ("local_polynomial", Basis::ModelFree)
    );
    assert!(a.pendulum.is_none());
    // The local polynomial is model-free: the lab's loads, as without the hub's motion.
    for e in errors(&a, &truth) {
        assert!(e < 0.01, "{e}");
    }
    // Asked for by name, the pendulum's refusal is the analysis's error.
    let rec = swing.record().unwrap();
    let forced = InverseOptions {
        impact_t_s: Some(0.0),
        impact_estimator: EstimatorChoice::PendulumFit,
        ..InverseOptions::default()
    };
    let err = analyze(&rec.recording, &forced).unwrap_err();
    assert_eq!(err.parameter(), Parameter::HubPosition);
    // A larger limit accepts it, and the fit about the hub's track is exact.
    let lenient = InverseOptions {
        pendulum: PendulumEstimator {
            max_hub_acceleration_m_s2: 30.0,
            ..PendulumEstimator::default()
        },
        ..forced
    };
    let b = analyze(&rec.recording, &lenient).unwrap();
    for e in errors(&b, &truth) {
        assert!(e < 1e-6, "{e}");
    }
}

#[test]
fn a_pendulum_fit_that_cannot_be_made_falls_back_and_says_why() {
    // 3 ms either side: four frames before a cut impact, one fewer than the fit needs.
    let short = InverseOptions {
        impact_t_s: Some(0.0),
        pendulum: PendulumEstimator {
            window_s: 0.003,
            ..PendulumEstimator::default()
        },
        ..InverseOptions::default()
    };
    let rec = lab(1000.0, 0.0, 0.0, 0).record().unwrap();
    let a = analyze(&rec.recording, &short).unwrap();
    let fallback = a.provenance.fallback.unwrap();
    assert_eq!(fallback.error.parameter(), Parameter::PendulumWindow);
    assert_eq!(a.impact.estimator, "local_polynomial");
    let forced = InverseOptions {
        impact_estimator: EstimatorChoice::PendulumFit,
        ..short
    };
    let err = analyze(&rec.recording, &forced).unwrap_err();
    assert!(matches!(err, RecordingError::Solver(_)), "{err:?}");
    assert_eq!(err.parameter(), Parameter::PendulumWindow);
}

// ---------------------------------------------------------------- coordinates and signs

#[test]
fn the_models_own_motion_comes_back_in_the_models_coordinates_and_signs() {
    let rec = lab(1000.0, 0.05, 0.0, 0).record().unwrap();
    let opts = InverseOptions {
        impact_t_s: Some(0.0),
        filter: FilterChoice::None,
        ..InverseOptions::default()
    };
    let a = analyze(&rec.recording, &opts).unwrap();
    let t = rec.truth;
    assert!(a.impact.k_alpha_n_m < 0.0, "MacKenzie's negative couple");
    // The y axis is the head's velocity at impact as the estimator reads it, within 1e-4 rad
    // of the model's; positions within 0.2 mm (1e-4 rad at the head's 1.8 m from the hub).
    let (angle, position) = (1e-4, 2e-4);
    assert!((a.impact.phi_rad - t.phi_rad).abs() < angle);
    assert!((a.impact.head_x_m - t.hub_to_line_m).abs() < position);
    assert!((a.impact.head_y_m - t.y_m).abs() < position);
    // Every frame's positions are the model's, in its axes (hub at the origin).
    for (f, s) in a.frames.iter().zip(&rec.samples) {
        for (got, want) in [
            (f.hands_x_m, s.hands_x_m),
            (f.hands_y_m, s.hands_y_m),
            (f.head_x_m, s.head_x_m),
            (f.head_y_m, s.head_y_m),
            (f.cm_x_m, s.cm_x_m),
            (f.cm_y_m, s.cm_y_m),
        ] {
            assert!(
                (got - want).abs() < position,
                "t = {}: {got} vs {want}",
                f.t_s
            );
        }
        assert!((f.theta_rad.unwrap() - s.theta_rad).abs() < angle);
        assert!((f.phi_rad - s.phi_rad).abs() < angle);
    }
    // The axes are right-handed in the plane and the normal is x × y: the lab image of the
    // model's z axis.
    let Embedding::Lab { rotation: r, hub_m } = Embedding::tilted_lab() else {
        unreachable!()
    };
    let plane = a.plane.unwrap();
    for i in 0..3 {
        assert!((plane.normal[i] - r[i][2]).abs() < 1e-9);
        assert!((a.axes.origin_m[i] - hub_m[i]).abs() < 1e-9);
    }
}

#[test]
fn a_rotated_mirrored_planar_recording_reads_like_the_model() {
    let swing = SyntheticSwing {
        embedding: Embedding::Plane {
            angle_rad: 2.0,
            mirrored: true,
            hub_m: [3.0, -1.0],
        },
        ..lab(1000.0, 0.05, 0.0, 0)
    };
    let (a, truth) = at_zero(&swing);
    assert!(a.plane.is_none());
    assert!(a.impact.k_alpha_n_m < 0.0);
    for e in errors(&a, &truth) {
        assert!(e < 0.005);
    }
    assert!((a.impact.phi_rad - truth.phi_rad).abs() < 1e-4);
    let id = a.identification.unwrap().identified;
    assert!(
        rel(id.y_m, truth.y_m) < 0.005,
        "y {} vs {}",
        id.y_m,
        truth.y_m
    );
    assert!(
        (id.theta_rad - truth.theta_rad).abs() < 1e-4,
        "θ {}",
        id.theta_rad
    );
    assert!(
        (id.alpha_rad - truth.alpha_rad).abs() < 1e-4,
        "α {}",
        id.alpha_rad
    );
}

#[test]
fn the_plane_residuals_measure_how_far_the_points_leave_it() {
    let rec = lab(1000.0, 0.05, 0.0, 0).record().unwrap();
    let opts = InverseOptions {
        impact_t_s: Some(0.0),
        ..InverseOptions::default()
    };
    assert!(
        analyze(&rec.recording, &opts)
            .unwrap()
            .plane
            .unwrap()
            .rms_out_of_plane_m
            < 1e-12
    );
    // Push every point off the plane by ±2 mm, alternately frame by frame: the plane stays,
    // and every residual is 2 mm.
    let Embedding::Lab { rotation: r, .. } = Embedding::tilted_lab() else {
        unreachable!()
    };
    let normal = [r[0][2], r[1][2], r[2][2]];
    let mut rec = rec;
    let d = 2e-3;
    for (k, (g, h)) in rec
        .recording
        .hands_m
        .iter_mut()
        .zip(rec.recording.head_m.iter_mut())
        .enumerate()
    {
        let sign = if k % 2 == 0 { d } else { -d };
        for q in [g, h].into_iter().flatten() {
            for i in 0..3 {
                q[i] += sign * normal[i];
            }
        }
    }
    let plane = analyze(&rec.recording, &opts).unwrap().plane.unwrap();
    assert!(
        (plane.rms_out_of_plane_m / d - 1.0).abs() < 0.02,
        "{plane:?}"
    );
    assert!(
        (plane.max_out_of_plane_m / d - 1.0).abs() < 0.05,
        "{plane:?}"
    );
    assert_eq!(plane.points, 2 * 81);
}

// ---------------------------------------------------------------- gaps

#[test]
fn short_gaps_are_filled_from_the_neighbours_never_with_zeros() {
    let clean = lab(1000.0, 0.05, 0.0, 0).record().unwrap();
    let mut rec = clean.clone();
    let head_gap = 88..94; // 6 frames, t = −12 … −7 ms
    let grip_gap = 110..113;
    for k in head_gap.clone() {
        rec.recording.head_m[k] = None;
    }
    for k in grip_gap.clone() {
        rec.recording.hands_m[k] = None;
    }
    let opts = InverseOptions {
        impact_t_s: Some(0.0),
        ..InverseOptions::default()
    };
    let (a, b) = (
        analyze(&clean.recording, &opts).unwrap(),
        analyze(&rec.recording, &opts).unwrap(),
    );
    assert_eq!(b.gaps.filled.len(), 2);
    assert_eq!(
        (b.gaps.filled[0].first_frame, b.gaps.filled[0].last_frame),
        (110, 112)
    );
    assert_eq!(b.gaps.filled[0].marker, Parameter::HandsPosition);
    assert_eq!(
        (b.gaps.filled[1].first_frame, b.gaps.filled[1].last_frame),
        (88, 93)
    );
    assert_eq!(b.gaps.longest_filled_frames, 6);
    assert_eq!(b.gaps.max_gap_frames, 10);
    // The filled head lies on the recorded path to a few micrometres.
    for k in head_gap {
        let (f, g) = (&b.frames[k], &a.frames[k]);
        assert!(f.filled && !g.filled);
        assert!((f.head_x_m - g.head_x_m).abs() < 1e-5 && (f.head_y_m - g.head_y_m).abs() < 1e-5);
    }
    for (x, y) in errors(&b, &clean.truth)
        .iter()
        .zip(errors(&a, &clean.truth))
    {
        assert!((x - y).abs() < 0.002);
    }
}

#[test]
fn a_gap_longer_than_the_limit_names_the_marker_and_the_frames() {
    let mut rec = lab(1000.0, 0.05, 0.0, 0).record().unwrap();
    for k in 30..42 {
        rec.recording.head_m[k] = None;
    }
    let err = analyze(&rec.recording, &InverseOptions::default()).unwrap_err();
    assert_eq!(
        err,
        RecordingError::GapTooLong {
            parameter: Parameter::HeadPosition,
            first_frame: 30,
            last_frame: 41,
            max_gap_frames: 10,
            max_gap_s: 0.01
        }
    );
    assert_eq!(err.parameter(), Parameter::HeadPosition);
}

#[test]
fn frames_before_every_marker_is_seen_are_dropped_and_reported() {
    let mut rec = lab(1000.0, 0.05, 0.0, 0).record().unwrap();
    for k in 0..7 {
        rec.recording.hands_m[k] = None;
    }
    let n = rec.recording.t_s.len();
    rec.recording.head_m[n - 1] = None;
    let opts = InverseOptions {
        impact_t_s: Some(0.0),
        ..InverseOptions::default()
    };
    let a = analyze(&rec.recording, &opts).unwrap();
    assert_eq!((a.gaps.dropped_at_start, a.gaps.dropped_at_end), (7, 1));
    assert_eq!(a.frames.len(), n - 8);
    assert_eq!(a.frames[0].frame, 7);
    assert_eq!(a.impact.frame, rec.impact_index);

    let mut gone = rec.clone();
    gone.recording.head_m.iter_mut().for_each(|p| *p = None);
    let err = analyze(&gone.recording, &opts).unwrap_err();
    assert!(matches!(
        err,
        RecordingError::MarkerMissing {
            parameter: Parameter::HeadPosition,
            ..
        }
    ));
}

// ---------------------------------------------------------------- impact detection

#[test]
fn a_sharp_speed_drop_after_impact_is_a_contact_and_the_frames_after_it_never_count() {
    for rate in RATES_HZ {
        let contact = SyntheticSwing {
            contact_speed_factor: Some(0.7),
            ..lab(rate, 0.05, 0.0, 0)
        }
        .record()
        .unwrap();
        let a = analyze(&contact.recording, &InverseOptions::default()).unwrap();
        assert_eq!(a.impact.detected_by, DetectedBy::Contact);
        assert_eq!(a.impact.t_s, 0.0, "{rate} Hz");
        assert_eq!(
            a.frames_after_contact,
            contact.recording.t_s.len() - 1 - contact.impact_index
        );
        // The same values as the recording cut at impact: nothing after contact entered.
        let cut = lab(rate, 0.0, 0.0, 0).record().unwrap();
        let b = analyze(
            &cut.recording,
            &InverseOptions {
                impact_t_s: Some(0.0),
                ..InverseOptions::default()
            },
        )
        .unwrap();
        assert_eq!(a.impact.k_alpha_n_m, b.impact.k_alpha_n_m);
        assert_eq!(a.impact.force_n, b.impact.force_n);
        assert_eq!(a.frames.len(), b.frames.len());
    }
}

#[test]
fn a_contact_is_found_through_marker_noise() {
    for seed in 0..5 {
        let rec = SyntheticSwing {
            contact_speed_factor: Some(0.7),
            ..lab(2000.0, 0.05, 5e-4, seed)
        }
        .record()
        .unwrap();
        let a = analyze(&rec.recording, &InverseOptions::default()).unwrap();
        // The touch, at 0 s on a frame, falls at the end of the interval before it or at the
        // start of the one after; either way it is placed within its standard error.
        assert_eq!(a.impact.detected_by, DetectedBy::Contact);
        assert!(
            [rec.impact_index - 1, rec.impact_index].contains(&a.impact.frame),
            "seed {seed}: frame {}",
            a.impact.frame
        );
        let se_t = a.provenance.impact_time_se_s.unwrap();
        assert!(
            a.impact.t_s.abs() <= 3.0 * se_t,
            "seed {seed}: the touch at {} s ± {se_t} s",
            a.impact.t_s
        );
    }
}

#[test]
fn without_a_drop_the_impact_is_the_frame_of_peak_head_speed() {
    // The model's head is fastest at impact (ÿ = 0 there, §2) within ±50 ms; further back
    // the constant-couple motion, which no golfer makes, runs faster again.
    for rate in RATES_HZ {
        let rec = SyntheticSwing {
            before_s: 0.05,
            ..lab(rate, 0.05, 0.0, 0)
        }
        .record()
        .unwrap();
        let a = analyze(&rec.recording, &InverseOptions::default()).unwrap();
        assert_eq!(a.impact.detected_by, DetectedBy::PeakSpeed);
        assert_eq!(a.impact.t_s, 0.0, "{rate} Hz");
        assert_eq!(a.frames_after_contact, 0);
    }
}

#[test]
fn a_given_impact_overrides_the_detector_and_a_contact_elsewhere_is_a_warning() {
    let rec = SyntheticSwing {
        contact_speed_factor: Some(0.7),
        ..lab(1000.0, 0.05, 0.0, 0)
    }
    .record()
    .unwrap();
    // Given after the contact the detector sees: the given impact is used, the contact
    // taken for a false one, and the answer says so.
    let opts = InverseOptions {
        impact_t_s: Some(0.01),
        ..InverseOptions::default()
    };
    let a = analyze(&rec.recording, &opts).unwrap();
    assert_eq!(
        (a.impact.detected_by, a.impact.t_s),
        (DetectedBy::Given, 0.01)
    );
    let w = a.warnings.iter().find(|w| w.code == CONTACT_ELSEWHERE);
    assert!(
        w.is_some_and(|w| w.message.contains("before the given")),
        "{:?}",
        a.warnings
    );
    // Given before it: the frames still end at the contact, and the answer says where.
    let before = InverseOptions {
        impact_t_s: Some(-0.002),
        ..InverseOptions::default()
    };
    let a = analyze(&rec.recording, &before).unwrap();
    assert_eq!(
        (a.impact.detected_by, a.impact.t_s),
        (DetectedBy::Given, -0.002)
    );
    assert_eq!(a.frames.last().unwrap().t_s, 0.0);
    let w = a.warnings.iter().find(|w| w.code == CONTACT_ELSEWHERE);
    assert!(
        w.is_some_and(|w| w.message.contains("after the given")),
        "{:?}",
        a.warnings
    );
    // Given at the contact: no warning.
    let at = InverseOptions {
        impact_t_s: Some(0.0),
        ..InverseOptions::default()
    };
    let a = analyze(&rec.recording, &at).unwrap();
    assert!(a.warnings.iter().all(|w| w.code != CONTACT_ELSEWHERE));
}

/// A recording at `rate_hz` through impact (no ball) with 0.2 mm of noise, its points as
/// owned lab vectors to spoil.
fn spoilable(
    rate_hz: f64,
    seed: u64,
) -> (
    nearimpact_solver::recorded::testing::SyntheticRecording,
    f64,
) {
    let rec = lab(rate_hz, 0.05, 2e-4, seed).record().unwrap();
    let truth = rec.truth.k_alpha_n_m;
    (rec, truth)
}

fn shift(p: &mut Option<Point>, by: [f64; 3]) {
    if let Some(q) = p {
        for (c, d) in q.iter_mut().zip(by) {
            *c += d;
        }
    }
}

#[test]
fn spikes_a_dropout_and_swapped_labels_are_no_contact() {
    for rate in [500.0, 1000.0, 2000.0] {
        for seed in 0..3 {
            let (mut rec, _) = spoilable(rate, seed);
            let i0 = rec.impact_index;
            // A head point 1.5 cm off, 20 ms before impact and 10 ms after it.
            let k = (0.02 * rate) as usize;
            shift(&mut rec.recording.head_m[i0 - k], [0.015, 0.0, 0.0]);
            shift(&mut rec.recording.head_m[i0 + k / 2], [0.0, -0.015, 0.01]);
            // A dropout of 4 ms of the head 30 ms before impact.
            let gap = (0.004 * rate) as usize;
            for p in &mut rec.recording.head_m[i0 - 3 * k / 2..i0 - 3 * k / 2 + gap] {
                *p = None;
            }
            // Two frames with grip and head swapped 5 ms after impact.
            let s = i0 + k / 4;
            for j in [s, s + 1] {
                let (g, h) = (rec.recording.hands_m[j], rec.recording.head_m[j]);
                rec.recording.hands_m[j] = h;
                rec.recording.head_m[j] = g;
            }
            let a = analyze(&rec.recording, &InverseOptions::default()).unwrap();
            assert_eq!(
                a.impact.detected_by,
                DetectedBy::PeakSpeed,
                "{rate} Hz, seed {seed}: {:?}",
                a.warnings
            );
            assert_eq!(a.frames_after_contact, 0);
            let swapped = a.warnings.iter().find(|w| w.code == LABELS_SWAPPED);
            assert!(
                swapped.is_some_and(|w| w.message.contains("2 frame(s)")),
                "{:?}",
                a.warnings
            );
        }
    }
}

#[test]
fn swapped_labels_are_swapped_back_and_change_nothing() {
    let (mut rec, _) = spoilable(1000.0, 4);
    let clean = analyze(&rec.recording, &InverseOptions::default()).unwrap();
    for j in [
        rec.impact_index - 3,
        rec.impact_index + 7,
        rec.impact_index + 8,
    ] {
        let (g, h) = (rec.recording.hands_m[j], rec.recording.head_m[j]);
        rec.recording.hands_m[j] = h;
        rec.recording.head_m[j] = g;
    }
    let a = analyze(&rec.recording, &InverseOptions::default()).unwrap();
    assert_eq!(a.impact.k_alpha_n_m, clean.impact.k_alpha_n_m);
    assert_eq!(a.impact.uncertainty, clean.impact.uncertainty);
    // All but the first frame swapped: the first frame is the swapped one.
    let (mut rec, _) = spoilable(1000.0, 4);
    let n = rec.recording.hands_m.len();
    for j in 1..n {
        let (g, h) = (rec.recording.hands_m[j], rec.recording.head_m[j]);
        rec.recording.hands_m[j] = h;
        rec.recording.head_m[j] = g;
    }
    let b = analyze(&rec.recording, &InverseOptions::default()).unwrap();
    assert_eq!(b.impact.k_alpha_n_m, clean.impact.k_alpha_n_m);
}

#[test]
fn a_club_whose_markers_spread_is_refused_or_taken_as_rigid_with_a_warning() {
    // The head marker slides 1.5 cm either way along the shaft with the frames (a system
    // sampling its markers one after another, a flexing shaft): a spread of 3 cm.
    let rec = lab(1000.0, 0.0, 0.0, 0).record().unwrap();
    let mut spread = rec.clone();
    for (i, (g, h)) in spread
        .recording
        .hands_m
        .iter()
        .zip(spread.recording.head_m.iter_mut())
        .enumerate()
    {
        if let (Some(g), Some(h)) = (g, h) {
            let d: Vec<f64> = (0..3).map(|k| h[k] - g[k]).collect();
            let n = d.iter().map(|x| x * x).sum::<f64>().sqrt();
            let slide = 0.015 * (i as f64 * 0.7).sin();
            for k in 0..3 {
                h[k] += slide * d[k] / n;
            }
        }
    }
    let opts = InverseOptions {
        impact_t_s: Some(0.0),
        ..InverseOptions::default()
    };
    let err = analyze(&spread.recording, &opts).unwrap_err();
    assert!(matches!(err, RecordingError::NotRigid { .. }), "{err}");
    assert!(err.to_string().contains("taken as rigid"), "{err}");
    let rigid = InverseOptions {
        rigid_club: true,
        ..opts
    };
    let a = analyze(&spread.recording, &rigid).unwrap();
    let exact = analyze(&rec.recording, &opts).unwrap();
    assert!(a.club.rigid_assumed && a.club.length_range_m > 0.025);
    assert!(
        (a.club.median_length_m - 1.092).abs() < 2e-3,
        "{:?}",
        a.club
    );
    let w = a.warnings.iter().find(|w| w.code == CLUB_LENGTH_SPREAD);
    assert!(
        w.is_some_and(|w| w.message.contains("mm")),
        "{:?}",
        a.warnings
    );
    // Its direction from the markers is the true shaft's: the values as without the slide,
    // up to the median length's small difference.
    assert!(
        rel(a.impact.k_alpha_n_m, exact.impact.k_alpha_n_m) < 0.01,
        "{} vs {}",
        a.impact.k_alpha_n_m,
        exact.impact.k_alpha_n_m
    );
    // The check is on the frames used: a recording cut at impact reports its own frames.
    assert_eq!(exact.club.last_frame, rec.impact_index);
}

// ---------------------------------------------------------------- rigid club, gravity, filter

#[test]
fn the_club_length_is_measured_and_a_slipping_marker_fails_the_rigid_club_check() {
    let rec = lab(1000.0, 0.05, 0.0, 0).record().unwrap();
    let a = analyze(&rec.recording, &InverseOptions::default()).unwrap();
    assert!((a.club.measured_length_m - 1.092).abs() < 1e-9);
    assert!(a.club.length_range_m < 1e-9);

    // The head marker slides 3 cm out along the shaft over the recording.
    let mut slipped = rec.clone();
    let n = slipped.recording.t_s.len();
    for (k, (g, h)) in slipped
        .recording
        .hands_m
        .iter()
        .zip(slipped.recording.head_m.iter_mut())
        .enumerate()
    {
        let (Some(g), Some(h)) = (g, h) else {
            unreachable!()
        };
        let s = 0.03 * k as f64 / (n - 1) as f64 / 1.092;
        for i in 0..3 {
            h[i] += s * (h[i] - g[i]);
        }
    }
    let err = analyze(&slipped.recording, &InverseOptions::default()).unwrap_err();
    let RecordingError::NotRigid {
        range_m,
        shortest_frame,
        longest_frame,
        ..
    } = err
    else {
        panic!("{err:?}")
    };
    assert!((range_m - 0.03).abs() < 1e-9);
    assert_eq!((shortest_frame, longest_frame), (0, n - 1));
    assert_eq!(err.parameter(), Parameter::Club);
}

#[test]
fn gravity_adds_minus_the_club_weight_to_the_force_and_nothing_by_default() {
    let rec = lab(1000.0, 0.0, 0.0, 0).record().unwrap();
    let g_lab = [0.0, 0.0, -9.81];
    let without = InverseOptions {
        impact_t_s: Some(0.0),
        ..InverseOptions::default()
    };
    let with = InverseOptions {
        gravity_m_s2: Some(Vector::lab(g_lab)),
        ..without
    };
    let (a, b) = (
        analyze(&rec.recording, &without).unwrap(),
        analyze(&rec.recording, &with).unwrap(),
    );
    // In-plane gravity in the model's axes.
    let dot = |u: [f64; 3]| u[0] * g_lab[0] + u[1] * g_lab[1] + u[2] * g_lab[2];
    let g = [dot(b.axes.x_axis), dot(b.axes.y_axis)];
    let m2 = 0.382;
    assert!((b.impact.force_x_n - a.impact.force_x_n + m2 * g[0]).abs() < 1e-9);
    assert!((b.impact.force_y_n - a.impact.force_y_n + m2 * g[1]).abs() < 1e-9);
    // The weight's moment about the centre of mass: −⟨R2⟩ u × (−M2 g); Kα takes the opposite.
    let (s, c) = a.impact.phi_rad.sin_cos();
    let dm = 0.661 * m2 * (c * g[1] - s * g[0]);
    assert!((b.impact.moment_of_force_n_m - a.impact.moment_of_force_n_m - dm).abs() < 1e-9);
    assert!((b.impact.k_alpha_n_m - a.impact.k_alpha_n_m + dm).abs() < 1e-9);
    assert_eq!(b.impact.club_torque_n_m, a.impact.club_torque_n_m);
    // Without gravity the force is the model's, which has none.
    assert!(rel(a.impact.force_n, rec.truth.force_n) < 0.01);
}

#[test]
fn the_automatic_cutoff_measures_the_marker_noise() {
    let noisy = lab(1000.0, 0.05, 2e-4, 3).record().unwrap();
    let a = analyze(&noisy.recording, &InverseOptions::default()).unwrap();
    assert_eq!(a.filter.chosen_by, CutoffSource::ResidualAnalysis);
    assert!(
        (a.filter.noise_rms_m / 2e-4 - 1.0).abs() < 0.15,
        "{:?}",
        a.filter
    );
    let f = a.filter.cutoff_hz.unwrap();
    assert!(f > 5.0 && f < 250.0);
    let clean = lab(1000.0, 0.05, 0.0, 3).record().unwrap();
    let b = analyze(&clean.recording, &InverseOptions::default()).unwrap();
    assert_eq!(b.filter.chosen_by, CutoffSource::HighestCutoff);
    assert!((b.filter.cutoff_hz.unwrap() - 250.0).abs() < 1e-9);
}

#[test]
fn the_frames_follow_the_theory_and_keep_the_torque_balance() {
    // ±50 ms, where Mα stays well away from 0 and a fractional error means something.
    let rec = SyntheticSwing {
        before_s: 0.05,
        ..lab(2000.0, 0.05, 0.0, 0)
    }
    .record()
    .unwrap();
    let opts = InverseOptions {
        filter: FilterChoice::None,
        ..InverseOptions::default()
    };
    let a = analyze(&rec.recording, &opts).unwrap();
    let n = a.frames.len();
    for (f, s) in a.frames.iter().zip(&rec.samples).skip(1).take(n - 2) {
        assert!(rel(f.force_n, s.force_n) < 0.01, "t = {}", f.t_s);
        assert!(rel(f.moment_of_force_n_m, s.moment_of_force_n_m) < 0.01);
        assert!(rel(f.phi_ddot_rad_s2, s.phi_ddot_rad_s2) < 0.01);
        assert!(rel(f.head_speed_m_s, s.head_speed_m_s) < 1e-4);
        assert!((f.club_torque_n_m - f.moment_of_force_n_m - f.k_alpha_n_m).abs() < 1e-9);
        let alpha = f.alpha_rad.unwrap();
        assert!((alpha - s.alpha_rad).abs() < 1e-9);
    }
}

#[test]
fn a_frame_rate_a_fixed_hub_and_times_give_the_same_answer() {
    let swing = lab(1000.0, 0.05, 0.0, 0);
    let per_frame = swing.record().unwrap();
    let fixed = SyntheticSwing {
        hub: SyntheticHub::Fixed,
        ..swing
    }
    .record()
    .unwrap();
    let opts = InverseOptions {
        impact_t_s: Some(0.0),
        ..InverseOptions::default()
    };
    let a = analyze(&per_frame.recording, &opts).unwrap();
    let b = analyze(&fixed.recording, &opts).unwrap();
    let (ia, ib) = (
        a.identification.unwrap().identified,
        b.identification.unwrap().identified,
    );
    assert!((ia.delta_m - ib.delta_m).abs() < 1e-9);
    assert!((a.impact.k_alpha_n_m - b.impact.k_alpha_n_m).abs() < 1e-9);
    // Frames at i / rate: the same recording on a clock that starts at its first frame.
    let mut rec = fixed.recording.clone();
    rec.frame_rate_hz = Some(1000.0);
    rec.t_s = (0..rec.t_s.len()).map(|i| i as f64 / 1000.0).collect();
    let c = analyze(
        &rec,
        &InverseOptions {
            impact_t_s: Some(0.1),
            ..InverseOptions::default()
        },
    )
    .unwrap();
    assert!((c.impact.t_s - 0.1).abs() < 1e-12);
    assert!((c.impact.k_alpha_n_m - b.impact.k_alpha_n_m).abs() < 1e-9);
}

#[test]
fn without_a_hub_the_hub_is_estimated_from_the_hands_and_the_swing_identified() {
    let swing = SyntheticSwing {
        hub: SyntheticHub::None,
        ..lab(1000.0, 0.05, 0.0, 0)
    };
    let (a, truth) = at_zero(&swing);
    for e in errors(&a, &truth) {
        assert!(e < 0.005);
    }
    // The grip circles the model's hub: the centre found is the hub, the radius the arm.
    let h = a.provenance.hands_hub.unwrap();
    assert!(h.used && h.marker_distance_m.is_none());
    let hub_lab = Embedding::tilted_lab().place([0.0, 0.0]);
    let off = (0..3)
        .map(|i| (h.centre_m[i] - hub_lab[i]).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(off < 1e-6, "estimated hub {off} m from the model's");
    assert!((h.radius_m - Model::paper().params().arm_length_m).abs() < 1e-6);
    let id = a.identification.unwrap().identified;
    assert!(rel(id.delta_m, truth.delta_m) < 1e-3, "{id:?}");
    assert!(a.frames.iter().all(|f| f.theta_rad.is_some()));
    // The origin is the estimated hub, as it is a recorded one.
    assert!(rel(a.impact.hands_x_m.hypot(a.impact.hands_y_m), h.radius_m) < 1e-6);
}

#[test]
fn with_a_hub_marker_the_hub_from_the_hands_is_reported_beside_it() {
    let (a, _) = at_zero(&lab(1000.0, 0.0, 2e-4, 5));
    let h = a.provenance.hands_hub.unwrap();
    assert!(!h.used);
    let d = h.marker_distance_m.unwrap();
    // Noise of 0.2 mm: the two within a few of the centre's standard errors.
    assert!(
        d < 5.0 * h.centre_se_m[0] && h.centre_se_m[0] < 0.01,
        "{h:?}"
    );
}

// ---------------------------------------------------------------- bad recordings

/// A small valid planar recording: a club turning about a fixed grip at 1000 Hz.
fn spinning(frames: usize) -> (Vec<f64>, Vec<Option<Point>>, Vec<Option<Point>>) {
    let t: Vec<f64> = (0..frames).map(|i| i as f64 * 0.001).collect();
    let hands = vec![Some([0.0, 0.0, 0.0]); frames];
    let head = t
        .iter()
        .map(|&t| Some([(30.0 * t).cos(), (30.0 * t).sin(), 0.0]))
        .collect();
    (t, hands, head)
}

/// A recording of these times and points, without a hub.
fn parts(
    t: &[f64],
    dimensions: Dimensions,
    hands: &[Option<Point>],
    head: &[Option<Point>],
) -> Recording {
    Recording {
        t_s: t.to_vec(),
        frame_rate_hz: None,
        dimensions,
        hands_m: hands.to_vec(),
        head_m: head.to_vec(),
        hub_m: None,
        labels: Vec::new(),
        events: Vec::new(),
        units_source: UnitsSource::Metres,
        warnings: Vec::new(),
    }
}

/// The analysis of a planar recording of these times and points.
fn analyze_parts(
    t: &[f64],
    hands: &[Option<Point>],
    head: &[Option<Point>],
    opts: &InverseOptions,
) -> Result<Analysis, RecordingError> {
    analyze(&parts(t, Dimensions::Two, hands, head), opts)
}

#[test]
fn every_bad_recording_is_a_typed_error_naming_the_problem() {
    let opts = InverseOptions::default();
    let (t, hands, head) = spinning(40);
    assert!(analyze_parts(&t, &hands, &head, &opts).is_ok());

    let few = analyze_parts(&t[..5], &hands[..5], &head[..5], &opts).unwrap_err();
    assert!(
        matches!(few, RecordingError::TooFewFrames { frames: 5, .. }),
        "{few:?}"
    );

    let mut back = t.clone();
    back[10] = back[9];
    let err = analyze_parts(&back, &hands, &head, &opts).unwrap_err();
    assert!(
        matches!(err, RecordingError::TimeNotIncreasing { frame: 10, .. }),
        "{err:?}"
    );
    assert_eq!(err.parameter(), Parameter::Times);

    let mut skipped = t.clone();
    for v in &mut skipped[20..] {
        *v += 0.001;
    }
    let err = analyze_parts(&skipped, &hands, &head, &opts).unwrap_err();
    assert!(
        matches!(err, RecordingError::UnevenSampling { frame: 20, .. }),
        "{err:?}"
    );

    let err = analyze_parts(&t, &hands, &head[..39], &opts).unwrap_err();
    assert_eq!(
        err,
        RecordingError::LengthMismatch {
            parameter: Parameter::HeadPosition,
            found: 39,
            reference: Parameter::Times,
            expected: 40
        }
    );

    // A planar recording's point off its plane has a third coordinate.
    let mixed_at_7 = RecordingError::MixedDimensions {
        parameter: Parameter::HeadPosition,
        frame: 7,
        found: 3,
        expected: 2,
    };
    let mut mixed = head.clone();
    mixed[7] = Some([1.0, 0.0, 0.5]);
    let err = analyze_parts(&t, &hands, &mixed, &opts).unwrap_err();
    assert_eq!(err, mixed_at_7);
    // A point of 3 coordinates where a form gives each point its own count: refused in the
    // checks' order, after what comes before it and before what comes after.
    let odd = OddPoint {
        parameter: Parameter::HeadPosition,
        frame: 7,
        dimensions: 3,
    };
    let planar = parts(&t, Dimensions::Two, &hands, &head);
    assert_eq!(refuse_odd_point(&planar, &opts, odd), mixed_at_7);
    let mut earlier = planar.clone();
    earlier.head_m[5] = Some([f64::NAN, 0.0, 0.0]);
    assert!(matches!(
        refuse_odd_point(&earlier, &opts, odd),
        RecordingError::InvalidValue {
            parameter: Parameter::HeadPosition,
            frame: 5,
            ..
        }
    ));
    let mut later = planar.clone();
    later.head_m[9] = Some([f64::NAN, 0.0, 0.0]);
    assert_eq!(refuse_odd_point(&later, &opts, odd), mixed_at_7);
    let mut uneven = planar.clone();
    uneven.t_s[20..].iter_mut().for_each(|v| *v += 0.001);
    assert!(matches!(
        refuse_odd_point(&uneven, &opts, odd),
        RecordingError::UnevenSampling { frame: 20, .. }
    ));
    let late_impact = InverseOptions {
        impact_t_s: Some(1.0),
        ..opts
    };
    assert_eq!(refuse_odd_point(&planar, &late_impact, odd), mixed_at_7);
    let fixed_hub = Recording {
        hub_m: Some(Hub::Fixed([0.0, 0.0, 0.0])),
        ..planar.clone()
    };
    let odd_hub = OddPoint {
        parameter: Parameter::HubPosition,
        frame: 0,
        dimensions: 3,
    };
    assert_eq!(
        refuse_odd_point(&fixed_hub, &opts, odd_hub),
        RecordingError::MixedDimensions {
            parameter: Parameter::HubPosition,
            frame: 0,
            found: 3,
            expected: 2
        }
    );

    let mut nan = head.clone();
    nan[12] = Some([f64::NAN, 0.0, 0.0]);
    let err = analyze_parts(&t, &hands, &nan, &opts).unwrap_err();
    assert!(matches!(
        err,
        RecordingError::InvalidValue {
            parameter: Parameter::HeadPosition,
            frame: 12,
            ..
        }
    ));
    let mut inf_t = t.clone();
    inf_t[3] = f64::INFINITY;
    let err = analyze_parts(&inf_t, &hands, &head, &opts).unwrap_err();
    assert!(matches!(
        err,
        RecordingError::InvalidValue {
            parameter: Parameter::Times,
            frame: 3,
            ..
        }
    ));

    let limited = InverseOptions {
        max_frames: 30,
        ..opts
    };
    let err = analyze_parts(&t, &hands, &head, &limited).unwrap_err();
    assert_eq!(
        err,
        RecordingError::LimitExceeded {
            what: "frames",
            limit: 30,
            requested: 40
        }
    );

    for (bad, field) in [
        (
            InverseOptions {
                filter: FilterChoice::CutoffHz(500.0),
                ..opts
            },
            Parameter::FilterCutoff,
        ),
        (
            InverseOptions {
                impact_t_s: Some(1.0),
                ..opts
            },
            Parameter::ImpactTime,
        ),
        (
            InverseOptions {
                gravity_m_s2: Some(Vector::lab([0.0, 0.0, -9.81])),
                ..opts
            },
            Parameter::Gravity,
        ),
        (
            InverseOptions {
                max_gap_s: f64::NAN,
                ..opts
            },
            Parameter::MaxGap,
        ),
        (
            InverseOptions {
                pendulum: PendulumEstimator {
                    window_s: 0.0,
                    ..PendulumEstimator::default()
                },
                ..opts
            },
            Parameter::PendulumWindow,
        ),
        (
            InverseOptions {
                pendulum: PendulumEstimator {
                    max_hub_acceleration_m_s2: f64::NAN,
                    ..PendulumEstimator::default()
                },
                ..opts
            },
            Parameter::PendulumMaxHubAcceleration,
        ),
    ] {
        assert_eq!(
            analyze_parts(&t, &hands, &head, &bad)
                .unwrap_err()
                .parameter(),
            field
        );
    }

    let rate = Recording {
        frame_rate_hz: Some(0.0),
        ..parts(&t, Dimensions::Two, &hands, &head)
    };
    assert_eq!(
        analyze(&rate, &opts).unwrap_err().parameter(),
        Parameter::FrameRate
    );

    let short_hub = Recording {
        hub_m: Some(Hub::PerFrame(vec![Some([0.0, 0.0, 0.0]); 3])),
        ..parts(&t, Dimensions::Two, &hands, &head)
    };
    assert_eq!(
        analyze(&short_hub, &opts).unwrap_err().parameter(),
        Parameter::HubPosition
    );

    // A club at rest: no plane to fit, no direction of motion.
    let still_t: Vec<f64> = (0..40).map(|i| i as f64 * 0.001).collect();
    let still_hands = vec![Some([0.0, 0.0, 1.0]); 40];
    let still_head = vec![Some([1.0, 0.0, 0.2]); 40];
    let still = parts(&still_t, Dimensions::Three, &still_hands, &still_head);
    let err = analyze(&still, &opts).unwrap_err();
    assert!(matches!(err, RecordingError::Degenerate { .. }), "{err:?}");

    // The grip and the head on one marker.
    let err = analyze_parts(&t, &hands, &hands, &opts).unwrap_err();
    assert_eq!(err.parameter(), Parameter::Club);
}

// ---------------------------------------------------------------- totality

/// One change to a recording of the model's own swing: each case of
/// [`any_recording_gives_finite_numbers_or_a_typed_error`] changes one dimension of it (or
/// none), so that the analysis meets recordings it can use as well as ones it must refuse.
#[derive(Debug, Clone)]
enum Change {
    /// The swing as recorded.
    Nothing,
    /// Its frames at another rate than the one they were recorded at, Hz.
    FrameRate(f64),
    /// A filter cutoff, Hz.
    Cutoff(f64),
    /// A time of impact, s (the recording runs from about -0.1 s to 0.02 s).
    Impact(f64),
    /// A run of one marker's points (the head's, or the grip's) replaced: by any number at
    /// all, or missing (`None`: a gap).
    Points {
        head: bool,
        first: usize,
        count: usize,
        value: Option<f64>,
    },
    /// One point in the swing plane among the lab's (as a form with a count per point can
    /// give it: refused through [`refuse_odd_point`]).
    MixedDimensions(usize),
    /// Only the first frames.
    Truncated(usize),
}

fn change_strategy() -> impl Strategy<Value = Change> {
    prop_oneof![
        Just(Change::Nothing),
        prop_oneof![5.0..5e6f64, 900.0..1100.0f64].prop_map(Change::FrameRate),
        prop_oneof![0.1..600.0f64, -10.0..0.1f64].prop_map(Change::Cutoff),
        (-0.2..0.05f64).prop_map(Change::Impact),
        (
            any::<bool>(),
            0usize..130,
            1usize..40,
            prop_oneof![
                Just(None),
                any::<f64>().prop_map(Some),
                (-3.0..3.0f64).prop_map(Some)
            ],
        )
            .prop_map(|(head, first, count, value)| Change::Points {
                head,
                first,
                count,
                value
            }),
        (0usize..130).prop_map(Change::MixedDimensions),
        (0usize..130).prop_map(Change::Truncated),
    ]
}

/// Whatever is changed in a recording, the analysis returns finite numbers or a typed error
/// that words itself, never a panic; and the cases reach both: the recording as made always
/// analyses, and at least a quarter of all cases do and a quarter do not.
#[test]
fn any_recording_gives_finite_numbers_or_a_typed_error() {
    use proptest::test_runner::{RngAlgorithm, TestRng, TestRunner};
    const CASES: u32 = 96;
    let made = lab(1000.0, 0.02, 2e-4, 3).record().unwrap();
    let (analysed, refused) = (std::cell::Cell::new(0u32), std::cell::Cell::new(0u32));
    let config = ProptestConfig {
        cases: CASES,
        ..ProptestConfig::default()
    };
    let rng = TestRng::deterministic_rng(RngAlgorithm::ChaCha);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let outcome = runner.run(&change_strategy(), |change| {
        let mut rec = Recording {
            hub_m: None,
            ..made.recording.clone()
        };
        let mut odd = None;
        let mut opts = InverseOptions {
            impact_t_s: Some(0.0),
            ..InverseOptions::default()
        };
        match change {
            Change::Nothing => {}
            Change::FrameRate(hz) => {
                rec.frame_rate_hz = Some(hz);
                rec.t_s = (0..rec.t_s.len()).map(|i| i as f64 / hz).collect();
            }
            Change::Cutoff(hz) => opts.filter = FilterChoice::CutoffHz(hz),
            Change::Impact(t_s) => opts.impact_t_s = Some(t_s),
            Change::Points {
                head: on_head,
                first,
                count,
                value,
            } => {
                let marker = if on_head {
                    &mut rec.head_m
                } else {
                    &mut rec.hands_m
                };
                for p in marker.iter_mut().skip(first).take(count) {
                    *p = value.map(|v| [v, v, v]);
                }
            }
            Change::MixedDimensions(frame) => {
                if let Some(p) = rec.hands_m.get_mut(frame) {
                    *p = Some([0.5, 0.5, 0.0]);
                    odd = Some(OddPoint {
                        parameter: Parameter::HandsPosition,
                        frame,
                        dimensions: 2,
                    });
                }
            }
            Change::Truncated(frames) => {
                rec.t_s.truncate(frames);
                rec.hands_m.truncate(frames);
                rec.head_m.truncate(frames);
            }
        }
        let analysis = match odd {
            Some(odd) => Err(refuse_odd_point(&rec, &opts, odd)),
            None => analyze(&rec, &opts),
        };
        match analysis {
            Ok(a) => {
                analysed.set(analysed.get() + 1);
                prop_assert!(
                    a.impact.k_alpha_n_m.is_finite()
                        && a.impact.uncertainty.k_alpha_n_m.is_finite()
                );
                prop_assert!(a
                    .frames
                    .iter()
                    .all(|f| f.force_n.is_finite() && f.k_alpha_n_m.is_finite()));
            }
            Err(e) => {
                refused.set(refused.get() + 1);
                prop_assert!(!matches!(change, Change::Nothing), "the swing as made: {e}");
                prop_assert!(!e.to_string().is_empty());
            }
        }
        Ok(())
    });
    if let Err(failure) = outcome {
        panic!("{failure}");
    }
    let (analysed, refused) = (analysed.get(), refused.get());
    println!("{analysed} of {CASES} recordings analysed, {refused} refused with a typed error");
    assert_eq!(analysed + refused, CASES);
    assert!(
        4 * analysed >= CASES && 4 * refused >= CASES,
        "{analysed} analysed, {refused} refused"
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// The model's swing with a hub marker that wanders anywhere (up to a metre from the
    /// hub, frame by frame), any pendulum window and hub limit, and any estimator: finite
    /// numbers or a typed error, and with a hub the default's estimator or its fallback.
    #[test]
    fn any_hub_and_pendulum_setting_gives_finite_numbers_or_a_typed_error(
        after in prop_oneof![Just(0.0), Just(0.05)],
        wander in prop::collection::vec([-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64], 151),
        scale_m in prop_oneof![Just(0.0), 1e-4..1e-2f64, 0.1..1.0f64],
        window_s in prop_oneof![Just(0.03), 0.001..0.12f64],
        limit in prop_oneof![Just(9.81), 0.0..100.0f64, Just(f64::INFINITY)],
        choice in prop_oneof![
            Just(EstimatorChoice::Auto),
            Just(EstimatorChoice::LocalPolynomial),
            Just(EstimatorChoice::PendulumFit)
        ],
    ) {
        let mut rec = lab(1000.0, after, 2e-4, 9).record().unwrap();
        let Some(Hub::PerFrame(hub)) = rec.recording.hub_m.as_mut() else {
            unreachable!("the study's recordings have a hub per frame")
        };
        for (p, w) in hub.iter_mut().zip(&wander) {
            if let Some(q) = p {
                for k in 0..3 {
                    q[k] += scale_m * w[k];
                }
            }
        }
        let opts = InverseOptions {
            impact_t_s: Some(0.0),
            impact_estimator: choice,
            pendulum: PendulumEstimator { window_s, max_hub_acceleration_m_s2: limit, ..PendulumEstimator::default() },
            ..InverseOptions::default()
        };
        match analyze(&rec.recording, &opts) {
            Ok(a) => {
                let (i, u) = (a.impact, a.impact.uncertainty);
                for x in [i.force_n, i.moment_of_force_n_m, i.k_alpha_n_m, u.force_n, u.k_alpha_n_m] {
                    prop_assert!(x.is_finite());
                }
                prop_assert_eq!(a.pendulum.is_some(), i.estimator == "pendulum_fit");
                if choice == EstimatorChoice::Auto {
                    prop_assert_eq!(a.provenance.fallback.is_some(), a.pendulum.is_none());
                }
            }
            Err(e) => prop_assert!(!e.parameter().name().is_empty(), "{:?}", e),
        }
    }

    /// The model's own swing, anywhere on the line and at any curvature, analyses cleanly and
    /// gives back its couple: within 3 % of the torques' scale noise-free (the paper's swing
    /// does a hundred times better; the more violent swings of the grid carry more of the
    /// polynomial's bias) and within three of its own standard errors plus 0.5 %.
    #[test]
    fn the_models_swings_analyse_cleanly(xi in 0.6..1.4f64, y_frac in 0.0..1.0f64) {
        let swing = SyntheticSwing {
            swing: SwingParams { xi, position: LinePosition::Fraction(y_frac), ..SwingParams::default() },
            model: Model::paper(),
            ..lab(1000.0, 0.02, 0.0, 0)
        };
        let rec = swing.record().unwrap();
        let a = analyze(&rec.recording, &InverseOptions { impact_t_s: Some(0.0), ..InverseOptions::default() });
        let (a, t) = (a.unwrap(), rec.truth);
        // Kα passes through 0 on the line: its error is measured on the torques' scale.
        let scale = 0.5 * (t.k_alpha_n_m.abs() + t.moment_of_force_n_m.abs());
        let err = (a.impact.k_alpha_n_m - t.k_alpha_n_m).abs();
        prop_assert!(err < 0.03 * scale, "Kα off by {err} N m of {scale}");
        prop_assert!(err < 3.0 * a.impact.uncertainty.k_alpha_n_m + 0.005 * scale);
        prop_assert!(rel(a.impact.force_n, t.force_n) < 0.01);
    }
}
