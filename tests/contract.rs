//! The committed OpenAPI document and the server agree, both ways.
//!
//! A table of requests — every example of the README, and each rule's valid and invalid
//! cases — is validated against `openapi/openapi.json` with a JSON Schema validator and sent
//! to a live server. A request the schema accepts is answered 200, or refused only as
//! `infeasible` (what JSON Schema cannot state: the model's geometry, `sin α ≈ 0`, overflow)
//! or `limit-exceeded`; a request the schema refuses is answered 422 `invalid-input` (or
//! `limit-exceeded`, for a limit the document also states). Each case also says by hand what
//! the schema and the server must answer, so that the table is no restatement of either.
//!
//! Then: every example in the document validates against its own schema, and every response
//! example is the service's answer to the request it was captured from.

#[allow(dead_code)] // each test binary uses its own part of the shared helper
#[path = "common/mod.rs"]
mod common;

use std::sync::OnceLock;

use common::{spawn_app, TestApp};
use jsonschema::Validator;
use serde_json::{json, Value};

const DOCUMENT: &str = include_str!("../openapi/openapi.json");
const INFEASIBLE: &str = "urn:nearimpact:problem:infeasible";
const INVALID: &str = "urn:nearimpact:problem:invalid-input";
const LIMIT: &str = "urn:nearimpact:problem:limit-exceeded";

fn document() -> &'static Value {
    static DOC: OnceLock<Value> = OnceLock::new();
    DOC.get_or_init(|| serde_json::from_str(DOCUMENT).expect("the document is JSON"))
}

/// A validator for the schema at `pointer` in the document (`/components/schemas/SwingSpec`),
/// whose `$ref`s resolve against the document's components.
fn validator(pointer: &str) -> Validator {
    let doc = document();
    let schema = doc
        .pointer(pointer)
        .unwrap_or_else(|| panic!("{pointer} is in the document"));
    let root = json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "allOf": [schema],
        "components": doc["components"],
    });
    jsonschema::draft202012::new(&root).unwrap_or_else(|e| panic!("{pointer}: {e}"))
}

/// Why `instance` breaks the schema at `pointer`, empty when it keeps it.
fn violations(pointer: &str, instance: &Value) -> Vec<String> {
    validator(pointer)
        .iter_errors(instance)
        .map(|e| format!("{} at {}", e, e.instance_path()))
        .collect()
}

/// Where a request goes.
#[derive(Debug, Clone, Copy)]
enum Route {
    /// `GET /couples`, the object's fields as query parameters.
    GetCouples,
    PostCouples,
    Sweep,
    Simulate,
    Fit,
    /// `POST /inverse`, the JSON form.
    Inverse,
}

impl Route {
    fn path(self) -> &'static str {
        match self {
            Route::GetCouples | Route::PostCouples => "/couples",
            Route::Sweep => "/couples/sweep",
            Route::Simulate => "/simulate",
            Route::Fit => "/fit",
            Route::Inverse => "/inverse",
        }
    }

    /// The schema of the request, as the document has it.
    fn schema_pointer(self) -> String {
        let (path, method) = match self {
            Route::GetCouples => return "/components/schemas/SwingSpec".to_string(),
            other => (other.path().replace('/', "~1"), "post"),
        };
        format!("/paths/{path}/{method}/requestBody/content/application~1json/schema")
    }
}

/// What the schema and the server must say of a request.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Expect {
    /// Schema-valid and answered 200.
    Ok,
    /// Schema-valid, and refused as physically infeasible.
    Infeasible,
    /// Schema-valid, and refused as over a limit.
    Limit,
    /// Schema-invalid, and refused as over a limit (the document states the default limit).
    InvalidLimit,
    /// Schema-invalid, and refused as invalid input.
    Invalid,
}

impl Expect {
    fn schema_valid(self) -> bool {
        matches!(self, Expect::Ok | Expect::Infeasible | Expect::Limit)
    }

    /// The status and problem type the server must answer with.
    fn answer(self) -> (u16, Option<&'static str>) {
        match self {
            Expect::Ok => (200, None),
            Expect::Infeasible => (422, Some(INFEASIBLE)),
            Expect::Limit | Expect::InvalidLimit => (422, Some(LIMIT)),
            Expect::Invalid => (422, Some(INVALID)),
        }
    }
}

struct Case {
    what: &'static str,
    route: Route,
    request: Value,
    expect: Expect,
}

fn case(what: &'static str, route: Route, request: Value, expect: Expect) -> Case {
    Case {
        what,
        route,
        request,
        expect,
    }
}

