//! The hand-written Levenberg–Marquardt of [`super::minimize`] held to the
//! `levenberg-marquardt` crate (MINPACK's `lmder`, with its QR factorisation of the whole
//! Jacobian) on the same problems: the same residuals and Jacobian, from the same start.
//!
//! The crate is run to tolerances far below the fit's ([`ORACLE_TOLERANCE`]), so its minimum
//! is the reference. The fit stops at a relative tolerance of [`TOLERANCE`] on the sum of
//! squares, the step and the gradient's cosine; near a minimum the sum of squares grows with
//! the square of the distance from it, so the fit's unknowns may lie up to about
//! `√TOLERANCE` ≈ 3e-5 of their scale from it, and its sum of squares a fraction
//! `TOLERANCE` above it. [`UNKNOWNS_TOLERANCE`] and [`COST_TOLERANCE`] allow three times that.

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DVector, Dyn, OMatrix, Owned};

use super::model::{Params, U9, UNKNOWNS};
use super::*;
use crate::recorded::testing::{Embedding, SyntheticHub, SyntheticSwing};

/// The crate's `ftol`, `xtol` and `gtol`.
const ORACLE_TOLERANCE: f64 = 1e-14;

/// How far the fit's unknowns may lie from the crate's minimum, as a fraction of each
/// unknown's scale (`Start::scale`): three times `√TOLERANCE`.
const UNKNOWNS_TOLERANCE: f64 = 1e-4;

/// How far the fit's sum of squares may lie above the crate's, as a fraction of it: three
/// times `TOLERANCE`, with (1 µm)² per residual for a noise-free recording, whose sum of squares
/// is the integration's error alone.
const COST_TOLERANCE: f64 = 3.0 * TOLERANCE;

/// [`Problem`] as the crate takes it.
struct Oracle<'a>(Problem<'a>);

impl LeastSquaresProblem<f64, Dyn, U9> for Oracle<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, U9>;
    type ParameterStorage = Owned<f64, U9>;

    fn set_params(&mut self, x: &Params) {
        self.0.set_params(x);
    }

    fn params(&self) -> Params {
        self.0.p
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        let r = self.0.residuals();
        r.iter().all(|x| x.is_finite()).then_some(r)
    }

    fn jacobian(&self) -> Option<OMatrix<f64, Dyn, U9>> {
        self.0.jacobian()
    }
}

/// A recording of the model's swing in its plane, no hub: `through` impact or cut at it.
fn recording(
    xi: f64,
    y_frac: f64,
    rate_hz: f64,
    through: bool,
    noise_m: f64,
    seed: u64,
) -> crate::recorded::testing::InPlaneRecording {
    let swing = SyntheticSwing {
        rate_hz,
        before_s: 0.03,
        after_s: if through { 0.03 } else { 0.0 },
        embedding: Embedding::model_plane(),
        hub: SyntheticHub::None,
        noise_m,
        seed,
        swing: SyntheticSwing::swing(xi, y_frac, 44.704).swing,
        ..SyntheticSwing::default()
    };
    swing
        .record()
        .expect("the model's swing simulates")
        .in_plane(&swing.embedding)
}

#[test]
fn the_minimiser_finds_the_minimum_the_levenberg_marquardt_crate_finds() {
    let cases = [
        // (ξ, y / y_max, rate, through impact, noise, A pinned)
        (1.0, 0.5, 1000.0, true, 0.0, true),
        (1.0, 0.5, 1000.0, false, 0.2e-3, false),
        (0.8, 0.2, 500.0, true, 0.2e-3, false),
        (1.3, 0.9, 2000.0, false, 0.5e-3, false),
        (1.1, 0.05, 1000.0, true, 0.2e-3, true),
    ];
    // Each case with the couples held constant and with them linear in time.
    let both = [CoupleModel::Constant, CoupleModel::Linear];
    for (i, (&(xi, y_frac, rate_hz, through, noise_m, pinned), couples)) in cases
        .iter()
        .flat_map(|c| both.iter().map(move |m| (c, *m)))
        .enumerate()
    {
        let rec = recording(xi, y_frac, rate_hz, through, noise_m, 7 + i as u64);
        let frames = Frames::select(&rec.motion(), rec.impact_index, &PendulumOptions::default())
            .expect("the window holds the frames");
        let model = measured_model(&Model::paper(), &frames).expect("the lengths make a model");
        let start = initial_guess(&model, &frames);
        // A held at the model's (the fit's first pass), or free under the prior weighed with
        // the noise (its later passes).
        let prior_m = if pinned {
            PINNED_PRIOR_M
        } else {
            noise_m / ARM_INERTIA_PRIOR
        };
        let tolerance = if pinned { PINNED_TOLERANCE } else { TOLERANCE };
        let ours = minimize(
            Problem::new(&model, &frames, &start, (prior_m, couples)),
            tolerance,
        )
        .expect("the fit converges on the model's own motion");
        let (theirs, report) = LevenbergMarquardt::new()
            .with_ftol(ORACLE_TOLERANCE)
            .with_xtol(ORACLE_TOLERANCE)
            .with_gtol(ORACLE_TOLERANCE)
            .with_patience(1000)
            .minimize(Oracle(Problem::new(
                &model,
                &frames,
                &start,
                (prior_m, couples),
            )));
        assert!(
            report.termination.was_successful(),
            "case {i}: {:?}",
            report.termination
        );
        let their_cost = theirs.0.residuals().norm_squared();
        let our_cost = ours.residuals.norm_squared();
        let rows = ours.residuals.len() as f64;
        let allowed = if pinned {
            3.0 * PINNED_TOLERANCE
        } else {
            COST_TOLERANCE
        };
        assert!(
            our_cost <= their_cost * (1.0 + allowed) + rows * 1e-12,
            "case {i}: sum of squares {our_cost:e} against the crate's {their_cost:e}"
        );
        let unknowns_tolerance = if pinned {
            3.0 * PINNED_TOLERANCE.sqrt()
        } else {
            UNKNOWNS_TOLERANCE
        };
        for j in 0..UNKNOWNS {
            let off = (ours.problem.p[j] - theirs.0.p[j]).abs() / start.scale[j];
            assert!(
                off <= unknowns_tolerance,
                "case {i}, unknown {j}: {} against the crate's {} ({off:e} of its scale {})",
                ours.problem.p[j],
                theirs.0.p[j],
                start.scale[j]
            );
        }
        println!(
            "case {i}: {} evaluations against the crate's {}; sums of squares {our_cost:e} and {their_cost:e}",
            ours.evaluations, report.number_of_evaluations
        );
    }
}
