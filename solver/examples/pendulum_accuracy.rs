//! The accuracy study of the pendulum fit (`docs/recorded-accuracy-pendulum.md`): errors of
//! `Kα`, `Mα` and `|F|` at impact, and the coverage of two standard errors, on recordings
//! made from the model's own motion, against frame rate, marker noise, window length,
//! through or cut at impact; beside the local polynomial estimate.
//!
//! ```text
//! cargo run --release -p nearimpact-solver --example pendulum_accuracy [-- RECORDINGS]
//! ```
//!
//! `RECORDINGS` (default 200) noisy recordings per row, each with its own seeded noise.

#[path = "../tests/support/recordings.rs"]
mod recordings;

use nearimpact_solver::{fit_pendulum, Model, ModelParams, PendulumFit, PendulumOptions, Swing};
use recordings::{
    local_polynomial, paper_swing, quantile, record, relative_error, rng, swing, Capture, Estimate,
    Recording,
};

/// One row's set-up.
#[derive(Clone, Copy)]
struct Case<'a> {
    truth: &'a Model,
    assumed: &'a Model,
    swing: &'a Swing,
    capture: Capture,
    sigma_m: f64,
    window_s: f64,
    /// Compare the club's couple `Tα − Mα` (what inverse dynamics measures) in the `Kα`
    /// column, rather than the model's `Kα`: they differ by `Is (φ̈ − θ̈)`.
    club_couple: bool,
}

/// Error statistics of one quantity over the recordings, in %.
struct Stats {
    median: f64,
    p90: f64,
    coverage: Option<f64>,
}

fn stats(errors: &[f64], within_2se: Option<&[bool]>) -> Stats {
    Stats {
        median: 100.0 * quantile(errors, 0.5),
        p90: 100.0 * quantile(errors, 0.9),
        coverage: within_2se
            .map(|w| 100.0 * w.iter().filter(|x| **x).count() as f64 / w.len() as f64),
    }
}

fn cell(s: &Stats) -> String {
    let coverage = s.coverage.map_or("–".into(), |c| format!("{c:.0}"));
    format!("{} | {} | {coverage}", percent(s.median), percent(s.p90))
}

/// Three decimals, or the order of magnitude of a smaller error.
fn percent(x: f64) -> String {
    if x >= 1e-3 {
        format!("{x:.3}")
    } else {
        format!("{x:.0e}")
    }
}

/// The pendulum fit on `n` noisy copies (one when noise-free): `[Kα, Mα, F]`.
fn pendulum_row(case: Case, n: usize, seed: u64) -> [Stats; 3] {
    let clean = record(case.truth, case.swing, case.capture);
    let truth = clean.truth;
    let n = if case.sigma_m > 0.0 { n } else { 1 };
    let mut generator = rng(seed);
    let opts = PendulumOptions {
        window_s: case.window_s,
    };
    let mut errors = [vec![], vec![], vec![]];
    let mut within = [vec![], vec![], vec![]];
    for _ in 0..n {
        let rec = clean.noisy(case.sigma_m, &mut generator);
        let fit: PendulumFit = fit_pendulum(case.assumed, &rec.motion(), rec.impact_index, &opts)
            .expect("the pendulum fit converges");
        let u = fit.uncertainty;
        let couple = if case.club_couple {
            let club = truth.club_torque_n_m - truth.moment_of_force_n_m;
            (fit.club_couple_n_m, u.club_couple_n_m, club)
        } else {
            (fit.k_alpha_n_m, u.k_alpha_n_m, truth.k_alpha_n_m)
        };
        let pairs = [
            couple,
            (
                fit.moment_of_force_n_m,
                u.moment_of_force_n_m,
                truth.moment_of_force_n_m,
            ),
            (fit.force_n, u.force_n, truth.force_n),
        ];
        for (k, (value, se, exact)) in pairs.into_iter().enumerate() {
            errors[k].push(relative_error(value, exact));
            within[k].push((value - exact).abs() <= 2.0 * se);
        }
    }
    let coverage = |k: usize| (case.sigma_m > 0.0).then_some(within[k].as_slice());
    [0, 1, 2].map(|k| stats(&errors[k], coverage(k)))
}

/// The local polynomial of `degree` over `span_s` on the same recordings: `[Kα, Mα, F]`.
fn polynomial_row(case: Case, n: usize, seed: u64, (degree, span_s): (usize, f64)) -> [Stats; 3] {
    let clean = record(case.truth, case.swing, case.capture);
    let n = if case.sigma_m > 0.0 { n } else { 1 };
    let mut generator = rng(seed);
    let mut errors = [vec![], vec![], vec![]];
    for _ in 0..n {
        let rec: Recording = clean.noisy(case.sigma_m, &mut generator);
        let e: Estimate = local_polynomial(case.truth, &rec, degree, span_s);
        let t = &clean.truth;
        errors[0].push(relative_error(e.k_alpha_n_m, t.k_alpha_n_m));
        errors[1].push(relative_error(e.moment_of_force_n_m, t.moment_of_force_n_m));
        errors[2].push(relative_error(e.force_n, t.force_n));
    }
    [0, 1, 2].map(|k| stats(&errors[k], None))
}

const HEADER: &str = "| Kα median | Kα p90 | Kα 2-SE cov. | Mα median | Mα p90 | Mα 2-SE cov. \
                      | F median | F p90 | F 2-SE cov. |";
