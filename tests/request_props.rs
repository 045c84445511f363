//! Property tests of the request layer: whatever JSON a client sends to whichever endpoint —
//! arbitrary nested values, or a valid request with one part replaced, removed or added —
//! the answer is never a 5xx (a panic in a handler would be caught and answered 500, so this
//! covers panics too), an error is always a problem document naming what is wrong, and a
//! success is well-formed JSON.
//!
//! The requests go straight into `nearimpact::app` with `tower::ServiceExt::oneshot`, so
//! every case is one call, with no socket.

use std::collections::BTreeMap;

use axum::body::Body;
use axum::http::{header, Method, Request, StatusCode};
use nearimpact::Config;
use proptest::prelude::*;
use proptest::test_runner::{Config as ProptestConfig, TestRunner};
use serde_json::{json, Map, Value};
use tower::ServiceExt;

/// Limits lowered from the defaults so that the largest request a case can make answers in
/// milliseconds; the checks against them are part of what is tested.
fn config() -> Config {
    Config {
        max_batch: 50,
        max_samples: 2_000,
        max_fit_cells: 5_000,
        ..Config::default()
    }
}

/// The field names the request types use, so that arbitrary objects reach past the first
/// level of each type as well as failing on an unknown key.
const KEYS: [&str; 36] = [
    "swing",
    "swings",
    "model",
    "measured",
    "search",
    "couples",
    "xi",
    "y_frac",
    "y_m",
    "y_in",
    "delta_m",
    "delta_in",
    "club_speed_m_s",
    "club_speed_mph",
    "club_length_m",
    "club_mass_kg",
    "club_cm_distance_m",
    "club_inertia_cm_kg_m2",
    "arm_length_m",
    "arm_inertia_kg_m2",
    "squaring_inertia_kg_m2",
    "t_start_s",
    "t_end_s",
    "sample_interval_s",
    "k_theta_n_m",
    "k_alpha_n_m",
    "force_n",
    "moment_of_force_n_m",
    "min",
    "max",
    "steps",
    "refine",
    "realizable_only",
    "include_grid",
    "",
    "unknown",
];

/// Numbers a physical input should not take, and ordinary ones.
fn any_number() -> impl Strategy<Value = Value> {
    prop_oneof![
        Just(json!(0)),
        Just(json!(-0.0)),
        Just(json!(1)),
        Just(json!(-1)),
        Just(json!(1e308)),
        Just(json!(-1e308)),
        Just(json!(5e-324)),
        Just(json!(u64::MAX)),
        Just(json!(i64::MIN)),
        (-2.0..2.0f64).prop_map(Value::from),
        any::<f64>()
            .prop_filter("JSON numbers are finite", |x| x.is_finite())
            .prop_map(Value::from),
        any::<i64>().prop_map(Value::from),
    ]
}

/// Any JSON value, nested up to four levels, objects keyed mostly by the request types'
/// field names.
fn any_json() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::from),
        any_number(),
        any_number(),
        ".{0,12}".prop_map(Value::from),
    ];
    leaf.prop_recursive(4, 48, 6, |inner| {
        let key = prop_oneof![
            4 => prop::sample::select(KEYS.to_vec()).prop_map(str::to_string),
            1 => ".{0,8}",
        ];
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..6).prop_map(Value::Array),
            prop::collection::btree_map(key, inner, 0..6)
                .prop_map(|map: BTreeMap<String, Value>| Value::Object(map.into_iter().collect())),
        ]
    })
}

