//! The `swing` object, in golfers' units or SI, and its conversion to a solver [`Swing`].

use nearimpact_solver::{LinePosition, Parameter, SolverError, Swing, SwingParams};
use serde::Deserialize;
use utoipa::openapi::{RefOr, Schema};
use utoipa::ToSchema;

use crate::error::{ApiError, FieldError};
use crate::extract::Check;
use crate::schema::golf::{self, Warning};
use crate::schema::rules::Rule;
use crate::schema::{
    converted_message, describe, every_error, present, solver_error_with, with_groups, Bounds,
};

/// Metres per second in one mile per hour (exact: 1609.344 m / 3600 s).
pub const M_S_PER_MPH: f64 = 0.44704;
/// Metres in one inch (exact).
pub const M_PER_IN: f64 = 0.0254;

/// The swing at impact. Give the club-head speed in exactly one unit; give `δ` in at most one
/// unit and the position on the target line in at most one form. Two fields of one group are
/// an error. Omitted fields default to the paper's section VII case.
///
/// The bounds below are each value's own; whether the values fit together (a ball within the
/// accessible line of this model, arms not in line) only the model can say: a swing that
/// does not is answered 422 with the problem type `infeasible`.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"club_speed_mph": 100.0, "delta_m": 0.0784, "xi": 1.0, "y_frac": 0.5}))]
pub struct SwingSpec {
    /// `v`, club-head speed at impact, m/s, > 0. Exactly one of `club_speed_m_s` and
    /// `club_speed_mph` is required. Real golf: about 20–70 m/s (45–157 mph); a speed
    /// outside that is computed all the same, with a warning.
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 44.704, exclusive_minimum = 0)]
    pub club_speed_m_s: Option<f64>,
    /// `v`, club-head speed at impact, mph (1 mph = 0.44704 m/s exactly), > 0, instead of
    /// `club_speed_m_s`. Real golf: about 20–70 m/s (45–157 mph).
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 100.0, exclusive_minimum = 0)]
    pub club_speed_mph: Option<f64>,
    /// `δ`, how far inside full extension (`R1 + R2`) the target line lies, m, > 0 and less
    /// than `2 R1` (default: 0.0784, about 3.09 in). At most one of `delta_m`, `delta_in`.
    /// Real golf: about 0.01–0.2 m (0.4–8 in); the paper fits 2–5 in.
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 0.0784, exclusive_minimum = 0)]
    pub delta_m: Option<f64>,
    /// `δ` in inches (1 in = 0.0254 m exactly), > 0, instead of `delta_m`. Real golf: about
    /// 0.01–0.2 m (0.4–8 in).
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 3.0, exclusive_minimum = 0)]
    pub delta_in: Option<f64>,
    /// `ξ = R_c / x_L`, the head path's radius of curvature at impact in units of the
    /// hub-to-line distance; 1 is a circle about the hub; dimensionless, > 0 (default: 1).
    /// Real golf: about 0.5–2 (the paper's figures span 0.6–1.4).
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 1.0, exclusive_minimum = 0)]
    pub xi: Option<f64>,
    /// `y`, where the head meets the ball along the target line, m, from 0 (the start of the
    /// accessible line) to `y_max` (past it: `infeasible`). At most one of `y_m`, `y_in`,
    /// `y_frac`.
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 0.1686, minimum = 0)]
    pub y_m: Option<f64>,
    /// `y` in inches, ≥ 0, instead of `y_m`.
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 6.64, minimum = 0)]
    pub y_in: Option<f64>,
    /// `y / y_max`, dimensionless, from 0 to 1 (default: 0.5), instead of `y_m`.
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 0.5, minimum = 0, maximum = 1)]
    pub y_frac: Option<f64>,
}

/// The rules between the fields of [`SwingSpec`]: its three unit groups.
pub(crate) const SWING_RULES: &[Rule] = &[
    Rule::ExactlyOne(&["club_speed_m_s", "club_speed_mph"]),
    Rule::AtMostOne(&["delta_m", "delta_in"]),
    Rule::AtMostOne(&["y_m", "y_in", "y_frac"]),
];

/// A swing of a batch: the fields of [`SwingSpec`], with their types but none of its rules.
/// The server checks each swing of a batch on its own and answers one that breaks a rule (or
/// is infeasible) with an error entry in `results`, so that one bad shot does not sink the
/// batch; only a wrong type or an unknown field refuses the whole request.
#[derive(Debug, Clone, Copy)]
pub struct BatchSwing;

impl ToSchema for BatchSwing {}

