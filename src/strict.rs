//! A JSON object must be sent as an object.
//!
//! serde's derived `Deserialize` for a struct accepts a JSON array as well as an object, taking
//! the array's items as the fields in declaration order: `"couples": [null, -40.0]` would be
//! read as `{"k_theta_n_m": null, "k_alpha_n_m": -40.0}`. The OpenAPI document says each of
//! these is an object, clients in other languages build them as objects, and a positional
//! array is almost always a mistake (a list sent where one item was meant), so it must be
//! rejected like any other value of the wrong type.
//!
//! [`count_objects`] bounds the memory a body can take to parse, before it is parsed.
//!
//! [`Strict`] wraps a deserializer and every deserializer nested in it, and answers a struct
//! asked for from anything but a map with serde's usual "invalid type" error, which the
//! extractor reports as a 422 naming the field.

use std::fmt;

use serde::de::{
    self, DeserializeSeed, Deserializer, EnumAccess, MapAccess, SeqAccess, Unexpected,
    VariantAccess, Visitor,
};

/// A deserializer that reads structs from maps only.
///
/// # Example
/// ```
/// #[derive(Debug, serde::Deserialize)]
/// struct Point { x: f64, y: f64 }
/// let mut json = serde_json::Deserializer::from_str("[1.0, 2.0]");
/// let positional: Result<Point, _> = serde::Deserialize::deserialize(nearimpact::strict::Strict(&mut json));
/// assert!(positional.is_err());
/// let mut json = serde_json::Deserializer::from_str(r#"{"x": 1.0, "y": 2.0}"#);
/// let named: Point = serde::Deserialize::deserialize(nearimpact::strict::Strict(&mut json)).unwrap();
/// assert_eq!((named.x, named.y), (1.0, 2.0));
/// ```
#[derive(Debug)]
pub struct Strict<D>(pub D);

/// A visitor whose nested deserializers are [`Strict`] too; `struct_only` makes it refuse
/// sequences, for the visitor of a struct.
struct StrictVisitor<V> {
    inner: V,
    struct_only: bool,
}

impl<V> StrictVisitor<V> {
    fn new(inner: V) -> Self {
        StrictVisitor {
            inner,
            struct_only: false,
        }
    }
}

/// Forwards each `deserialize_*` method that takes only a visitor.
macro_rules! forward_visitor_only {
    ($($method:ident)*) => {$(
        fn $method<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
            self.0.$method(StrictVisitor::new(visitor))
        }
    )*};
}

impl<'de, D: Deserializer<'de>> Deserializer<'de> for Strict<D> {
    type Error = D::Error;

    forward_visitor_only! {
        deserialize_any deserialize_bool deserialize_i8 deserialize_i16 deserialize_i32
        deserialize_i64 deserialize_i128 deserialize_u8 deserialize_u16 deserialize_u32
        deserialize_u64 deserialize_u128 deserialize_f32 deserialize_f64 deserialize_char
        deserialize_str deserialize_string deserialize_bytes deserialize_byte_buf
        deserialize_option deserialize_unit deserialize_seq deserialize_map
        deserialize_identifier deserialize_ignored_any
    }

    fn deserialize_unit_struct<V: Visitor<'de>>(
        self,
        name: &'static str,
        visitor: V,
    ) -> Result<V::Value, Self::Error> {
        self.0
            .deserialize_unit_struct(name, StrictVisitor::new(visitor))
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        name: &'static str,
        visitor: V,
    ) -> Result<V::Value, Self::Error> {
        self.0
            .deserialize_newtype_struct(name, StrictVisitor::new(visitor))
    }

    fn deserialize_tuple<V: Visitor<'de>>(
        self,
        len: usize,
        visitor: V,
    ) -> Result<V::Value, Self::Error> {
        self.0.deserialize_tuple(len, StrictVisitor::new(visitor))
    }

    fn deserialize_tuple_struct<V: Visitor<'de>>(
        self,
        name: &'static str,
        len: usize,
        visitor: V,
    ) -> Result<V::Value, Self::Error> {
        self.0
            .deserialize_tuple_struct(name, len, StrictVisitor::new(visitor))
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        name: &'static str,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, Self::Error> {
        let visitor = StrictVisitor {
            inner: visitor,
            struct_only: true,
        };
        self.0.deserialize_struct(name, fields, visitor)
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        name: &'static str,
        variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, Self::Error> {
        self.0
            .deserialize_enum(name, variants, StrictVisitor::new(visitor))
    }

    fn is_human_readable(&self) -> bool {
        self.0.is_human_readable()
    }
}

/// Forwards each `visit_*` method of a plain value.
macro_rules! forward_visit {
    ($($method:ident: $ty:ty)*) => {$(
        fn $method<E: de::Error>(self, v: $ty) -> Result<V::Value, E> {
            self.inner.$method(v)
        }
    )*};
}