/// A valid request for each endpoint that takes a body (the documented examples).
fn valid_requests() -> Vec<(&'static str, Value)> {
    vec![
        (
            "/couples",
            json!({"swing": {"club_speed_mph": 100.0, "delta_m": 0.0784, "xi": 1.0, "y_frac": 0.5}}),
        ),
        (
            "/couples",
            json!({"model": {"club_length_m": 1.092},
                   "swings": [{"club_speed_mph": 100.0, "xi": 1.0, "y_frac": 0.5},
                              {"club_speed_m_s": 52.08, "delta_in": 3.0, "xi": 0.9, "y_frac": 0.25}]}),
        ),
        (
            "/couples/sweep",
            json!({"swing": {"club_speed_mph": 100.0, "delta_m": 0.0784}, "xi": [0.8, 1.0, 1.2],
                   "y_frac": {"min": 0.0, "max": 1.0, "steps": 11}}),
        ),
        (
            "/simulate",
            json!({"swing": {"club_speed_mph": 100.0, "delta_m": 0.0784, "xi": 1.0, "y_frac": 0.5},
                   "t_start_s": -0.01, "t_end_s": 0.01, "sample_interval_s": 0.0005,
                   "couples": {"k_alpha_n_m": 0.0}}),
        ),
        (
            "/fit",
            json!({"measured": {"force_n": 456.0, "moment_of_force_n_m": 55.8, "k_alpha_n_m": -59.1,
                                "club_speed_mph": 116.5},
                   "model": {"arm_length_m": 0.7644},
                   "search": {"delta_in": [2.0, 3.0], "xi": {"min": 0.6, "max": 1.4, "steps": 9},
                              "y_frac": {"min": 0.0, "max": 1.0, "steps": 11}},
                   "refine": true, "realizable_only": false, "include_grid": true}),
        ),
    ]
}

/// The JSON pointer of every value inside `value`, `value` itself included (`""`).
fn pointers(value: &Value, at: String, out: &mut Vec<String>) {
    match value {
        Value::Object(map) => {
            for (k, v) in map {
                pointers(
                    v,
                    format!("{at}/{}", k.replace('~', "~0").replace('/', "~1")),
                    out,
                );
            }
        }
        Value::Array(items) => {
            for (i, v) in items.iter().enumerate() {
                pointers(v, format!("{at}/{i}"), out);
            }
        }
        _ => {}
    }
    out.push(at);
}

/// One change to a valid request.
#[derive(Debug, Clone)]
enum Change {
    /// The value at the pointer becomes another.
    Replace(Value),
    /// The value at the pointer is removed from its object or array.
    Remove,
    /// The object at the pointer gets one more key (an unknown or a duplicate-free known one).
    Add(String, Value),
}

fn change() -> impl Strategy<Value = Change> {
    prop_oneof![
        3 => any_json().prop_map(Change::Replace),
        1 => Just(Change::Remove),
        1 => (prop::sample::select(KEYS.to_vec()), any_json())
            .prop_map(|(k, v)| Change::Add(k.to_string(), v)),
    ]
}

/// `request` with `change` made at `pointer`.
fn perturbed(request: &Value, pointer: &str, change: &Change) -> Value {
    let mut out = request.clone();
    match change {
        Change::Replace(value) => {
            if let Some(slot) = out.pointer_mut(pointer) {
                *slot = value.clone();
            }
        }
        Change::Remove => {
            let (parent, last) = pointer.rsplit_once('/').unwrap_or(("", ""));
            match out.pointer_mut(parent) {
                Some(Value::Object(map)) => {
                    map.remove(&last.replace("~1", "/").replace("~0", "~"));
                }
                Some(Value::Array(items)) => {
                    if let Ok(i) = last.parse::<usize>() {
                        if i < items.len() {
                            items.remove(i);
                        }
                    }
                }
                _ => out = Value::Null,
            }
        }
        Change::Add(key, value) => {
            if let Some(Value::Object(map)) = out.pointer_mut(pointer) {
                map.insert(key.clone(), value.clone());
            }
        }
    }
    out
}

/// What the service answered.
struct Answer {
    status: StatusCode,
    content_type: String,
    body: Vec<u8>,
}

fn call(runtime: &tokio::runtime::Runtime, app: &axum::Router, request: Request<Body>) -> Answer {
    runtime.block_on(async {
        let response = app.clone().oneshot(request).await.expect("infallible");
        let status = response.status();
        let content_type = response
            .headers()
            .get(header::CONTENT_TYPE)
            .and_then(|v| v.to_str().ok())
            .unwrap_or_default()
            .to_string();
        let body = axum::body::to_bytes(response.into_body(), usize::MAX)
            .await
            .expect("the whole body")
            .to_vec();
        Answer {
            status,
            content_type,
            body,
        }
    })
}

