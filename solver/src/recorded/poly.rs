//! Least-squares polynomials through a few samples: the gap filler and the local-polynomial
//! estimator both fit several series sampled at the same times, so the design is factored
//! once and shared.

use nalgebra::{DMatrix, DVector};

/// A least-squares polynomial design of one degree on sample times `t_i`, expanded about a
/// time `t0`, in the scaled variable `τ = (t − t0) / s` with `s = max |t_i − t0|` (which
/// keeps the normal equations well conditioned up to degree 6 or so).
#[derive(Debug, Clone)]
pub(crate) struct PolyDesign {
    scale_s: f64,
    /// `X`, one row per sample: `1, τ, τ², …`.
    x: DMatrix<f64>,
    /// `(XᵀX)⁻¹`.
    gram_inv: DMatrix<f64>,
}

impl PolyDesign {
    /// The design for the samples at `offsets_s = t_i − t0`; `None` when the samples cannot
    /// determine a polynomial of this degree (fewer distinct times than coefficients).
    pub fn new(offsets_s: &[f64], degree: usize) -> Option<PolyDesign> {
        let n = offsets_s.len();
        let terms = degree + 1;
        let scale_s = offsets_s.iter().fold(0.0_f64, |m, t| m.max(t.abs()));
        if n < terms || !(scale_s > 0.0 && scale_s.is_finite()) {
            return None;
        }
        let x = DMatrix::from_fn(n, terms, |i, k| (offsets_s[i] / scale_s).powi(k as i32));
        let gram_inv = x.tr_mul(&x).cholesky()?.inverse();
        gram_inv
            .iter()
            .all(|v| v.is_finite())
            .then_some(PolyDesign {
                scale_s,
                x,
                gram_inv,
            })
    }

    /// Number of coefficients, `degree + 1`.
    pub fn terms(&self) -> usize {
        self.x.ncols()
    }

    /// The least-squares coefficients (in `τ`) of the series `y` (one value per sample) and
    /// its residuals `y − p(τ)`.
    pub fn fit(&self, y: &[f64]) -> (DVector<f64>, DVector<f64>) {
        let y = DVector::from_column_slice(y);
        let c = &self.gram_inv * self.x.tr_mul(&y);
        let r = y - &self.x * &c;
        (c, r)
    }

    /// The polynomial with coefficients `c` at `t0 + offset_s`.
    pub fn value_at(&self, c: &DVector<f64>, offset_s: f64) -> f64 {
        let tau = offset_s / self.scale_s;
        c.iter().rev().fold(0.0, |acc, ck| acc * tau + ck)
    }

    /// Value, first and second derivative (per second) at `t0`.
    pub fn derivatives_at_origin(&self, c: &DVector<f64>) -> [f64; 3] {
        let s = self.scale_s;
        let coef = |k: usize| c.get(k).copied().unwrap_or(0.0);
        [coef(0), coef(1) / s, 2.0 * coef(2) / (s * s)]
    }

    /// The covariance of [`Self::derivatives_at_origin`] for samples of unit variance: for
    /// two series with noise covariance `σ_ab`, the covariance of their derivatives is
    /// `σ_ab` times this matrix.
    pub fn derivative_covariance(&self) -> [[f64; 3]; 3] {
        let s = self.scale_s;
        let scale = [1.0, 1.0 / s, 2.0 / (s * s)];
        let mut out = [[0.0; 3]; 3];
        for (j, row) in out.iter_mut().enumerate() {
            for (k, v) in row.iter_mut().enumerate() {
                if j < self.terms() && k < self.terms() {
                    *v = scale[j] * scale[k] * self.gram_inv[(j, k)];
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cubic_is_fitted_exactly_with_its_derivatives() {
        // p(t) = 1 + 2t − 3t² + 0.5t³ about t0 = 0.3: p(t0), p'(t0), p''(t0) by hand.
        let p = |t: f64| 1.0 + 2.0 * t - 3.0 * t * t + 0.5 * t.powi(3);
        let t0 = 0.3;
        let times: Vec<f64> = (0..9).map(|i| 0.1 * i as f64).collect();
        let offsets: Vec<f64> = times.iter().map(|t| t - t0).collect();
        let design = PolyDesign::new(&offsets, 3).unwrap();
        let y: Vec<f64> = times.iter().map(|&t| p(t)).collect();
        let (c, r) = design.fit(&y);
        assert!(r.iter().all(|v| v.abs() < 1e-12));
        let [v, d1, d2] = design.derivatives_at_origin(&c);
        assert!((v - p(t0)).abs() < 1e-12);
        assert!((d1 - (2.0 - 6.0 * t0 + 1.5 * t0 * t0)).abs() < 1e-11);
        assert!((d2 - (-6.0 + 3.0 * t0)).abs() < 1e-10);
        assert!((design.value_at(&c, 0.55) - p(0.85)).abs() < 1e-12);
    }

    #[test]
    fn the_variance_of_a_straight_line_fit_is_the_textbook_one() {
        // Slope of a least-squares line on t = −2..2: variance σ² / Σ t² = 1/10.
        let offsets = [-2.0, -1.0, 0.0, 1.0, 2.0];
        let design = PolyDesign::new(&offsets, 1).unwrap();
        let cov = design.derivative_covariance();
        assert!((cov[1][1] - 0.1).abs() < 1e-12);
        assert!((cov[0][0] - 0.2).abs() < 1e-12);
        assert_eq!(cov[2][2], 0.0);
    }

    #[test]
    fn too_few_samples_for_the_degree_have_no_design() {
        assert!(PolyDesign::new(&[-1.0, 0.0, 1.0], 3).is_none());
        assert!(PolyDesign::new(&[0.0, 0.0, 0.0, 0.0], 1).is_none());
    }
}
