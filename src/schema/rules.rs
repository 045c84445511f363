//! The rules between the fields of a request object — "exactly one of these", "at most one of
//! these" — in the JSON Schema form that both client generators the project checks in CI
//! understand. `#[derive(ToSchema)]` states each field alone; these are added to the derived
//! schemas by name when the document is built.
//!
//! The form, found by generating clients from small schemas (docs/clients.md
//! has the experiment): the object keeps every property, typed and bounded, and
//! `additionalProperties: false`; an `allOf` holds one `oneOf` per group, whose disjoint
//! branches each list the fields they require, typed, and every other field of the group as
//! forbidden, `{"type": "null", "not": {}}`. That matches no value at all (as `false`
//! would): openapi-typescript reads it as `null`, which meets the property's own `number` in
//! an intersection and leaves `never`, so `tsc` refuses a request with two units or none; and
//! openapi-python-client accepts it (it refuses the boolean schema `false`) and gives a flat
//! class with every field.

use serde_json::{json, Map, Value};
use utoipa::openapi::{OpenApi, RefOr, Schema};

/// A rule over a group of optional fields of one object, each a number.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Rule {
    /// Exactly one of the fields is given.
    ExactlyOne(&'static [&'static str]),
    /// At most one of the fields is given.
    AtMostOne(&'static [&'static str]),
    /// The field, a number, is not 0.
    NotZero(&'static str),
}

/// A property that must be absent: no value matches it.
fn forbidden() -> Value {
    json!({"type": "null", "not": {}})
}

/// The branch of a group in which `given` (if any) is the field present, with its type from
/// `types`, and every other field of the group is absent.
fn branch(group: &[&str], given: Option<&str>, types: &Map<String, Value>) -> Value {
    let mut properties = Map::new();
    for &field in group {
        let value = match (given, types.get(field)) {
            (Some(g), Some(schema)) if g == field => schema.clone(),
            _ => forbidden(),
        };
        properties.insert(field.to_string(), value);
    }
    match given {
        Some(field) => json!({"required": [field], "properties": properties}),
        None => json!({"properties": properties}),
    }
}

impl Rule {
    /// The rule as a `oneOf` of disjoint branches; `types` holds the type each field has when
    /// present (the object's own property carries its bounds and description).
    pub(crate) fn to_json_schema(self, types: &Map<String, Value>) -> Value {
        let (group, none_allowed) = match self {
            Rule::ExactlyOne(group) => (group, false),
            Rule::AtMostOne(group) => (group, true),
            Rule::NotZero(field) => {
                return json!({"properties": {field: {"not": {"const": 0}}}});
            }
        };
        let given = group.iter().map(|&field| Some(field));
        let branches: Vec<Value> = none_allowed
            .then_some(None)
            .into_iter()
            .chain(given)
            .map(|given| branch(group, given, types))
            .collect();
        json!({"oneOf": branches})
    }

    /// The fields of the group.
    pub(crate) fn fields(&self) -> &[&'static str] {
        match self {
            Rule::ExactlyOne(group) | Rule::AtMostOne(group) => group,
            Rule::NotZero(field) => std::slice::from_ref(field),
        }
    }
}

/// The type of a property, without its bounds and description: `{"type": ...}` or its `$ref`.
fn type_of(property: &RefOr<Schema>) -> Option<Value> {
    match property {
        RefOr::T(Schema::Object(object)) => Some(json!({"type": object.schema_type})),
        RefOr::T(Schema::Array(_)) => Some(json!({"type": "array"})),
        RefOr::Ref(reference) => Some(json!({"$ref": reference.ref_location})),
        RefOr::T(_) => None,
    }
}

/// Adds `rules` to the component schema `name` of `doc`, as an `allOf` of one `oneOf` per
/// rule. A name that is not an object schema of `doc`, or a field that is not one of its
/// properties, adds nothing (the contract test checks that every rule is in the document).
pub(crate) fn add_rules(doc: &mut OpenApi, name: &str, rules: &[Rule]) {
    let Some(components) = doc.components.as_mut() else {
        return;
    };
    let Some(RefOr::T(Schema::Object(object))) = components.schemas.get_mut(name) else {
        return;
    };
    let all_of: Vec<Value> = rules
        .iter()
        .map(|rule| {
            let types = rule
                .fields()
                .iter()
                .filter_map(|&field| {
                    Some((field.to_string(), type_of(object.properties.get(field)?)?))
                })
                .collect();
            rule.to_json_schema(&types)
        })
        .collect();
    object
        .extensions
        .get_or_insert_with(Default::default)
        .insert("allOf".to_string(), Value::Array(all_of));
}