fn post(path: &str, accept: &str, body: &[u8]) -> Request<Body> {
    Request::builder()
        .method(Method::POST)
        .uri(path)
        .header(header::CONTENT_TYPE, "application/json")
        .header(header::ACCEPT, accept)
        .body(Body::from(body.to_vec()))
        .expect("a valid request")
}

/// The properties every answer has, whatever was asked.
fn check(answer: &Answer, what: &str) -> Result<(), TestCaseError> {
    let text = String::from_utf8_lossy(&answer.body);
    prop_assert!(
        !answer.status.is_server_error(),
        "{what}: {} {text}",
        answer.status
    );
    if answer.status.is_client_error() {
        prop_assert_eq!(&answer.content_type, "application/problem+json", "{}", what);
        let doc: Value = serde_json::from_slice(&answer.body)
            .map_err(|e| TestCaseError::fail(format!("{what}: problem is not JSON: {e}")))?;
        prop_assert_eq!(
            doc["status"].as_u64(),
            Some(u64::from(answer.status.as_u16()))
        );
        if answer.status == StatusCode::UNPROCESSABLE_ENTITY {
            // A 422 names at least one field, each with a message.
            let errors = doc["errors"].as_array().cloned().unwrap_or_default();
            prop_assert!(!errors.is_empty(), "{what}: {text}");
            for e in errors {
                prop_assert!(e["field"].is_string() && e["message"].is_string(), "{text}");
            }
        }
    } else {
        prop_assert_eq!(answer.status, StatusCode::OK, "{}: {}", what, text);
        if answer.content_type == "application/json" {
            prop_assert!(
                serde_json::from_slice::<Value>(&answer.body).is_ok(),
                "{what}: {text}"
            );
        }
    }
    Ok(())
}

const PATHS: [&str; 4] = ["/couples", "/couples/sweep", "/simulate", "/fit"];

fn any_accept() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => Just("application/json".to_string()),
        1 => Just("text/csv".to_string()),
        1 => Just("image/svg+xml".to_string()),
        1 => Just("*/*;q=0.1, text/html".to_string()),
        1 => "[ -~]{0,20}",
    ]
}

fn runner(cases: u32) -> TestRunner {
    TestRunner::new(ProptestConfig {
        cases,
        ..ProptestConfig::default()
    })
}

#[test]
fn arbitrary_json_to_any_endpoint_is_never_a_5xx() {
    let runtime = tokio::runtime::Runtime::new().unwrap();
    let app = nearimpact::app(&config());
    let cases = (
        prop::sample::select(PATHS.to_vec()),
        any_json(),
        any_accept(),
    );
    runner(512)
        .run(&cases, |(path, body, accept)| {
            let bytes = serde_json::to_vec(&body).unwrap();
            let answer = call(&runtime, &app, post(path, &accept, &bytes));
            check(&answer, &format!("POST {path} (Accept: {accept}) {body}"))
        })
        .unwrap();
}

#[test]
fn a_valid_request_with_one_part_changed_is_never_a_5xx() {
    let runtime = tokio::runtime::Runtime::new().unwrap();
    let app = nearimpact::app(&config());
    // Each valid request as it is succeeds: the changes below start from working requests.
    for (path, body) in valid_requests() {
        let answer = call(
            &runtime,
            &app,
            post(path, "application/json", body.to_string().as_bytes()),
        );
        assert_eq!(answer.status, StatusCode::OK, "{path} {body}");
    }
    let requests = valid_requests();
    let cases = (
        0..requests.len(),
        any::<prop::sample::Index>(),
        change(),
        any_accept(),
    );
    let answered = std::cell::RefCell::new(BTreeMap::<u16, usize>::new());
    runner(1024)
        .run(&cases, |(which, at, change, accept)| {
            let (path, valid) = &requests[which];
            let mut all = Vec::new();
            pointers(valid, String::new(), &mut all);
            let pointer = at.get(&all);
            let body = perturbed(valid, pointer, &change);
            let bytes = serde_json::to_vec(&body).unwrap();
            let answer = call(&runtime, &app, post(path, &accept, &bytes));
            *answered
                .borrow_mut()
                .entry(answer.status.as_u16())
                .or_default() += 1;
            check(&answer, &format!("POST {path} (Accept: {accept}) {body}"))
        })
        .unwrap();
    // The changes reach both sides: some requests still succeed, others are refused.
    let answered = answered.into_inner();
    eprintln!("statuses of the changed requests: {answered:?}");
    assert!(answered.get(&200).is_some_and(|&n| n > 0), "{answered:?}");
    assert!(answered.get(&422).is_some_and(|&n| n > 0), "{answered:?}");
}

