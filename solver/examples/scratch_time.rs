use nearimpact_solver::recorded::testing::SyntheticSwing;
use nearimpact_solver::recorded::{analyze, EstimatorChoice, InverseOptions};
use std::time::Instant;
fn main() {
    let rec = SyntheticSwing {
        before_s: 0.8,
        after_s: 0.199,
        noise_m: 2e-4,
        ..SyntheticSwing::default()
    }
    .record()
    .unwrap();
    let r = rec.recording();
    for choice in [EstimatorChoice::Auto, EstimatorChoice::LocalPolynomial] {
        let opts = InverseOptions {
            impact_estimator: choice,
            ..InverseOptions::default()
        };
        let a = analyze(&r, &opts).unwrap();
        println!(
            "{} fallback {:?} evals {:?} impact {}",
            a.impact.estimator,
            a.provenance.fallback,
            a.pendulum.map(|p| p.evaluations),
            a.impact.t_s
        );
        let mut v = vec![];
        for _ in 0..2000 {
            let t = Instant::now();
            std::hint::black_box(analyze(&r, &opts).unwrap());
            v.push(t.elapsed().as_secs_f64());
        }
        v.sort_by(f64::total_cmp);
        println!(
            "{choice:?}: median {:.0} µs min {:.0} µs",
            v[v.len() / 2] * 1e6,
            v[0] * 1e6
        );
    }
}
