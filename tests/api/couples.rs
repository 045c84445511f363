//! `GET /couples`, `POST /couples` (single and batch) and `GET /model`.

use approx::assert_relative_eq;
use nearimpact::Config;
use reqwest::StatusCode;
use serde_json::{json, Value};

use crate::common::{fields, num, ok_json, problem, spawn_app, spawn_app_with};

/// The paper's Appendix A lengths, m.
const R1_M: f64 = 0.7644;
const R2_M: f64 = 1.092;
/// The paper's default `δ`, m.
const DELTA_M: f64 = 0.0784;

/// Tolerance for numbers that must agree to rounding (same computation, other units).
const SAME: f64 = 1e-12;

/// The section VII case as the API's JSON.
fn section_vii() -> Value {
    json!({"club_speed_mph": 100.0, "delta_m": DELTA_M, "xi": 1.0, "y_frac": 0.5})
}

/// Every numeric field of two impact states agrees to `epsilon`, relative.
fn assert_same_state(a: &Value, b: &Value, epsilon: f64) {
    let a = a.as_object().expect("an object");
    assert!(a.len() > 30, "an ImpactState has every api.md field: {a:?}");
    for (key, value) in a {
        match value {
            Value::Number(n) => assert_relative_eq!(
                n.as_f64().unwrap(),
                num(b, key),
                epsilon = epsilon,
                max_relative = epsilon
            ),
            other => assert_eq!(other, &b[key], "{key}"),
        }
    }
}

#[tokio::test]
async fn the_section_vii_swing_has_the_papers_negative_couple() {
    let app = spawn_app().await;
    let state = ok_json(app.post_couples(&json!({"swing": section_vii()})).await).await;
    // model.md §5: Kα = −43.4 N m; the paper's section VII prints −43.39.
    assert_relative_eq!(num(&state, "k_alpha_n_m"), -43.39, epsilon = 0.005);
    // model.md §1: y_max = 0.33721 m, x_L = R1 + R2 − δ = 1.778 m.
    assert_relative_eq!(num(&state, "y_max_m"), 0.33721, epsilon = 5e-6);
    assert_relative_eq!(
        num(&state, "hub_to_line_m"),
        R1_M + R2_M - DELTA_M,
        epsilon = SAME
    );
    assert_eq!(state["realizable"], true);
}

#[tokio::test]
async fn the_query_form_gives_the_same_state_as_the_json_form() {
    let app = spawn_app().await;
    let from_query = ok_json(app.get_couples("club_speed_mph=100&xi=1&y_frac=0.5").await).await;
    let from_json = ok_json(app.post_couples(&json!({"swing": section_vii()})).await).await;
    assert_same_state(&from_query, &from_json, SAME);
    assert_relative_eq!(num(&from_query, "k_alpha_n_m"), -43.39, epsilon = 0.005);
}

#[tokio::test]
async fn omitted_swing_fields_and_an_empty_model_take_the_papers_defaults() {
    let app = spawn_app().await;
    let explicit = ok_json(
        app.post_couples(&json!({
            "model": {
                "club_length_m": 1.092, "club_mass_kg": 0.382, "club_cm_distance_m": 0.661,
                "club_inertia_cm_kg_m2": 0.071, "arm_length_m": 0.7644,
                "arm_inertia_kg_m2": 0.213, "squaring_inertia_kg_m2": 0.0
            },
            "swing": section_vii()
        }))
        .await,
    )
    .await;
    let defaulted = ok_json(
        app.post_couples(&json!({"model": {}, "swing": {"club_speed_mph": 100.0}}))
            .await,
    )
    .await;
    assert_same_state(&defaulted, &explicit, SAME);
}

#[tokio::test]
async fn speed_in_mph_and_in_m_s_give_the_same_state() {
    let app = spawn_app().await;
    // 1 mph = 0.44704 m/s exactly.
    let mph = ok_json(app.get_couples("club_speed_mph=100").await).await;
    let m_s = ok_json(app.get_couples("club_speed_m_s=44.704").await).await;
    assert_same_state(&mph, &m_s, SAME);
    assert_relative_eq!(num(&mph, "club_speed_m_s"), 44.704, epsilon = SAME);
}

#[tokio::test]
async fn delta_in_inches_and_in_metres_give_the_same_state() {
    let app = spawn_app().await;
    // 1 in = 0.0254 m exactly: 3 in = 0.0762 m.
    let inches = ok_json(app.get_couples("club_speed_mph=100&delta_in=3").await).await;
    let metres = ok_json(app.get_couples("club_speed_mph=100&delta_m=0.0762").await).await;
    assert_same_state(&inches, &metres, SAME);
}

