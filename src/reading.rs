//! Every error of a request's shape, typed and worded without serde's messages: the JSON
//! tree is read into its type through [`Node`], a deserializer whose errors are [`Fault`]s
//! (a missing or unknown field, a value of another kind than asked for, with its path); each is
//! worded ([`words`]), its value set aside, and the tree read again until it reads. `eserde`
//! collects serde's own messages, `deserr` needs a second derive and error type on every
//! request type; this keeps the messages with no change to the request types.

use std::fmt;

use serde::de::{
    self, DeserializeOwned, DeserializeSeed, EnumAccess, IntoDeserializer, MapAccess, SeqAccess,
    Unexpected, VariantAccess, Visitor,
};
use serde_json::{Map, Value};

use crate::error::{covered, ApiError, FieldError};

/// The most errors reported for one request's shape.
pub const MAX_ERRORS: usize = 50;

/// What a value had to be, as the type asked for it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Kind {
    /// A number (`f64`).
    Number,
    /// A count (`usize`, `u64`).
    WholeNumber,
    /// A whole number of either sign.
    Integer,
    /// `true` or `false`.
    Boolean,
    /// A string.
    Text,
    /// A list, each item as the probe found (`None`: nothing known of them).
    List(Option<Box<Kind>>),
    /// A struct, by its type's name.
    Struct(&'static str),
    /// What a visitor of the project's own says, in its words (an object of a request type,
    /// a list of points, a whole number sent as `81.0`).
    Words(String),
}

/// What is wrong with one value of a request.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Fault {
    /// A value of another kind than the type asks for; `sent` its JSON, when known.
    WrongKind {
        expected: Kind,
        sent: Option<String>,
    },
    /// A required field left out.
    Missing(&'static str),
    /// A key the object does not take; its fields.
    Unknown {
        key: String,
        fields: &'static [&'static str],
    },
    /// A name that is not one of the choices.
    UnknownVariant {
        sent: String,
        variants: &'static [&'static str],
    },
    /// An error in the type's own words.
    Said(String),
}

/// A [`Fault`] and where it is: the keys and indexes from the root.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ShapeError {
    path: Option<Vec<Step>>,
    fault: Fault,
}

/// One step of a path.
#[derive(Debug, Clone, PartialEq)]
enum Step {
    Key(String),
    Index(usize),
}

impl ShapeError {
    fn new(fault: Fault) -> Self {
        ShapeError { path: None, fault }
    }

    /// The error placed at `path`, unless a deeper node placed it already.
    fn at(mut self, path: &[Step], value: &Value) -> Self {
        if self.path.is_none() {
            self.path = Some(path.to_vec());
            if let Fault::WrongKind {
                sent: sent @ None, ..
            } = &mut self.fault
            {
                *sent = Some(shown(value));
            }
        }
        self
    }
}

impl fmt::Display for ShapeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?}", self.fault)
    }
}

impl std::error::Error for ShapeError {}

impl de::Error for ShapeError {
    fn custom<M: fmt::Display>(message: M) -> Self {
        ShapeError::new(Fault::Said(message.to_string()))
    }

    fn invalid_type(unexpected: Unexpected<'_>, expected: &dyn de::Expected) -> Self {
        ShapeError::new(Fault::WrongKind {
            expected: Kind::Words(expected.to_string()),
            sent: sent_of(&unexpected),
        })
    }

    fn invalid_value(unexpected: Unexpected<'_>, expected: &dyn de::Expected) -> Self {
        Self::invalid_type(unexpected, expected)
    }

    fn unknown_variant(variant: &str, expected: &'static [&'static str]) -> Self {
        ShapeError::new(Fault::UnknownVariant {
            sent: variant.to_string(),
            variants: expected,
        })
    }

    fn unknown_field(field: &str, expected: &'static [&'static str]) -> Self {
        ShapeError::new(Fault::Unknown {
            key: field.to_string(),
            fields: expected,
        })
    }

    fn missing_field(field: &'static str) -> Self {
        ShapeError::new(Fault::Missing(field))
    }
}

