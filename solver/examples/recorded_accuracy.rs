//! The accuracy study of the values at impact from recorded motion (model.md §8), printed
//! as Markdown: the tables of `docs/recorded-accuracy.md`.
//!
//! ```sh
//! cargo run --release -p nearimpact-solver --example recorded_accuracy [-- RECORDINGS]
//! ```
//!
//! How well `|F|`, `Mα` and `Kα` at impact come back from recordings of the model's own
//! motion (`recorded::testing`), against frame rate, marker noise, filter cutoff, the
//! estimator's window and the hub's motion, through impact and cut at impact, for the three
//! ways of reading them off: the pendulum fit (the default), the local polynomial
//! (the default without one) and plain filtered central differences. `RECORDINGS` (default
//! 200) noisy recordings per row, seeds 0, 1, …

use nearimpact_solver::recorded::testing::{quantile, Capture, SyntheticRecording, SyntheticSwing};
use nearimpact_solver::recorded::{
    analyze, analyze_with, ClubEstimate, EstimatorChoice, EstimatorInput, FilterChoice,
    ImpactEstimator, InverseOptions, LocalPolynomial, PendulumEstimator, RecordingError,
};
use nearimpact_solver::recorded::{testing::SyntheticHub, Basis, RATE_TOO_LOW};
use nearimpact_solver::{CoupleModel, ImpactState, LinePosition, Model, ModelParams, SwingParams};

const RATES_HZ: [f64; 3] = [500.0, 1000.0, 2000.0];
const NOISE_M: [f64; 4] = [0.0, 1e-4, 2e-4, 5e-4];
/// Through impact (50 ms after it) and cut at impact.
const WINDOWS: [(&str, f64); 2] = [("through impact", 0.05), ("cut at impact", 0.0)];

/// The values at impact a method reads off one recording.
#[derive(Debug, Clone, Copy)]
struct Reading {
    /// `|F|`, `Mα`, `Kα`.
    values: [f64; 3],
    /// Their standard errors, where the method gives them.
    se: Option<[f64; 3]>,
    /// Whether the default estimator fell back to the local polynomial.
    fell_back: bool,
}

/// Reads the values at impact off one recording, or `None` where the analysis fails.
type Reader = Box<dyn Fn(&SyntheticRecording) -> Option<Reading>>;

/// A way of reading the values at impact off a recording.
struct Method {
    read: Reader,
}

/// The options every method starts from: the impact given at `t = 0`.
fn at_zero() -> InverseOptions {
    InverseOptions {
        impact_t_s: Some(0.0),
        ..InverseOptions::default()
    }
}

fn reading(a: &nearimpact_solver::recorded::Analysis) -> Reading {
    let (i, u) = (a.impact, a.impact.uncertainty);
    Reading {
        values: [i.force_n, i.moment_of_force_n_m, i.k_alpha_n_m],
        se: Some([u.force_n, u.moment_of_force_n_m, u.k_alpha_n_m]),
        fell_back: a.provenance.fallback.is_some(),
    }
}

impl Method {
    /// The values at impact of [`analyze`] with these options.
    fn analysis(opts: InverseOptions) -> Method {
        Method {
            read: Box::new(move |rec| Some(reading(&analyze(&rec.recording, &opts).ok()?))),
        }
    }

    /// The values at impact of [`analyze_with`] this estimator.
    fn estimator(opts: InverseOptions, estimator: impl ImpactEstimator + 'static) -> Method {
        Method {
            read: Box::new(move |rec| {
                Some(reading(
                    &analyze_with(&rec.recording, &opts, &estimator).ok()?,
                ))
            }),
        }
    }

