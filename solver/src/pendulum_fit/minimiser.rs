//! The minimiser: Levenberg–Marquardt on the fit's least-squares [`Problem`].

use super::model::{Params, Problem, Square, U9, UNKNOWNS};
use super::{Convergence, BLOWN_UP_M, INITIAL_DAMPING, MAX_DAMPING, MAX_EVALUATIONS, PASSES};
use crate::error::{Result, SolverError};
use nalgebra::{DVector, Dyn, OMatrix};

/// A converged least-squares problem.
pub(super) struct Minimum<'a> {
    pub(super) problem: Problem<'a>,
    pub(super) residuals: DVector<f64>,
    /// The Jacobian at the minimum, where the last test was made on it.
    pub(super) jacobian: Option<OMatrix<f64, Dyn, U9>>,
    pub(super) evaluations: usize,
    pub(super) convergence: Convergence,
}

/// Levenberg–Marquardt on `problem` from its current unknowns, to relative `tolerance`:
/// Marquardt's scaling of the damping by the normal matrix's diagonal (never decreasing, as
/// MINPACK's), Nielsen's update of the damping, and MINPACK's three tests — the relative
/// reduction of the sum of squares, the relative size of the step, and the cosine between
/// the residuals and the Jacobian's columns — each against `tolerance`.
///
/// Hand-written on the 9 × 9 normal equations rather than with the `levenberg-marquardt`
/// crate (0.15, MINPACK's `lmder`), whose QR factorisation of the whole Jacobian at each step
/// took 52 % of the fit's instructions (callgrind: 2.1 of 4.0 million per fit, 31 frames
/// cut at impact, 0.2 mm of noise); the normal equations take about 4 thousand per step.
/// They square the condition number, which the column scaling and the prior on `β` keep far
/// from the rounding error (noise-free, the fit comes within 1e-7 of the values).
pub(super) fn minimize(problem: Problem<'_>, tolerance: f64) -> Result<Minimum<'_>> {
    minimize_from(problem, tolerance, None)
}

/// [`minimize`], given the Jacobian at the problem's current unknowns where the caller has
/// it (a later pass of the fit starts where the one before ended, whose last Jacobian it
/// holds: only the prior's row differs, and the caller sets it), saving its computation.
pub(super) fn minimize_from(
    problem: Problem<'_>,
    tolerance: f64,
    jacobian: Option<OMatrix<f64, Dyn, U9>>,
) -> Result<Minimum<'_>> {
    let mut lm = Marquardt::start(problem)?;
    lm.given = jacobian;
    let (jacobian, convergence) = loop {
        if lm.cost == 0.0 {
            break (None, Convergence::ExactFit);
        }
        let linear = lm.linearise()?;
        // gtol: every column of J nearly orthogonal to the residuals.
        if linear.cosine(lm.cost) <= tolerance {
            break (Some(linear.jac), Convergence::Converged);
        }
        match lm.step(&linear, tolerance)? {
            // xtol: the step is negligible against the unknowns; the Jacobian is the point's.
            Step::Negligible => break (Some(linear.jac), Convergence::Converged),
            // ftol: taken, and the sum of squares fell by a negligible fraction.
            Step::Final => break (None, Convergence::Converged),
            Step::Taken => {}
        }
    };
    Ok(Minimum {
        problem: lm.problem,
        residuals: lm.residuals,
        jacobian,
        evaluations: lm.evaluations,
        convergence,
    })
}

/// The minimiser's state between accepted steps.
struct Marquardt<'a> {
    problem: Problem<'a>,
    residuals: DVector<f64>,
    /// `|r|²` of `residuals`.
    cost: f64,
    evaluations: usize,
    /// The largest diagonal of the normal matrix so far (Marquardt's scaling).
    diag: Params,
    /// The damping relative to `diag`, and its factor at the next rejection (Nielsen's).
    damping: f64,
    growth: f64,
    /// The Jacobian at the current unknowns, where the caller gave it.
    given: Option<OMatrix<f64, Dyn, U9>>,
}

/// The problem linearised at the current unknowns.
struct Linear {
    jac: OMatrix<f64, Dyn, U9>,
    /// `JᵀJ`.
    normal: Square,
    /// `Jᵀr`.
    gradient: Params,
}

impl Linear {
    /// The largest cosine between the residuals (of sum of squares `cost`) and a column of J.
    fn cosine(&self, cost: f64) -> f64 {
        (0..UNKNOWNS)
            .map(|j| self.gradient[j].abs() / (self.normal[(j, j)] * cost).sqrt())
            .fold(0.0, f64::max)
    }
}