/// Every example of the README, each rule's valid and invalid cases, and what JSON Schema
/// cannot state.
fn cases() -> Vec<Case> {
    use Expect::*;
    use Route::*;
    let mackenzie = json!({"force_n": 456, "moment_of_force_n_m": 55.8, "k_alpha_n_m": -59.1, "club_speed_mph": 116.5});
    let small_box = json!({"delta_in": [3], "xi": {"min": 0.8, "max": 1.0, "steps": 3}, "y_frac": {"min": 0.25, "max": 0.5, "steps": 2}});
    let fit_with = |search: Value| json!({"measured": mackenzie, "search": search});
    let fit_measured = |measured: Value| json!({"measured": measured, "search": small_box});
    let sweep_with = |swing: Value, xi: Value, y_frac: Value| {
        let mut body = json!({"swing": swing, "xi": xi});
        if !y_frac.is_null() {
            body["y_frac"] = y_frac;
        }
        body
    };
    let mph = json!({"club_speed_mph": 100});
    // The example recording (examples/recordings/swing.json), and it edited.
    let swing: Value = serde_json::from_str(include_str!("../examples/recordings/swing.json"))
        .expect("swing.json is JSON");
    let recording = |edit: &dyn Fn(&mut Value)| {
        let mut body = swing.clone();
        edit(&mut body);
        body
    };
    let frames = |body: &mut Value, n: usize| {
        for key in ["t_s", "hands_m", "head_m", "hub_m"] {
            let kept: Vec<Value> = body["motion"][key].as_array().unwrap()[..n].to_vec();
            body["motion"][key] = Value::Array(kept);
        }
    };
    let many_swings: Vec<Value> = (0..10_001)
        .map(|_| json!({"club_speed_mph": 100}))
        .collect();
    vec![
        // The README's examples.
        case(
            "README: GET /couples",
            GetCouples,
            json!({"club_speed_mph": 100, "xi": 1, "y_frac": 0.5}),
            Ok,
        ),
        case(
            "README: POST /couples, one swing",
            PostCouples,
            json!({"swing": {"club_speed_mph": 100, "delta_in": 3, "xi": 1.1, "y_in": 6}}),
            Ok,
        ),
        case(
            "README: POST /couples, a batch with an entry out of bounds",
            PostCouples,
            json!({"model": {"club_length_m": 1.092}, "swings": [{"club_speed_mph": 100, "y_frac": 0.5}, {"club_speed_mph": 100, "y_frac": 1.5}]}),
            Ok,
        ),
        case(
            "README: a batch as a table",
            PostCouples,
            json!({"swings": [{"club_speed_mph": 90}, {"club_speed_mph": 100}]}),
            Ok,
        ),
        case(
            "README: POST /simulate",
            Simulate,
            json!({"swing": {"club_speed_mph": 100}, "t_start_s": -0.002, "t_end_s": 0.002, "sample_interval_s": 0.001}),
            Ok,
        ),
        case(
            "README: POST /simulate, defaults",
            Simulate,
            json!({"swing": {"club_speed_mph": 100}}),
            Ok,
        ),
        case(
            "README: POST /simulate, figure",
            Simulate,
            json!({"swing": {"club_speed_mph": 100, "xi": 1.0, "y_frac": 0.5}}),
            Ok,
        ),
        case("README: POST /fit", Fit, json!({"measured": mackenzie}), Ok),
        case("README: POST /inverse", Inverse, swing.clone(), Ok),
        case(
            "README: POST /couples/sweep",
            Sweep,
            sweep_with(
                mph.clone(),
                json!([0.8, 1.0]),
                json!({"min": 0, "max": 1, "steps": 3}),
            ),
            Ok,
        ),
        case(
            "README: POST /couples/sweep, three curves",
            Sweep,
            sweep_with(
                json!({"club_speed_mph": 100, "delta_m": 0.0784}),
                json!([0.8, 1.0, 1.2]),
                json!({"min": 0, "max": 1, "steps": 51}),
            ),
            Ok,
        ),
        case(
            "README: POST /couples/sweep, one ξ",
            Sweep,
            sweep_with(mph.clone(), json!([1]), Value::Null),
            Ok,
        ),
        // The marked swing of a sweep: ξ > 0 and y/y_max in [0, 1], as the swing's own.
        case(
            "sweep: mark at the line's ends",
            Sweep,
            json!({"swing": mph.clone(), "xi": [1.0], "mark": {"xi": 1e-3, "y_frac": 1.0}}),
            Ok,
        ),
        case(
            "sweep: mark at ξ = 0",
            Sweep,
            json!({"swing": mph.clone(), "xi": [1.0], "mark": {"xi": 0.0, "y_frac": 0.0}}),
            Invalid,
        ),
        case(
            "sweep: mark beyond the line",
            Sweep,
            json!({"swing": mph.clone(), "xi": [1.0], "mark": {"xi": 1.0, "y_frac": 1.5}}),
            Invalid,
        ),
        case(
            "README: the error example",
            PostCouples,
            json!({"model": {"club_length_m": -1}, "swing": {"club_speed_mph": 100}}),
            Invalid,
        ),
        // Exactly one speed.
        case(
            "GET: speed in m/s",
            GetCouples,
            json!({"club_speed_m_s": 44.704}),
            Ok,
        ),
        case(
            "GET: both speeds",
            GetCouples,
            json!({"club_speed_m_s": 44.704, "club_speed_mph": 100.0, "xi": 1}),
            Invalid,
        ),
        case("GET: no speed", GetCouples, json!({"xi": 1}), Invalid),
        case(
            "swing: both speeds",
            PostCouples,
            json!({"swing": {"club_speed_m_s": 44.704, "club_speed_mph": 100}}),
            Invalid,
        ),
        case(
            "swing: no speed",
            PostCouples,
            json!({"swing": {"xi": 1}}),
            Invalid,
        ),
        case(
            "simulate: both speeds",
            Simulate,
            json!({"swing": {"club_speed_m_s": 44.704, "club_speed_mph": 100}}),
            Invalid,
        ),
        case("simulate: no swing", Simulate, json!({}), Invalid),
        case(
            "sweep: both speeds",
            Sweep,
            sweep_with(
                json!({"club_speed_m_s": 44.704, "club_speed_mph": 100}),
                json!([1]),
                Value::Null,
            ),
            Invalid,
        ),
        case(
            "sweep: no speed",
            Sweep,
            sweep_with(json!({"delta_m": 0.0784}), json!([1]), Value::Null),
            Invalid,
        ),
        case(
            "fit: speed in m/s",
            Fit,
            fit_measured(
                json!({"force_n": 456, "moment_of_force_n_m": 55.8, "k_alpha_n_m": -59.1, "club_speed_m_s": 52.08}),
            ),
            Ok,
        ),
        case(
            "fit: both speeds",
            Fit,
            fit_measured(
                json!({"force_n": 456, "moment_of_force_n_m": 55.8, "k_alpha_n_m": -59.1, "club_speed_m_s": 52.08, "club_speed_mph": 116.5}),
            ),
            Invalid,
        ),
        case(
            "fit: no speed",
            Fit,
            fit_measured(
                json!({"force_n": 456, "moment_of_force_n_m": 55.8, "k_alpha_n_m": -59.1}),
            ),
            Invalid,
        ),
        // At most one δ, at most one position.
        case(
            "GET: both δ",
            GetCouples,
            json!({"club_speed_mph": 100, "delta_m": 0.0762, "delta_in": 3}),
            Invalid,
        ),
        case(
            "swing: δ in inches",
            PostCouples,
            json!({"swing": {"club_speed_mph": 100, "delta_in": 3}}),
            Ok,
        ),
        case(
            "swing: both δ",
            PostCouples,
            json!({"swing": {"club_speed_mph": 100, "delta_m": 0.0762, "delta_in": 3}}),
            Invalid,
        ),
        case(
            "sweep: both δ",
            Sweep,
            sweep_with(
                json!({"club_speed_mph": 100, "delta_m": 0.0762, "delta_in": 3}),
                json!([1]),
                Value::Null,
            ),
            Invalid,
        ),
        case(
            "swing: y in metres",
            PostCouples,
            json!({"swing": {"club_speed_mph": 100, "y_m": 0.1}}),
            Ok,
        ),
        case(
            "swing: y_m and y_frac",
            PostCouples,
            json!({"swing": {"club_speed_mph": 100, "y_m": 0.1, "y_frac": 0.5}}),
            Invalid,
        ),
        case(
            "swing: y_in and y_m",
            PostCouples,
            json!({"swing": {"club_speed_mph": 100, "y_in": 4, "y_m": 0.1}}),
            Invalid,
        ),
        case(
            "GET: y_in and y_frac",
            GetCouples,
            json!({"club_speed_mph": 100, "y_in": 4, "y_frac": 0.5}),
            Invalid,
        ),
        case(
            "fit: δ in metres",
            Fit,
            fit_with(json!({"delta_m": [0.0762], "xi": {"min": 1, "max": 1, "steps": 1}})),
            Ok,
        ),
        case(
            "fit: both δ lists",
            Fit,
            fit_with(json!({"delta_m": [0.0762], "delta_in": [3]})),
            Invalid,
        ),
        // `swing` xor `swings`.
        case(
            "couples: swing and swings",
            PostCouples,
            json!({"swing": {"club_speed_mph": 100}, "swings": [{"club_speed_mph": 100}]}),
            Invalid,
        ),
        case(
            "couples: neither",
            PostCouples,
            json!({"model": {"club_mass_kg": 0.4}}),
            Invalid,
        ),
        case(
            "couples: an empty batch",
            PostCouples,
            json!({"swings": []}),
            Ok,
        ),
        case(
            "batch: a swing breaking a rule is an entry",
            PostCouples,
            json!({"swings": [{"club_speed_mph": 100, "club_speed_m_s": 44.704}, {}]}),
            Ok,
        ),
        case(
            "batch: a wrong type refuses the batch",
            PostCouples,
            json!({"swings": [{"club_speed_mph": "fast"}]}),
            Invalid,
        ),
        // One clock.
        case(
            "inverse: the frame rate instead of the times",
            Inverse,
            recording(&|b| {
                b["motion"].as_object_mut().unwrap().remove("t_s");
                b["motion"]["frame_rate_hz"] = json!(1000);
            }),
            Ok,
        ),
        case(
            "inverse: both clocks",
            Inverse,
            recording(&|b| b["motion"]["frame_rate_hz"] = json!(1000)),
            Invalid,
        ),
        case(
            "inverse: no clock",
            Inverse,
            recording(&|b| {
                b["motion"].as_object_mut().unwrap().remove("t_s");
            }),
            Invalid,
        ),
        // Bounds of each value alone.
        case(
            "swing: ξ = 0",
            PostCouples,
            json!({"swing": {"club_speed_mph": 100, "xi": 0}}),
            Invalid,
        ),
        case(
            "GET: ξ < 0",
            GetCouples,
            json!({"club_speed_mph": 100, "xi": -1}),
            Invalid,
        ),
        case(
            "swing: speed 0",
            PostCouples,
            json!({"swing": {"club_speed_m_s": 0}}),
            Invalid,
        ),
        case(
            "swing: δ 0",
            PostCouples,
            json!({"swing": {"club_speed_mph": 100, "delta_m": 0}}),
            Invalid,
        ),
        case(
            "swing: y_frac 1",
            PostCouples,
            json!({"swing": {"club_speed_mph": 100, "y_frac": 1}}),
            Ok,
        ),
        case(
            "swing: y_frac 1.5",
            PostCouples,
            json!({"swing": {"club_speed_mph": 100, "y_frac": 1.5}}),
            Invalid,
        ),
        case(
            "GET: y_m < 0",
            GetCouples,
            json!({"club_speed_mph": 100, "y_m": -0.01}),
            Invalid,
        ),
        case(
            "model: mass 0",
            PostCouples,
            json!({"model": {"club_mass_kg": 0}, "swing": mph}),
            Invalid,
        ),
        case(
            "model: no squaring inertia",
            PostCouples,
            json!({"model": {"squaring_inertia_kg_m2": 0}, "swing": mph}),
            Ok,
        ),
        case(
            "model: negative squaring inertia",
            PostCouples,
            json!({"model": {"squaring_inertia_kg_m2": -0.01}, "swing": mph}),
            Invalid,
        ),
        case(
            "simulate: t_start_s > 0",
            Simulate,
            json!({"swing": mph, "t_start_s": 0.001}),
            Invalid,
        ),
        case(
            "simulate: t_end_s < 0",
            Simulate,
            json!({"swing": mph, "t_end_s": -0.001}),
            Invalid,
        ),
        case(
            "simulate: interval 0",
            Simulate,
            json!({"swing": mph, "sample_interval_s": 0}),
            Invalid,
        ),
        case(
            "simulate: couples overridden",
            Simulate,
            json!({"swing": mph, "couples": {"k_alpha_n_m": 0}}),
            Ok,
        ),
        case(
            "fit: force 0",
            Fit,
            fit_measured(
                json!({"force_n": 0, "moment_of_force_n_m": 55.8, "k_alpha_n_m": -59.1, "club_speed_mph": 116.5}),
            ),
            Invalid,
        ),
        case(
            "fit: moment 0",
            Fit,
            fit_measured(
                json!({"force_n": 456, "moment_of_force_n_m": 0, "k_alpha_n_m": -59.1, "club_speed_mph": 116.5}),
            ),
            Invalid,
        ),
        case(
            "fit: couple 0",
            Fit,
            fit_measured(
                json!({"force_n": 456, "moment_of_force_n_m": 55.8, "k_alpha_n_m": 0.0, "club_speed_mph": 116.5}),
            ),
            Invalid,
        ),
        case(
            "fit: ξ min 0",
            Fit,
            fit_with(json!({"xi": {"min": 0, "max": 1, "steps": 2}})),
            Invalid,
        ),
        case(
            "fit: y_frac max 1.5",
            Fit,
            fit_with(json!({"y_frac": {"min": 0, "max": 1.5, "steps": 2}})),
            Invalid,
        ),
        case(
            "fit: steps 0",
            Fit,
            fit_with(json!({"xi": {"min": 1, "max": 1, "steps": 0}})),
            Invalid,
        ),
        case(
            "fit: an empty δ list",
            Fit,
            fit_with(json!({"delta_in": []})),
            Invalid,
        ),
        case(
            "fit: a δ < 0",
            Fit,
            fit_with(json!({"delta_in": [-1]})),
            Invalid,
        ),
        case(
            "sweep: no ξ",
            Sweep,
            sweep_with(mph.clone(), json!([]), Value::Null),
            Invalid,
        ),
        case(
            "sweep: ξ 0",
            Sweep,
            sweep_with(mph.clone(), json!([0]), Value::Null),
            Invalid,
        ),
        case(
            "sweep: steps 0",
            Sweep,
            sweep_with(
                mph.clone(),
                json!([1]),
                json!({"min": 0, "max": 1, "steps": 0}),
            ),
            Invalid,
        ),
        case(
            "fit: steps as a whole number with a fraction part of 0",
            Fit,
            fit_with(json!({"xi": {"min": 0.8, "max": 1.0, "steps": 3.0}})),
            Ok,
        ),
        case(
            "sweep: steps 2.5",
            Sweep,
            sweep_with(
                mph.clone(),
                json!([1]),
                json!({"min": 0, "max": 1, "steps": 2.5}),
            ),
            Invalid,
        ),
        case(
            "inverse: a frame rate below 10 Hz",
            Inverse,
            recording(&|b| {
                b["motion"].as_object_mut().unwrap().remove("t_s");
                b["motion"]["frame_rate_hz"] = json!(5);
            }),
            Invalid,
        ),
        case(
            "inverse: a point of 4 coordinates",
            Inverse,
            recording(&|b| b["motion"]["head_m"][3] = json!([1, 2, 3, 4])),
            Invalid,
        ),
        case(
            "inverse: a coordinate beyond 1e6 m",
            Inverse,
            recording(&|b| b["motion"]["head_m"][3][0] = json!(2e6)),
            Invalid,
        ),
        case(
            "inverse: a time beyond 1e9 s",
            Inverse,
            recording(&|b| b["motion"]["t_s"][40] = json!(2e9)),
            Invalid,
        ),
        case(
            "inverse: a cutoff of 0",
            Inverse,
            recording(&|b| b["filter"] = json!({"cutoff_hz": 0})),
            Invalid,
        ),
        case(
            "inverse: a given cutoff",
            Inverse,
            recording(&|b| b["filter"] = json!({"cutoff_hz": 40})),
            Ok,
        ),
        case(
            "inverse: no filter",
            Inverse,
            recording(&|b| b["filter"] = json!("none")),
            Ok,
        ),
        case(
            "inverse: a filter of another name",
            Inverse,
            recording(&|b| b["filter"] = json!("smooth")),
            Invalid,
        ),
        case(
            "inverse: gravity and an impact time, or null for none",
            Inverse,
            recording(&|b| {
                b["gravity_m_s2"] = json!([0, 0, -9.81]);
                b["impact_t_s"] = json!(0.035);
            }),
            Ok,
        ),
        case(
            "inverse: gravity null and impact null",
            Inverse,
            recording(&|b| {
                b["gravity_m_s2"] = Value::Null;
                b["impact_t_s"] = Value::Null;
            }),
            Ok,
        ),
        case(
            "inverse: a missing point is null",
            Inverse,
            recording(&|b| b["motion"]["head_m"][20] = Value::Null),
            Ok,
        ),
        case(
            "inverse: a fixed hub",
            Inverse,
            recording(&|b| b["motion"]["hub_m"] = json!([1.2, -0.45, 1.56])),
            Ok,
        ),
        case(
            "inverse: each impact estimator",
            Inverse,
            recording(&|b| b["impact_estimator"] = json!("local_polynomial")),
            Ok,
        ),
        case(
            "inverse: the pendulum fit asked for",
            Inverse,
            recording(&|b| b["impact_estimator"] = json!("pendulum_fit")),
            Ok,
        ),
        case(
            "inverse: an estimator of another name",
            Inverse,
            recording(&|b| b["impact_estimator"] = json!("spline")),
            Invalid,
        ),
        // Absent or a value, never null; types; unknown fields.
        case(
            "swing: ξ null",
            PostCouples,
            json!({"swing": {"club_speed_mph": 100, "xi": null}}),
            Invalid,
        ),
        case(
            "couples: model null",
            PostCouples,
            json!({"model": null, "swing": mph}),
            Invalid,
        ),
        case(
            "fit: search null",
            Fit,
            json!({"measured": mackenzie, "search": null}),
            Invalid,
        ),
        case(
            "GET: ξ not a number",
            GetCouples,
            json!({"club_speed_mph": 100, "xi": "one"}),
            Invalid,
        ),
        case(
            "swing: an unknown field",
            PostCouples,
            json!({"swing": {"club_speed_mph": 100, "xii": 1}}),
            Invalid,
        ),
        case(
            "GET: an unknown parameter",
            GetCouples,
            json!({"club_speed_mph": 100, "figure": "x"}),
            Invalid,
        ),
        case(
            "inverse: model null",
            Inverse,
            recording(&|b| b["model"] = Value::Null),
            Invalid,
        ),
        case(
            "inverse: an unknown field",
            Inverse,
            recording(&|b| b["motion"]["grip_m"] = json!([])),
            Invalid,
        ),
        // What JSON Schema cannot state: infeasible.
        case(
            "swing: y past the end of the line",
            PostCouples,
            json!({"swing": {"club_speed_mph": 100, "y_m": 0.5}}),
            Infeasible,
        ),
        case(
            "GET: y past the end of the line, in inches",
            GetCouples,
            json!({"club_speed_mph": 100, "y_in": 20}),
            Infeasible,
        ),
        case(
            "swing: the arms in line, sin α ≈ 0",
            PostCouples,
            json!({"swing": {"club_speed_mph": 100, "delta_m": 1e-14, "y_frac": 0}}),
            Infeasible,
        ),
        case(
            "swing: δ ≥ 2 R1",
            PostCouples,
            json!({"swing": {"club_speed_mph": 100, "delta_m": 2}}),
            Infeasible,
        ),
        case(
            "swing: a speed beyond double precision",
            GetCouples,
            json!({"club_speed_m_s": 1e200}),
            Infeasible,
        ),
        case(
            "model: centre of mass beyond the club",
            PostCouples,
            json!({"model": {"club_cm_distance_m": 1.5}, "swing": mph}),
            Infeasible,
        ),
        case(
            "model: more inertia than the mass allows",
            PostCouples,
            json!({"model": {"club_inertia_cm_kg_m2": 5}, "swing": mph}),
            Infeasible,
        ),
        case(
            "simulate: a window of one sample",
            Simulate,
            json!({"swing": mph, "t_start_s": 0, "t_end_s": 0}),
            Infeasible,
        ),
        case(
            "fit: ξ max below min",
            Fit,
            fit_with(json!({"xi": {"min": 1.2, "max": 0.8, "steps": 3}})),
            Infeasible,
        ),
        case(
            "fit: one step for two ends",
            Fit,
            fit_with(json!({"xi": {"min": 0.8, "max": 1.2, "steps": 1}})),
            Infeasible,
        ),
        case(
            "sweep: y_frac max below min",
            Sweep,
            sweep_with(
                mph.clone(),
                json!([1]),
                json!({"min": 0.8, "max": 0.2, "steps": 3}),
            ),
            Infeasible,
        ),
        case(
            "sweep: δ ≥ 2 R1",
            Sweep,
            sweep_with(
                json!({"club_speed_mph": 100, "delta_m": 2}),
                json!([1]),
                Value::Null,
            ),
            Infeasible,
        ),
        case(
            "GET: a speed in mph that is 0 in m/s",
            GetCouples,
            json!({"club_speed_mph": 5e-324}),
            Infeasible,
        ),
        case(
            "fit: a measured speed in mph that is 0 in m/s",
            Fit,
            fit_measured(
                json!({"force_n": 456, "moment_of_force_n_m": 55.8, "k_alpha_n_m": -59.1, "club_speed_mph": 5e-324}),
            ),
            Infeasible,
        ),
        case(
            "fit: a δ in inches that is 0 in metres",
            Fit,
            fit_with(json!({"delta_in": [5e-324]})),
            Infeasible,
        ),
        case(
            "swing: a δ in inches that is 0 in metres",
            PostCouples,
            json!({"swing": {"club_speed_mph": 100, "delta_in": 5e-324}}),
            Infeasible,
        ),
        case(
            "inverse: fewer frames than the method needs",
            Inverse,
            recording(&|b| frames(b, 5)),
            Infeasible,
        ),
        case(
            "inverse: arrays of different lengths",
            Inverse,
            recording(&|b| {
                b["motion"]["head_m"].as_array_mut().unwrap().pop();
            }),
            Infeasible,
        ),
        case(
            "inverse: time not increasing",
            Inverse,
            recording(&|b| b["motion"]["t_s"][10] = json!(0.009)),
            Infeasible,
        ),
        case(
            "inverse: points of 2 and 3 coordinates",
            Inverse,
            recording(&|b| b["motion"]["head_m"][3] = json!([1, 2])),
            Infeasible,
        ),
        case(
            "inverse: a club that is not rigid",
            Inverse,
            recording(&|b| b["motion"]["head_m"][30][2] = json!(0.5)),
            Infeasible,
        ),
        case(
            "inverse: a cutoff above the Nyquist frequency",
            Inverse,
            recording(&|b| b["filter"] = json!({"cutoff_hz": 600})),
            Infeasible,
        ),
        case(
            "inverse: gravity of 2 components in a 3-D lab",
            Inverse,
            recording(&|b| b["gravity_m_s2"] = json!([0, -9.81])),
            Infeasible,
        ),
        case(
            "inverse: an impact time after the recording",
            Inverse,
            recording(&|b| b["impact_t_s"] = json!(1.0)),
            Infeasible,
        ),
        case(
            "inverse: the pendulum fit without a hub",
            Inverse,
            recording(&|b| {
                b["motion"].as_object_mut().unwrap().remove("hub_m");
                b["impact_estimator"] = json!("pendulum_fit");
            }),
            Infeasible,
        ),
        case(
            "inverse: a marker in no frame",
            Inverse,
            recording(&|b| {
                let n = b["motion"]["head_m"].as_array().unwrap().len();
                b["motion"]["head_m"] = Value::Array(vec![Value::Null; n]);
            }),
            Infeasible,
        ),
        // Limits.
        case(
            "inverse: more frames than --max-frames",
            Inverse,
            json!({"motion": {
                "frame_rate_hz": 1000,
                "hands_m": vec![Value::Null; 200_001],
                "head_m": vec![Value::Null; 200_001]
            }}),
            Limit,
        ),
        case(
            "simulate: a window over 1 s",
            Simulate,
            json!({"swing": mph, "t_start_s": -0.8, "t_end_s": 0.8}),
            Limit,
        ),
        case(
            "simulate: a window start before −1 s",
            Simulate,
            json!({"swing": mph, "t_start_s": -2}),
            InvalidLimit,
        ),
        case(
            "fit: more cells than the limit",
            Fit,
            fit_with(
                json!({"delta_m": [0.05, 0.06], "xi": {"min": 0.8, "max": 1.2, "steps": 4_000_000}, "y_frac": {"min": 0, "max": 1, "steps": 2}}),
            ),
            Limit,
        ),
        case(
            "sweep: more rows than the limit",
            Sweep,
            sweep_with(
                mph.clone(),
                json!([0.8, 1.0]),
                json!({"min": 0, "max": 1, "steps": 10_000}),
            ),
            Limit,
        ),
        case(
            "couples: a batch over the limit",
            PostCouples,
            json!({"swings": many_swings}),
            InvalidLimit,
        ),
    ]
}

