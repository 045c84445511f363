//! Where the club head can be on the target line (model.md §1), in closed form.
//!
//! Nothing here calls `sin`, `cos` or `asin`: the sines and cosines of `θ`, `φ` and `α` follow
//! algebraically from the head's position, which keeps one impact evaluation cheap.

use crate::error::Parameter;
use crate::error::{positive, Result, SolverError};
use crate::model::Model;

/// Below this `|sin α|` the Jacobian of eq. 14 is treated as singular.
pub const MIN_SIN_ALPHA: f64 = 1e-6;

/// The target line for one model and one `δ`: `x_L = R1 + R2 − δ` and `y_max`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    r1: f64,
    r2: f64,
    delta_m: f64,
    x_l: f64,
    y_max: f64,
}

/// The sines and cosines of the angles with the head at one point of the target line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Position of the head along the line, m.
    pub y_m: f64,
    /// `sin θ`, `cos θ`: the proximal arm.
    pub sin_theta: f64,
    /// See `sin_theta`.
    pub cos_theta: f64,
    /// `sin φ`, `cos φ`: the club.
    pub sin_phi: f64,
    /// See `sin_phi`.
    pub cos_phi: f64,
    /// `sin α`, `cos α`, with `α = θ − φ` the release angle.
    pub sin_alpha: f64,
    /// See `sin_alpha`.
    pub cos_alpha: f64,
}

impl Pose {
    /// `θ`, rad.
    pub fn theta_rad(&self) -> f64 {
        self.sin_theta.atan2(self.cos_theta)
    }
    /// `φ`, rad.
    pub fn phi_rad(&self) -> f64 {
        self.sin_phi.atan2(self.cos_phi)
    }
    /// `α = θ − φ`, rad.
    pub fn alpha_rad(&self) -> f64 {
        self.sin_alpha.atan2(self.cos_alpha)
    }
}

impl Geometry {
    /// The target line `δ` inside full extension.
    ///
    /// # Errors
    /// [`SolverError::InvalidParameter`] on `delta_m` when it is not finite, `δ ≤ 0` (the line
    /// would be out of reach), or `δ ≥ 2 R1` (no accessible segment, `y_max` undefined), or when
    /// the hub is too close to the line for the club to reach it (`x_L ≤ |R2 − R1|`).
    ///
    /// # Example
    /// ```
    /// use nearimpact_solver::{Geometry, Model};
    /// let g = Geometry::new(&Model::paper(), 0.0784).unwrap();
    /// assert!((g.y_max_m() - 0.33721).abs() < 1e-5);
    /// assert!(Geometry::new(&Model::paper(), 0.0).is_err());
    /// ```
    pub fn new(model: &Model, delta_m: f64) -> Result<Geometry> {
        positive(Parameter::Delta, delta_m)?;
        let r1 = model.params().arm_length_m;
        let r2 = model.params().club_length_m;
        if delta_m >= 2.0 * r1 {
            return Err(SolverError::InvalidParameter {
                parameter: Parameter::Delta,
                value: delta_m,
                reason: format!(
                    "must be less than twice the arm length (2 R1 = {} m)",
                    2.0 * r1
                ),
            });
        }
        let x_l = r1 + r2 - delta_m;
        if x_l <= (r2 - r1).abs() {
            return Err(SolverError::InvalidParameter {
                parameter: Parameter::Delta,
                value: delta_m,
                reason: format!(
                    "the target line must be farther than |R2 - R1| = {} m from the hub",
                    (r2 - r1).abs()
                ),
            });
        }
        // §1: at y_max the club points along x (φ = 0).
        let y_max = (2.0 * r1 * delta_m - delta_m * delta_m).sqrt();
        Ok(Geometry {
            r1,
            r2,
            delta_m,
            x_l,
            y_max,
        })
    }

    /// `δ`, m.
    pub fn delta_m(&self) -> f64 {
        self.delta_m
    }
    /// `x_L = R1 + R2 − δ`, the distance from the hub to the target line, m.
    pub fn hub_to_line_m(&self) -> f64 {
        self.x_l
    }
    /// `y_max = sqrt(2 R1 δ − δ²)`, the end of the accessible line, m.
    pub fn y_max_m(&self) -> f64 {
        self.y_max
    }

    /// The pose with the head at `y_m` on the line, from the "+" root of §1.
    ///
    /// # Errors
    /// * [`SolverError::InvalidParameter`] on `y_m` when it is not finite;
    /// * [`SolverError::OffTargetLine`] when `y_m` is outside `[0, y_max]` (a relative slack of
    ///   `1e-12` admits the end points computed in floating point);
    /// * [`SolverError::Singular`] when `|sin α| <` [`MIN_SIN_ALPHA`].
    ///
    /// # Example
    /// ```
    /// use nearimpact_solver::{Geometry, Model};
    /// let g = Geometry::new(&Model::paper(), 0.0784).unwrap();
    /// let end = g.pose(g.y_max_m()).unwrap();
    /// assert!(end.sin_phi.abs() < 1e-9); // φ = 0 at the end of the line
    /// assert!(g.pose(1.0).is_err());
    /// ```
    pub fn pose(&self, y_m: f64) -> Result<Pose> {
        crate::error::finite(Parameter::LinePosition, y_m)?;
        let slack = 1e-12 * self.y_max;
        if !(-slack..=self.y_max + slack).contains(&y_m) {
            return Err(SolverError::OffTargetLine {
                y_m,
                y_max_m: self.y_max,
            });
        }
        let y = y_m.clamp(0.0, self.y_max);
        let (r1, r2, x) = (self.r1, self.r2, self.x_l);
        // §1: Q cos θ + S sin θ = P. Its discriminant P²S² − (Q²+S²)(P²−Q²) = Q²(Q²+S²−P²),
        // which gives both sin θ and cos θ without dividing by Q or S.
        let p = x * x + y * y + r1 * r1 - r2 * r2;
        let q = 2.0 * x * r1;
        let s = 2.0 * y * r1;
        let n = q * q + s * s;
        let root = (n - p * p).max(0.0).sqrt();
        let sin_theta = (p * s + q * root) / n;
        let cos_theta = (p * q - s * root) / n;
        let sin_phi = (y - r1 * sin_theta) / r2;
        let cos_phi = (x - r1 * cos_theta) / r2;
        let sin_alpha = sin_theta * cos_phi - cos_theta * sin_phi;
        let cos_alpha = cos_theta * cos_phi + sin_theta * sin_phi;
        if sin_alpha.abs() < MIN_SIN_ALPHA || !sin_alpha.is_finite() {
            return Err(SolverError::Singular { sin_alpha });
        }
        Ok(Pose {
            y_m: y,
            sin_theta,
            cos_theta,
            sin_phi,
            cos_phi,
            sin_alpha,
            cos_alpha,
        })
    }
}
