//! Model parameters (model.md, "Coordinates and parameters") and the derived constants `A`, `B`, `C`.

use crate::error::Parameter;
use crate::error::{finite, positive, Result, SolverError};

/// The physical parameters of the double pendulum, as a caller states them.
///
/// Every field defaults to the paper's Appendix A value (club from Nesbit); build one with
/// struct-update syntax and turn it into a validated [`Model`] with [`Model::new`].
///
/// # Example
/// ```
/// use nearimpact_solver::{Model, ModelParams};
/// let driver = Model::new(ModelParams { club_length_m: 1.15, ..ModelParams::default() }).unwrap();
/// assert_eq!(driver.params().club_length_m, 1.15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelParams {
    /// `R2`, club length from the hands to the middle of the face, m (default: `1.092`).
    pub club_length_m: f64,
    /// `M2`, club mass, kg (default: `0.382`).
    pub club_mass_kg: f64,
    /// `⟨R2⟩`, distance from the hands to the club's centre of mass, m (default: `0.661`).
    pub club_cm_distance_m: f64,
    /// `I2,cm`, club moment of inertia about its centre of mass, kg m² (default: `0.071`).
    pub club_inertia_cm_kg_m2: f64,
    /// `R1`, proximal arm length, hub to hands, m (default: `0.7 · 1.092 = 0.7644`).
    pub arm_length_m: f64,
    /// `I1`, proximal arm moment of inertia about the hub, kg m² (default: `3 · 0.071 = 0.213`).
    pub arm_inertia_kg_m2: f64,
    /// `Is`, face-squaring inertia of the section IX.C extension, kg m² (default: `0`).
    pub squaring_inertia_kg_m2: f64,
}

impl ModelParams {
    /// The paper's Appendix A parameters.
    pub const PAPER: ModelParams = ModelParams {
        club_length_m: 1.092,
        club_mass_kg: 0.382,
        club_cm_distance_m: 0.661,
        club_inertia_cm_kg_m2: 0.071,
        arm_length_m: 0.7 * 1.092,
        // Written out: `3.0 * 0.071` is 0.21299999999999997 in floating point.
        arm_inertia_kg_m2: 0.213,
        squaring_inertia_kg_m2: 0.0,
    };
}

impl Default for ModelParams {
    fn default() -> Self {
        Self::PAPER
    }
}

/// A validated model: the parameters plus the derived inertial constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Model {
    p: ModelParams,
    a: f64,
    b: f64,
    c: f64,
}

impl Model {
    /// Validates `params` and derives `A = I1 + M2 R1²`, `B = I2,cm + M2 ⟨R2⟩²`,
    /// `C = M2 R1 ⟨R2⟩` (model.md, "Derived inertial constants").
    ///
    /// # Errors
    /// [`SolverError::InvalidParameter`], naming the field, when
    /// * any value is NaN or infinite;
    /// * a length, the mass or an inertia is not positive (`squaring_inertia_kg_m2` may be 0);
    /// * `club_cm_distance_m ≥ club_length_m` (the centre of mass must lie on the club);
    /// * `club_inertia_cm_kg_m2 > M2 ⟨R2⟩ (R2 − ⟨R2⟩)`, the largest moment of inertia a body
    ///   of that mass, length and balance point can have (all its mass at the two ends).
    ///
    /// # Example
    /// ```
    /// use nearimpact_solver::{Model, ModelParams, Parameter};
    /// let m = Model::new(ModelParams::default()).unwrap();
    /// assert!((m.b_kg_m2() - 0.23790).abs() < 1e-5);
    /// let bad = Model::new(ModelParams { club_cm_distance_m: 2.0, ..ModelParams::default() });
    /// assert_eq!(bad.unwrap_err().parameter(), Parameter::ClubCmDistance);
    /// ```
    pub fn new(p: ModelParams) -> Result<Model> {
        positive(Parameter::ClubLength, p.club_length_m)?;
        positive(Parameter::ClubMass, p.club_mass_kg)?;
        positive(Parameter::ClubCmDistance, p.club_cm_distance_m)?;
        positive(Parameter::ClubInertiaCm, p.club_inertia_cm_kg_m2)?;
        positive(Parameter::ArmLength, p.arm_length_m)?;
        positive(Parameter::ArmInertia, p.arm_inertia_kg_m2)?;
        finite(Parameter::SquaringInertia, p.squaring_inertia_kg_m2)?;
        if p.squaring_inertia_kg_m2 < 0.0 {
            return Err(SolverError::InvalidParameter {
                parameter: Parameter::SquaringInertia,
                value: p.squaring_inertia_kg_m2,
                reason: "must be 0 or greater".into(),
            });
        }
        if p.club_cm_distance_m >= p.club_length_m {
            return Err(SolverError::InvalidParameter {
                parameter: Parameter::ClubCmDistance,
                value: p.club_cm_distance_m,
                reason: format!(
                    "the centre of mass must lie on the club: less than club_length_m = {}",
                    p.club_length_m
                ),
            });
        }
        // A mass distribution on [0, R2] with mean ⟨R2⟩ has variance at most ⟨R2⟩(R2 − ⟨R2⟩).
        let max_inertia =
            p.club_mass_kg * p.club_cm_distance_m * (p.club_length_m - p.club_cm_distance_m);
        if p.club_inertia_cm_kg_m2 > max_inertia {
            return Err(SolverError::InvalidParameter {
                parameter: Parameter::ClubInertiaCm,
                value: p.club_inertia_cm_kg_m2,
                reason: format!(
                    "no real club of this mass, length and balance point has so large an inertia \
                     (at most M2 <R2> (R2 - <R2>) = {max_inertia:.6} kg m^2)"
                ),
            });
        }
        Ok(Model::derive(p))
    }

    /// The derived constants, for parameters already known to be valid.
    fn derive(p: ModelParams) -> Model {
        // `M2 · R1²` with `R1²` first, as `B`'s `⟨R2⟩²`: with the paper's values this gives
        // A = 0.43620541152 exactly as printed in model.md.
        let a = p.arm_inertia_kg_m2 + p.club_mass_kg * p.arm_length_m.powi(2);
        let b = p.club_inertia_cm_kg_m2 + p.club_mass_kg * p.club_cm_distance_m.powi(2);
        let c = p.club_mass_kg * p.arm_length_m * p.club_cm_distance_m;
        Model { p, a, b, c }
    }

    /// The paper's model (Appendix A).
    ///
    /// # Example
    /// ```
    /// let m = nearimpact_solver::Model::paper();
    /// assert!((m.a_kg_m2() - 0.43621).abs() < 1e-5);
    /// ```
    pub fn paper() -> Model {
        Model::derive(ModelParams::PAPER)
    }

    /// The parameters this model was built from.
    pub fn params(&self) -> &ModelParams {
        &self.p
    }
    /// `A = I1 + M2 R1²`, kg m².
    pub fn a_kg_m2(&self) -> f64 {
        self.a
    }
    /// `B = I2,cm + M2 ⟨R2⟩²`, the club's inertia about the hands, kg m².
    pub fn b_kg_m2(&self) -> f64 {
        self.b
    }
    /// `C = M2 R1 ⟨R2⟩`, kg m².
    pub fn c_kg_m2(&self) -> f64 {
        self.c
    }
}

impl Default for Model {
    fn default() -> Self {
        Model::paper()
    }
}
