//! The swing plane and the model's in-plane axes (model.md §8; api.md, "Swing-plane
//! coordinates").
//!
//! **Plane.** For a lab recording, the least-squares plane through the grip and head points
//! near impact: through their centroid, normal to the eigenvector of their 3 × 3 covariance
//! with the smallest eigenvalue (the biomechanics literature's "functional swing plane").
//! The out-of-plane distances of those points are its residuals.
//!
//! **Axes.** The model's: origin at the hub at impact (without a hub, the grip at impact),
//! `y` along the head's velocity at impact projected into the plane, `x` perpendicular to it
//! in the plane on the head's side (so that the head's line of motion is at `x = x_L > 0`),
//! angles from `x` towards `y`. The normal reported is `x × y`. A planar recording gets the
//! same axes by a rotation of its own, and a reflection when its axes were left-handed with
//! respect to the motion, so that a right- and a left-handed golfer read alike.

use crate::error::Parameter;
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use super::error::RecordingError;

/// The fitted swing plane of a lab recording.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneFit {
    /// Unit normal, `x × y` of the in-plane axes, in lab coordinates.
    pub normal: [f64; 3],
    /// RMS distance of the fitted points from the plane, m.
    pub rms_out_of_plane_m: f64,
    /// Largest distance of a fitted point from the plane, m.
    pub max_out_of_plane_m: f64,
    /// How many points (grip and head, over the frames near impact) it was fitted to.
    pub points: usize,
}

/// The model's in-plane axes in the recording's coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axes {
    /// Origin: the hub at impact, or the grip at impact without a hub, m.
    pub origin_m: [f64; 3],
    /// Unit `x` axis: towards the head's line of motion.
    pub x_axis: [f64; 3],
    /// Unit `y` axis: along the head's velocity at impact.
    pub y_axis: [f64; 3],
}

impl Axes {
    /// A point's in-plane coordinates.
    pub fn project(&self, p: &[f64; 3]) -> [f64; 2] {
        let d = [
            p[0] - self.origin_m[0],
            p[1] - self.origin_m[1],
            p[2] - self.origin_m[2],
        ];
        [dot(&d, &self.x_axis), dot(&d, &self.y_axis)]
    }

    /// A vector's (velocity, gravity) in-plane components.
    pub fn project_vector(&self, v: &[f64; 3]) -> [f64; 2] {
        [dot(v, &self.x_axis), dot(v, &self.y_axis)]
    }

    /// `x × y`, the plane's normal.
    pub fn normal(&self) -> [f64; 3] {
        cross(&self.x_axis, &self.y_axis)
    }
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn unit(v: [f64; 3]) -> Option<[f64; 3]> {
    let n = dot(&v, &v).sqrt();
    (n > 0.0 && n.is_finite()).then(|| [v[0] / n, v[1] / n, v[2] / n])
}

/// The least-squares plane through the points: its unit normal (either sign) and the
/// residual statistics.
///
/// # Errors
/// [`RecordingError::Degenerate`] when fewer than 3 points are given or they lie on one line.
pub(crate) fn fit_plane(points: &[[f64; 3]]) -> Result<PlaneFit, RecordingError> {
    let degenerate = |reason: &str| RecordingError::Degenerate {
        parameter: Parameter::Recording,
        reason: reason.into(),
    };
    if points.len() < 3 {
        return Err(degenerate(
            "fewer than 3 grip and head points near impact: no swing plane",
        ));
    }
    let n = points.len() as f64;
    let mut c = Vector3::zeros();
    for p in points {
        c += Vector3::from(*p);
    }
    c /= n;
    let mut cov = Matrix3::zeros();
    for p in points {
        let d = Vector3::from(*p) - c;
        cov += d * d.transpose();
    }
    cov /= n;
    let eigen = SymmetricEigen::new(cov);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eigen.eigenvalues[a].total_cmp(&eigen.eigenvalues[b]));
    let (smallest, middle) = (order[0], order[1]);
    // Points on a line: the two smaller spreads both vanish beside the largest.
    if eigen.eigenvalues[middle] <= 1e-12 * eigen.eigenvalues[order[2]].max(f64::MIN_POSITIVE) {
        return Err(degenerate(
            "the grip and head points near impact lie on one line: no swing plane",
        ));
    }
    let normal = eigen.eigenvectors.column(smallest).into_owned();
    let (mut sum, mut max) = (0.0_f64, 0.0_f64);
    for p in points {
        let d = (Vector3::from(*p) - c).dot(&normal);
        sum += d * d;
        max = max.max(d.abs());
    }
    Ok(PlaneFit {
        normal: [normal[0], normal[1], normal[2]],
        rms_out_of_plane_m: (sum / n).sqrt(),
        max_out_of_plane_m: max,
        points: points.len(),
    })
}

