//! The committed OpenAPI document is the one the code renders, and the one the service serves.

use serde_json::Value;

use crate::common::{ok_json, spawn_app};

const COMMITTED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/openapi/openapi.json");

#[test]
fn the_committed_openapi_document_is_the_one_the_code_renders() {
    let rendered = nearimpact::openapi_json();
    if std::env::var_os("UPDATE_OPENAPI").is_some() {
        std::fs::write(COMMITTED, &rendered).expect("rewrite openapi/openapi.json");
    }
    let committed = std::fs::read_to_string(COMMITTED).unwrap_or_default();
    assert!(
        committed == rendered,
        "openapi/openapi.json is out of date: run `UPDATE_OPENAPI=1 cargo test -p nearimpact \
         --test api openapi` and review the diff"
    );
}

#[tokio::test]
async fn get_openapi_json_serves_the_committed_bytes() {
    let app = spawn_app().await;
    let response = app.openapi_json().await;
    assert_eq!(response.status(), 200);
    let served = response.bytes().await.expect("a body");
    // While the file is being rewritten by the test above, compare with what it will hold.
    let committed = if std::env::var_os("UPDATE_OPENAPI").is_some() {
        nearimpact::openapi_json().into_bytes()
    } else {
        std::fs::read(COMMITTED).expect("openapi/openapi.json exists")
    };
    assert!(
        served == committed,
        "GET /openapi.json differs from the committed file"
    );
}

#[tokio::test]
async fn the_document_is_openapi_3_1_with_every_endpoint() {
    let app = spawn_app().await;
    let doc = ok_json(app.openapi_json().await).await;
    assert_eq!(doc["openapi"], "3.1.0");
    let paths = doc["paths"].as_object().unwrap();
    for (path, method) in [
        ("/healthz", "get"),
        ("/openapi.json", "get"),
        ("/model", "get"),
        ("/couples", "get"),
        ("/couples", "post"),
        ("/simulate", "post"),
        ("/fit", "post"),
    ] {
        assert!(
            paths[path][method].is_object(),
            "{method} {path} is documented"
        );
    }
}

/// Every property of every schema, with the schema's name: its own, or for a schema that is
/// only an `allOf` (a record flattened into another), its parts'. (The `allOf` beside a
/// schema's own properties holds the rules between them, whose branches repeat the fields.)
fn properties(doc: &Value) -> Vec<(String, String, Value)> {
    let mut out = Vec::new();
    for (name, schema) in doc["components"]["schemas"].as_object().unwrap() {
        let parts = match (schema["allOf"].as_array(), schema.get("properties")) {
            (Some(parts), None) => parts.clone(),
            _ => vec![schema.clone()],
        };
        for part in parts {
            if let Some(props) = part["properties"].as_object() {
                for (field, prop) in props {
                    out.push((name.clone(), field.clone(), prop.clone()));
                }
            }
        }
    }
    out
}

#[test]
fn every_schema_field_is_documented() {
    let doc: Value = serde_json::from_str(&nearimpact::openapi_json()).unwrap();
    let props = properties(&doc);
    assert!(props.len() > 100, "the schemas have their fields");
    for (schema, field, prop) in props {
        // An optional object is `oneOf: [null, {$ref, description}]`.
        let description = prop["description"]
            .as_str()
            .or_else(|| {
                prop["oneOf"]
                    .as_array()?
                    .iter()
                    .find_map(|branch| branch["description"].as_str())
            })
            .unwrap_or_default();
        assert!(
            description.len() > 5,
            "{schema}.{field} has no description: {prop}"
        );
    }
}

#[test]
fn request_schemas_are_closed_to_unknown_fields() {
    let doc: Value = serde_json::from_str(&nearimpact::openapi_json()).unwrap();
    let schemas = &doc["components"]["schemas"];
    for name in [
        "CouplesRequest",
        "SwingSpec",
        "ModelSpec",
        "SimulateRequest",
        "CouplesOverride",
        "FitRequest",
        "MeasuredSpec",
        "FitSearchSpec",
        "XiRange",
        "FractionRange",
        "SweepRequest",
        "SweepSwingSpec",
        "BatchSwing",
    ] {
        assert_eq!(schemas[name]["additionalProperties"], false, "{name}");
    }
}

#[test]
fn the_request_schemas_carry_the_papers_cases_as_examples() {
    let doc: Value = serde_json::from_str(&nearimpact::openapi_json()).unwrap();
    let schemas = &doc["components"]["schemas"];
    // Section VII: 100 mph, δ = 0.0784 m, ξ = 1, y = 0.5 y_max.
    let swing = &schemas["SwingSpec"]["example"];
    assert_eq!(swing["club_speed_mph"], 100.0);
    assert_eq!(swing["delta_m"], 0.0784);
    assert_eq!(swing["xi"], 1.0);
    assert_eq!(swing["y_frac"], 0.5);
    assert_eq!(schemas["CouplesRequest"]["examples"][0]["swing"], *swing);
    assert_eq!(schemas["SimulateRequest"]["example"]["swing"], *swing);
    // MacKenzie's golfer: 116.5 mph, 456 N, 55.8 N m, −59.1 N m.
    let measured = &schemas["FitRequest"]["example"]["measured"];
    assert_eq!(measured["club_speed_mph"], 116.5);
    assert_eq!(measured["force_n"], 456.0);
    assert_eq!(measured["moment_of_force_n_m"], 55.8);
    assert_eq!(measured["k_alpha_n_m"], -59.1);
}
