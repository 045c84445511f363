//! A JSON object must be sent as an object.
//!
//! serde's derived `Deserialize` for a struct accepts a JSON array as well as an object, taking
//! the array's items as the fields in declaration order: `"couples": [null, -40.0]` would be
//! read as `{"k_theta_n_m": null, "k_alpha_n_m": -40.0}`. The OpenAPI document says each of
//! these is an object, clients in other languages build them as objects, and a positional
//! array is almost always a mistake (a list sent where one item was meant), so it must be
//! rejected like any other value of the wrong type.
//!
//! [`Object`] reads a struct from a JSON object only, and answers anything else as a value
//! of the wrong type, expecting the object in words ("an object with `k_theta_n_m`,
//! `k_alpha_n_m` or both", [`object_words`]), which the extractor reports as a 422 naming the
//! field. The extractor reads each request
//! through it; a struct nested in a request says so on its field, with [`object`],
//! [`optional`] or [`optional_list`] as `deserialize_with` (a test sends an array in the place
//! of every object the OpenAPI document describes).
//!
//! [`count_objects`] bounds the memory a body can take to parse, before it is parsed.

use std::fmt;
use std::marker::PhantomData;

use serde::de::value::MapAccessDeserializer;
use serde::de::{Deserialize, Deserializer, MapAccess, SeqAccess, Visitor};

/// A `T` read from a map only.
///
/// # Example
/// ```
/// use nearimpact::strict::Object;
/// #[derive(Debug, serde::Deserialize)]
/// struct Point { x: f64, y: f64 }
/// assert!(serde_json::from_str::<Object<Point>>("[1.0, 2.0]").is_err());
/// let Object(named) = serde_json::from_str::<Object<Point>>(r#"{"x": 1.0, "y": 2.0}"#).unwrap();
/// assert_eq!((named.x, named.y), (1.0, 2.0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Object<T>(pub T);

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Object<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer
            .deserialize_map(ObjectVisitor(PhantomData))
            .map(Object)
    }
}

struct ObjectVisitor<T>(PhantomData<T>);

impl<'de, T: Deserialize<'de>> Visitor<'de> for ObjectVisitor<T> {
    type Value = T;

    /// What the object holds, in words ([`object_words`]).
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = std::any::type_name::<T>();
        f.write_str(object_words(name.rsplit("::").next().unwrap_or(name)))
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<T, A::Error> {
        T::deserialize(MapAccessDeserializer::new(map))
    }
}

/// For `#[serde(deserialize_with = "...")]` on a struct field: the struct from an object only.
///
/// # Errors
/// The deserializer's, for anything but an object of the struct's fields.
pub fn object<'de, D: Deserializer<'de>, T: Deserialize<'de>>(d: D) -> Result<T, D::Error> {
    Object::deserialize(d).map(|Object(value)| value)
}

/// As [`object`], for an optional struct (with `#[serde(default)]`): absent is `None`, an
/// object is `Some`, and `null` is refused like any other value of the wrong type (the
/// document types optional fields as absent-or-a-value, so that generated clients do not offer
/// `null`, which would mean nothing the default does not).
///
/// # Errors
/// As [`object`].
pub fn optional<'de, D, T>(d: D) -> Result<Option<T>, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    object(d).map(Some)
}

/// As [`optional`], for an optional list of structs: absent, or an array of objects. Anything
/// else is refused as not "a list, each item" of the struct's [`object_words`].
///
/// # Errors
/// As [`object`].
pub fn optional_list<'de, D, T>(d: D) -> Result<Option<Vec<T>>, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    d.deserialize_seq(ListVisitor(PhantomData)).map(Some)
}

struct ListVisitor<T>(PhantomData<T>);

impl<'de, T: Deserialize<'de>> Visitor<'de> for ListVisitor<T> {
    type Value = Vec<T>;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a list, each item ")?;
        ObjectVisitor::<T>(PhantomData).expecting(f)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<T>, A::Error> {
        // Not the size the client claims: a hint of a few objects' worth at most.
        let mut items = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(64));
        while let Some(Object(item)) = seq.next_element::<Object<T>>()? {
            items.push(item);
        }
        Ok(items)
    }
}