const RULE: &str = "|---|---|---|---|---|---|---|---|---|";

fn print_row(label: &str, s: &[Stats; 3]) {
    println!(
        "| {label} | {} | {} | {} |",
        cell(&s[0]),
        cell(&s[1]),
        cell(&s[2])
    );
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .map(|a| a.parse().expect("RECORDINGS is a whole number"))
        .unwrap_or(200);
    let paper = Model::paper();
    let paper_swing = paper_swing();
    let base = Case {
        truth: &paper,
        assumed: &paper,
        swing: &paper_swing,
        capture: Capture {
            rate_hz: 1000.0,
            span_s: 0.03,
            through: false,
        },
        sigma_m: 0.0,
        window_s: 0.03,
        club_couple: false,
    };
    let side = |through: bool| if through { "through" } else { "cut" };
    println!("Errors in % of the model's value (median, 90th percentile) and the share of");
    println!("recordings whose true value lies within 2 standard errors, in %; {n} noisy");
    println!("recordings per row (one when noise-free). The paper's swing and model.\n");

    println!("## Frame rate and noise (window 30 ms)\n");
    println!("| impact | rate, Hz | noise, mm {HEADER}");
    println!("|---|---|---{RULE}");
    for through in [false, true] {
        for rate_hz in [500.0, 1000.0, 2000.0] {
            for sigma_mm in [0.0, 0.1, 0.2, 0.5] {
                let case = Case {
                    capture: Capture {
                        rate_hz,
                        span_s: 0.03,
                        through,
                    },
                    sigma_m: sigma_mm * 1e-3,
                    ..base
                };
                let label = format!("{} | {rate_hz} | {sigma_mm}", side(through));
                print_row(&label, &pendulum_row(case, n, 1));
            }
        }
    }

    println!("\n## Window length (1000 Hz, 0.2 mm)\n");
    println!("| impact | window, ms {HEADER}");
    println!("|---|---{RULE}");
    for through in [false, true] {
        for window_ms in [10.0, 20.0, 30.0, 40.0] {
            let case = Case {
                capture: Capture {
                    rate_hz: 1000.0,
                    span_s: 0.04,
                    through,
                },
                sigma_m: 0.2e-3,
                window_s: window_ms * 1e-3,
                ..base
            };
            let label = format!("{} | {window_ms}", side(through));
            print_row(&label, &pendulum_row(case, n, 2));
        }
    }

    println!("\n## Against local polynomials (1000 Hz)\n");
    println!("| impact | noise, mm | method {HEADER}");
    println!("|---|---|---{RULE}");
    for through in [false, true] {
        for sigma_mm in [0.0, 0.2] {
            let case = Case {
                capture: Capture {
                    rate_hz: 1000.0,
                    span_s: 0.03,
                    through,
                },
                sigma_m: sigma_mm * 1e-3,
                ..base
            };
            let label = |method: &str| format!("{} | {sigma_mm} | {method}", side(through));
            print_row(&label("pendulum, 30 ms"), &pendulum_row(case, n, 3));
            for (degree, span_ms) in [(3, 10.0), (4, 20.0)] {
                let name = format!("degree {degree}, {span_ms} ms");
                let row = polynomial_row(case, n, 3, (degree, span_ms * 1e-3));
                print_row(&label(&name), &row);
            }
        }
    }

    println!("\n## Other swings and models (1000 Hz, 0.2 mm, window 30 ms)\n");
    let heavy_arms = Model::new(ModelParams {
        arm_inertia_kg_m2: 0.71,
        ..ModelParams::default()
    })
    .expect("a valid model");
    let squaring = Model::new(ModelParams {
        squaring_inertia_kg_m2: 0.1,
        ..ModelParams::default()
    })
    .expect("a valid model");
    let swings = [
        ("paper's swing", paper_swing),
        ("ξ 0.8, y 0.2, 40 m/s", swing(0.8, 0.2, 40.0)),
        ("ξ 1.3, y 0.9, 52 m/s", swing(1.3, 0.9, 52.0)),
        ("ξ 1.0, y 0.0, 35 m/s", swing(1.0, 0.0, 35.0)),
    ];
    println!("| impact | case {HEADER}");
    println!("|---|---{RULE}");
    for through in [false, true] {
        let capture = Capture {
            rate_hz: 1000.0,
            span_s: 0.03,
            through,
        };
        for (name, s) in &swings {
            let case = Case {
                swing: s,
                capture,
                sigma_m: 0.2e-3,
                ..base
            };
            print_row(
                &format!("{} | {name}", side(through)),
                &pendulum_row(case, n, 4),
            );
        }
        let models = [
            (
                "I1 = 0.71 kg m² recorded, 0.213 assumed, no noise",
                &heavy_arms,
                &paper,
                0.0,
            ),
            (
                "I1 = 0.71 kg m² recorded, 0.213 assumed",
                &heavy_arms,
                &paper,
                0.2e-3,
            ),
            (
                "Is = 0.1 kg m² (Kα: the club's Tα − Mα)",
                &squaring,
                &squaring,
                0.2e-3,
            ),
        ];
        for (name, truth, assumed, sigma_m) in models {
            let case = Case {
                truth,
                assumed,
                capture,
                sigma_m,
                club_couple: truth.params().squaring_inertia_kg_m2 > 0.0,
                ..base
            };
            print_row(
                &format!("{} | {name}", side(through)),
                &pendulum_row(case, n, 5),
            );
        }
    }
}