    /// The per-frame values at the impact frame: the paths filtered, then central differences
    /// (one-sided second-order ones at the last frame of a recording cut at impact).
    fn filtered_differences(filter: FilterChoice) -> Method {
        Method {
            read: Box::new(move |rec| {
                let opts = InverseOptions {
                    filter,
                    impact_estimator: EstimatorChoice::LocalPolynomial,
                    ..at_zero()
                };
                let a = analyze(&rec.recording, &opts).ok()?;
                let f = a.frames.iter().find(|f| f.frame == a.impact.frame)?;
                Some(Reading {
                    values: [f.force_n, f.moment_of_force_n_m, f.k_alpha_n_m],
                    se: None,
                    fell_back: false,
                })
            }),
        }
    }
}

/// The pendulum fit (the default).
fn pendulum() -> Method {
    Method::analysis(at_zero())
}

/// The local polynomial (the model-free check beside the default), on the same recordings.
fn polynomial() -> Method {
    Method::analysis(InverseOptions {
        impact_estimator: EstimatorChoice::LocalPolynomial,
        ..at_zero()
    })
}

/// The pendulum fit with the hub held fixed at its position at impact: what the estimator
/// would do without measuring the hub's motion.
struct HubHeldFixed(PendulumEstimator);

impl ImpactEstimator for HubHeldFixed {
    fn name(&self) -> &'static str {
        "pendulum_fit_hub_held_fixed"
    }
    fn basis(&self) -> Basis {
        Basis::ModelBased
    }
    fn estimate(&self, input: &EstimatorInput<'_>) -> Result<ClubEstimate, RecordingError> {
        let origin = vec![[0.0, 0.0]; input.t_s.len()];
        self.0.estimate(&EstimatorInput {
            hub_m: Some(&origin),
            ..*input
        })
    }
}

/// Median and 90th percentile of the fractional errors, and the 2-SE coverage, of one
/// method over one row's recordings.
#[derive(Debug, Clone, Copy, Default)]
struct Summary {
    /// `|F|`, `Mα`, `Kα`.
    median: [f64; 3],
    p90: [f64; 3],
    coverage: Option<[f64; 3]>,
    failed: usize,
    fell_back: usize,
}

/// The truth a recording is held to: the model's `|F|`, `Mα` and the couple inverse dynamics
/// measures, `Tα − Mα` (the model's `Kα` unless the squaring inertia `Is` is set).
fn truth(t: &ImpactState) -> [f64; 3] {
    [
        t.force_n,
        t.moment_of_force_n_m,
        t.club_torque_n_m - t.moment_of_force_n_m,
    ]
}

fn summarise(method: &Method, recordings: &[SyntheticRecording]) -> Summary {
    let mut errors: [Vec<f64>; 3] = Default::default();
    let mut covered = [0usize; 3];
    let mut s = Summary::default();
    let mut with_se = 0;
    for rec in recordings {
        let Some(r) = (method.read)(rec) else {
            s.failed += 1;
            continue;
        };
        s.fell_back += usize::from(r.fell_back);
        let truth = truth(&rec.truth);
        for i in 0..3 {
            errors[i].push((r.values[i] / truth[i] - 1.0).abs());
        }
        if let Some(se) = r.se {
            with_se += 1;
            for i in 0..3 {
                covered[i] += usize::from((r.values[i] - truth[i]).abs() <= 2.0 * se[i]);
            }
        }
    }
    for (i, e) in errors.iter().enumerate() {
        s.median[i] = quantile(e, 0.5);
        s.p90[i] = quantile(e, 0.9);
    }
    if with_se > 0 && recordings.len() > 1 {
        s.coverage = Some(covered.map(|c| c as f64 / with_se as f64));
    }
    s
}

/// An error in %, with two significant decimals below 0.1 %.
fn pct(x: f64) -> String {
    if x.is_nan() {
        "—".into()
    } else if x >= 0.001 {
        format!("{:.1}", 100.0 * x)
    } else {
        format!("{:.2}", 100.0 * x)
    }
}

impl Summary {
    /// `Kα (p90) / Mα / F`, medians in %, and what failed or fell back.
    fn errors(&self) -> String {
        let mut cell = format!(
            "{} ({}) / {} / {}",
            pct(self.median[2]),
            pct(self.p90[2]),
            pct(self.median[1]),
            pct(self.median[0])
        );
        if self.failed > 0 {
            cell += &format!(" ({} failed)", self.failed);
        }
        if self.fell_back > 0 {
            cell += &format!(" ({} fell back)", self.fell_back);
        }
        cell
    }