/// What each object of a request holds, by its type's name, as an error says the value must
/// be: "an object with …".
const OBJECTS: &[(&str, &str)] = &[
    (
        "SwingSpec",
        "an object with the swing's fields (`club_speed_mph` or `club_speed_m_s`, `delta_m` or \
         `delta_in`, `xi`, `y_frac`, `y_m` or `y_in`)",
    ),
    (
        "SweepSwingSpec",
        "an object with the sweep's speed and δ (`club_speed_mph` or `club_speed_m_s`, \
         `delta_m` or `delta_in`)",
    ),
    (
        "ModelSpec",
        "an object with the model's parameters (`club_length_m`, `club_mass_kg`, …)",
    ),
    (
        "ClubSpec",
        "an object with `tolerance_m` or `rigid`, such as {\"tolerance_m\": 0.02} or \
         {\"rigid\": true}",
    ),
    (
        "MeasuredSpec",
        "an object with what was measured (`force_n`, `moment_of_force_n_m`, `k_alpha_n_m`, \
         and `club_speed_mph` or `club_speed_m_s`)",
    ),
    (
        "FitSearchSpec",
        "an object with the box to search (`delta_in` or `delta_m`, `xi`, `y_frac`)",
    ),
    (
        "RangeSpec",
        "an object with `min`, `max` and `steps`, such as {\"min\": 0, \"max\": 1, \"steps\": 101}",
    ),
    (
        "SweepMark",
        "an object with the marked swing's `xi` and `y_frac`",
    ),
    (
        "CouplesOverride",
        "an object with `k_theta_n_m`, `k_alpha_n_m` or both",
    ),
    (
        "CouplesRequest",
        "an object with `swing` (one swing) or `swings` (a list), and optionally `model`",
    ),
    (
        "SweepRequest",
        "an object with `swing` and `xi`, and optionally `y_frac`, `model` and `mark`",
    ),
    (
        "SimulateRequest",
        "an object with `swing`, and optionally `t_start_s`, `t_end_s`, `sample_interval_s`, \
         `couples` and `model`",
    ),
    (
        "Uncertainty",
        "an object with one standard error of each value (`force_n`, `moment_of_force_n_m`, \
         `k_alpha_n_m`, `club_torque_n_m`, `club_speed_m_s`)",
    ),
    (
        "MotionSpec",
        "an object with the recording (`t_s` or `frame_rate_hz`, `hands_m`, `head_m`, and \
         optionally `hub_m`)",
    ),
    (
        "MarkersSpec",
        "an object with the C3D labels of each role (`hands`, `head`, and optionally `hub`)",
    ),
    (
        "InverseRequest",
        "an object with `motion`, and optionally `model`, `filter`, `impact_estimator`, \
         `impact_t_s` and `gravity_m_s2`",
    ),
    (
        "FileRequest",
        "an object with the options of the file (`markers`, `units`, `frame_rate_hz`, `model`, \
         `filter`, `impact_estimator`, `impact_t_s`, `gravity_m_s2`)",
    ),
    (
        "FitRequest",
        "an object with `measured`, and optionally `search`, `model`, `refine`, \
         `realizable_only` and `include_grid`",
    ),
];

/// What an object of the request type `name` holds, in words (`an object` for a type the
/// table does not know).
pub(crate) fn object_words(name: &str) -> &'static str {
    OBJECTS
        .iter()
        .find(|(rust, _)| *rust == name)
        .map_or("an object", |(_, words)| words)
}

/// How many more JSON objects than `max_batch` a body may hold: the objects around the batch
/// (the request, its `model`, a `search` and its ranges).
pub const OBJECTS_BEYOND_BATCH: usize = 64;