/// The JSON of a value serde describes, where it can be told (a number, a string); else
/// `None`, and the node it is about shows its own.
fn sent_of(unexpected: &Unexpected<'_>) -> Option<String> {
    match *unexpected {
        Unexpected::Bool(b) => Some(b.to_string()),
        Unexpected::Unsigned(n) => Some(n.to_string()),
        Unexpected::Signed(n) => Some(n.to_string()),
        Unexpected::Float(x) => Some(Value::from(x).to_string()),
        Unexpected::Str(s) => Some(Value::from(s).to_string()),
        Unexpected::Unit => Some("null".to_string()),
        _ => None,
    }
}

/// A value as a message shows it: its JSON, shortened past 40 characters.
pub(crate) fn shown(value: &Value) -> String {
    const LONGEST: usize = 40;
    let text = value.to_string();
    if text.chars().count() <= LONGEST {
        return text;
    }
    let mut short: String = text.chars().take(LONGEST - 1).collect();
    short.push('…');
    short
}

/// One node of the tree, at its path; in a query string, a value is text that a number or a
/// flag is read from.
struct Node<'a> {
    value: &'a Value,
    path: Vec<Step>,
    query: bool,
}

impl<'a> Node<'a> {
    fn child(&self, step: Step, value: &'a Value) -> Node<'a> {
        let mut path = self.path.clone();
        path.push(step);
        Node {
            value,
            path,
            query: self.query,
        }
    }

    fn wrong(&self, expected: Kind) -> ShapeError {
        ShapeError::new(Fault::WrongKind {
            expected,
            sent: None,
        })
        .at(&self.path, self.value)
    }

    fn placed<T>(&self, result: Result<T, ShapeError>) -> Result<T, ShapeError> {
        result.map_err(|e| e.at(&self.path, self.value))
    }

    fn number<'de, V: Visitor<'de>>(self, visitor: V, kind: Kind) -> Result<V::Value, ShapeError> {
        if let (true, Value::String(text)) = (self.query, self.value) {
            let read = match kind {
                Kind::Number => text.parse().ok().map(|x| visitor.visit_f64(x)),
                Kind::WholeNumber => text.parse().ok().map(|u| visitor.visit_u64(u)),
                _ => text.parse().ok().map(|i| visitor.visit_i64(i)),
            };
            return match read {
                Some(read) => self.placed(read),
                None => Err(self.wrong(kind)),
            };
        }
        let result = match (self.value, &kind) {
            (Value::Number(n), Kind::Number) => match n.as_f64() {
                Some(x) => visitor.visit_f64(x),
                None => return Err(self.wrong(kind)),
            },
            (Value::Number(n), Kind::WholeNumber) => match n.as_u64() {
                Some(u) => visitor.visit_u64(u),
                None => return Err(self.wrong(kind)),
            },
            (Value::Number(n), _) => match (n.as_i64(), n.as_u64()) {
                (Some(i), _) => visitor.visit_i64(i),
                (None, Some(u)) => visitor.visit_u64(u),
                _ => return Err(self.wrong(kind)),
            },
            _ => return Err(self.wrong(kind)),
        };
        self.placed(result)
    }
}

/// Deserializer methods that read a number of `kind` ([`Node::number`]).
macro_rules! asked_as {
    ($($method:ident => $kind:expr),* $(,)?) => {$(
        fn $method<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, ShapeError> {
            self.number(visitor, $kind)
        }
    )*};
}

/// Deserializer methods of the probe that note `kind` ([`ProbeItem::note`]).
macro_rules! noted_as {
    ($($method:ident => $kind:expr),* $(,)?) => {$(
        fn $method<V: Visitor<'de>>(self, _: V) -> Result<V::Value, ShapeError> {
            Err(self.note($kind))
        }
    )*};
}