    /// `Kα / Mα / F` medians in %.
    fn medians(&self) -> String {
        format!(
            "{} / {} / {}",
            pct(self.median[2]),
            pct(self.median[1]),
            pct(self.median[0])
        )
    }

    /// The 2-SE coverage of `Kα / Mα / F`, in %.
    fn coverage(&self) -> String {
        match self.coverage {
            Some(c) => format!(
                "{:.0} / {:.0} / {:.0}",
                100.0 * c[2],
                100.0 * c[1],
                100.0 * c[0]
            ),
            None => "—".into(),
        }
    }

    /// The medians and, with noise, the coverage of `Kα`.
    fn medians_and_couple_coverage(&self) -> String {
        match self.coverage {
            Some(c) => format!("{}, {:.0} %", self.medians(), 100.0 * c[2]),
            None => self.medians(),
        }
    }
}

/// The recordings of one row: `swing` at `noise_m`, `n` seeds when noisy, one otherwise.
fn recordings(swing: SyntheticSwing, noise_m: f64, n: u64) -> Vec<SyntheticRecording> {
    let seeds = if noise_m == 0.0 { 1 } else { n };
    (0..seeds)
        .map(|seed| {
            SyntheticSwing {
                noise_m,
                seed,
                ..swing
            }
            .record()
            .expect("the model's swing simulates")
        })
        .collect()
}

/// The study's recording: the paper's swing in the tilted lab with a hub per frame, 100 ms
/// before impact and `after_s` after it.
fn study(rate_hz: f64, after_s: f64) -> SyntheticSwing {
    SyntheticSwing::study(Capture {
        rate_hz,
        after_s,
        noise_m: 0.0,
        seed: 0,
    })
}

fn table_header(columns: &[&str]) {
    println!("| {} |", columns.join(" | "));
    println!("|{}", "---|".repeat(columns.len()));
}

fn rate_and_noise(n: u64) {
    println!("## Frame rate and noise\n");
    println!(
        "Each cell: median error of Kα (its 90th percentile) / Mα / F, in %; *2 SE*: the share \
         of noisy recordings whose truth lies within two standard errors, Kα / Mα / F, in %. \
         *pendulum fit*: the default (`PendulumEstimator`, couples linear in time, 45 ms \
         either side of impact the recording has). *local polynomial*: the model-free check \
         beside it \
         (`LocalPolynomial::default()`, degree 6, its span chosen from the data up to 30 ms \
         either side or 100 ms before a cut). *filtered differences*: the per-frame values at \
         the impact frame, zero-lag Butterworth with the automatic cutoff and central \
         differences (one-sided at the end of a cut recording), the textbook method; it gives \
         no standard error.\n"
    );
    let methods = [
        pendulum(),
        polynomial(),
        Method::filtered_differences(FilterChoice::Auto),
    ];
    for (label, after) in WINDOWS {
        println!("### {label}\n");
        table_header(&[
            "rate",
            "noise",
            "pendulum fit",
            "2 SE",
            "local polynomial",
            "2 SE",
            "filtered differences",
        ]);
        for rate in RATES_HZ {
            for noise in NOISE_M {
                let recs = recordings(study(rate, after), noise, n);
                let s: Vec<Summary> = methods.iter().map(|m| summarise(m, &recs)).collect();
                println!(
                    "| {rate:.0} Hz | {:.1} mm | {} | {} | {} | {} | {} |",
                    noise * 1e3,
                    s[0].errors(),
                    s[0].coverage(),
                    s[1].errors(),
                    s[1].coverage(),
                    s[2].errors()
                );
            }
        }
        println!();
    }
}