/// The number of JSON objects in `json` (each `{` outside a string), or `None` as soon as
/// there are more than `max`.
///
/// A request's objects are where its memory goes: `{}` is 2 bytes of body and a swing of 128
/// bytes once parsed, so an 8 MiB body of empty swings would take some 400 MB to parse before
/// any limit on the batch could be checked. Counting first keeps a body's parsed size within
/// a small multiple of the largest batch allowed. The count needs no parsing: a body that is
/// not JSON at all is left for the parser to report.
///
/// # Example
/// ```
/// use nearimpact::strict::count_objects;
/// assert_eq!(count_objects(br#"{"a": [{}, {"b": "{not one}"}]}"#, 10), Some(3));
/// assert_eq!(count_objects(b"[{}, {}, {}]", 2), None);
/// ```
pub fn count_objects(json: &[u8], max: usize) -> Option<usize> {
    let mut objects = 0usize;
    let mut in_string = false;
    let mut escaped = false;
    for &byte in json {
        if in_string {
            match (escaped, byte) {
                (true, _) => escaped = false,
                (false, b'\\') => escaped = true,
                (false, b'"') => in_string = false,
                _ => {}
            }
        } else if byte == b'"' {
            in_string = true;
        } else if byte == b'{' {
            objects += 1;
            if objects > max {
                return None;
            }
        }
    }
    Some(objects)
}

#[cfg(test)]
mod tests {
    use serde::Deserialize;

    use super::{count_objects, Object};

    #[derive(Debug, PartialEq, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Inner {
        a: Option<f64>,
        b: Option<f64>,
    }

    #[derive(Debug, PartialEq, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Outer {
        #[serde(default, deserialize_with = "super::optional")]
        inner: Option<Inner>,
        #[serde(default, deserialize_with = "super::optional_list")]
        list: Option<Vec<Inner>>,
        numbers: Option<Vec<f64>>,
    }

    fn parse(json: &str) -> Result<Outer, serde_json::Error> {
        serde_json::from_str::<Object<Outer>>(json).map(|Object(outer)| outer)
    }

    #[test]
    fn a_struct_given_as_an_array_is_refused_at_any_depth() {
        // Plain serde takes the array's items as the fields, in order.
        let lenient: Inner = serde_json::from_str("[1.0, null]").unwrap();
        assert_eq!(
            lenient,
            Inner {
                a: Some(1.0),
                b: None
            }
        );
        for (json, expected) in [
            (r#"[null, null, null]"#, "an object"),
            (r#"{"inner": [1.0, null]}"#, "an object"),
            (r#"{"list": [{"a": 1.0}, [2.0]]}"#, "an object"),
        ] {
            let err = parse(json).unwrap_err();
            assert!(err.is_data(), "{json}: {err}");
            let message = format!("invalid type: sequence, expected {expected}");
            assert!(err.to_string().starts_with(&message), "{err}");
        }
    }

    #[test]
    fn braces_inside_strings_and_after_escaped_quotes_are_not_objects() {
        // One object: the brace after the escaped quote is still inside the string.
        assert_eq!(count_objects(br#"{"a": "\"{", "b": "\\"}"#, 9), Some(1));
        // The string ends at the quote after an escaped backslash, so this brace counts.
        assert_eq!(count_objects(br#"["\\", {}]"#, 9), Some(1));
        assert_eq!(count_objects(b"", 0), Some(0));
        assert_eq!(count_objects(b"{{{", 2), None);
        assert_eq!(count_objects(b"{{", 2), Some(2));
    }

    #[test]
    fn objects_arrays_of_objects_and_arrays_of_numbers_still_parse() {
        let parsed = parse(
            r#"{"inner": {"a": 1.0}, "list": [{"b": 2.0}, {}], "numbers": [3.0, 4.5], "inner": null}"#,
        );
        // A repeated field is still refused, as serde refuses it.
        assert!(parsed.is_err());
        let parsed =
            parse(r#"{"inner": {"a": 1.0}, "list": [{"b": 2.0}, {}], "numbers": [3.0, 4.5]}"#)
                .unwrap();
        assert_eq!(
            parsed,
            Outer {
                inner: Some(Inner {
                    a: Some(1.0),
                    b: None
                }),
                list: Some(vec![
                    Inner {
                        a: None,
                        b: Some(2.0)
                    },
                    Inner { a: None, b: None }
                ]),
                numbers: Some(vec![3.0, 4.5]),
            }
        );
        assert!(
            parse(r#"{"inner": null}"#).is_err(),
            "null is not an absent struct"
        );
        assert!(parse(r#"{"list": null}"#).is_err());
        // Unknown fields are still refused through the wrapper.
        assert!(parse(r#"{"inner": {"c": 1.0}}"#).is_err());
    }
}
