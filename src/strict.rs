//! A JSON object must be sent as an object.
//!
//! serde's derived `Deserialize` for a struct accepts a JSON array as well as an object, taking
//! the array's items as the fields in declaration order: `"couples": [null, -40.0]` would be
//! read as `{"k_theta_n_m": null, "k_alpha_n_m": -40.0}`. The OpenAPI document says each of
//! these is an object, clients in other languages build them as objects, and a positional
//! array is almost always a mistake (a list sent where one item was meant), so it must be
//! rejected like any other value of the wrong type.
//!
//! [`Object`] reads a struct from a JSON object only, and answers anything else with serde's
//! usual "invalid type" error (`invalid type: sequence, expected struct CouplesOverride`),
//! which the extractor reports as a 422 naming the field. The extractor reads each request
//! through it; a struct nested in a request says so on its field, with [`object`],
//! [`optional`] or [`optional_list`] as `deserialize_with` (a test sends an array in the place
//! of every object the OpenAPI document describes).
//!
//! [`count_objects`] bounds the memory a body can take to parse, before it is parsed.

use std::fmt;
use std::marker::PhantomData;

use serde::de::value::MapAccessDeserializer;
use serde::de::{Deserialize, Deserializer, MapAccess, Visitor};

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

    /// As the derived visitor says it: `struct` and the type's name.
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = std::any::type_name::<T>();
        write!(f, "struct {}", name.rsplit("::").next().unwrap_or(name))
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

/// As [`optional`], for an optional list of structs: absent, or an array of objects.
///
/// # Errors
/// As [`object`].
pub fn optional_list<'de, D, T>(d: D) -> Result<Option<Vec<T>>, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    let list = Vec::<Object<T>>::deserialize(d)?;
    Ok(Some(list.into_iter().map(|Object(value)| value).collect()))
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
            (r#"[null, null, null]"#, "struct Outer"),
            (r#"{"inner": [1.0, null]}"#, "struct Inner"),
            (r#"{"list": [{"a": 1.0}, [2.0]]}"#, "struct Inner"),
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
