//! Whether the standard errors at impact are honest: over seeded noisy recordings of the
//! model's own motion, and of swings that depart from it, the truth lies within two standard
//! errors as often as that claims — not less (errors too small), and the errors not so large
//! that the typical miss is a small fraction of them.

use nearimpact_solver::recorded::testing::{
    Capture, SyntheticHub, SyntheticRecording, SyntheticSwing,
};
use nearimpact_solver::recorded::{
    analyze, DetectedBy, Hub, InverseOptions, Point, Recording, RATE_TOO_LOW,
};

/// Recordings per case: `30`, enough to tell 95 % coverage from 70 % and few enough for the
/// debug test suite.
const RECORDINGS: u64 = 30;

/// The share of recordings whose `Kα` lies within two standard errors of the truth, the
/// median of `|error| / SE` (0.67 for honest Gaussian errors) and how many answers warned
/// that the rate is too low.
fn coverage(swing: impl Fn(u64) -> SyntheticSwing) -> (f64, f64, usize) {
    let opts = InverseOptions {
        impact_t_s: Some(0.0),
        ..InverseOptions::default()
    };
    let mut z = Vec::new();
    let mut rate_warnings = 0;
    for seed in 0..RECORDINGS {
        let rec = swing(seed).record().unwrap();
        let a = analyze(&rec.recording, &opts).unwrap();
        let truth = rec.truth.k_alpha_n_m;
        z.push((a.impact.k_alpha_n_m - truth).abs() / a.impact.uncertainty.k_alpha_n_m);
        rate_warnings += a.warnings.iter().filter(|w| w.code == RATE_TOO_LOW).count();
    }
    let (covered, median_z) = spread(z);
    (covered, median_z, rate_warnings)
}

/// Of misses in standard errors, `|error| / SE`: the share within two, and the median.
fn spread(mut z: Vec<f64>) -> (f64, f64) {
    let covered = z.iter().filter(|z| **z <= 2.0).count() as f64 / z.len() as f64;
    z.sort_by(f64::total_cmp);
    (covered, z[z.len() / 2])
}

fn cut_at_impact(rate_hz: f64, noise_m: f64, seed: u64) -> SyntheticSwing {
    SyntheticSwing::study(Capture {
        rate_hz,
        after_s: 0.0,
        noise_m,
        seed,
    })
}

fn assert_honest(name: &str, (covered, median_z, _): (f64, f64, usize)) {
    assert!(
        covered >= 0.8,
        "{name}: the truth within 2 SE in {:.0} % of the recordings",
        100.0 * covered
    );
    assert!(
        (0.3..=1.1).contains(&median_z),
        "{name}: median |error| / SE {median_z:.2} (honest errors give 0.67)"
    );
}

#[test]
fn the_model_cut_at_impact_is_within_two_standard_errors_at_least_80_percent_of_the_time() {
    let c = coverage(|seed| cut_at_impact(1000.0, 2e-4, seed));
    assert_honest("1000 Hz, 0.2 mm, cut at impact", c);
    assert_eq!(c.2, 0, "no rate warning at 1000 Hz");
}

#[test]
fn couples_changing_20_percent_over_30_ms_keep_the_standard_errors_honest() {
    for change in [0.2, -0.2] {
        let c = coverage(|seed| SyntheticSwing {
            couple_change: change,
            ..cut_at_impact(1000.0, 2e-4, seed)
        });
        assert_honest(&format!("couples changing {change} over 30 ms"), c);
    }
}

#[test]
fn without_a_hub_marker_the_hub_from_the_hands_keeps_the_standard_errors_honest() {
    for drift in [0.0, 0.5] {
        let c = coverage(|seed| SyntheticSwing {
            hub: SyntheticHub::None,
            hub_velocity_m_s: [drift, 0.0],
            ..cut_at_impact(1000.0, 2e-4, seed)
        });
        assert_honest(&format!("no hub marker, hub drifting at {drift} m/s"), c);
        assert_eq!(c.2, 0, "no rate warning at 1000 Hz");
    }
}