/// The model's axes for a plane of unit normal `normal`, the head at `head_m` moving with
/// `head_velocity_m_s` at impact, and the origin.
///
/// # Errors
/// [`RecordingError::Degenerate`] on the head when the head's velocity has no
/// component in the plane, or the head's line of motion passes through the origin.
pub(crate) fn axes(
    normal: &[f64; 3],
    origin_m: [f64; 3],
    head_m: &[f64; 3],
    head_velocity_m_s: &[f64; 3],
) -> Result<Axes, RecordingError> {
    let degenerate = |reason: &str| RecordingError::Degenerate {
        parameter: Parameter::HeadPosition,
        reason: reason.into(),
    };
    let v = head_velocity_m_s;
    let along = dot(v, normal);
    let in_plane = [
        v[0] - along * normal[0],
        v[1] - along * normal[1],
        v[2] - along * normal[2],
    ];
    let speed = dot(v, v).sqrt();
    let y_axis = unit(in_plane)
        .filter(|_| dot(&in_plane, &in_plane).sqrt() > 1e-9 * speed.max(1e-300))
        .ok_or_else(|| {
            degenerate("the head does not move in the swing plane at impact: no direction for y")
        })?;
    let mut x_axis = cross(&y_axis, normal);
    let to_head = [
        head_m[0] - origin_m[0],
        head_m[1] - origin_m[1],
        head_m[2] - origin_m[2],
    ];
    let side = dot(&to_head, &x_axis);
    // Zero, or NaN from a degenerate motion.
    if side == 0.0 || side.is_nan() {
        return Err(degenerate(
            "the head moves straight at or away from the origin at impact: no side for x",
        ));
    }
    if side < 0.0 {
        x_axis = [-x_axis[0], -x_axis[1], -x_axis[2]];
    }
    Ok(Axes {
        origin_m,
        x_axis,
        y_axis,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_in_a_tilted_plane_give_its_normal_and_no_residual() {
        // The plane z = 0.5 x + 1, sampled on a grid: normal ∝ (−0.5, 0, 1).
        let pts: Vec<[f64; 3]> = (0..25)
            .map(|k| {
                let (x, y) = ((k % 5) as f64, (k / 5) as f64);
                [x, y, 0.5 * x + 1.0]
            })
            .collect();
        let fit = fit_plane(&pts).unwrap();
        let expected = unit([-0.5, 0.0, 1.0]).unwrap();
        assert!((dot(&fit.normal, &expected).abs() - 1.0).abs() < 1e-12);
        assert!(fit.rms_out_of_plane_m < 1e-12);
        assert_eq!(fit.points, 25);
    }

    #[test]
    fn points_on_a_line_have_no_plane() {
        let pts: Vec<[f64; 3]> = (0..10).map(|k| [k as f64, 2.0 * k as f64, 1.0]).collect();
        assert!(fit_plane(&pts).is_err());
    }

    #[test]
    fn the_axes_put_y_along_the_velocity_and_the_head_on_the_positive_x_side() {
        let normal = [0.0, 0.0, -1.0];
        // Head at (2, 1) moving along +x in a recording whose y must become the model's x.
        let a = axes(&normal, [0.0; 3], &[2.0, 1.0, 0.0], &[5.0, 0.0, 0.3]).unwrap();
        assert_eq!(a.y_axis, [1.0, 0.0, 0.0]);
        let p = a.project(&[2.0, 1.0, 0.0]);
        assert!(p[0] > 0.0 && (p[0] - 1.0).abs() < 1e-15 && (p[1] - 2.0).abs() < 1e-15);
        // Right-handed in-plane axes: the normal is x × y.
        assert_eq!(a.normal(), cross(&a.x_axis, &a.y_axis));
    }
}
