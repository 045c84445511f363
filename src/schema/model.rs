//! The `model` object: the physical parameters of the double pendulum.

use nearimpact_solver::{Model, ModelParams, Parameter};
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::error::ApiError;
use crate::schema::golf::{self, Warning};
use crate::schema::{described_as, every_error, is_infeasible, present, solver_error_with, Bounds};

/// The model's physical parameters. Every field is optional and defaults to the paper's
/// Appendix A value (club from Nesbit). Values each within their bounds that cannot go
/// together — a centre of mass beyond the club's end, more inertia than a club of that mass,
/// length and balance point can have — are answered 422 with the problem type `infeasible`.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"club_length_m": 1.092, "club_mass_kg": 0.382}))]
pub struct ModelSpec {
    /// `R2`, club length from the hands to the middle of the face, m (default: 1.092). Real
    /// clubs: about 0.7–1.3 m; outside that, the answer carries a warning.
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 1.092, exclusive_minimum = 0)]
    pub club_length_m: Option<f64>,
    /// `M2`, club mass, kg (default: 0.382). Real clubs: about 0.2–0.7 kg.
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 0.382, exclusive_minimum = 0)]
    pub club_mass_kg: Option<f64>,
    /// `⟨R2⟩`, distance from the hands to the club's centre of mass, m; less than
    /// `club_length_m` (default: 0.661). Real clubs: about 0.3–1.0 m.
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 0.661, exclusive_minimum = 0)]
    pub club_cm_distance_m: Option<f64>,
    /// `I2,cm`, the club's moment of inertia about its centre of mass, kg m² (default: 0.071).
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 0.071, exclusive_minimum = 0)]
    pub club_inertia_cm_kg_m2: Option<f64>,
    /// `R1`, proximal arm length from the hub (mid-sternum) to the hands, m (default: 0.7644,
    /// 0.7 times the default club length; it does not follow a `club_length_m` you give).
    /// Real golfers: about 0.5–1.0 m.
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 0.7644, exclusive_minimum = 0)]
    pub arm_length_m: Option<f64>,
    /// `I1`, the proximal arm's moment of inertia about the hub, kg m² (default: 0.213,
    /// 3 times the default `I2,cm`).
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 0.213, exclusive_minimum = 0)]
    pub arm_inertia_kg_m2: Option<f64>,
    /// `Is`, face-squaring inertia of the paper's section IX.C extension, kg m²; 0 switches
    /// the extension off (default: 0).
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 0.0, minimum = 0)]
    pub squaring_inertia_kg_m2: Option<f64>,
}

/// The field of the `model` object that gives the solver's `parameter`, if one does: the
/// model's fields are named as the solver names its parameters.
pub(crate) fn model_field(parameter: Parameter) -> Option<&'static str> {
    use Parameter as P;
    match parameter {
        P::ClubLength
        | P::ClubMass
        | P::ClubCmDistance
        | P::ClubInertiaCm
        | P::ArmLength
        | P::ArmInertia
        | P::SquaringInertia => Some(parameter.name()),
        _ => None,
    }
}

impl TryFrom<&ModelSpec> for Model {
    type Error = ApiError;

    /// Fills in the defaults and validates (field paths relative to the `model` object),
    /// reporting every offending field.
    fn try_from(spec: &ModelSpec) -> Result<Model, ApiError> {
        let d = ModelParams::PAPER;
        let params = ModelParams {
            club_length_m: spec.club_length_m.unwrap_or(d.club_length_m),
            club_mass_kg: spec.club_mass_kg.unwrap_or(d.club_mass_kg),
            club_cm_distance_m: spec.club_cm_distance_m.unwrap_or(d.club_cm_distance_m),
            club_inertia_cm_kg_m2: spec
                .club_inertia_cm_kg_m2
                .unwrap_or(d.club_inertia_cm_kg_m2),
            arm_length_m: spec.arm_length_m.unwrap_or(d.arm_length_m),
            arm_inertia_kg_m2: spec.arm_inertia_kg_m2.unwrap_or(d.arm_inertia_kg_m2),
            squaring_inertia_kg_m2: spec
                .squaring_inertia_kg_m2
                .unwrap_or(d.squaring_inertia_kg_m2),
        };
        every_error(
            params,
            Model::new,
            reset_model,
            |err| !is_infeasible(err, None, model_bounds(err.parameter())),
            |err| {
                let field = model_field(err.parameter()).unwrap_or_default();
                let bounds = model_bounds(err.parameter());
                solver_error_with(err, field, described_as(err, field), None, bounds)
            },
        )
    }
}

/// The bounds the document states for the `model` object's field that gives `parameter`.
pub(crate) fn model_bounds(parameter: Parameter) -> Bounds {
    model_field(parameter).map_or_else(Bounds::default, |f| Bounds::of::<ModelSpec>(f, &[]))
}