fn cutoff(n: u64) {
    println!("## Filtered differences against the cutoff\n");
    println!(
        "The textbook method at 1000 Hz with fixed cutoffs (of the two-pass filter) and the \
         automatic one (residual analysis; the median cutoff it chose in brackets). Median \
         errors of Kα / Mα / F, in %. The estimators at impact read the unfiltered paths: the \
         cutoff changes only the per-frame values.\n"
    );
    let cutoffs: [(&str, FilterChoice); 6] = [
        ("auto", FilterChoice::Auto),
        ("20 Hz", FilterChoice::CutoffHz(20.0)),
        ("40 Hz", FilterChoice::CutoffHz(40.0)),
        ("80 Hz", FilterChoice::CutoffHz(80.0)),
        ("160 Hz", FilterChoice::CutoffHz(160.0)),
        ("none", FilterChoice::None),
    ];
    let mut columns = vec!["window", "noise"];
    columns.extend(cutoffs.iter().map(|(name, _)| *name));
    table_header(&columns);
    for (label, after) in WINDOWS {
        for noise in [0.0, 2e-4] {
            let recs = recordings(study(1000.0, after), noise, n);
            print!("| {label} | {:.1} mm |", noise * 1e3);
            for (_, filter) in cutoffs {
                let s = summarise(&Method::filtered_differences(filter), &recs);
                let chosen = if filter == FilterChoice::Auto {
                    let opts = InverseOptions {
                        impact_estimator: EstimatorChoice::LocalPolynomial,
                        ..at_zero()
                    };
                    let f: Vec<f64> = recs
                        .iter()
                        .filter_map(|r| analyze(&r.recording, &opts).ok()?.filter.cutoff_hz)
                        .collect();
                    format!(" ({:.0} Hz)", quantile(&f, 0.5))
                } else {
                    String::new()
                };
                print!(" {}{chosen} |", s.medians());
            }
            println!();
        }
    }
    println!();
}

/// A table of `(name, method)` rows against the four captures at 1000 Hz: through and cut,
/// noise-free and 0.2 mm; cells are medians of Kα / Mα / F and, with noise, Kα's coverage.
fn four_captures(rows: Vec<(String, SyntheticSwing, Method)>, n: u64) {
    table_header(&[
        "",
        "through, 0 mm",
        "through, 0.2 mm",
        "cut, 0 mm",
        "cut, 0.2 mm",
    ]);
    for (name, swing, method) in rows {
        print!("| {name} |");
        for (_, after) in WINDOWS {
            for noise in [0.0, 2e-4] {
                let recs = recordings(
                    SyntheticSwing {
                        after_s: after,
                        ..swing
                    },
                    noise,
                    n,
                );
                let s = summarise(&method, &recs);
                let mut cell = s.medians_and_couple_coverage();
                if s.fell_back > 0 {
                    cell += &format!(" ({} of {} fell back)", s.fell_back, recs.len());
                }
                if s.failed > 0 {
                    cell += &format!(" ({} failed)", s.failed);
                }
                print!(" {cell} |");
            }
        }
        println!();
    }
    println!();
}