/// What came of one attempt at a step from the current unknowns.
enum Step {
    /// Accepted: the unknowns moved and the sum of squares fell.
    Taken,
    /// Accepted, and the fall was negligible: the minimum.
    Final,
    /// Not taken: the step that would lower the misfit is negligible, the point is the
    /// minimum.
    Negligible,
}

impl<'a> Marquardt<'a> {
    fn start(problem: Problem<'a>) -> Result<Marquardt<'a>> {
        let residuals = problem.residuals();
        let cost = residuals.norm_squared();
        let lm = Marquardt {
            problem,
            residuals,
            cost,
            evaluations: 1,
            diag: Params::zeros(),
            damping: INITIAL_DAMPING,
            growth: 2.0,
            given: None,
        };
        if cost.is_nan() || cost >= BLOWN_UP_M {
            return Err(lm.non_finite());
        }
        Ok(lm)
    }

    fn not_converged(&self, reason: String) -> SolverError {
        SolverError::NotConverged {
            evaluations: self.evaluations,
            reason,
        }
    }

    fn non_finite(&self) -> SolverError {
        self.not_converged("the fitted motion is not finite".into())
    }

    /// The Jacobian and the normal equations at the current unknowns, with the scaling's
    /// diagonal updated.
    fn linearise(&mut self) -> Result<Linear> {
        let jac = match self.given.take() {
            Some(jac) => jac,
            None => self.problem.jacobian().ok_or_else(|| self.non_finite())?,
        };
        let normal: Square = jac.transpose() * &jac;
        let gradient: Params = jac.transpose() * &self.residuals;
        for j in 0..UNKNOWNS {
            self.diag[j] = self.diag[j].max(normal[(j, j)]);
        }
        if self.diag.iter().any(|d| !(*d > 0.0 && d.is_finite())) {
            return Err(self.not_converged(
                "the recording does not determine the state at impact and the couples (the \
                 positions do not depend on one of the unknowns)"
                    .into(),
            ));
        }
        Ok(Linear {
            jac,
            normal,
            gradient,
        })
    }

    /// Damped steps from the current unknowns, more damped after each rejection, until one
    /// lowers the sum of squares (or is negligible).
    fn step(&mut self, linear: &Linear, tolerance: f64) -> Result<Step> {
        let budget = MAX_EVALUATIONS / PASSES;
        let p = self.problem.p;
        let scale = self.diag.map(f64::sqrt);
        let scaled_norm = |v: &Params| v.component_mul(&scale).norm();
        loop {
            let damped = linear.normal + Square::from_diagonal(&(self.diag * self.damping));
            let step = match damped.cholesky() {
                Some(c) => -c.solve(&linear.gradient),
                None => Params::from_element(f64::NAN),
            };
            if step.iter().all(|x| x.is_finite()) {
                if scaled_norm(&step) <= tolerance * (scaled_norm(&p) + tolerance) {
                    return Ok(Step::Negligible);
                }
                if self.evaluations >= budget {
                    return Err(self.not_converged(format!(
                        "the pendulum fit did not converge in {budget} evaluations: the \
                         recording is not a swing the model describes near impact"
                    )));
                }
                self.problem.set_params(&(p + step));
                let trial = self.problem.residuals();
                self.evaluations += 1;
                let trial_cost = trial.norm_squared();
                // The reduction the linear model predicts: −2 gᵀδ − δᵀ Jᵀ J δ.
                let predicted =
                    -(2.0 * linear.gradient.dot(&step) + step.dot(&(linear.normal * step)));
                let ratio = (self.cost - trial_cost) / predicted;
                if trial_cost < self.cost && ratio > 0.0 {
                    // ftol: the sum of squares falls, and is predicted to fall, by a
                    // negligible fraction.
                    let negligible = (self.cost - trial_cost) <= tolerance * self.cost
                        && predicted <= tolerance * self.cost;
                    self.residuals = trial;
                    self.cost = trial_cost;
                    self.damping *= (1.0 - (2.0 * ratio - 1.0).powi(3)).max(0.1);
                    self.growth = 2.0;
                    return Ok(if negligible { Step::Final } else { Step::Taken });
                }
            }
            // Rejected (or not finite): back to p, more damping.
            self.problem.set_params(&p);
            self.damping *= self.growth;
            self.growth *= 2.0;
            if self.damping.is_nan() || self.damping >= MAX_DAMPING {
                return Err(self.not_converged(
                    "the pendulum fit found no step that lowers the misfit".into(),
                ));
            }
        }
    }
}