impl<'de, V: Visitor<'de>> Visitor<'de> for StrictVisitor<V> {
    type Value = V::Value;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.inner.expecting(f)
    }

    forward_visit! {
        visit_bool: bool visit_i8: i8 visit_i16: i16 visit_i32: i32 visit_i64: i64
        visit_i128: i128 visit_u8: u8 visit_u16: u16 visit_u32: u32 visit_u64: u64
        visit_u128: u128 visit_f32: f32 visit_f64: f64 visit_char: char visit_str: &str
        visit_string: String visit_bytes: &[u8] visit_byte_buf: Vec<u8>
    }

    fn visit_borrowed_str<E: de::Error>(self, v: &'de str) -> Result<V::Value, E> {
        self.inner.visit_borrowed_str(v)
    }

    fn visit_borrowed_bytes<E: de::Error>(self, v: &'de [u8]) -> Result<V::Value, E> {
        self.inner.visit_borrowed_bytes(v)
    }

    fn visit_none<E: de::Error>(self) -> Result<V::Value, E> {
        self.inner.visit_none()
    }

    fn visit_unit<E: de::Error>(self) -> Result<V::Value, E> {
        self.inner.visit_unit()
    }

    fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<V::Value, D::Error> {
        self.inner.visit_some(Strict(d))
    }

    fn visit_newtype_struct<D: Deserializer<'de>>(self, d: D) -> Result<V::Value, D::Error> {
        self.inner.visit_newtype_struct(Strict(d))
    }

    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<V::Value, A::Error> {
        if self.struct_only {
            return Err(de::Error::invalid_type(Unexpected::Seq, &self));
        }
        self.inner.visit_seq(Strict(seq))
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<V::Value, A::Error> {
        self.inner.visit_map(Strict(map))
    }

    fn visit_enum<A: EnumAccess<'de>>(self, data: A) -> Result<V::Value, A::Error> {
        self.inner.visit_enum(Strict(data))
    }
}

/// A seed whose deserializer is made [`Strict`].
struct StrictSeed<S>(S);

impl<'de, S: DeserializeSeed<'de>> DeserializeSeed<'de> for StrictSeed<S> {
    type Value = S::Value;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<S::Value, D::Error> {
        self.0.deserialize(Strict(d))
    }
}

impl<'de, A: SeqAccess<'de>> SeqAccess<'de> for Strict<A> {
    type Error = A::Error;

    fn next_element_seed<T: DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, A::Error> {
        self.0.next_element_seed(StrictSeed(seed))
    }

    fn size_hint(&self) -> Option<usize> {
        self.0.size_hint()
    }
}

impl<'de, A: MapAccess<'de>> MapAccess<'de> for Strict<A> {
    type Error = A::Error;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, A::Error> {
        self.0.next_key_seed(StrictSeed(seed))
    }

    fn next_value_seed<T: DeserializeSeed<'de>>(&mut self, seed: T) -> Result<T::Value, A::Error> {
        self.0.next_value_seed(StrictSeed(seed))
    }

    fn size_hint(&self) -> Option<usize> {
        self.0.size_hint()
    }
}

impl<'de, A: EnumAccess<'de>> EnumAccess<'de> for Strict<A> {
    type Error = A::Error;
    type Variant = Strict<A::Variant>;

    fn variant_seed<T: DeserializeSeed<'de>>(
        self,
        seed: T,
    ) -> Result<(T::Value, Self::Variant), A::Error> {
        self.0
            .variant_seed(StrictSeed(seed))
            .map(|(value, variant)| (value, Strict(variant)))
    }
}

impl<'de, A: VariantAccess<'de>> VariantAccess<'de> for Strict<A> {
    type Error = A::Error;

    fn unit_variant(self) -> Result<(), A::Error> {
        self.0.unit_variant()
    }

    fn newtype_variant_seed<T: DeserializeSeed<'de>>(self, seed: T) -> Result<T::Value, A::Error> {
        self.0.newtype_variant_seed(StrictSeed(seed))
    }

    fn tuple_variant<V: Visitor<'de>>(self, len: usize, visitor: V) -> Result<V::Value, A::Error> {
        self.0.tuple_variant(len, StrictVisitor::new(visitor))
    }

    fn struct_variant<V: Visitor<'de>>(
        self,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, A::Error> {
        let visitor = StrictVisitor {
            inner: visitor,
            struct_only: true,
        };
        self.0.struct_variant(fields, visitor)
    }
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

    use super::Strict;

    #[derive(Debug, PartialEq, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Inner {
        a: Option<f64>,
        b: Option<f64>,
    }

    #[derive(Debug, PartialEq, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Outer {
        inner: Option<Inner>,
        list: Option<Vec<Inner>>,
        numbers: Option<Vec<f64>>,
    }

    fn parse(json: &str) -> Result<Outer, serde_json::Error> {
        let mut de = serde_json::Deserializer::from_str(json);
        Outer::deserialize(Strict(&mut de))
    }

    #[test]
    fn a_struct_given_as_an_array_is_refused_at_any_depth() {
        // Plain serde takes the array's items as the fields, in order.
        let lenient: Outer = serde_json::from_str(r#"{"inner": [1.0, null]}"#).unwrap();
        assert_eq!(
            lenient.inner,
            Some(Inner {
                a: Some(1.0),
                b: None
            })
        );
        for json in [
            r#"[null, null, null]"#,
            r#"{"inner": [1.0, null]}"#,
            r#"{"list": [{"a": 1.0}, [2.0]]}"#,
        ] {
            let err = parse(json).unwrap_err();
            assert!(err.is_data(), "{json}: {err}");
            assert!(err.to_string().contains("invalid type: sequence"), "{err}");
        }
    }

    #[test]
    fn braces_inside_strings_and_after_escaped_quotes_are_not_objects() {
        use super::count_objects;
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
        // Unknown fields are still refused through the wrapper.
        assert!(parse(r#"{"inner": {"c": 1.0}}"#).is_err());
    }
}