#[test]
fn arbitrary_bytes_and_query_strings_are_never_a_5xx() {
    let runtime = tokio::runtime::Runtime::new().unwrap();
    let app = nearimpact::app(&config());
    // Raw bodies (broken JSON, other encodings) and raw query strings (on every route that
    // reads one), as a client's own code might produce them.
    // Every character a URI's query may hold, percent signs with or without their digits.
    let query = "[A-Za-z0-9_.~&=%+,;:@/?!$'()*-]{0,40}";
    let cases = (
        prop::sample::select(PATHS.to_vec()),
        prop::collection::vec(any::<u8>(), 0..64),
        query,
    );
    runner(512)
        .run(&cases, |(path, bytes, query)| {
            let posted = call(
                &runtime,
                &app,
                post(&format!("{path}?{query}"), "*/*", &bytes),
            );
            check(&posted, &format!("POST {path}?{query} {bytes:?}"))?;
            let get = Request::builder()
                .uri(format!("/couples?{query}"))
                .body(Body::empty())
                .expect("a valid request");
            check(&call(&runtime, &app, get), &format!("GET /couples?{query}"))
        })
        .unwrap();
}

#[test]
fn a_struct_sent_as_an_array_is_a_422_naming_it() {
    // serde would read `[null, -40.0]` as the couples' two fields in order; the service must
    // not, since the document says `couples` is an object.
    let runtime = tokio::runtime::Runtime::new().unwrap();
    let app = nearimpact::app(&config());
    let body = json!({"swing": {"club_speed_mph": 100.0}, "couples": [null, -40.0]});
    let answer = call(
        &runtime,
        &app,
        post("/simulate", "application/json", body.to_string().as_bytes()),
    );
    assert_eq!(answer.status, StatusCode::UNPROCESSABLE_ENTITY);
    let doc: Value = serde_json::from_slice(&answer.body).unwrap();
    assert_eq!(doc["errors"][0]["field"], "couples", "{doc}");
    let mut swing = Map::new();
    swing.insert("swing".into(), json!([44.704]));
    let answer = call(
        &runtime,
        &app,
        post(
            "/couples",
            "application/json",
            Value::Object(swing).to_string().as_bytes(),
        ),
    );
    assert_eq!(answer.status, StatusCode::UNPROCESSABLE_ENTITY);
    let doc: Value = serde_json::from_slice(&answer.body).unwrap();
    assert_eq!(doc["errors"][0]["field"], "swing", "{doc}");
}

/// The object schema `schema` stands for, following a `$ref` and looking through
/// `oneOf [null, ...]`, or `None` if it is not an object.
fn object_schema<'a>(schema: &'a Value, doc: &'a Value) -> Option<&'a Value> {
    if let Some(reference) = schema["$ref"].as_str() {
        let name = reference.rsplit('/').next()?;
        return object_schema(&doc["components"]["schemas"][name], doc);
    }
    if let Some(options) = schema["oneOf"].as_array() {
        return options.iter().find_map(|o| object_schema(o, doc));
    }
    schema["properties"].is_object().then_some(schema)
}

