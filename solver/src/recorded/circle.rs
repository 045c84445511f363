//! The hub from the hands: in the model the arms are a rigid rod about a fixed hub, so near
//! impact the grip runs along a circle about it in the swing plane. [`fit_circle`] finds that
//! circle's centre from the grip's in-plane points — an algebraic fit (Kåsa's: linear least
//! squares on `x² + y² + D x + E y + F = 0`) as the start, then the geometric fit (the sum of
//! squared distances from the circle, by Gauss–Newton), which is unbiased where the algebraic
//! one is not on a short arc — with the centre's covariance from the residuals.
//!
//! Model-based: the centre is the hub only where the arms swing as the model's rod about a
//! fixed point; a hub that moves, or arms that bend, leave residuals that run smoothly along
//! the arc ([`CircleFit::residual_autocorrelation`]).

use nalgebra::{Matrix3, Vector3};

/// Most Gauss–Newton steps of the geometric fit: `50` (a clean arc takes fewer than 10).
const MAX_STEPS: usize = 50;
/// A step below this fraction of the radius ends the geometric fit: `1e-12`.
const STEP_TOLERANCE: f64 = 1e-12;
/// Fewest points a circle is fitted to: `5` (three unknowns and a noise).
pub const MIN_CIRCLE_POINTS: usize = 5;

/// A circle fitted to points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CircleFit {
    /// The centre, m.
    pub centre_m: [f64; 2],
    /// The radius, m.
    pub radius_m: f64,
    /// The centre's covariance, m², from the residuals.
    pub centre_covariance_m2: [[f64; 2]; 2],
    /// RMS distance of the points from the circle, m.
    pub residual_rms_m: f64,
    /// The residuals' correlation from one point to the next (near 0 for noise about a
    /// circle, towards 1 for a path that is not one).
    pub residual_autocorrelation: f64,
    /// The arc the points span, rad.
    pub arc_rad: f64,
    /// How many points were fitted.
    pub points: usize,
}

impl CircleFit {
    /// The centre's principal standard deviations and their directions: `[(sd, unit), …]`,
    /// largest first.
    pub fn principal_errors(&self) -> [(f64, [f64; 2]); 2] {
        let [[a, b], [_, d]] = self.centre_covariance_m2;
        let mean = 0.5 * (a + d);
        let spread = (0.25 * (a - d).powi(2) + b * b).sqrt();
        let (l1, l2) = (mean + spread, (mean - spread).max(0.0));
        let angle = 0.5 * (2.0 * b).atan2(a - d);
        let (s, c) = angle.sin_cos();
        [(l1.max(0.0).sqrt(), [c, s]), (l2.sqrt(), [-s, c])]
    }
}