impl utoipa::PartialSchema for BatchSwing {
    fn schema() -> RefOr<Schema> {
        let mut schema = SwingSpec::schema();
        if let RefOr::T(Schema::Object(object)) = &mut schema {
            object.description = Some(
                "A swing of a batch: the fields of `SwingSpec`, but each swing is checked on its \
                 own. One that breaks a rule of `SwingSpec` (two fields of one unit group, no \
                 speed, a value out of its bounds) or that is infeasible gets an error entry in \
                 `results` instead of failing the batch; only a wrong type or an unknown field \
                 refuses the whole request."
                    .to_string(),
            );
            for property in object.properties.values_mut() {
                if let RefOr::T(Schema::Object(field)) = property {
                    field.minimum = None;
                    field.maximum = None;
                    field.exclusive_minimum = None;
                    field.exclusive_maximum = None;
                }
            }
        }
        schema
    }
}

/// A validated swing, with the names the request used for its inputs, so that errors the
/// solver reports later (`y_m` off the line, `delta_m` too large) name the field the client
/// actually sent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwingInput {
    /// The solver's swing.
    pub swing: Swing,
    names: SwingNames,
}

/// Which unit of each group the request used, and the values as it sent them: messages say
/// the value as sent, then its conversion; the document's bounds are on the values sent, and
/// a positive value so small that it is 0 once converted to SI is beyond double precision
/// (`infeasible`), not out of bounds.
#[derive(Debug, Clone, Copy, PartialEq)]
struct SwingNames {
    speed: &'static str,
    delta: &'static str,
    position: &'static str,
    speed_sent: f64,
    delta_sent: f64,
    position_sent: f64,
}

impl SwingSpec {
    /// The swing of a query string such as `club_speed_mph=100&xi=1&y_frac=0.5`, read
    /// directly when it is that simple: every parameter one of the swing's, named once, with a
    /// value that needs no decoding. `None` for anything else (an unknown or repeated
    /// parameter, a `%` or `+` to decode, a value that is not a number), which the general
    /// parser reads, or names in its error. A test holds the two to the same result.
    pub(crate) fn from_simple_query(query: &str) -> Option<SwingSpec> {
        let mut spec = SwingSpec::default();
        if query.is_empty() {
            return Some(spec);
        }
        for pair in query.split('&') {
            let (name, value) = pair.split_once('=')?;
            if value.bytes().any(|b| b == b'%' || b == b'+') {
                return None;
            }
            let slot = match name {
                "club_speed_m_s" => &mut spec.club_speed_m_s,
                "club_speed_mph" => &mut spec.club_speed_mph,
                "delta_m" => &mut spec.delta_m,
                "delta_in" => &mut spec.delta_in,
                "xi" => &mut spec.xi,
                "y_m" => &mut spec.y_m,
                "y_in" => &mut spec.y_in,
                "y_frac" => &mut spec.y_frac,
                _ => return None,
            };
            if slot.is_some() {
                return None;
            }
            *slot = Some(value.parse().ok()?);
        }
        Some(spec)
    }
}

/// A query string's swing (`GET /couples`): its fields are named bare.
impl Check for SwingSpec {
    type Checked = SwingInput;

    fn check(self) -> Result<SwingInput, ApiError> {
        SwingInput::try_from(&self)
    }
}

impl SwingInput {
    /// The request's name for the solver's `parameter`, if it is a swing field.
    pub fn name_of(&self, parameter: Parameter) -> Option<&'static str> {
        self.names.name_of(parameter)
    }

    /// A solver error about this swing as an [`ApiError`], its field path relative to the
    /// swing (the caller places it under `swing` or `swings[i]`). Errors about other inputs
    /// keep the solver's name.
    pub fn error(&self, err: &SolverError) -> ApiError {
        self.names.error(err)
    }

    /// The inputs of this swing far outside golf (speed, `δ`, `ξ`), named under `prefix`
    /// (`swing`, `swings[3]`, or empty for a query string) as the request sent them.
    pub fn warnings(&self, prefix: &str) -> Vec<Warning> {
        let p = self.swing.params();
        let n = &self.names;
        let mut warnings = Vec::new();
        let checks = [
            (golf::CLUB_SPEED, n.speed, n.speed_sent, p.club_speed_m_s),
            (golf::DELTA, n.delta, n.delta_sent, p.delta_m),
            (golf::XI, "xi", p.xi, p.xi),
        ];
        for (range, name, sent, si) in checks {
            range.check(golf::path(prefix, name), name, sent, si, &mut warnings);
        }
        warnings
    }
}