#[test]
fn through_impact_without_a_hub_marker_the_hubs_drift_is_read_off_the_motion() {
    // The hub drifting at 0.5 m/s along the plane's x, no hub marker, 1000 Hz through
    // impact: the pendulum fit refines the hands' circle into a moving hub, whose velocity
    // the answer gives within its standard error, and the values at impact stay honest
    // (about a hub held fixed they missed by about its error every time).
    let opts = InverseOptions {
        impact_t_s: Some(0.0),
        ..InverseOptions::default()
    };
    let swing = |seed| SyntheticSwing {
        hub: SyntheticHub::None,
        hub_velocity_m_s: [0.5, 0.0],
        ..SyntheticSwing::study(Capture {
            rate_hz: 1000.0,
            after_s: 0.05,
            noise_m: 2e-4,
            seed,
        })
    };
    for seed in 0..5 {
        let rec = swing(seed).record().unwrap();
        let a = analyze(&rec.recording, &opts).unwrap();
        let hub = a.hub_motion.expect("the hub's motion");
        let se = hub.velocity_se_m_s;
        assert!(se > 0.0 && se < 0.05, "seed {seed}: ± {se} m/s");
        for (v, truth) in hub.velocity_m_s.iter().zip([0.5, 0.0]) {
            assert!(
                (v - truth).abs() <= 3.0 * se,
                "seed {seed}: the hub at {:?} ± {se} m/s",
                hub.velocity_m_s
            );
        }
    }
    assert_honest("no hub marker, through impact, drifting", coverage(swing));
}

#[test]
fn a_hub_drifting_at_half_a_metre_per_second_keeps_the_standard_errors_honest() {
    let c = coverage(|seed| SyntheticSwing {
        hub_velocity_m_s: [0.5, 0.0],
        ..cut_at_impact(1000.0, 2e-4, seed)
    });
    assert_honest("hub drifting at 0.5 m/s", c);
}

#[test]
fn a_couple_the_noise_hides_is_said_to_need_a_faster_recording() {
    // Without a hub, cut at impact, 3 mm of noise at 100 Hz: the estimate's error is larger
    // than half the couple, and the answer names the rate it would need.
    let opts = InverseOptions {
        impact_t_s: Some(0.0),
        ..InverseOptions::default()
    };
    let rec = SyntheticSwing {
        hub: SyntheticHub::None,
        ..cut_at_impact(100.0, 3e-3, 3)
    }
    .record()
    .unwrap();
    let a = analyze(&rec.recording, &opts).unwrap();
    let u = a.impact.uncertainty.k_alpha_n_m;
    assert!(u > 0.5 * a.impact.k_alpha_n_m.abs(), "SE {u}");
    let w = a
        .warnings
        .iter()
        .find(|w| w.code == RATE_TOO_LOW)
        .expect("a rate warning");
    assert!(w.message.contains("Hz instead of 100 Hz"), "{}", w.message);
}

#[test]
fn too_few_frames_before_a_contact_says_how_many_it_has_needs_and_at_what_rate() {
    // Seven frames up to a ball contact at 1000 Hz: fewer than any estimate needs.
    let rec = SyntheticSwing {
        before_s: 0.006,
        contact_speed_factor: Some(0.7),
        ..SyntheticSwing::study(Capture {
            rate_hz: 1000.0,
            after_s: 0.05,
            noise_m: 0.0,
            seed: 0,
        })
    }
    .record()
    .unwrap();
    let err = analyze(&rec.recording, &InverseOptions::default()).unwrap_err();
    match &err {
        nearimpact_solver::recorded::RecordingError::TooFewFrames { frames, needed, .. } => {
            assert_eq!(
                (*frames, *needed),
                (7, nearimpact_solver::recorded::MIN_FRAMES)
            );
        }
        other => panic!("{other}"),
    }
    let text = err.to_string();
    assert!(
        text.contains("6.0 ms at 1000 Hz") && text.contains("7.0 ms"),
        "{text}"
    );
}