/// The circle through `points` (in order along the path), or `None` with fewer than
/// [`MIN_CIRCLE_POINTS`], points that do not determine one (on a line, all at one place), or
/// a fit that does not settle.
///
/// # Example
/// ```
/// use nearimpact_solver::recorded::circle::fit_circle;
/// let points: Vec<[f64; 2]> = (0..20)
///     .map(|i| {
///         let a = 0.05 * i as f64;
///         [0.3 + 0.76 * a.cos(), -0.1 + 0.76 * a.sin()]
///     })
///     .collect();
/// let c = fit_circle(&points).unwrap();
/// assert!((c.centre_m[0] - 0.3).abs() < 1e-9 && (c.centre_m[1] + 0.1).abs() < 1e-9);
/// assert!((c.radius_m - 0.76).abs() < 1e-9);
/// ```
pub fn fit_circle(points: &[[f64; 2]]) -> Option<CircleFit> {
    let n = points.len();
    if n < MIN_CIRCLE_POINTS {
        return None;
    }
    // Centred on the points' mean, for the conditioning of the algebraic fit.
    let mean = points
        .iter()
        .fold([0.0, 0.0], |m, p| [m[0] + p[0], m[1] + p[1]])
        .map(|s| s / n as f64);
    let local: Vec<[f64; 2]> = points
        .iter()
        .map(|p| [p[0] - mean[0], p[1] - mean[1]])
        .collect();
    let mut normal = Matrix3::zeros();
    let mut rhs = Vector3::zeros();
    for p in &local {
        let row = Vector3::new(p[0], p[1], 1.0);
        normal += row * row.transpose();
        rhs -= row * (p[0] * p[0] + p[1] * p[1]);
    }
    let def = normal.cholesky()?.solve(&rhs);
    let mut c = [-0.5 * def[0], -0.5 * def[1]];
    let mut r = (c[0] * c[0] + c[1] * c[1] - def[2]).sqrt();
    if !(r.is_finite() && r > 0.0) {
        return None;
    }
    // The geometric fit.
    let mut jtj = Matrix3::zeros();
    let mut settled = false;
    for _ in 0..MAX_STEPS {
        jtj = Matrix3::zeros();
        let mut jtr = Vector3::zeros();
        for p in &local {
            let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
            let d = dx.hypot(dy);
            if d == 0.0 {
                return None;
            }
            let row = Vector3::new(-dx / d, -dy / d, -1.0);
            jtj += row * row.transpose();
            jtr += row * (d - r);
        }
        let step = -jtj.cholesky()?.solve(&jtr);
        c = [c[0] + step[0], c[1] + step[1]];
        r += step[2];
        if !(r.is_finite() && r > 0.0) {
            return None;
        }
        if step.norm() <= STEP_TOLERANCE * r {
            settled = true;
            break;
        }
    }
    if !settled {
        return None;
    }
    let residuals: Vec<f64> = local
        .iter()
        .map(|p| (p[0] - c[0]).hypot(p[1] - c[1]) - r)
        .collect();
    let ss: f64 = residuals.iter().map(|e| e * e).sum();
    let lagged: f64 = residuals.windows(2).map(|w| w[0] * w[1]).sum();
    let variance = ss / (n - 3) as f64;
    let cov = jtj.try_inverse()? * variance;
    let angle = |p: &[f64; 2]| (p[1] - c[1]).atan2(p[0] - c[0]);
    let mut arc = 0.0;
    for w in local.windows(2) {
        let turn = angle(&w[1]) - angle(&w[0]);
        arc +=
            (turn + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    }
    Some(CircleFit {
        centre_m: [c[0] + mean[0], c[1] + mean[1]],
        radius_m: r,
        centre_covariance_m2: [[cov[(0, 0)], cov[(0, 1)]], [cov[(1, 0)], cov[(1, 1)]]],
        residual_rms_m: (ss / n as f64).sqrt(),
        residual_autocorrelation: if ss > 0.0 { lagged / ss } else { 0.0 },
        arc_rad: arc.abs(),
        points: n,
    })
    .filter(|f| {
        f.centre_m.iter().all(|x| x.is_finite())
            && f.centre_covariance_m2
                .iter()
                .flatten()
                .all(|x| x.is_finite())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_on_a_line_or_too_few_make_no_circle() {
        let line: Vec<[f64; 2]> = (0..10).map(|i| [i as f64, 2.0 * i as f64]).collect();
        assert!(fit_circle(&line).is_none());
        assert!(fit_circle(&[[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]]).is_none());
        assert!(fit_circle(&[[1.0, 1.0]; 8]).is_none());
    }

    #[test]
    fn the_centres_errors_are_those_of_noisy_arcs() {
        // Deterministic noise of ±0.2 mm alternating along an arc of 1 rad: the centre within
        // a few of its standard errors, which are millimetres.
        let points: Vec<[f64; 2]> = (0..45)
            .map(|i| {
                let a = -0.5 + i as f64 / 44.0;
                let e = if i % 2 == 0 { 2e-4 } else { -2e-4 };
                [(0.76 + e) * a.cos(), (0.76 + e) * a.sin()]
            })
            .collect();
        let c = fit_circle(&points).unwrap();
        let [(sd1, _), (sd2, _)] = c.principal_errors();
        assert!(sd1 >= sd2 && sd1 < 0.01, "{sd1} {sd2}");
        assert!(c.centre_m[0].hypot(c.centre_m[1]) < 5.0 * sd1, "{c:?}");
        assert!(
            c.residual_autocorrelation < -0.5,
            "alternating noise: {c:?}"
        );
        assert!((c.arc_rad - 1.0).abs() < 1e-3);
    }
}