impl<'de> de::Deserializer<'de> for Node<'_> {
    type Error = ShapeError;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, ShapeError> {
        let result = match self.value {
            Value::Null => visitor.visit_unit(),
            Value::Bool(b) => visitor.visit_bool(*b),
            Value::Number(n) => match (n.as_u64(), n.as_i64(), n.as_f64()) {
                (Some(u), _, _) => visitor.visit_u64(u),
                (None, Some(i), _) => visitor.visit_i64(i),
                (_, _, Some(x)) => visitor.visit_f64(x),
                _ => return Err(self.wrong(Kind::Number)),
            },
            Value::String(s) => visitor.visit_str(s),
            Value::Array(_) => return self.deserialize_seq(visitor),
            Value::Object(_) => return self.deserialize_map(visitor),
        };
        self.placed(result)
    }

    fn deserialize_bool<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, ShapeError> {
        match self.value {
            Value::Bool(b) => self.placed(visitor.visit_bool(*b)),
            Value::String(text) if self.query => match text.parse() {
                Ok(b) => self.placed(visitor.visit_bool(b)),
                Err(_) => Err(self.wrong(Kind::Boolean)),
            },
            _ => Err(self.wrong(Kind::Boolean)),
        }
    }

    asked_as! {
        deserialize_f64 => Kind::Number, deserialize_f32 => Kind::Number,
        deserialize_u64 => Kind::WholeNumber, deserialize_u32 => Kind::WholeNumber,
        deserialize_u16 => Kind::WholeNumber, deserialize_u8 => Kind::WholeNumber,
        deserialize_i64 => Kind::Integer, deserialize_i32 => Kind::Integer,
        deserialize_i16 => Kind::Integer, deserialize_i8 => Kind::Integer
    }

    fn deserialize_str<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, ShapeError> {
        match self.value {
            Value::String(s) => self.placed(visitor.visit_str(s)),
            _ => Err(self.wrong(Kind::Text)),
        }
    }

    fn deserialize_string<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, ShapeError> {
        self.deserialize_str(visitor)
    }

    fn deserialize_identifier<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, ShapeError> {
        self.deserialize_str(visitor)
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, ShapeError> {
        match self.value {
            Value::Null if !self.query => self.placed(visitor.visit_none()),
            _ => visitor.visit_some(self),
        }
    }

    fn deserialize_seq<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, ShapeError> {
        let Value::Array(items) = self.value else {
            let words = Kind::Words(expected_words(&visitor));
            let probed = probe_items(visitor);
            return Err(self.wrong(probed.unwrap_or(words)));
        };
        let seq = Items {
            node: &self,
            items: items.iter().enumerate(),
        };
        self.placed(visitor.visit_seq(seq))
    }

    fn deserialize_map<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, ShapeError> {
        let Value::Object(map) = self.value else {
            return Err(self.wrong(Kind::Words(expected_words(&visitor))));
        };
        let entries = Entries {
            node: &self,
            entries: map.iter(),
            value: None,
        };
        self.placed(visitor.visit_map(entries))
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        name: &'static str,
        _fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, ShapeError> {
        match self.value {
            Value::Object(_) => self.deserialize_map(visitor),
            _ => Err(self.wrong(Kind::Struct(name))),
        }
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, ShapeError> {
        match self.value {
            Value::String(s) => self.placed(visitor.visit_enum(Variant(s))),
            _ => Err(self.wrong(Kind::Words(one_of(variants)))),
        }
    }

    fn deserialize_unit<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, ShapeError> {
        self.deserialize_any(visitor)
    }

    fn deserialize_ignored_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, ShapeError> {
        visitor.visit_unit()
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> Result<V::Value, ShapeError> {
        visitor.visit_newtype_struct(self)
    }

    serde::forward_to_deserialize_any! {
        i128 u128 char bytes byte_buf unit_struct tuple tuple_struct
    }
}

/// What a visitor says it expects.
fn expected_words<'de, V: Visitor<'de>>(visitor: &V) -> String {
    struct Expecting<'v, V>(&'v V);
    impl<'de, V: Visitor<'de>> fmt::Display for Expecting<'_, V> {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            self.0.expecting(f)
        }
    }
    Expecting(visitor).to_string()
}

/// What the items of a list must be, found by offering the list's visitor one probe item and
/// noting what it asks the item to be.
fn probe_items<'de, V: Visitor<'de>>(visitor: V) -> Option<Kind> {
    let mut asked = None;
    let _ = visitor.visit_seq(Probe { asked: &mut asked });
    asked.map(|kind| Kind::List(Some(Box::new(kind))))
}

/// A list of one item that notes what it is asked to be, and is none.
struct Probe<'p> {
    asked: &'p mut Option<Kind>,
}

impl<'de> SeqAccess<'de> for Probe<'_> {
    type Error = ShapeError;

    fn next_element_seed<T: DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, ShapeError> {
        if self.asked.is_some() {
            return Ok(None);
        }
        let probe = ProbeItem {
            asked: &mut *self.asked,
        };
        seed.deserialize(probe).map(Some)
    }
}

/// The probe item: each request to be something is noted and refused.
struct ProbeItem<'p> {
    asked: &'p mut Option<Kind>,
}

