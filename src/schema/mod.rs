//! The request and response types shared by several routes: the `model` and `swing` objects
//! clients send and the `ImpactState` record they get back.
//!
//! Requests are parsed, not validated: each `*Spec` converts with `TryFrom` into the solver's
//! validated type, and the solver's constructors are the one place the physics' rules live.

pub(crate) mod examples;
pub mod golf;
pub mod impact;
pub mod model;
pub(crate) mod rules;
pub mod swing;

use nearimpact_solver::{Parameter, SolverError};
use serde::{Deserialize, Deserializer};

use crate::error::{readable, readable_numbers, ApiError, FieldError};

/// `deserialize_with` for an optional field of a request, with `#[serde(default)]`: absent is
/// `None`, a value is `Some`, and `null` is refused as a value of the wrong type. The document
/// types optional fields as absent-or-a-value, so that generated clients do not offer `null`
/// (it would mean nothing the default does not).
pub(crate) fn present<'de, D, T>(deserializer: D) -> Result<Option<T>, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    T::deserialize(deserializer).map(Some)
}

/// `deserialize_with` for a list of numbers, refusing anything else as not `a list of
/// numbers` (serde's own says `a sequence`).
pub(crate) fn numbers<'de, D>(deserializer: D) -> Result<Vec<f64>, D::Error>
where
    D: Deserializer<'de>,
{
    struct Numbers;

    impl<'de> serde::de::Visitor<'de> for Numbers {
        type Value = Vec<f64>;

        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a list of numbers")
        }

        fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<f64>, A::Error> {
            // Not the size the client claims: a hint of a few numbers' worth at most.
            let mut values = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(1024));
            while let Some(value) = seq.next_element()? {
                values.push(value);
            }
            Ok(values)
        }
    }

    deserializer.deserialize_seq(Numbers)
}

/// [`numbers`] for an optional field, as [`present`]: absent is `None`, `null` refused.
pub(crate) fn optional_numbers<'de, D>(deserializer: D) -> Result<Option<Vec<f64>>, D::Error>
where
    D: Deserializer<'de>,
{
    numbers(deserializer).map(Some)
}

/// [`whole_number`] for a field that is required, but whose absence is reported with the
/// request's other errors rather than alone: absent is `None`, `null` refused.
pub(crate) fn optional_whole_number<'de, D>(deserializer: D) -> Result<Option<usize>, D::Error>
where
    D: Deserializer<'de>,
{
    whole_number(deserializer).map(Some)
}

/// The value of a field the document requires, which serde reads as optional so that a
/// request missing several reports them all: `required: give ...` naming `field` otherwise.
///
/// # Errors
/// [`ApiError::InvalidInput`] naming `field` when `value` is `None`.
pub(crate) fn required<T>(value: Option<T>, field: &str, what: &str) -> Result<T, ApiError> {
    value.ok_or_else(|| ApiError::invalid(field, format!("required: give {what}")))
}

/// A solver error about the input at `field` (already in the request's naming), whose
/// document states `bounds` for it: `infeasible` when the input is within them,
/// so that only its combination with others rules it out; `invalid-input` otherwise.
pub(crate) fn solver_error(
    err: &SolverError,
    field: impl Into<String>,
    bounds: Bounds,
) -> ApiError {
    solver_error_with(err, field, describe(err), None, bounds)
}

/// As [`solver_error`], with `message` in place of the solver's; `sent` is the value as the
/// request gave it, when the solver saw it converted to SI (the document's bounds are on the
/// value sent).
pub(crate) fn solver_error_with(
    err: &SolverError,
    field: impl Into<String>,
    message: String,
    sent: Option<f64>,
    bounds: Bounds,
) -> ApiError {
    if is_infeasible(err, sent, bounds) {
        ApiError::infeasible(field, message)
    } else {
        ApiError::invalid(field, message)
    }
}