/// `k=v&...` of an object of plain values, as a client writes the query parameters of an
/// exploded form-style object.
fn query_string(object: &Value) -> String {
    let pairs = object.as_object().expect("a query is an object");
    let mut query = form_urlencoded::Serializer::new(String::new());
    for (k, v) in pairs {
        match v {
            Value::String(s) => query.append_pair(k, s),
            other => query.append_pair(k, &other.to_string()),
        };
    }
    query.finish()
}

async fn send(app: &TestApp, case: &Case) -> (u16, Value) {
    let response = match case.route {
        Route::GetCouples => app.get_couples(&query_string(&case.request)).await,
        route => app.post_json(route.path(), &case.request).await,
    };
    let status = response.status().as_u16();
    let body = response.json::<Value>().await.unwrap_or(Value::Null);
    (status, body)
}

#[tokio::test]
async fn the_schema_and_the_server_agree_on_every_request_of_the_table() {
    let app = spawn_app().await;
    let mut disagreements = Vec::new();
    for case in cases() {
        let pointer = case.route.schema_pointer();
        let broken = violations(&pointer, &case.request);
        let (status, body) = send(&app, &case).await;
        let problem_type = body["type"].as_str();
        let (expected_status, expected_type) = case.expect.answer();
        let schema_agrees = broken.is_empty() == case.expect.schema_valid();
        let server_agrees =
            status == expected_status && (expected_type.is_none() || problem_type == expected_type);
        // The property itself, whatever the table says: schema-valid ⇔ not refused for a
        // schema reason.
        let refused_as_invalid = problem_type == Some(INVALID);
        let refused = (400..500).contains(&status);
        let consistent = if broken.is_empty() {
            !refused_as_invalid
        } else {
            refused && problem_type != Some(INFEASIBLE)
        };
        if !(schema_agrees && server_agrees && consistent) {
            disagreements.push(format!(
                "{}: expected {:?}; schema: {:?}; server: {status} {}",
                case.what,
                case.expect,
                broken,
                serde_json::to_string(&body["errors"]).unwrap_or_default()
            ));
        }
    }
    assert!(
        disagreements.is_empty(),
        "{} disagreements:\n{}",
        disagreements.len(),
        disagreements.join("\n")
    );
}