impl ProbeItem<'_> {
    fn note(self, kind: Kind) -> ShapeError {
        self.asked.get_or_insert(kind);
        ShapeError::new(Fault::Said(String::new()))
    }
}

impl<'de> de::Deserializer<'de> for ProbeItem<'_> {
    type Error = ShapeError;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, ShapeError> {
        Err(self.note(Kind::Words(expected_words(&visitor))))
    }

    noted_as! {
        deserialize_f64 => Kind::Number, deserialize_f32 => Kind::Number,
        deserialize_u64 => Kind::WholeNumber, deserialize_bool => Kind::Boolean,
        deserialize_str => Kind::Text, deserialize_string => Kind::Text
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        name: &'static str,
        _: &'static [&'static str],
        _: V,
    ) -> Result<V::Value, ShapeError> {
        Err(self.note(Kind::Struct(name)))
    }

    fn deserialize_map<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, ShapeError> {
        Err(self.note(Kind::Words(expected_words(&visitor))))
    }

    fn deserialize_seq<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, ShapeError> {
        Err(self.note(Kind::Words(expected_words(&visitor))))
    }

    serde::forward_to_deserialize_any! {
        i8 i16 i32 i64 i128 u8 u16 u32 u128 char bytes byte_buf option unit unit_struct
        newtype_struct tuple tuple_struct enum identifier ignored_any
    }
}

/// A list's items, each at its index.
struct Items<'n, 'a> {
    node: &'n Node<'a>,
    items: std::iter::Enumerate<std::slice::Iter<'a, Value>>,
}

impl<'de> SeqAccess<'de> for Items<'_, '_> {
    type Error = ShapeError;

    fn next_element_seed<T: DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, ShapeError> {
        match self.items.next() {
            Some((i, item)) => seed
                .deserialize(self.node.child(Step::Index(i), item))
                .map(Some),
            None => Ok(None),
        }
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.items.len())
    }
}

/// An object's entries, each value at its key.
struct Entries<'n, 'a> {
    node: &'n Node<'a>,
    entries: serde_json::map::Iter<'a>,
    value: Option<(&'a String, &'a Value)>,
}

impl<'de> MapAccess<'de> for Entries<'_, '_> {
    type Error = ShapeError;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, ShapeError> {
        let Some((key, value)) = self.entries.next() else {
            return Ok(None);
        };
        self.value = Some((key, value));
        let at = self.node.child(Step::Key(key.clone()), value);
        seed.deserialize(key.as_str().into_deserializer())
            .map(Some)
            .map_err(|e: ShapeError| e.at(&at.path, value))
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(
        &mut self,
        seed: V,
    ) -> Result<V::Value, ShapeError> {
        match self.value.take() {
            Some((key, value)) => seed.deserialize(self.node.child(Step::Key(key.clone()), value)),
            None => Err(ShapeError::new(Fault::Said(
                "a value without its key".into(),
            ))),
        }
    }
}

/// A unit variant named by a string.
struct Variant<'a>(&'a str);

impl<'de> EnumAccess<'de> for Variant<'_> {
    type Error = ShapeError;
    type Variant = UnitOnly;

    fn variant_seed<V: DeserializeSeed<'de>>(
        self,
        seed: V,
    ) -> Result<(V::Value, UnitOnly), ShapeError> {
        let de: de::value::StrDeserializer<'_, ShapeError> = self.0.into_deserializer();
        seed.deserialize(de).map(|v| (v, UnitOnly))
    }
}

/// A variant without data.
struct UnitOnly;

impl<'de> VariantAccess<'de> for UnitOnly {
    type Error = ShapeError;

    fn unit_variant(self) -> Result<(), ShapeError> {
        Ok(())
    }

    fn newtype_variant_seed<T: DeserializeSeed<'de>>(self, _: T) -> Result<T::Value, ShapeError> {
        Err(de::Error::custom("a name without data"))
    }

    fn tuple_variant<V: Visitor<'de>>(self, _: usize, _: V) -> Result<V::Value, ShapeError> {
        Err(de::Error::custom("a name without data"))
    }

    fn struct_variant<V: Visitor<'de>>(self, _: &[&str], _: V) -> Result<V::Value, ShapeError> {
        Err(de::Error::custom("a name without data"))
    }
}