/// A solver error's message, its numbers written readably ([`readable`]: 1e200, not 201
/// digits).
pub(crate) fn describe(err: &SolverError) -> String {
    described_as(err, err.parameter().name())
}

/// [`describe`], with the value's name as the request has it (`xi[2]` for the solver's `xi`).
pub(crate) fn described_as(err: &SolverError, name: &str) -> String {
    match err {
        SolverError::InvalidParameter { value, reason, .. } => {
            format!(
                "{name} = {}: {}",
                readable(*value),
                readable_numbers(reason)
            )
        }
        other => readable_numbers(&other.to_string()),
    }
}

/// A required value of a request, or, when it is missing, a stand-in after naming it in
/// `missing` (`required: give {what} as `{name}``), so that the request's other values are
/// checked too.
pub(crate) fn or_stand_in(
    value: Option<f64>,
    name: &str,
    what: &str,
    stand_in: f64,
    missing: &mut Vec<FieldError>,
) -> f64 {
    value.unwrap_or_else(|| {
        missing.push(FieldError::new(
            name,
            format!("required: give {what} as `{name}`"),
        ));
        stand_in
    })
}

/// A solver error about a value the request sent as `name` = `sent`, which the solver saw
/// converted to SI: the value as sent, then the conversion
/// (`delta_in = -1: must be greater than 0 (delta_m = -0.0254 after conversion)`).
pub(crate) fn converted_message(err: &SolverError, name: &str, sent: f64) -> String {
    match err {
        SolverError::InvalidParameter {
            parameter,
            value,
            reason,
        } => format!(
            "{name} = {}: {} ({parameter} = {} after conversion)",
            readable(sent),
            readable_numbers(reason),
            readable(*value)
        ),
        other => format!("{name} = {}: {}", readable(sent), describe(other)),
    }
}

/// Every error a constructor that stops at its first finds in `params`, as the solver's do,
/// each as the request words it (`to_api`): after each error, the offending field takes its
/// default (`reset`, `false` for a field it has none for) and the constructor runs again.
/// After the first, only errors about a value alone (`alone`) are kept, and the search ends at
/// one about values together: its values may include a default that stood in.
///
/// # Errors
/// Every error found, as one ([`ApiError::and`]), the first first.
pub(crate) fn every_error<P: Copy, T>(
    mut params: P,
    build: impl Fn(P) -> Result<T, SolverError>,
    reset: impl Fn(&mut P, Parameter) -> bool,
    alone: impl Fn(&SolverError) -> bool,
    to_api: impl Fn(&SolverError) -> ApiError,
) -> Result<T, ApiError> {
    let first = match build(params) {
        Ok(value) => return Ok(value),
        Err(err) => err,
    };
    let mut seen = vec![first.parameter()];
    let mut error = to_api(&first);
    let mut more = reset(&mut params, first.parameter());
    while more {
        match build(params) {
            Err(err) if !seen.contains(&err.parameter()) && alone(&err) => {
                seen.push(err.parameter());
                error = error.and(to_api(&err));
                more = reset(&mut params, err.parameter());
            }
            _ => break,
        }
    }
    Err(error)
}

/// A checked value, or the errors of its unit groups (two fields of one group, a missing
/// speed: `groups`) and of its values, which are checked with a value of each group standing
/// in (the first given, or the default), and whose errors at a group's fields are already
/// named there.
///
/// # Errors
/// `groups`' and `checked`'s.
pub(crate) fn with_groups<T>(
    groups: Vec<FieldError>,
    checked: Result<T, ApiError>,
) -> Result<T, ApiError> {
    match (
        (!groups.is_empty()).then_some(ApiError::InvalidInput { errors: groups }),
        checked,
    ) {
        (None, checked) => checked,
        (Some(groups), Ok(_)) => Err(groups),
        (Some(groups), Err(values)) => Err(groups.and_beyond(values)),
    }
}