#[test]
fn the_document_states_the_default_limits() {
    let config = nearimpact::Config::default();
    let schemas = &document()["components"]["schemas"];
    let swings = &schemas["CouplesRequest"]["properties"]["swings"];
    assert_eq!(swings["maxItems"], config.max_batch);
    assert_eq!(
        schemas["SweepRequest"]["properties"]["xi"]["maxItems"],
        config.max_batch
    );
    for range in ["XiRange", "FractionRange"] {
        assert_eq!(
            schemas[range]["properties"]["steps"]["maximum"], config.max_fit_cells,
            "{range}"
        );
    }
    let delta = &schemas["FitSearchSpec"]["properties"]["delta_in"];
    assert_eq!(delta["maxItems"], config.max_fit_cells);
}

#[test]
fn the_document_names_the_infeasible_problem_type() {
    let doc = document();
    assert!(doc["info"]["description"]
        .as_str()
        .unwrap()
        .contains(INFEASIBLE));
    let problem_type = &doc["components"]["schemas"]["Problem"]["properties"]["type"];
    assert!(problem_type["description"]
        .as_str()
        .unwrap()
        .contains("`infeasible`"));
}

/// Every `example` and `examples` entry under `value`, with the JSON pointer of the schema
/// (or media type) that carries it.
fn examples_in(value: &Value, pointer: &str, out: &mut Vec<(String, Value)>) {
    match value {
        Value::Object(map) => {
            // A schema's examples describe the schema; a media type's, its `schema`.
            let target = if map.contains_key("schema") && !map.contains_key("type") {
                format!("{pointer}/schema")
            } else {
                pointer.to_string()
            };
            if let Some(example) = map.get("example") {
                out.push((target.clone(), example.clone()));
            }
            if let Some(Value::Array(examples)) = map.get("examples") {
                for example in examples {
                    out.push((target.clone(), example.clone()));
                }
            }
            for (key, child) in map {
                if key == "example" || key == "examples" {
                    continue;
                }
                let escaped = key.replace('~', "~0").replace('/', "~1");
                examples_in(child, &format!("{pointer}/{escaped}"), out);
            }
        }
        Value::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                examples_in(item, &format!("{pointer}/{i}"), out);
            }
        }
        _ => {}
    }
}