/// Every `factor`-th frame of `rec` (made `factor` times faster than wanted), from the frame
/// `offset` fast frames before the impact: the true impact (`t = 0`) falls `offset / factor`
/// of a frame after a recorded one.
fn subsampled(rec: &SyntheticRecording, factor: usize, offset: usize) -> SyntheticRecording {
    let phase = (rec.impact_index + factor - offset) % factor;
    let keep = |i: &usize| i % factor == phase;
    let pick = |v: &[Option<Point>]| -> Vec<Option<Point>> {
        (0..v.len()).filter(keep).map(|i| v[i]).collect()
    };
    let r = &rec.recording;
    let recording = Recording {
        t_s: (0..r.t_s.len()).filter(keep).map(|i| r.t_s[i]).collect(),
        hands_m: pick(&r.hands_m),
        head_m: pick(&r.head_m),
        hub_m: r.hub_m.as_ref().map(|hub| match hub {
            Hub::PerFrame(points) => Hub::PerFrame(pick(points)),
            Hub::Fixed(p) => Hub::Fixed(*p),
        }),
        ..r.clone()
    };
    SyntheticRecording {
        recording,
        impact_index: (rec.impact_index - offset) / factor,
        ..rec.clone()
    }
}

#[test]
fn a_detected_impact_between_frames_is_in_the_standard_errors() {
    // 107.5 Hz, cut at a ball contact the detector finds: the ball touches from a tenth to
    // nine tenths of a frame after a recorded frame, which is the impact frame (the last the
    // ball has not touched, in either half of the interval), and the values at impact are
    // carried from it to the touch read off the speed. F and Mα change by several standard
    // errors within a frame; the answer's errors own up to what is left of it.
    let opts = InverseOptions::default();
    let mut z: [Vec<f64>; 3] = Default::default();
    for seed in 0..RECORDINGS {
        let fast = SyntheticSwing {
            contact_speed_factor: Some(0.7),
            ..SyntheticSwing::study(Capture {
                rate_hz: 1075.0,
                after_s: 0.05,
                noise_m: 5e-5,
                seed,
            })
        }
        .record()
        .unwrap();
        let offset = 1 + (seed as usize % 9);
        let rec = subsampled(&fast, 10, offset);
        let a = analyze(&rec.recording, &opts).unwrap();
        assert_eq!(a.impact.detected_by, DetectedBy::Contact, "seed {seed}");
        let dt = rec.recording.t_s[1] - rec.recording.t_s[0];
        let frame_t = rec.recording.t_s[a.impact.frame];
        assert!(
            frame_t < 0.0 && frame_t > -dt,
            "seed {seed}: the impact frame at {frame_t} s, not the last before the touch"
        );
        let se_t = a
            .provenance
            .impact_time_se_s
            .expect("the impact's time counted");
        assert!(se_t <= dt / 12f64.sqrt() * (1.0 + 1e-9), "{se_t} s");
        assert!(
            a.impact.t_s.abs() <= 3.0 * se_t,
            "seed {seed}: the touch placed at {} s, ± {se_t} s",
            a.impact.t_s
        );
        let (i, u, t) = (a.impact, a.impact.uncertainty, rec.truth);
        let pairs = [
            (i.force_n, t.force_n, u.force_n),
            (
                i.moment_of_force_n_m,
                t.moment_of_force_n_m,
                u.moment_of_force_n_m,
            ),
            (i.k_alpha_n_m, t.k_alpha_n_m, u.k_alpha_n_m),
        ];
        for (z, (value, truth, se)) in z.iter_mut().zip(pairs) {
            z.push((value - truth).abs() / se);
        }
    }
    for (name, z) in ["F", "Mα", "Kα"].into_iter().zip(z) {
        let (covered, median_z) = spread(z);
        assert_honest(name, (covered, median_z, 0));
    }
}