impl SwingNames {
    /// The field of the swing that gives the solver's `parameter`, as the request named it
    /// (`club_speed_mph` for a speed sent in mph).
    fn name_of(&self, parameter: Parameter) -> Option<&'static str> {
        use Parameter as P;
        match parameter {
            P::ClubSpeed => Some(self.speed),
            P::Delta => Some(self.delta),
            P::LinePosition | P::LineFraction => Some(self.position),
            P::Xi => Some("xi"),
            _ => None,
        }
    }

    /// The value the request sent for the solver's field `solver_field`, when the solver saw
    /// it converted.
    fn sent(&self, parameter: Parameter) -> Option<f64> {
        use Parameter as P;
        let sent = match parameter {
            P::ClubSpeed => self.speed_sent,
            P::Delta => self.delta_sent,
            P::LinePosition | P::LineFraction => self.position_sent,
            _ => return None,
        };
        (self.name_of(parameter) != Some(parameter.name())).then_some(sent)
    }

    /// The bounds the document states for the field that gave `parameter`, as sent.
    fn bounds(&self, parameter: Parameter) -> Bounds {
        self.name_of(parameter)
            .map_or_else(Bounds::default, |name| {
                Bounds::of::<SwingSpec>(name, SWING_RULES)
            })
    }

    /// Whether `err` is about one value alone (out of its own bounds), not about values
    /// together.
    fn alone(&self, err: &SolverError) -> bool {
        let parameter = err.parameter();
        !crate::schema::is_infeasible(err, self.sent(parameter), self.bounds(parameter))
    }

    fn error(&self, err: &SolverError) -> ApiError {
        let parameter = err.parameter();
        match (self.name_of(parameter), self.sent(parameter)) {
            (Some(name), Some(sent)) => {
                let message = converted_message(err, name, sent);
                solver_error_with(err, name, message, Some(sent), self.bounds(parameter))
            }
            (Some(name), None) => {
                solver_error_with(err, name, describe(err), None, self.bounds(parameter))
            }
            (None, _) => {
                let bounds = Bounds::default();
                solver_error_with(err, parameter.name(), describe(err), None, bounds)
            }
        }
    }
}

