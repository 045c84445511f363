//! The accuracy study of the recorded-motion analysis (model.md §8): how well `|F|`, `Mα`
//! and `Kα` at impact come back from recordings of the model's own motion, against frame
//! rate, marker noise and filter cutoff, through impact and cut at impact, for each method of
//! reading them off; printed as Markdown (the tables of `docs/recorded-accuracy.md`).
//!
//! ```sh
//! cargo run --release -p nearimpact-solver --example recorded_accuracy > docs/recorded-accuracy.md
//! ```
//!
//! A method is anything that turns a recording into the three values (and, if it can, their
//! standard errors): every [`ImpactEstimator`] is one through [`Method::estimator`], so a
//! new estimator is one more line in `methods()`.

use nearimpact_solver::recorded::testing::{Capture, SyntheticRecording, SyntheticSwing};
use nearimpact_solver::recorded::{
    analyze, analyze_with, FilterChoice, ImpactEstimator, InverseOptions, LocalPolynomial,
};
use nearimpact_solver::{LinePosition, SwingParams};

/// Recordings per noisy row (seeds 0, 1, …).
const RECORDINGS: u64 = 20;
const RATES_HZ: [f64; 3] = [500.0, 1000.0, 2000.0];
const NOISE_M: [f64; 4] = [0.0, 1e-4, 2e-4, 5e-4];

/// The values at impact a method reads off one recording.
#[derive(Debug, Clone, Copy)]
struct Reading {
    /// `|F|`, `Mα`, `Kα`.
    values: [f64; 3],
    /// Their standard errors, where the method gives them.
    se: Option<[f64; 3]>,
}

/// Reads the values at impact off one recording, or `None` where the analysis fails.
type Reader = Box<dyn Fn(&SyntheticRecording, &InverseOptions) -> Option<Reading>>;

/// A way of reading the values at impact off a recording.
struct Method {
    name: String,
    read: Reader,
}

impl Method {
    /// The values at impact of [`analyze_with`] this estimator.
    fn estimator(name: &str, estimator: impl ImpactEstimator + 'static) -> Method {
        Method {
            name: name.into(),
            read: Box::new(move |rec, opts| {
                let a = analyze_with(&rec.recording(), opts, &estimator).ok()?;
                let (i, u) = (a.impact, a.impact.uncertainty);
                Some(Reading {
                    values: [i.force_n, i.moment_of_force_n_m, i.k_alpha_n_m],
                    se: Some([u.force_n, u.moment_of_force_n_m, u.k_alpha_n_m]),
                })
            }),
        }
    }

    /// The per-frame values at the impact frame: the paths filtered, then central differences
    /// (one-sided second-order ones at the last frame of a recording cut at impact).
    fn filtered_differences(name: &str, filter: FilterChoice) -> Method {
        Method {
            name: name.into(),
            read: Box::new(move |rec, opts| {
                let opts = InverseOptions { filter, ..*opts };
                let a = analyze(&rec.recording(), &opts).ok()?;
                let f = a.frames.iter().find(|f| f.frame == a.impact.frame)?;
                Some(Reading {
                    values: [f.force_n, f.moment_of_force_n_m, f.k_alpha_n_m],
                    se: None,
                })
            }),
        }
    }
}

/// The methods compared in the main table.
fn methods() -> Vec<Method> {
    vec![
        Method::estimator("local polynomial (default)", LocalPolynomial::default()),
        Method::filtered_differences("filtered differences (auto cutoff)", FilterChoice::Auto),
    ]
}

/// Median and 90th percentile of the fractional errors, and the 2-SE coverage, of one
/// method over one row's recordings.
#[derive(Debug, Clone, Copy, Default)]
struct Summary {
    median: [f64; 3],
    p90: [f64; 3],
    coverage: Option<[f64; 3]>,
    failed: usize,
}

impl Summary {
    /// The median errors of Kα, Mα and F, `"Kα / Mα / F %"`.
    fn medians(&self) -> String {
        format!(
            "{} / {} / {} %",
            pct(self.median[2]),
            pct(self.median[1]),
            pct(self.median[0])
        )
    }
}

fn quantile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() as f64 * q).ceil() as usize).clamp(1, v.len()) - 1]
}