/// `deserialize_with` for a count: a JSON number that is a whole number, `81` or `81.0`, as
/// JSON Schema's `integer` is (serde's `usize` takes only the first).
pub(crate) fn whole_number<'de, D>(deserializer: D) -> Result<usize, D::Error>
where
    D: Deserializer<'de>,
{
    struct WholeNumber;

    impl serde::de::Visitor<'_> for WholeNumber {
        type Value = usize;

        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a whole number, 0 or more")
        }

        fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<usize, E> {
            usize::try_from(v)
                .map_err(|_| E::invalid_value(serde::de::Unexpected::Unsigned(v), &self))
        }

        fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<usize, E> {
            usize::try_from(v)
                .map_err(|_| E::invalid_value(serde::de::Unexpected::Signed(v), &self))
        }

        fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<usize, E> {
            // Exact below 2^53; larger counts are far over every limit anyway.
            const EXACT: f64 = 9_007_199_254_740_992.0;
            if v.fract() == 0.0 && (0.0..EXACT).contains(&v) {
                Ok(v as usize)
            } else {
                Err(E::invalid_value(serde::de::Unexpected::Float(v), &self))
            }
        }
    }

    deserializer.deserialize_any(WholeNumber)
}

/// Whether a solver error is about inputs that are each within the bounds the OpenAPI
/// document states for them alone (`bounds`, of the value the request sent), so that only
/// their combination with other inputs, or the model, rules them out: such a request is
/// `infeasible`, not invalid. (Limits are neither: their errors are `limit-exceeded`.) `sent`
/// is the value as the request gave it, when the solver saw it converted to SI: a positive
/// speed in mph so small that it is 0 in m/s keeps the document's bound and is beyond double
/// precision.
pub(crate) fn is_infeasible(err: &SolverError, sent: Option<f64>, bounds: Bounds) -> bool {
    match err {
        SolverError::InvalidParameter { value, .. } => bounds.admit(sent.unwrap_or(*value)),
        SolverError::LimitExceeded { .. } => false,
        SolverError::RangeReversed { .. }
        | SolverError::SingleStep { .. }
        | SolverError::OffTargetLine { .. }
        | SolverError::Singular { .. }
        | SolverError::Overflow { .. }
        | SolverError::NoFeasibleCell { .. }
        | SolverError::Integration { .. }
        | SolverError::NotConverged { .. } => true,
    }
}

/// The bounds the OpenAPI document states for one number of a request, read from the schema
/// its type derives (`#[schema(exclusive_minimum = 0)]`, a custom schema's `minimum`) and the
/// rules added to it ([`rules::Rule::NotZero`]): stated once, there, and read by the checks
/// that tell a value out of them (`invalid-input`) from one within them that the model rules
/// out (`infeasible`). None stated: any finite number.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Bounds {
    minimum: Option<f64>,
    exclusive_minimum: Option<f64>,
    maximum: Option<f64>,
    exclusive_maximum: Option<f64>,
    not_zero: bool,
}