/// `` `a` ``, `` `a` or `b` ``, `` `a`, `b`, `c` ``: a list of names as the messages give it.
fn one_of(names: &[&str]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    match quoted.as_slice() {
        [] => String::new(),
        [one] => one.clone(),
        [a, b] => format!("{a} or {b}"),
        many => many.join(", "),
    }
}

/// The path as a request names it: `swings[3].y_frac`; the body as a whole is `(body)`.
fn path_text(path: &[Step]) -> String {
    let mut text = String::new();
    for step in path {
        match step {
            Step::Key(key) if text.is_empty() => text.push_str(key),
            Step::Key(key) => {
                text.push('.');
                text.push_str(key);
            }
            Step::Index(i) => text.push_str(&format!("[{i}]")),
        }
    }
    text
}

/// The field an error names: a missing field by itself, not its object.
fn field_of(err: &ShapeError) -> String {
    let path = err.path.as_deref().unwrap_or_default();
    match &err.fault {
        Fault::Missing(name) if path.is_empty() => (*name).to_string(),
        Fault::Missing(name) => format!("{}.{name}", path_text(path)),
        _ if path.is_empty() => "(body)".to_string(),
        _ => path_text(path),
    }
}

/// What a value of `kind` is, in words.
fn kind_in_words(kind: &Kind) -> String {
    match kind {
        Kind::Number => "a number".into(),
        Kind::WholeNumber => "a whole number, 0 or more".into(),
        Kind::Integer => "a whole number".into(),
        Kind::Boolean => "true or false".into(),
        Kind::Text => "a string".into(),
        Kind::List(None) => "a list".into(),
        Kind::List(Some(item)) => match item.as_ref() {
            Kind::Number => "a list of numbers".into(),
            Kind::Text => "a list of strings".into(),
            Kind::List(_) => "a list".into(),
            other => format!("a list, each item {}", kind_in_words(other)),
        },
        Kind::Struct(name) => crate::strict::object_words(name).into(),
        Kind::Words(words) => words.clone(),
    }
}

/// An error in words: what is wrong with the value at its field.
pub(crate) fn words(err: &ShapeError) -> String {
    let path = err.path.as_deref().unwrap_or_default();
    match &err.fault {
        Fault::Unknown { key, fields: [] } => {
            format!("unknown field `{key}`; this object takes none")
        }
        Fault::Unknown { key, fields } => {
            format!(
                "unknown field `{key}`; the fields here are {}",
                one_of(fields)
            )
        }
        Fault::Missing(name) => format!("required: give `{name}`"),
        Fault::UnknownVariant { sent, variants } => {
            format!(
                "unknown variant `{sent}`, expected one of {}",
                one_of(variants)
            )
        }
        Fault::Said(text) => text.clone(),
        Fault::WrongKind { expected, sent } => {
            let sent = sent.clone().unwrap_or_else(|| "null".into());
            let expected = kind_in_words(expected);
            let hint = if sent == "null" {
                " (an optional field is left out, not sent as null)".to_string()
            } else if expected == "a number" && is_quoted_number(&sent) {
                ", written without quotes".to_string()
            } else if expected.starts_with("a list of") && sent.parse::<f64>().is_ok() {
                format!(", such as [{sent}]")
            } else {
                String::new()
            };
            let name = path_text(path);
            match name
                .rsplit_once('.')
                .map_or(name.as_str(), |(_, leaf)| leaf)
            {
                "" => format!("the body is {sent}: it must be {expected}"),
                leaf => format!("{leaf} = {sent}: must be {expected}{hint}"),
            }
        }
    }
}

/// An error of a query string in words: a parameter's value is text, shown as sent.
fn parameter_words(err: &ShapeError, query: &Value) -> String {
    let path = err.path.as_deref().unwrap_or_default();
    let name = path_text(path);
    match &err.fault {
        Fault::Unknown { key, fields } => {
            let list = match fields.is_empty() {
                true => "none".to_string(),
                false => one_of(fields),
            };
            format!("unknown query parameter `{key}`; the parameters here are {list}")
        }
        Fault::WrongKind { expected, .. } => {
            let expected = match expected {
                Kind::WholeNumber | Kind::Integer => "a whole number".to_string(),
                other => kind_in_words(other),
            };
            match query.get(name.as_str()).and_then(Value::as_str) {
                Some("") | None => format!("{name} has no value: it must be {expected}"),
                Some(value) => format!("{name} = `{value}`: must be {expected}"),
            }
        }
        _ => words(err),
    }
}