#[tokio::test]
async fn y_as_a_fraction_in_metres_and_in_inches_give_the_same_state() {
    let app = spawn_app().await;
    // model.md §1, computed here independently: y_max = sqrt(2 R1 δ − δ²).
    let y_max = (2.0 * R1_M * DELTA_M - DELTA_M * DELTA_M).sqrt();
    let y_m = 0.3 * y_max;
    let y_in = y_m / 0.0254;
    let frac = ok_json(app.get_couples("club_speed_mph=100&y_frac=0.3").await).await;
    let metres = ok_json(
        app.get_couples(&format!("club_speed_mph=100&y_m={y_m}"))
            .await,
    )
    .await;
    let inches = ok_json(
        app.get_couples(&format!("club_speed_mph=100&y_in={y_in}"))
            .await,
    )
    .await;
    assert_same_state(&frac, &metres, 1e-9);
    assert_same_state(&frac, &inches, 1e-9);
    assert_relative_eq!(num(&frac, "y_max_m"), y_max, max_relative = SAME);
}

#[tokio::test]
async fn the_impact_state_satisfies_the_models_identities() {
    let app = spawn_app().await;
    for query in [
        "club_speed_mph=100",
        "club_speed_mph=116.5&delta_in=2&xi=0.8&y_frac=0.9",
        "club_speed_m_s=30&delta_in=5&xi=1.3&y_frac=0.05",
    ] {
        let s = ok_json(app.get_couples(query).await).await;
        // model.md §4: Tα = Mα + Kα.
        assert_relative_eq!(
            num(&s, "club_torque_n_m"),
            num(&s, "moment_of_force_n_m") + num(&s, "k_alpha_n_m"),
            epsilon = 1e-9
        );
        // §2: R_c = ξ x_L; the head is on the line at y.
        assert_relative_eq!(
            num(&s, "radius_of_curvature_m"),
            num(&s, "xi") * num(&s, "hub_to_line_m"),
            max_relative = SAME
        );
        assert_relative_eq!(
            num(&s, "head_x_m"),
            num(&s, "hub_to_line_m"),
            epsilon = 1e-9
        );
        assert_relative_eq!(num(&s, "head_y_m"), num(&s, "y_m"), epsilon = 1e-9);
        assert_relative_eq!(
            num(&s, "alpha_rad"),
            num(&s, "theta_rad") - num(&s, "phi_rad"),
            epsilon = 1e-12
        );
        // |F| is the magnitude of (F_x, F_y).
        assert_relative_eq!(
            num(&s, "force_n"),
            num(&s, "force_x_n").hypot(num(&s, "force_y_n")),
            max_relative = SAME
        );
    }
}

#[tokio::test]
async fn a_squaring_inertia_adds_its_torque_to_the_couple_and_nothing_else() {
    let app = spawn_app().await;
    let plain = ok_json(app.post_couples(&json!({"swing": section_vii()})).await).await;
    let is = 0.1;
    let squared = ok_json(
        app.post_couples(&json!({"model": {"squaring_inertia_kg_m2": is}, "swing": section_vii()}))
            .await,
    )
    .await;
    // model.md §3: the kinematics do not depend on Is; Kα gains Is (φ̈ − θ̈).
    let relative = num(&plain, "phi_ddot_rad_s2") - num(&plain, "theta_ddot_rad_s2");
    assert_relative_eq!(
        num(&squared, "k_alpha_n_m"),
        num(&plain, "k_alpha_n_m") + is * relative,
        epsilon = 1e-9
    );
    assert_relative_eq!(
        num(&squared, "squaring_torque_n_m"),
        -is * relative,
        epsilon = 1e-9
    );
    assert_relative_eq!(
        num(&squared, "phi_ddot_rad_s2"),
        num(&plain, "phi_ddot_rad_s2")
    );
}

#[tokio::test]
async fn a_batch_answers_each_swing_in_order_with_an_error_for_each_infeasible_one() {
    let app = spawn_app().await;
    let swings = json!([
        section_vii(),
        {"club_speed_mph": 100.0, "y_frac": 1.5},
        {"club_speed_mph": 100.0, "y_m": 0.5},
        {"club_speed_mph": 100.0, "delta_m": 0.05, "delta_in": 2.0},
        {"club_speed_m_s": 52.08, "delta_in": 2.0, "xi": 0.8, "y_frac": 0.9}
    ]);
    let batch = ok_json(app.post_couples(&json!({"swings": swings})).await).await;
    let results = batch["results"].as_array().expect("results");
    assert_eq!(results.len(), 5);

    let first = ok_json(app.post_couples(&json!({"swing": section_vii()})).await).await;
    assert_same_state(&results[0], &first, SAME);
    let last = ok_json(app.post_couples(&json!({"swing": swings[4]})).await).await;
    assert_same_state(&results[4], &last, SAME);

    assert_eq!(results[1]["error"]["field"], "swings[1].y_frac");
    // y = 0.5 m is past y_max = 0.337 m.
    assert_eq!(results[2]["error"]["field"], "swings[2].y_m");
    assert_eq!(results[3]["error"]["field"], "swings[3].delta_m");
    for bad in &results[1..4] {
        assert!(bad["error"]["message"]
            .as_str()
            .is_some_and(|m| !m.is_empty()));
    }
}