/// The schema's fields as a positional array, in the schema's order: `example`'s value of
/// each, or `null`. Plain serde would read it as the struct.
fn positional(schema: &Value, example: &Value) -> Value {
    let properties = schema["properties"].as_object().unwrap();
    Value::Array(
        properties
            .keys()
            .map(|key| example.get(key).cloned().unwrap_or(Value::Null))
            .collect(),
    )
}

#[test]
fn every_object_of_every_request_sent_as_an_array_is_a_422_naming_it() {
    // Driven by the OpenAPI document, so that an object added to a request is covered too:
    // each request's example, with one of its objects (at the first or second level, or the
    // first item of a list of objects) replaced by its fields as an array.
    let runtime = tokio::runtime::Runtime::new().unwrap();
    let app = nearimpact::app(&config());
    let doc: Value = serde_json::from_str(&nearimpact::openapi_json()).unwrap();
    let mut checked = Vec::new();
    for (path, item) in doc["paths"].as_object().unwrap() {
        let Some(body) = item["post"]["requestBody"].get("content") else {
            continue;
        };
        // A route that takes only files (`POST /inspect`) has no JSON body to vary.
        let Some(json) = body.get("application/json") else {
            continue;
        };
        let request = object_schema(&json["schema"], &doc).unwrap();
        let example = request["examples"][0].clone();
        let example = if example.is_null() {
            request["example"].clone()
        } else {
            example
        };
        let mut variants = Vec::new();
        for (key, property) in request["properties"].as_object().unwrap() {
            let given = example.get(key).cloned().unwrap_or(json!({}));
            if let Some(schema) = object_schema(property, &doc) {
                variants.push((key.clone(), vec![key.clone()], positional(schema, &given)));
                for (inner, inner_property) in schema["properties"].as_object().unwrap() {
                    if let Some(inner_schema) = object_schema(inner_property, &doc) {
                        let inner_given = given.get(inner).cloned().unwrap_or(json!({}));
                        variants.push((
                            format!("{key}.{inner}"),
                            vec![key.clone(), inner.clone()],
                            positional(inner_schema, &inner_given),
                        ));
                    }
                }
            } else if let Some(schema) = object_schema(&property["items"], &doc) {
                let first = example.get(key).and_then(|list| list.get(0)).cloned();
                let array = positional(schema, &first.unwrap_or(json!({})));
                variants.push((format!("{key}[0]"), vec![key.clone()], json!([array])));
            }
        }
        for (field, pointer, replacement) in variants {
            let mut body = example.clone();
            let mut slot = &mut body;
            for key in &pointer {
                if slot.get(key).is_none() {
                    slot[key.as_str()] = json!({});
                }
                slot = &mut slot[key.as_str()];
            }
            *slot = replacement;
            let answer = call(
                &runtime,
                &app,
                post(path, "application/json", body.to_string().as_bytes()),
            );
            let doc: Value = serde_json::from_slice(&answer.body).unwrap();
            let shown: String = doc.to_string().chars().take(300).collect();
            assert_eq!(
                answer.status,
                StatusCode::UNPROCESSABLE_ENTITY,
                "{path} {body}: {shown}"
            );
            assert_eq!(
                doc["errors"][0]["field"],
                field.as_str(),
                "{path} {body}: {shown}"
            );
            // In words: what the object must be (an object with its fields, or for a value
            // of several forms such as `filter`, the forms), not serde's name for its Rust
            // type or for JSON's kinds.
            let message = doc["errors"][0]["message"].as_str().unwrap_or_default();
            let (_, must_be) = message.split_once(": must be ").unwrap_or_default();
            assert!(
                (must_be.starts_with("an object with ") || must_be.contains(" or "))
                    && ["struct", "sequence", "map"]
                        .iter()
                        .all(|jargon| !message.contains(jargon)),
                "{path} {field}: {message}"
            );
            checked.push(format!("{path} {field}"));
        }
    }
    // The objects of the four requests: their models, swings, ranges and the rest.
    for expected in [
        "/couples swings[0]",
        "/simulate couples",
        "/fit search.xi",
        "/couples/sweep y_frac",
    ] {
        assert!(
            checked.iter().any(|c| c == expected),
            "{expected} not in {checked:?}"
        );
    }
}