fn windows(n: u64) {
    println!("## The estimators' windows\n");
    println!(
        "At 1000 Hz, median errors of Kα / Mα / F in % and, with noise, the 2-SE coverage of \
         Kα. The pendulum fit over windows of 10 to 60 ms either side of impact (before it \
         when cut); the local polynomial of degree 4 and 6 over fixed spans (either side of \
         impact through it / before it when cut) and with the span chosen from the data. \
         Noise-free, the error is the method's bias; with noise, bias and variance trade.\n"
    );
    let base = study(1000.0, 0.05);
    let mut rows = Vec::new();
    for window_ms in [10.0, 20.0, 30.0, 45.0, 60.0] {
        let opts = InverseOptions {
            pendulum: PendulumEstimator {
                window_s: window_ms * 1e-3,
                ..PendulumEstimator::default()
            },
            ..at_zero()
        };
        let default = if window_ms == 45.0 { " (default)" } else { "" };
        rows.push((
            format!("pendulum fit, {window_ms:.0} ms{default}"),
            base,
            Method::analysis(opts),
        ));
    }
    // The couples held constant (the paper's model, and this estimator's default before
    // the linear couples), on the model's swing and on one whose couples change by 20 %
    // over the 30 ms before impact; the default on the latter.
    let ramp = SyntheticSwing {
        couple_change: 0.2,
        ..base
    };
    for (label, swing, couples, window_ms) in [
        ("constant couples, 30 ms", base, CoupleModel::Constant, 30.0),
        ("constant couples, 45 ms", base, CoupleModel::Constant, 45.0),
        (
            "constant couples, 30 ms, couples +20 % / 30 ms",
            ramp,
            CoupleModel::Constant,
            30.0,
        ),
        (
            "default, couples +20 % / 30 ms",
            ramp,
            CoupleModel::Linear,
            45.0,
        ),
    ] {
        let opts = InverseOptions {
            pendulum: PendulumEstimator {
                window_s: window_ms * 1e-3,
                couples,
                ..PendulumEstimator::default()
            },
            ..at_zero()
        };
        rows.push((
            format!("pendulum fit, {label}"),
            swing,
            Method::analysis(opts),
        ));
    }
    for degree in [4, 6] {
        for (two, one) in [(0.01, 0.02), (0.02, 0.05), (0.04, 0.1)] {
            let estimator = LocalPolynomial {
                degree,
                one_sided_degree: degree,
                span_s: two,
                one_sided_span_s: one,
                adaptive: false,
                ..LocalPolynomial::default()
            };
            rows.push((
                format!(
                    "local polynomial, degree {degree}, fixed {:.0} / {:.0} ms",
                    two * 1e3,
                    one * 1e3
                ),
                base,
                Method::estimator(at_zero(), estimator),
            ));
        }
        let estimator = LocalPolynomial {
            degree,
            one_sided_degree: degree,
            ..LocalPolynomial::default()
        };
        let default = if degree == 6 { " (default)" } else { "" };
        rows.push((
            format!("local polynomial, degree {degree}, adaptive up to 30 / 100 ms{default}"),
            base,
            Method::estimator(at_zero(), estimator),
        ));
    }
    four_captures(rows, n);
}

fn moving_hub(n: u64) {
    println!("## A moving hub\n");
    println!(
        "At 1000 Hz, median errors of Kα / Mα / F in % and, with noise, the 2-SE coverage of \
         Kα, of the default analysis (the pendulum fit about the hub's fitted track) on the \
         model's motion about a hub that moves: the loads the truth holds are the lab's \
         (model.md §8), the model's plus the club's share of the hub's acceleration. *held \
         fixed*: the pendulum fit about the hub's position at impact, as if it did not move. \
         With noise, the hub marker is as noisy as the others. The default refuses a hub \
         accelerating faster than one g (by two standard errors) and falls back to the local \
         polynomial.\n"
    );
    let base = study(1000.0, 0.05);
    let moving = |v: [f64; 2], a: [f64; 2]| SyntheticSwing {
        hub_velocity_m_s: v,
        hub_acceleration_m_s2: a,
        ..base
    };
    let held = || Method::estimator(at_zero(), HubHeldFixed(PendulumEstimator::default()));
    let rows = vec![
        (
            "fixed hub (one point)".to_string(),
            SyntheticSwing {
                hub: SyntheticHub::Fixed,
                ..base
            },
            pendulum(),
        ),
        ("hub per frame, at rest".into(), base, pendulum()),
        (
            "no hub (the local polynomial)".into(),
            SyntheticSwing {
                hub: SyntheticHub::None,
                ..base
            },
            pendulum(),
        ),
        (
            "0.1 m/s across the line, held fixed".into(),
            moving([0.1, 0.0], [0.0; 2]),
            held(),
        ),
        (
            "0.1 m/s along the line, held fixed".into(),
            moving([0.0, 0.1], [0.0; 2]),
            held(),
        ),
        (
            "1 m/s across the line, held fixed".into(),
            moving([1.0, 0.0], [0.0; 2]),
            held(),
        ),
        (
            "1 m/s across the line".into(),
            moving([1.0, 0.0], [0.0; 2]),
            pendulum(),
        ),
        (
            "1 m/s along the line".into(),
            moving([0.0, 1.0], [0.0; 2]),
            pendulum(),
        ),
        (
            "1 m/s and 5 m/s² along the line, held fixed".into(),
            moving([0.0, 1.0], [0.0, 5.0]),
            held(),
        ),
        (
            "1 m/s and 5 m/s² along the line".into(),
            moving([0.0, 1.0], [0.0, 5.0]),
            pendulum(),
        ),
        (
            "9 m/s² across the line".into(),
            moving([0.0; 2], [9.0, 0.0]),
            pendulum(),
        ),
        (
            "20 m/s² across the line (refused: the local polynomial)".into(),
            moving([0.0; 2], [20.0, 0.0]),
            pendulum(),
        ),
    ];
    four_captures(rows, n);
}