#[tokio::test]
async fn an_empty_batch_has_no_results() {
    let app = spawn_app().await;
    let batch = ok_json(app.post_couples(&json!({"swings": []})).await).await;
    assert_eq!(batch, json!({"results": []}));
}

#[tokio::test]
async fn a_batch_with_an_invalid_model_is_rejected_whole() {
    let app = spawn_app().await;
    let body = json!({"model": {"club_length_m": -1.0}, "swings": [section_vii()]});
    let doc = problem(
        app.post_couples(&body).await,
        StatusCode::UNPROCESSABLE_ENTITY,
    )
    .await;
    assert_eq!(fields(&doc), ["model.club_length_m"]);
}

#[tokio::test]
async fn a_batch_over_the_limit_is_a_422_naming_the_limit_and_its_value() {
    let app = spawn_app_with(Config {
        max_batch: 3,
        ..Config::default()
    })
    .await;
    let body = json!({"swings": [section_vii(), section_vii(), section_vii(), section_vii()]});
    let doc = problem(
        app.post_couples(&body).await,
        StatusCode::UNPROCESSABLE_ENTITY,
    )
    .await;
    assert_eq!(fields(&doc), ["swings"]);
    let message = doc["errors"][0]["message"].as_str().unwrap();
    assert!(message.contains("max_batch = 3"), "{message}");
    assert!(message.contains('4'), "{message}");
    // At the limit it is served.
    let three = json!({"swings": [section_vii(), section_vii(), section_vii()]});
    ok_json(app.post_couples(&three).await).await;
}

#[tokio::test]
async fn both_swing_and_swings_is_a_422_naming_both() {
    let app = spawn_app().await;
    let body = json!({"swing": section_vii(), "swings": [section_vii()]});
    let doc = problem(
        app.post_couples(&body).await,
        StatusCode::UNPROCESSABLE_ENTITY,
    )
    .await;
    assert_eq!(fields(&doc), ["swing", "swings"]);
}

#[tokio::test]
async fn neither_swing_nor_swings_is_a_422() {
    let app = spawn_app().await;
    let doc = problem(
        app.post_couples(&json!({"model": {}})).await,
        StatusCode::UNPROCESSABLE_ENTITY,
    )
    .await;
    assert_eq!(fields(&doc), ["swing"]);
}

#[tokio::test]
async fn the_model_endpoint_gives_the_papers_parameters_and_derived_constants() {
    let app = spawn_app().await;
    let m = ok_json(app.model().await).await;
    assert_relative_eq!(num(&m, "club_length_m"), R2_M);
    assert_relative_eq!(num(&m, "arm_length_m"), R1_M, max_relative = SAME);
    assert_relative_eq!(num(&m, "arm_inertia_kg_m2"), 0.213, max_relative = SAME);
    // model.md: A = 0.43621, B = 0.23790, C = 0.19301 kg m² (printed to 5 decimals).
    assert_relative_eq!(num(&m, "a_kg_m2"), 0.43621, epsilon = 5e-6);
    assert_relative_eq!(num(&m, "b_kg_m2"), 0.23790, epsilon = 5e-6);
    assert_relative_eq!(num(&m, "c_kg_m2"), 0.19301, epsilon = 5e-6);
}

#[tokio::test]
async fn a_number_is_read_as_the_nearest_double_and_comes_back_as_sent() {
    // Numbers of 17 significant digits, as the service writes them (`0.9141339341835767` is a
    // `xi` of the fit's example), that serde_json reads one ulp away without
    // `float_roundtrip`: each must come back as sent.
    let app = spawn_app().await;
    let body = r#"{"swing": {"club_speed_mph": 100, "xi": 0.9141339341835767, "y_frac": 0.42625923349075956}}"#;
    let response = app
        .send_raw(
            reqwest::Method::POST,
            "/couples",
            Some("application/json"),
            body,
        )
        .await;
    assert_eq!(response.status(), StatusCode::OK);
    let text = response.text().await.expect("a body");
    for echoed in [
        r#""xi":0.9141339341835767"#,
        r#""y_frac":0.42625923349075956"#,
    ] {
        assert!(text.contains(echoed), "{echoed} in {text}");
    }
}