/// The model's field `field` back to the paper's value, for [`every_error`].
fn reset_model(params: &mut ModelParams, parameter: Parameter) -> bool {
    use Parameter as P;
    let d = ModelParams::PAPER;
    let slot = match parameter {
        P::ClubLength => (&mut params.club_length_m, d.club_length_m),
        P::ClubMass => (&mut params.club_mass_kg, d.club_mass_kg),
        P::ClubCmDistance => (&mut params.club_cm_distance_m, d.club_cm_distance_m),
        P::ClubInertiaCm => (&mut params.club_inertia_cm_kg_m2, d.club_inertia_cm_kg_m2),
        P::ArmLength => (&mut params.arm_length_m, d.arm_length_m),
        P::ArmInertia => (&mut params.arm_inertia_kg_m2, d.arm_inertia_kg_m2),
        P::SquaringInertia => (&mut params.squaring_inertia_kg_m2, d.squaring_inertia_kg_m2),
        _ => return false,
    };
    *slot.0 = slot.1;
    true
}

/// The model of an optional `model` object, with errors placed under `model`, and the
/// warnings of its parameters far outside real clubs and golfers.
pub(crate) fn model_with_warnings(
    spec: Option<&ModelSpec>,
) -> (Result<Model, ApiError>, Vec<Warning>) {
    (model_from(spec), model_warnings(spec))
}

/// The parameters of an optional `model` object far outside real clubs and golfers (lengths
/// and mass), named under `model`.
fn model_warnings(spec: Option<&ModelSpec>) -> Vec<Warning> {
    let Some(spec) = spec else {
        return Vec::new();
    };
    let mut warnings = Vec::new();
    let checks = [
        (golf::CLUB_LENGTH, "club_length_m", spec.club_length_m),
        (golf::CLUB_MASS, "club_mass_kg", spec.club_mass_kg),
        (
            golf::CLUB_CM_DISTANCE,
            "club_cm_distance_m",
            spec.club_cm_distance_m,
        ),
        (golf::ARM_LENGTH, "arm_length_m", spec.arm_length_m),
    ];
    for (range, name, value) in checks {
        if let Some(value) = value {
            range.check(golf::path("model", name), name, value, value, &mut warnings);
        }
    }
    warnings
}

/// The model of an optional `model` object, with errors placed under `model`.
pub(crate) fn model_from(spec: Option<&ModelSpec>) -> Result<Model, ApiError> {
    match spec {
        Some(spec) => Model::try_from(spec).map_err(|e| e.within("model")),
        None => Ok(Model::paper()),
    }
}

/// The default model: its parameters and the derived inertial constants.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
#[schema(example = crate::schema::examples::model_defaults)]
pub struct ModelDefaults {
    /// `R2`, club length from the hands to the middle of the face, m.
    pub club_length_m: f64,
    /// `M2`, club mass, kg.
    pub club_mass_kg: f64,
    /// `⟨R2⟩`, distance from the hands to the club's centre of mass, m.
    pub club_cm_distance_m: f64,
    /// `I2,cm`, the club's moment of inertia about its centre of mass, kg m².
    pub club_inertia_cm_kg_m2: f64,
    /// `R1`, proximal arm length from the hub to the hands, m.
    pub arm_length_m: f64,
    /// `I1`, the proximal arm's moment of inertia about the hub, kg m².
    pub arm_inertia_kg_m2: f64,
    /// `Is`, face-squaring inertia (section IX.C extension), kg m².
    pub squaring_inertia_kg_m2: f64,
    /// `A = I1 + M2 R1²`, kg m².
    pub a_kg_m2: f64,
    /// `B = I2,cm + M2 ⟨R2⟩²`, the club's moment of inertia about the hands, kg m².
    pub b_kg_m2: f64,
    /// `C = M2 R1 ⟨R2⟩`, the coupling inertia of the two arms, kg m².
    pub c_kg_m2: f64,
}

impl From<&Model> for ModelDefaults {
    fn from(model: &Model) -> Self {
        let p = model.params();
        ModelDefaults {
            club_length_m: p.club_length_m,
            club_mass_kg: p.club_mass_kg,
            club_cm_distance_m: p.club_cm_distance_m,
            club_inertia_cm_kg_m2: p.club_inertia_cm_kg_m2,
            arm_length_m: p.arm_length_m,
            arm_inertia_kg_m2: p.arm_inertia_kg_m2,
            squaring_inertia_kg_m2: p.squaring_inertia_kg_m2,
            a_kg_m2: model.a_kg_m2(),
            b_kg_m2: model.b_kg_m2(),
            c_kg_m2: model.c_kg_m2(),
        }
    }
}