fn other_swings() {
    println!("## Other swings\n");
    println!(
        "Noise-free, 1000 Hz, across the model's swings (100 mph, δ = 7.84 cm): the errors of \
         Kα / Mα in units of the torque scale `(|Kα| + |Mα|) / 2` (either alone can pass \
         through 0 on this grid) and of F, in %.\n"
    );
    table_header(&[
        "ξ",
        "y / y_max",
        "Kα (model)",
        "pendulum fit, through",
        "pendulum fit, cut",
        "local polynomial, through",
        "local polynomial, cut",
    ]);
    let methods = [pendulum(), polynomial()];
    for xi in [0.6, 1.0, 1.4] {
        for y_frac in [0.0, 0.25, 0.5, 0.75, 1.0] {
            let mut cells = Vec::new();
            let mut k_model = 0.0;
            for method in &methods {
                for (_, after) in WINDOWS {
                    let rec = SyntheticSwing {
                        swing: SwingParams {
                            xi,
                            position: LinePosition::Fraction(y_frac),
                            ..SwingParams::default()
                        },
                        ..study(1000.0, after)
                    }
                    .record()
                    .expect("the swing simulates");
                    let t = rec.truth;
                    k_model = t.k_alpha_n_m;
                    let scale = 0.5 * (t.k_alpha_n_m.abs() + t.moment_of_force_n_m.abs());
                    cells.push(match (method.read)(&rec) {
                        Some(r) => format!(
                            "{} / {} / {}",
                            pct((r.values[2] - t.k_alpha_n_m).abs() / scale),
                            pct((r.values[1] - t.moment_of_force_n_m).abs() / scale),
                            pct((r.values[0] / t.force_n - 1.0).abs())
                        ),
                        None => "failed".into(),
                    });
                }
            }
            println!(
                "| {xi} | {y_frac} | {k_model:.1} N m | {} |",
                cells.join(" | ")
            );
        }
    }
    println!();
}