#[test]
fn every_example_of_the_document_validates_against_its_own_schema() {
    let mut examples = Vec::new();
    examples_in(&document()["components"], "/components", &mut examples);
    examples_in(&document()["paths"], "/paths", &mut examples);
    assert!(examples.len() > 60, "{} examples", examples.len());
    let mut broken = Vec::new();
    for (pointer, example) in &examples {
        // The examples of a `oneOf` branch of the rules are none; a media type's example of
        // CSV, SVG or text is a string for a string schema.
        let errors = violations(pointer, example);
        if !errors.is_empty() {
            broken.push(format!("{pointer}: {errors:?}"));
        }
    }
    assert!(broken.is_empty(), "{}", broken.join("\n"));
}

#[test]
fn every_request_body_and_json_response_has_an_example() {
    let doc = document();
    let schemas = &doc["components"]["schemas"];
    let has_example = |schema: &Value| {
        let named = schema["$ref"]
            .as_str()
            .and_then(|r| r.strip_prefix("#/components/schemas/"))
            .map(|name| &schemas[name]);
        [Some(schema), named]
            .into_iter()
            .flatten()
            .any(|s| s.get("example").is_some() || s.get("examples").is_some())
    };
    let mut missing = Vec::new();
    for (path, item) in doc["paths"].as_object().unwrap() {
        for (method, operation) in item.as_object().unwrap() {
            let bodies = operation["requestBody"]["content"]
                .as_object()
                .into_iter()
                .flatten()
                .map(|(media, content)| (format!("request {media}"), content));
            let responses = operation["responses"]
                .as_object()
                .into_iter()
                .flatten()
                .flat_map(|(status, response)| {
                    response["content"]
                        .as_object()
                        .into_iter()
                        .flatten()
                        .map(move |(media, content)| (format!("{status} {media}"), content))
                });
            for (what, content) in bodies.chain(responses) {
                let json = what.ends_with("json");
                let example = content.get("example").is_some() || has_example(&content["schema"]);
                if json && !example {
                    missing.push(format!("{method} {path} {what}"));
                }
            }
        }
    }
    assert!(missing.is_empty(), "no example: {missing:#?}");
}

