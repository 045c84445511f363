//! A JSON object must be sent as an object: serde's derived `Deserialize` for a struct also
//! takes an array of its fields in order (`"couples": [null, -40.0]`), almost always a mistake.
//! [`Object`] reads a struct from an object only, answering anything else as a value of the
//! wrong kind in words ([`object_words`]); nested structs say so with [`object`], [`optional`]
//! or [`optional_list`] as `deserialize_with`. [`count_objects`] bounds a body's memory.

use std::fmt;
use std::marker::PhantomData;

use serde::de::value::MapAccessDeserializer;
use serde::de::{Deserialize, Deserializer, MapAccess, SeqAccess, Visitor};

/// A `T` read from a map only.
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

/// As [`object`], for an optional struct (with `#[serde(default)]`): absent is `None`, and
/// `null` is refused like any other value of the wrong type (the document has no `null`).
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

/// As [`optional`], for an optional list of structs.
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

/// How many more JSON objects than `max_batch` a body may hold (its `model`, `search`, ...).
pub const OBJECTS_BEYOND_BATCH: usize = 64;

/// The number of JSON objects in `json` (each `{` outside a string), or `None` as soon as
/// there are more than `max`: `{}` is 2 bytes of body and a swing 128 bytes parsed, so an 8 MiB
/// body of empty swings would take some 400 MB to parse before the batch limit is checked.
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
    use super::count_objects;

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
}