fn other_models(n: u64) {
    println!("## Other swings and models, with noise\n");
    println!(
        "At 1000 Hz, median errors of Kα / Mα / F in % and, with noise, the 2-SE coverage of \
         Kα, of the default analysis (the pendulum fit); the analysis assumes the paper's \
         model. With the squaring inertia `Is` the couple compared is the club's `Tα − Mα`, \
         which inverse dynamics measures (it differs from the model's `Kα` by \
         `Is (φ̈ − θ̈)`).\n"
    );
    let base = study(1000.0, 0.05);
    let model = |params: ModelParams| Model::new(params).expect("a valid model");
    let heavy = model(ModelParams {
        arm_inertia_kg_m2: 0.71,
        ..ModelParams::default()
    });
    let squaring = model(ModelParams {
        squaring_inertia_kg_m2: 0.1,
        ..ModelParams::default()
    });
    let swing = |xi, y, v| SyntheticSwing {
        swing: SyntheticSwing::swing(xi, y, v).swing,
        ..base
    };
    let rows = vec![
        ("the paper's swing".to_string(), base, pendulum()),
        (
            "ξ 0.8, y 0.2 y_max, 40 m/s".into(),
            swing(0.8, 0.2, 40.0),
            pendulum(),
        ),
        (
            "ξ 1.3, y 0.9 y_max, 52 m/s".into(),
            swing(1.3, 0.9, 52.0),
            pendulum(),
        ),
        (
            "ξ 1.0, y 0, 35 m/s".into(),
            swing(1.0, 0.0, 35.0),
            pendulum(),
        ),
        (
            "arms of I1 = 0.71 kg m² (0.213 assumed)".into(),
            SyntheticSwing {
                model: heavy,
                ..base
            },
            pendulum(),
        ),
        (
            "Is = 0.1 kg m² (assumed too)".into(),
            SyntheticSwing {
                model: squaring,
                ..base
            },
            Method::analysis(InverseOptions {
                model: squaring,
                ..at_zero()
            }),
        ),
    ];
    four_captures(rows, n);
}

/// What the default answer (`analyze` with the impact given) gives on one row's recordings:
/// the medians of `|F|`, `Mα`, `Kα`, the share within two standard errors of `Kα` among the
/// answers given without a rate warning, and how often it warned.
#[derive(Debug, Clone, Copy, Default)]
struct Answered {
    median: [f64; 3],
    /// `Kα` within 2 SE, among the answers without a rate warning; `None` where every answer
    /// warned.
    coverage: Option<f64>,
    rate_warned: usize,
    any_warned: usize,
    answers: usize,
    failed: usize,
}

fn answered(recordings: &[SyntheticRecording]) -> Answered {
    let opts = at_zero();
    let mut errors: [Vec<f64>; 3] = Default::default();
    let (mut covered, mut unwarned) = (0, 0);
    let mut out = Answered::default();
    for rec in recordings {
        let Ok(a) = analyze(&rec.recording, &opts) else {
            out.failed += 1;
            continue;
        };
        out.answers += 1;
        let (i, u) = (a.impact, a.impact.uncertainty);
        let values = [i.force_n, i.moment_of_force_n_m, i.k_alpha_n_m];
        let t = truth(&rec.truth);
        for k in 0..3 {
            errors[k].push((values[k] / t[k] - 1.0).abs());
        }
        let rate = a.warnings.iter().any(|w| w.code == RATE_TOO_LOW);
        out.rate_warned += usize::from(rate);
        out.any_warned += usize::from(!a.warnings.is_empty());
        if !rate {
            unwarned += 1;
            covered += usize::from((values[2] - t[2]).abs() <= 2.0 * u.k_alpha_n_m);
        }
    }
    for (k, e) in errors.iter().enumerate() {
        out.median[k] = quantile(e, 0.5);
    }
    out.coverage = (unwarned > 0).then(|| covered as f64 / unwarned as f64);
    out
}

impl Answered {
    /// `Kα / Mα / F | 2 SE | rate warnings | any warning`, the coverage in bold outside
    /// 80–99 %.
    fn cells(&self) -> String {
        let share = |k: usize| {
            if self.answers == 0 {
                "—".to_string()
            } else {
                format!("{:.0}", 100.0 * k as f64 / self.answers as f64)
            }
        };
        let coverage = match self.coverage {
            Some(c) if (0.8..=0.99).contains(&c) => format!("{:.0}", 100.0 * c),
            Some(c) => format!("**{:.0}**", 100.0 * c),
            None => "—".into(),
        };
        let mut medians = format!(
            "{} / {} / {}",
            pct(self.median[2]),
            pct(self.median[1]),
            pct(self.median[0])
        );
        if self.failed > 0 {
            medians += &format!(" ({} refused)", self.failed);
        }
        format!(
            "{medians} | {coverage} | {} | {}",
            share(self.rate_warned),
            share(self.any_warned)
        )
    }
}