fn summarise(method: &Method, recordings: &[SyntheticRecording], opts: &InverseOptions) -> Summary {
    let mut errors: [Vec<f64>; 3] = Default::default();
    let mut covered = [0usize; 3];
    let mut with_se = 0;
    let mut failed = 0;
    for rec in recordings {
        let Some(r) = (method.read)(rec, opts) else {
            failed += 1;
            continue;
        };
        let t = rec.truth;
        let truth = [t.force_n, t.moment_of_force_n_m, t.k_alpha_n_m];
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
    if errors[0].is_empty() {
        return Summary {
            failed,
            ..Summary::default()
        };
    }
    let mut s = Summary {
        failed,
        ..Summary::default()
    };
    for (i, e) in errors.iter_mut().enumerate() {
        s.median[i] = quantile(e, 0.5);
        s.p90[i] = quantile(e, 0.9);
    }
    if with_se > 0 {
        s.coverage = Some(covered.map(|c| c as f64 / with_se as f64));
    }
    s
}

fn pct(x: f64) -> String {
    if x >= 0.1 {
        format!("{:.1}", 100.0 * x)
    } else {
        format!("{:.2}", 100.0 * x)
    }
}

/// The recordings of one row: the paper's swing, 100 ms before impact and 50 ms after it (or
/// none), `RECORDINGS` seeds when noisy.
fn recordings(rate_hz: f64, after_s: f64, noise_m: f64) -> Vec<SyntheticRecording> {
    let seeds = if noise_m == 0.0 { 1 } else { RECORDINGS };
    (0..seeds)
        .map(|seed| {
            let capture = Capture {
                rate_hz,
                after_s,
                noise_m,
                seed,
            };
            SyntheticSwing::study(capture)
                .record()
                .expect("the paper's swing simulates")
        })
        .collect()
}

const WINDOWS: [(&str, f64); 2] = [("through impact", 0.05), ("cut at impact", 0.0)];

fn main() {
    let opts = InverseOptions {
        impact_t_s: Some(0.0),
        ..InverseOptions::default()
    };
    let methods = methods();

    println!("# Accuracy of the values at impact from recorded motion\n");
    println!(
        "Recordings of the model's own motion (the paper's section VII swing: 100 mph, ξ = 1, \
         y = 0.5 y_max; the solver's constant-couple simulation), 100 ms before impact and \
         50 ms after it (*through impact*) or none (*cut at impact*), embedded in a swing \
         plane tilted 55° in the lab with the hub 1.5 m from the origin, with Gaussian noise \
         of the stated RMS on every coordinate of the grip, head and hub markers. The impact \
         time is given (t = 0). Errors are `|measured / model − 1|` of `|F|`, `Mα`, `Kα` \
         against the model's impact state (model.md §2–4): the median and 90th percentile \
         over {RECORDINGS} recordings (1 when noise-free); *2 SE* is the share of recordings \
         whose truth lies within two of the method's standard errors.\n"
    );
    println!(
        "Printed by `cargo run --release -p nearimpact-solver --example recorded_accuracy`.\n"
    );

    println!("## Methods against frame rate and noise\n");
    println!(
        "*local polynomial (default)*: `LocalPolynomial::default()`, the model-free estimator \
         of `POST /inverse` (degree 6, span chosen from the data up to 30 ms either side, or \
         100 ms before a cut; unfiltered paths). *filtered differences*: the per-frame values \
         at the impact frame — zero-lag Butterworth with the automatic cutoff, then central \
         differences (one-sided at the end of a cut recording), the textbook method.\n"
    );
    for (label, after) in WINDOWS {
        println!("### {label}\n");
        print!("| rate | noise |");
        for m in &methods {
            print!(" {}: Kα median / p90 | Mα | F | 2 SE (F, Mα, Kα) |", m.name);
        }
        println!();
        print!("|---|---|");
        for _ in &methods {
            print!("---|---|---|---|");
        }
        println!();
        for rate in RATES_HZ {
            for noise in NOISE_M {
                let recs = recordings(rate, after, noise);
                print!("| {rate:.0} Hz | {:.1} mm |", noise * 1e3);
                for m in &methods {
                    let s = summarise(m, &recs, &opts);
                    let coverage = match (noise > 0.0, s.coverage) {
                        (true, Some(c)) => c.map(|v| format!("{:.0} %", 100.0 * v)).join(", "),
                        (false, Some(_)) => "—".into(),
                        (_, None) => "no SE".into(),
                    };
                    let failed = if s.failed > 0 {
                        format!(" ({} failed)", s.failed)
                    } else {
                        String::new()
                    };
                    print!(
                        " {} / {} % | {} % | {} % | {coverage}{failed} |",
                        pct(s.median[2]),
                        pct(s.p90[2]),
                        pct(s.median[1]),
                        pct(s.median[0])
                    );
                }
                println!();
            }
        }
        println!();
    }

    println!("## Filtered differences against the cutoff\n");
    println!(
        "The textbook method at 1000 Hz with fixed cutoffs (of the two-pass filter) and the \
         automatic one (residual analysis; the median cutoff it chose is given). Median \
         errors of Kα / Mα / F. The local polynomial does not filter and does not depend on \
         the cutoff.\n"
    );
    let cutoffs: [(String, FilterChoice); 6] = [
        ("auto".into(), FilterChoice::Auto),
        ("20 Hz".into(), FilterChoice::CutoffHz(20.0)),
        ("40 Hz".into(), FilterChoice::CutoffHz(40.0)),
        ("80 Hz".into(), FilterChoice::CutoffHz(80.0)),
        ("160 Hz".into(), FilterChoice::CutoffHz(160.0)),
        ("none".into(), FilterChoice::None),
    ];
    print!("| window | noise |");
    for (name, _) in &cutoffs {
        print!(" {name} |");
    }
    println!();
    println!("|---|---|{}", "---|".repeat(cutoffs.len()));
    for (label, after) in WINDOWS {
        for noise in [0.0, 2e-4] {
            let recs = recordings(1000.0, after, noise);
            print!("| {label} | {:.1} mm |", noise * 1e3);
            for (name, filter) in &cutoffs {
                let m = Method::filtered_differences(name, *filter);
                let s = summarise(&m, &recs, &opts);
                let chosen = if matches!(filter, FilterChoice::Auto) {
                    let mut f: Vec<f64> = recs
                        .iter()
                        .filter_map(|r| analyze(&r.recording(), &opts).ok()?.filter.cutoff_hz)
                        .collect();
                    format!(" ({:.0} Hz)", quantile(&mut f, 0.5))
                } else {
                    String::new()
                };
                print!(" {}{chosen} |", s.medians());
            }
            println!();
        }
    }
    println!();

    println!("## The local polynomial's degree and span\n");
    println!(
        "At 1000 Hz, median errors of Kα / Mα / F and the 2-SE coverage of Kα, for fixed \
         spans (either side of impact through it; before it when cut) and for the adaptive \
         choice up to the longest span. Noise-free, the error is the polynomial's bias; with \
         noise, bias and variance trade.\n"
    );
    println!("| estimator | through, 0 mm | through, 0.2 mm | cut, 0 mm | cut, 0.2 mm |");
    println!("|---|---|---|---|---|");
    let mut variants: Vec<(String, LocalPolynomial)> = Vec::new();
    for degree in [4, 6] {
        for (two, one) in [(0.01, 0.02), (0.02, 0.05), (0.04, 0.1)] {
            variants.push((
                format!(
                    "degree {degree}, fixed {:.0} / {:.0} ms",
                    two * 1e3,
                    one * 1e3
                ),
                LocalPolynomial {
                    degree,
                    one_sided_degree: degree,
                    span_s: two,
                    one_sided_span_s: one,
                    adaptive: false,
                    ..LocalPolynomial::default()
                },
            ));
        }
        variants.push((
            format!("degree {degree}, adaptive up to 30 / 100 ms"),
            LocalPolynomial {
                degree,
                one_sided_degree: degree,
                ..LocalPolynomial::default()
            },
        ));
    }
    for (name, estimator) in variants {
        let m = Method::estimator(&name, estimator);
        print!("| {name} |");
        for (_, after) in WINDOWS {
            for noise in [0.0, 2e-4] {
                let s = summarise(&m, &recordings(1000.0, after, noise), &opts);
                let cov = match (noise > 0.0, s.coverage) {
                    (true, Some(c)) => format!(", {:.0} %", 100.0 * c[2]),
                    _ => String::new(),
                };
                print!(" {}{cov} |", s.medians());
            }
        }
        println!();
    }
    println!();

    println!("## Other swings\n");
    println!(
        "Noise-free, 1000 Hz, the default estimator, across the model's swings (100 mph, \
         δ = 7.84 cm): the error of Kα and Mα in units of the torque scale \
         `(|Kα| + |Mα|) / 2` (Kα or Mα alone can pass through 0 on this grid), and of F. \
         Through impact / cut at impact.\n"
    );
    println!("| ξ | y / y_max | Kα (model) | Kα | Mα | F |");
    println!("|---|---|---|---|---|---|");
    for xi in [0.6, 1.0, 1.4] {
        for y_frac in [0.0, 0.25, 0.5, 0.75, 1.0] {
            let mut cells = Vec::new();
            let mut k_model = 0.0;
            for (_, after) in WINDOWS {
                let rec = SyntheticSwing {
                    swing: SwingParams {
                        xi,
                        position: LinePosition::Fraction(y_frac),
                        ..SwingParams::default()
                    },
                    before_s: 0.1,
                    after_s: after,
                    ..SyntheticSwing::default()
                }
                .record()
                .expect("the swing simulates");
                let t = rec.truth;
                k_model = t.k_alpha_n_m;
                let scale = 0.5 * (t.k_alpha_n_m.abs() + t.moment_of_force_n_m.abs());
                cells.push(match analyze(&rec.recording(), &opts) {
                    Ok(a) => [
                        (a.impact.k_alpha_n_m - t.k_alpha_n_m).abs() / scale,
                        (a.impact.moment_of_force_n_m - t.moment_of_force_n_m).abs() / scale,
                        (a.impact.force_n / t.force_n - 1.0).abs(),
                    ],
                    Err(_) => [f64::NAN; 3],
                });
            }
            println!(
                "| {xi} | {y_frac} | {k_model:.1} N m | {} / {} % | {} / {} % | {} / {} % |",
                pct(cells[0][0]),
                pct(cells[1][0]),
                pct(cells[0][1]),
                pct(cells[1][1]),
                pct(cells[0][2]),
                pct(cells[1][2])
            );
        }
    }
}