impl Bounds {
    /// The bounds of `T`'s property at `path` (`min`; `couples.k_theta_n_m` through nested
    /// objects; an array's items), with `rules` (only [`rules::Rule::NotZero`] bounds a value).
    /// A property behind a `$ref` states none here.
    pub(crate) fn of<T: utoipa::PartialSchema + 'static>(
        path: &str,
        rules: &[rules::Rule],
    ) -> Bounds {
        use std::collections::HashMap;
        use std::sync::{LazyLock, Mutex};
        type Key = (std::any::TypeId, String);
        static READ: LazyLock<Mutex<HashMap<Key, Bounds>>> = LazyLock::new(Mutex::default);
        let key = (std::any::TypeId::of::<T>(), path.to_string());
        if let Some(bounds) = READ.lock().ok().and_then(|read| read.get(&key).copied()) {
            return bounds;
        }
        let schema = serde_json::to_value(T::schema()).unwrap_or_default();
        let node = path
            .split('.')
            .try_fold(&schema, |node, name| node.get("properties")?.get(name))
            .map(|node| node.get("items").unwrap_or(node));
        let number = |key: &str| {
            node.and_then(|n| n.get(key))
                .and_then(serde_json::Value::as_f64)
        };
        let bounds = Bounds {
            minimum: number("minimum"),
            exclusive_minimum: number("exclusiveMinimum"),
            maximum: number("maximum"),
            exclusive_maximum: number("exclusiveMaximum"),
            not_zero: rules
                .iter()
                .any(|r| matches!(r, rules::Rule::NotZero(field) if *field == path)),
        };
        if let Ok(mut read) = READ.lock() {
            read.insert(key, bounds);
        }
        bounds
    }

    /// Whether `value` is within the bounds.
    fn admit(self, value: f64) -> bool {
        value.is_finite()
            && self.minimum.is_none_or(|m| value >= m)
            && self.exclusive_minimum.is_none_or(|m| value > m)
            && self.maximum.is_none_or(|m| value <= m)
            && self.exclusive_maximum.is_none_or(|m| value < m)
            && !(self.not_zero && value == 0.0)
    }
}

/// Defines a response record that mirrors one of the solver's: a struct of numbers (each
/// with its doc, which the OpenAPI document shows) and then other fields, written once; from
/// the same list, its conversion from the solver's record and `numbers()`, every number by its
/// JSON name in the record's order, and `non_finite_field()`.
macro_rules! solver_record {
    (
        $(#[$meta:meta])*
        pub struct $name:ident from $source:path {
            $( $(#[doc = $doc:expr])* $field:ident, )+
        }
        $( $(#[doc = $other_doc:expr])* $other:ident: $other_ty:ty, )*
    ) => {
        $(#[$meta])*
        pub struct $name {
            $( $(#[doc = $doc])* pub $field: f64, )+
            $( $(#[doc = $other_doc])* pub $other: $other_ty, )*
        }

        impl From<&$source> for $name {
            fn from(s: &$source) -> Self {
                $name {
                    $( $field: s.$field, )+
                    $( $other: s.$other, )*
                }
            }
        }

        impl $name {
            /// The JSON names of every field, in the record's order: a CSV table's header.
            #[allow(dead_code)] // only the records that can make an empty table need it
            pub(crate) const FIELD_NAMES: [&'static str;
                [$(stringify!($field)),+ $(, stringify!($other))*].len()] =
                [$(stringify!($field)),+ $(, stringify!($other))*];

            /// The JSON names of the numbers, in the record's order.
            pub(crate) const NUMBER_NAMES: [&'static str; [$(stringify!($field)),+].len()] =
                [$(stringify!($field)),+];

            /// The numbers, in the order of `NUMBER_NAMES`.
            pub(crate) fn number_values(&self) -> [f64; Self::NUMBER_NAMES.len()] {
                [$(self.$field),+]
            }

            /// Every number by its JSON name, in the record's order.
            pub(crate) fn numbers(&self) -> [(&'static str, f64); Self::NUMBER_NAMES.len()] {
                let values = self.number_values();
                std::array::from_fn(|i| (Self::NUMBER_NAMES[i], values[i]))
            }

            /// The first number that is not finite. Valid inputs of absurd size (a club
            /// 10¹⁵⁰ m long) overflow `f64`; the service answers those with an error, never
            /// with a `null` where a number belongs.
            pub(crate) fn non_finite_field(&self) -> Option<&'static str> {
                $crate::schema::impact::first_non_finite(self.numbers())
            }
        }
    };
}
pub(crate) use solver_record;

pub use impact::ImpactState;
pub use model::{ModelDefaults, ModelSpec};
pub use swing::{BatchSwing, SwingInput, SwingSpec, M_PER_IN, M_S_PER_MPH};