/// The swings of the departures table: the model's own, and two ways off it.
const DEPARTURES: [(&str, f64, f64); 5] = [
    ("the model", 0.0, 0.0),
    ("couples +20 % / 30 ms", 0.2, 0.0),
    ("couples −20 % / 30 ms", -0.2, 0.0),
    ("hub drifting 0.5 m/s", 0.0, 0.5),
    ("hub drifting 1 m/s", 0.0, 1.0),
];
const DEPARTURE_RATES_HZ: [f64; 6] = [100.0, 200.0, 250.0, 500.0, 1000.0, 2000.0];

fn departures(n: u64) {
    println!("## The default at every rate, with and without a hub marker, on and off the model\n");
    println!(
        "What `POST /inverse` answers by default (`analyze`, the impact given): with a hub \
         marker the pendulum fit about its track, without one the pendulum fit about the hub \
         estimated from the hands (the grip's circle, refined by the fit into a hub that may \
         drift uniformly), in both cases with the couples linear \
         in time over 45 ms either side of impact the recording has. Swings off the model: \
         both couples changing linearly in time by ±20 % of their values at impact over the \
         30 ms before it (`couple_change`), or the hub (and with it the arms and club) \
         drifting at 0.5 or 1 m/s across the target line. Each cell over {n} recordings: \
         median error of Kα / Mα / F in %; *2 SE*: the share of the answers given without a \
         rate warning whose Kα lies within two standard errors of the truth, in % (bold \
         outside 80–99 %; — where every answer warned); *rate*: the share of answers warning \
         that the rate is too low to tell Kα (`rate_too_low`: its standard error over half its \
         value); *any*: the share with any warning (also `model_misfit`, \
         `estimators_disagree`).\n"
    );
    for noise_m in [2e-4, 1e-3] {
        for (window, after_s) in WINDOWS {
            println!("### {} mm, {window}\n", noise_m * 1e3);
            table_header(&[
                "rate",
                "swing",
                "marker: Kα / Mα / F",
                "2 SE",
                "rate",
                "any",
                "no marker: Kα / Mα / F",
                "2 SE",
                "rate",
                "any",
            ]);
            for rate in DEPARTURE_RATES_HZ {
                for (name, change, drift) in DEPARTURES {
                    let cells = [SyntheticHub::PerFrame, SyntheticHub::None].map(|hub| {
                        let swing = SyntheticSwing {
                            hub,
                            couple_change: change,
                            hub_velocity_m_s: [drift, 0.0],
                            ..study(rate, after_s)
                        };
                        answered(&recordings(swing, noise_m, n)).cells()
                    });
                    println!("| {rate} Hz | {name} | {} | {} |", cells[0], cells[1]);
                }
            }
            println!();
        }
    }
}

fn main() {
    let n: u64 = std::env::args()
        .nth(1)
        .map(|a| a.parse().expect("RECORDINGS is a whole number"))
        .unwrap_or(200);
    println!("# Tables\n");
    println!(
        "Recordings of the model's own motion (the paper's section VII swing: 100 mph, ξ = 1, \
         y = 0.5 y_max, unless a table says otherwise; the solver's constant-couple \
         simulation), 100 ms before impact and 50 ms after it (*through impact*) or none (*cut \
         at impact*), embedded in a swing plane tilted 55° in the lab with the hub 1.5 m from \
         the origin and tracked per frame, with Gaussian noise of the stated RMS on every \
         coordinate of the grip, head and hub markers. The impact time is given (t = 0). \
         Errors are `|measured / model − 1|` of `|F|`, `Mα`, `Kα` against the model's impact \
         state (model.md §2–4): medians and 90th percentiles over {n} recordings (one when \
         noise-free).\n"
    );
    println!(
        "Printed by `cargo run --release -p nearimpact-solver --example recorded_accuracy`.\n"
    );
    departures(n);
    rate_and_noise(n);
    cutoff(n);
    windows(n);
    moving_hub(n);
    other_swings();
    other_models(n);
}