/// The one value given of a unit group: its field name, the value as sent, and the value
/// converted to SI by `scale`. When more than one is given, every field of the group is
/// named in `errors` and the first is still answered, so that the swing's other values are
/// checked too.
pub(crate) fn one_of(
    group: &[(&'static str, Option<f64>, f64)],
    errors: &mut Vec<FieldError>,
) -> Option<(&'static str, f64, f64)> {
    let given: Vec<_> = group.iter().filter(|(_, v, _)| v.is_some()).collect();
    if given.len() > 1 {
        let names: Vec<_> = given
            .iter()
            .map(|(name, _, _)| format!("`{name}`"))
            .collect();
        let names = names.join(", ");
        for (name, _, _) in &given {
            errors.push(FieldError::new(
                *name,
                format!("give only one of {names}: they are the same quantity in other units"),
            ));
        }
    }
    given
        .first()
        .and_then(|(name, value, scale)| value.map(|v| (*name, v, convert(v, *scale))))
}

/// `sent` × `scale`, keeping a negative value negative where the product underflows to −0
/// (`y_in = -5e-324`), so that the bound the value breaks as sent is broken after conversion.
fn convert(sent: f64, scale: f64) -> f64 {
    let si = sent * scale;
    if sent < 0.0 && si == 0.0 {
        -f64::from_bits(1)
    } else {
        si
    }
}

/// The swing's fields the solver names in its errors, back to their defaults, for
/// [`every_error`].
fn reset_swing(params: &mut SwingParams, parameter: Parameter) -> bool {
    use Parameter as P;
    let defaults = SwingParams::default();
    match parameter {
        P::ClubSpeed => params.club_speed_m_s = defaults.club_speed_m_s,
        P::Delta => params.delta_m = defaults.delta_m,
        P::Xi => params.xi = defaults.xi,
        P::LinePosition | P::LineFraction => params.position = defaults.position,
        _ => return false,
    }
    true
}

impl TryFrom<&SwingSpec> for SwingInput {
    type Error = ApiError;

    /// Converts golfers' units to SI, fills in the defaults and validates (field paths
    /// relative to the swing object), reporting every offending field.
    fn try_from(spec: &SwingSpec) -> Result<SwingInput, ApiError> {
        let defaults = SwingParams::default();
        let mut errors = Vec::new();
        let speed = one_of(
            &[
                ("club_speed_m_s", spec.club_speed_m_s, 1.0),
                ("club_speed_mph", spec.club_speed_mph, M_S_PER_MPH),
            ],
            &mut errors,
        );
        let delta = one_of(
            &[
                ("delta_m", spec.delta_m, 1.0),
                ("delta_in", spec.delta_in, M_PER_IN),
            ],
            &mut errors,
        );
        let position = one_of(
            &[
                ("y_m", spec.y_m, 1.0),
                ("y_in", spec.y_in, M_PER_IN),
                ("y_frac", spec.y_frac, 1.0),
            ],
            &mut errors,
        );
        if speed.is_none() {
            errors.push(FieldError::new(
                "club_speed_m_s",
                "required: give the club-head speed as `club_speed_m_s` or `club_speed_mph`",
            ));
        }
        // Without a speed, the paper's stands in, so that the other values are checked.
        let (speed_name, speed_sent, club_speed_m_s) = speed.unwrap_or((
            "club_speed_m_s",
            defaults.club_speed_m_s,
            defaults.club_speed_m_s,
        ));
        let (delta_name, delta_sent, delta_m) =
            delta.unwrap_or(("delta_m", defaults.delta_m, defaults.delta_m));
        let (position_name, position_sent, position) = match position {
            Some(("y_frac", f, _)) => ("y_frac", f, LinePosition::Fraction(f)),
            Some((name, sent, y)) => (name, sent, LinePosition::Metres(y)),
            None => ("y_frac", 0.5, defaults.position),
        };
        let names = SwingNames {
            speed: speed_name,
            delta: delta_name,
            position: position_name,
            speed_sent,
            delta_sent,
            position_sent,
        };
        let params = SwingParams {
            club_speed_m_s,
            delta_m,
            xi: spec.xi.unwrap_or(defaults.xi),
            position,
        };
        let checked = every_error(
            params,
            Swing::new,
            reset_swing,
            |err| names.alone(err),
            |err| names.error(err),
        );
        with_groups(errors, checked).map(|swing| SwingInput { swing, names })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use proptest::strategy::ValueTree;

    /// A parameter of a query string: the swing's names and others, values of every kind.
    fn any_pair() -> impl Strategy<Value = String> {
        let name = prop_oneof![
            Just("club_speed_m_s"),
            Just("club_speed_mph"),
            Just("delta_m"),
            Just("delta_in"),
            Just("xi"),
            Just("y_m"),
            Just("y_in"),
            Just("y_frac"),
            Just("figure"),
            Just("x%69"),
            Just(""),
        ];
        let value = prop_oneof![
            any::<f64>().prop_map(|v| v.to_string()),
            (-1e3..1e3_f64).prop_map(|v| format!("{v:e}")),
            Just("NaN".to_string()),
            Just("-inf".to_string()),
            Just("1%2E5".to_string()),
            Just("+1".to_string()),
            Just(" 1".to_string()),
            Just(String::new()),
            "[0-9.eE+-]{1,6}",
        ];
        (name, value, any::<bool>()).prop_map(|(name, value, with_equals)| {
            if with_equals {
                format!("{name}={value}")
            } else {
                name.to_string()
            }
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4000))]

        #[test]
        fn the_simple_reading_agrees_with_the_general_parser(
            pairs in prop::collection::vec(any_pair(), 0..6),
            separator in prop_oneof![Just("&"), Just("&&")],
        ) {
            let query = pairs.join(separator);
            let general = crate::extract::from_query_str::<SwingSpec>(&query);
            if let Some(simple) = SwingSpec::from_simple_query(&query) {
                // Compared through `Debug`, which tells every f64 apart but NaNs, as equality
                // does not.
                let general = general.map_err(|e| e.problem().detail);
                prop_assert_eq!(
                    format!("{:?}", Ok::<_, String>(simple)),
                    format!("{general:?}"),
                    "{}", query
                );
            }
        }
    }

    #[test]
    fn the_comparison_sees_many_queries_read_directly() {
        // The property above only compares queries the direct reading takes: make sure
        // they are not rare among those generated.
        let mut runner = proptest::test_runner::TestRunner::deterministic();
        let strategy = prop::collection::vec(any_pair(), 0..6);
        let simple = (0..1000)
            .filter(|_| {
                let pairs = strategy.new_tree(&mut runner).unwrap().current();
                SwingSpec::from_simple_query(&pairs.join("&")).is_some()
            })
            .count();
        assert!(simple >= 100, "{simple} of 1000");
    }

    #[test]
    fn the_usual_queries_are_read_directly() {
        let spec = SwingSpec::from_simple_query("club_speed_mph=100&xi=1&y_frac=0.5").unwrap();
        assert_eq!(spec.club_speed_mph, Some(100.0));
        assert_eq!(spec.xi, Some(1.0));
        assert_eq!(spec.y_frac, Some(0.5));
        assert_eq!(spec.delta_m, None);
        for other in [
            "xi=1&xi=2",
            "xi=1&nope=2",
            "xi=%31",
            "xi=",
            "xi",
            "xi=1&&y_m=0",
        ] {
            assert_eq!(SwingSpec::from_simple_query(other), None, "{other}");
        }
    }
}