#[test]
fn the_document_carries_the_version_a_server_and_readable_operation_ids() {
    let doc = document();
    assert_eq!(doc["info"]["version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(doc["servers"][0]["url"], "http://127.0.0.1:8080");
    let mut ids = Vec::new();
    for item in doc["paths"].as_object().unwrap().values() {
        for operation in item.as_object().unwrap().values() {
            let id = operation["operationId"].as_str().unwrap_or_default();
            let summary = operation["summary"].as_str().unwrap_or_default();
            assert!(
                !summary.is_empty() && !summary.contains('\n'),
                "{id}: {summary:?}"
            );
            ids.push(id.to_string());
        }
    }
    ids.sort();
    assert_eq!(
        ids,
        [
            "fit",
            "get_couples",
            "healthz",
            "inspect",
            "inverse",
            "metrics",
            "model",
            "openapi",
            "post_couples",
            "readyz",
            "simulate",
            "sweep_couples",
            "version"
        ]
    );
}

#[tokio::test]
async fn every_response_example_is_the_services_answer_to_its_request() {
    let app = spawn_app().await;
    let schemas = &document()["components"]["schemas"];
    let fit_box = json!({"delta_in": [3], "xi": {"min": 0.8, "max": 1.0, "steps": 3}, "y_frac": {"min": 0.25, "max": 0.5, "steps": 2}});
    let captured = [
        ("ImpactState", app.get_couples("club_speed_mph=100&xi=1&y_frac=0.5").await),
        ("ModelDefaults", app.model().await),
        (
            "CouplesBatch",
            app.post_couples(&json!({"swings": [{"club_speed_mph": 100, "y_frac": 0.5}, {"club_speed_mph": 100, "y_frac": 1.5}]}))
                .await,
        ),
        (
            "SimulateResponse",
            app.simulate(&json!({"swing": {"club_speed_mph": 100}, "t_start_s": -0.001, "t_end_s": 0.001, "sample_interval_s": 0.0005}))
                .await,
        ),
        (
            "FitResponse",
            app.fit(&json!({"measured": {"force_n": 456, "moment_of_force_n_m": 55.8, "k_alpha_n_m": -59.1, "club_speed_mph": 116.5}, "search": fit_box, "include_grid": true}))
                .await,
        ),
        (
            "InverseResponse",
            app.inverse(&serde_json::from_str(include_str!("../examples/recordings/swing.json")).unwrap())
                .await,
        ),
        (
            "SweepResponse",
            app.sweep(&json!({"swing": {"club_speed_mph": 100}, "xi": [1.0], "y_frac": {"min": 0.5, "max": 0.5, "steps": 1}}))
                .await,
        ),
    ];
    for (name, response) in captured {
        let answer = common::ok_json(response).await;
        assert_eq!(
            schemas[name]["example"], answer,
            "the example of {name} is not the service's answer: rewrite openapi/examples/"
        );
    }
}