/// Whether `sent` is a JSON string holding a number (`"100"`).
fn is_quoted_number(sent: &str) -> bool {
    sent.strip_prefix('"')
        .and_then(|rest| rest.strip_suffix('"'))
        .is_some_and(|inner| inner.trim().parse::<f64>().is_ok())
}

/// Reads `tree` into a `T`: the value, or the first error.
fn read<T: DeserializeOwned>(tree: &Value, query: bool) -> Result<T, ShapeError> {
    T::deserialize(Node {
        value: tree,
        path: Vec::new(),
        query,
    })
}

/// The node of `tree` at `path`, to change.
fn node_mut<'t>(tree: &'t mut Value, path: &[Step]) -> Option<&'t mut Value> {
    path.iter().try_fold(tree, |node, step| match step {
        Step::Key(key) => node.get_mut(key.as_str()),
        Step::Index(i) => node.get_mut(*i),
    })
}

/// A value of `kind`, to stand in for one of the wrong kind.
fn stand_in(kind: &Kind) -> Value {
    match kind {
        Kind::Boolean => Value::Bool(false),
        Kind::Text => Value::String(String::new()),
        Kind::List(_) => Value::Array(Vec::new()),
        Kind::Struct(_) => Value::Object(Map::new()),
        Kind::Words(words) if words.starts_with("an object") => Value::Object(Map::new()),
        Kind::Words(words) if words.starts_with("a list") => Value::Array(Vec::new()),
        _ => Value::from(1),
    }
}

/// Sets aside the value `err` is about: an unknown key removed, a value of the wrong kind
/// replaced by a stand-in of the kind asked for, a missing field probed with `null` (the
/// next reading says what it must be). `false` when it cannot be.
fn set_aside(tree: &mut Value, err: &ShapeError) -> bool {
    let path = err.path.as_deref().unwrap_or_default();
    match &err.fault {
        Fault::Missing(name) => match node_mut(tree, path) {
            Some(Value::Object(map)) if !map.contains_key(*name) => {
                map.insert((*name).to_string(), Value::Null);
                true
            }
            _ => false,
        },
        Fault::Unknown { key, .. } => {
            let Some((_, parent)) = path.split_last() else {
                return false;
            };
            match node_mut(tree, parent) {
                Some(Value::Object(map)) => map.shift_remove(key.as_str()).is_some(),
                _ => false,
            }
        }
        Fault::WrongKind { expected, .. } => match node_mut(tree, path) {
            Some(slot) if !path.is_empty() => {
                *slot = stand_in(expected);
                true
            }
            _ => false,
        },
        _ => false,
    }
}

/// Reads `tree` into a `T` again and again, each error in words and its value set aside,
/// until it reads, or an error cannot be set aside, or [`MAX_ERRORS`] are found, or `passes`
/// are made; `errors` are those already found (keys given twice).
///
/// # Errors
/// Every error found, and the request read without the values set aside, when it was.
pub(crate) fn every_error<T: DeserializeOwned>(
    mut tree: Value,
    mut errors: Vec<FieldError>,
    passes: usize,
    query: bool,
) -> (ApiError, Option<T>) {
    let mut repaired = None;
    let mut set_aside_at: Vec<String> = Vec::new();
    for _ in 0..passes {
        if errors.len() >= MAX_ERRORS {
            break;
        }
        let err = match read::<T>(&tree, query) {
            Ok(value) => {
                repaired = Some(value);
                break;
            }
            Err(err) => err,
        };
        let field = field_of(&err);
        if set_aside_at.contains(&field) {
            break;
        }
        // An error at or under a field already reported (given twice, or set aside with its
        // stand-in) is not the client's news.
        let reported: Vec<String> = errors.iter().map(|e| e.field.clone()).collect();
        if !covered(&reported, &field) {
            let words = match query {
                true => parameter_words(&err, &tree),
                false => words(&err),
            };
            errors.push(FieldError::new(field.clone(), words));
        }
        if !set_aside(&mut tree, &err) {
            break;
        }
        // A missing field's probe is read again, as the kind it turns out to need.
        if !matches!(err.fault, Fault::Missing(_)) {
            set_aside_at.push(field);
        }
    }
    (ApiError::InvalidInput { errors }, repaired)
}
