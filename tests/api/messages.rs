//! The errors as a person reads them: each message in words (no Rust type names), each
//! field named as the request sent it, and every error of a request at once.

use reqwest::{Method, StatusCode};
use serde_json::{json, Value};

use crate::common::{problem, spawn_app, TestApp};

const UNPROCESSABLE: StatusCode = StatusCode::UNPROCESSABLE_ENTITY;

/// MacKenzie's golfer, as the README's `/fit` example sends it.
fn mackenzie() -> Value {
    json!({"force_n": 456, "moment_of_force_n_m": 55.8, "k_alpha_n_m": -59.1, "club_speed_mph": 116.5})
}

/// Each `(field, message)` of a 422 problem.
fn errors(doc: &Value) -> Vec<(String, String)> {
    doc["errors"]
        .as_array()
        .expect("a problem lists its errors")
        .iter()
        .map(|e| {
            let text = |key: &str| e[key].as_str().unwrap_or_default().to_string();
            (text("field"), text("message"))
        })
        .collect()
}

/// The `(field, message)` pairs of the 422 answer to a JSON `POST` of `body` to `path`.
async fn posted(app: &TestApp, path: &str, body: Value) -> Vec<(String, String)> {
    errors(&problem(app.post_json(path, &body).await, UNPROCESSABLE).await)
}

/// The `(field, message)` pairs of the 422 answer to `GET /couples?{query}`.
async fn queried(app: &TestApp, query: &str) -> Vec<(String, String)> {
    errors(&problem(app.get_couples(query).await, UNPROCESSABLE).await)
}

fn pair(field: &str, message: &str) -> (String, String) {
    (field.to_string(), message.to_string())
}

/// No message a client reads names a Rust type or serde's words for JSON.
fn assert_in_words(errors: &[(String, String)]) {
    for (field, message) in errors {
        for jargon in [
            "f64",
            "usize",
            "struct ",
            "sequence",
            "map,",
            "invalid type",
            "invalid value",
        ] {
            assert!(
                !message.contains(jargon),
                "{field}: `{message}` says `{jargon}`"
            );
        }
    }
}

#[tokio::test]
async fn a_number_sent_as_text_must_be_a_number_written_without_quotes() {
    let app = spawn_app().await;
    let got = posted(
        &app,
        "/couples",
        json!({"swing": {"club_speed_mph": "100"}}),
    )
    .await;
    assert_eq!(
        got,
        [pair(
            "swing.club_speed_mph",
            r#"club_speed_mph = "100": must be a number, written without quotes"#
        )]
    );
    assert_in_words(&got);
}

#[tokio::test]
async fn a_list_sent_for_the_swing_must_be_an_object_with_the_swings_fields() {
    let app = spawn_app().await;
    let got = posted(&app, "/couples", json!({"swing": [100]})).await;
    assert_eq!(got.len(), 1, "{got:?}");
    assert_eq!(got[0].0, "swing");
    assert!(
        got[0].1.starts_with(
            "swing = [100]: must be an object with the swing's fields (`club_speed_mph`"
        ),
        "{got:?}"
    );
    assert_in_words(&got);
}

#[tokio::test]
async fn a_number_sent_for_a_sweeps_xi_must_be_a_list_of_numbers() {
    let app = spawn_app().await;
    let body = json!({"swing": {"club_speed_mph": 100}, "xi": 1});
    let got = posted(&app, "/couples/sweep", body).await;
    assert_eq!(
        got,
        [pair("xi", "xi = 1: must be a list of numbers, such as [1]")]
    );
    let body = json!({"swing": {"club_speed_mph": 100}, "xi": [1, "1.2"]});
    let got = posted(&app, "/couples/sweep", body).await;
    assert_eq!(
        got,
        [pair(
            "xi[1]",
            r#"xi[1] = "1.2": must be a number, written without quotes"#
        )]
    );
}

#[tokio::test]
async fn null_for_a_speed_in_mph_names_the_mph_field_and_says_to_leave_it_out() {
    let app = spawn_app().await;
    let got = posted(&app, "/couples", json!({"swing": {"club_speed_mph": null}})).await;
    // The field the client sent, not `club_speed_m_s`, which it never did.
    assert_eq!(
        got,
        [pair(
            "swing.club_speed_mph",
            "club_speed_mph = null: must be a number (an optional field is left out, not sent as null)"
        )]
    );
    let got = posted(
        &app,
        "/couples",
        json!({"swing": {"club_speed_mph": 100}, "model": null}),
    )
    .await;
    assert_eq!(got.len(), 1, "{got:?}");
    assert_eq!(got[0].0, "model");
    assert!(
        got[0]
            .1
            .starts_with("model = null: must be an object with the model's parameters"),
        "{got:?}"
    );
}

#[tokio::test]
async fn an_object_or_true_sent_for_a_number_or_a_flag_is_named_in_words() {
    let app = spawn_app().await;
    let got = posted(
        &app,
        "/couples",
        json!({"swing": {"club_speed_mph": {"v": 100}}}),
    )
    .await;
    assert_eq!(
        got,
        [pair(
            "swing.club_speed_mph",
            r#"club_speed_mph = {"v":100}: must be a number"#
        )]
    );
    let got = posted(&app, "/fit", json!({"measured": mackenzie(), "refine": 1})).await;
    assert_eq!(got, [pair("refine", "refine = 1: must be true or false")]);
}

#[tokio::test]
async fn a_count_with_a_fraction_must_be_a_whole_number() {
    let app = spawn_app().await;
    let search = json!({"xi": {"min": 0.8, "max": 1.2, "steps": 1.5}});
    let got = posted(
        &app,
        "/fit",
        json!({"measured": mackenzie(), "search": search}),
    )
    .await;
    assert_eq!(
        got,
        [pair(
            "search.xi.steps",
            "steps = 1.5: must be a whole number, 0 or more"
        )]
    );
}

#[tokio::test]
async fn swings_sent_as_one_object_must_be_a_list_of_swings() {
    let app = spawn_app().await;
    let got = posted(&app, "/couples", json!({"swings": {"club_speed_mph": 100}})).await;
    assert_eq!(got.len(), 1, "{got:?}");
    assert_eq!(got[0].0, "swings");
    assert!(
        got[0].1.starts_with(
            r#"swings = {"club_speed_mph":100}: must be a list, each item an object with the swing's fields"#
        ),
        "{got:?}"
    );
}

#[tokio::test]
async fn a_body_that_is_not_an_object_is_named_body() {
    let app = spawn_app().await;
    for (body, sent) in [("[1, 2]", "[1,2]"), ("null", "null"), ("7", "7")] {
        let response = app
            .send_raw(Method::POST, "/simulate", Some("application/json"), body)
            .await;
        let got = errors(&problem(response, UNPROCESSABLE).await);
        assert_eq!(got.len(), 1, "{got:?}");
        assert_eq!(got[0].0, "(body)");
        assert!(
            got[0].1.starts_with(&format!(
                "the body is {sent}: it must be an object with `swing`"
            )),
            "{got:?}"
        );
    }
}

#[tokio::test]
async fn an_unknown_field_lists_the_fields_of_its_object() {
    let app = spawn_app().await;
    let got = posted(
        &app,
        "/couples",
        json!({"swing": {"club_speed_mph": 100, "xii": 1}}),
    )
    .await;
    assert_eq!(
        got,
        [pair(
            "swing.xii",
            "unknown field `xii`; the fields here are `club_speed_m_s`, `club_speed_mph`, \
             `delta_m`, `delta_in`, `xi`, `y_m`, `y_in`, `y_frac`"
        )]
    );
    let got = queried(&app, "club_speed_mph=100&xii=1").await;
    assert_eq!(got.len(), 1, "{got:?}");
    assert_eq!(got[0].0, "xii");
    assert!(
        got[0]
            .1
            .starts_with("unknown query parameter `xii`; the parameters here are"),
        "{got:?}"
    );
}

#[tokio::test]
async fn a_query_parameter_given_twice_is_named() {
    let app = spawn_app().await;
    let got = queried(&app, "club_speed_mph=100&club_speed_mph=90").await;
    assert_eq!(
        got,
        [pair(
            "club_speed_mph",
            "given more than once: give each query parameter once"
        )]
    );
}

#[tokio::test]
async fn a_json_key_given_twice_is_named_with_its_path() {
    let app = spawn_app().await;
    let given_twice = "given more than once: give each field once";
    for (body, field) in [
        (
            r#"{"swing": {"club_speed_mph": 100, "club_speed_mph": 90}}"#,
            "swing.club_speed_mph",
        ),
        (
            r#"{"swing": {"club_speed_mph": 100}, "swing": {"club_speed_mph": 90}}"#,
            "swing",
        ),
        (
            r#"{"swings": [{"xi": 1, "club_speed_mph": 100}, {"club_speed_mph": 100, "xi": 1, "xi": 2}]}"#,
            "swings[1].xi",
        ),
    ] {
        let response = app
            .send_raw(Method::POST, "/couples", Some("application/json"), body)
            .await;
        let got = errors(&problem(response, UNPROCESSABLE).await);
        assert_eq!(got, [pair(field, given_twice)], "{body}");
    }
}

#[tokio::test]
async fn two_missing_fields_of_a_measurement_are_both_named() {
    let app = spawn_app().await;
    let measured = json!({"club_speed_mph": 116.5, "k_alpha_n_m": -59.1});
    let got = posted(&app, "/fit", json!({"measured": measured})).await;
    assert_eq!(
        got,
        [
            pair(
                "measured.force_n",
                "required: give the measured force, N, as `force_n`"
            ),
            pair(
                "measured.moment_of_force_n_m",
                "required: give the measured moment of force, N m, as `moment_of_force_n_m`"
            ),
        ]
    );
    let got = posted(&app, "/fit", json!({})).await;
    assert_eq!(got.len(), 1, "{got:?}");
    assert_eq!(got[0].0, "measured");
}

#[tokio::test]
async fn a_swing_with_two_bad_fields_names_both() {
    let app = spawn_app().await;
    let body = json!({"swing": {"club_speed_mph": -1, "xi": 0, "y_frac": 0.5}});
    let got = posted(&app, "/couples", body).await;
    assert_eq!(
        got,
        [
            pair(
                "swing.club_speed_mph",
                "club_speed_mph = -1: must be greater than 0 (club_speed_m_s = -0.44704 after conversion)"
            ),
            pair("swing.xi", "xi = 0: must be greater than 0"),
        ]
    );
    // The same in the query form, with a value that is not a number among them.
    let got = queried(&app, "club_speed_mph=fast&xi=0&y_frac=2").await;
    assert_eq!(
        got,
        [
            pair(
                "club_speed_mph",
                "club_speed_mph = `fast`: must be a number"
            ),
            pair("xi", "xi = 0: must be greater than 0"),
            pair("y_frac", "y_frac = 2: must be between 0 and 1 (y / y_max)"),
        ]
    );
}

#[tokio::test]
async fn errors_of_shape_and_of_value_in_every_object_come_back_together() {
    let app = spawn_app().await;
    let body = json!({
        "model": {"club_mass_kg": -0.4, "club_lenght_m": 1.1},
        "swing": {"club_speed_mph": "100", "xi": -1, "y_frac": 2}
    });
    let got = posted(&app, "/couples", body).await;
    let mut fields: Vec<&str> = got.iter().map(|(f, _)| f.as_str()).collect();
    fields.sort_unstable();
    assert_eq!(
        fields,
        [
            "model.club_lenght_m",
            "model.club_mass_kg",
            "swing.club_speed_mph",
            "swing.xi",
            "swing.y_frac"
        ],
        "{got:?}"
    );
    assert_in_words(&got);
    // A query parameter's error comes with the body's.
    let response = app
        .post_json(
            "/simulate?figure=fig7",
            &json!({"swing": {"club_speed_mph": 100, "xi": -1}}),
        )
        .await;
    let got = errors(&problem(response, UNPROCESSABLE).await);
    let fields: Vec<&str> = got.iter().map(|(f, _)| f.as_str()).collect();
    assert_eq!(fields, ["swing.xi", "figure"], "{got:?}");
}

#[tokio::test]
async fn a_delta_in_inches_says_the_value_as_sent_then_its_conversion() {
    let app = spawn_app().await;
    let search = json!({"delta_in": [2, -1]});
    let got = posted(
        &app,
        "/fit",
        json!({"measured": mackenzie(), "search": search}),
    )
    .await;
    assert_eq!(
        got,
        [pair(
            "search.delta_in[1]",
            "delta_in[1] = -1: must be greater than 0 (delta_m = -0.0254 after conversion)"
        )]
    );
}

#[tokio::test]
async fn an_absurd_speed_is_written_in_scientific_notation_not_in_200_digits() {
    let app = spawn_app().await;
    let body = json!({"swing": {"club_speed_mph": 1e200}, "xi": [1]});
    let doc = problem(app.sweep(&body).await, UNPROCESSABLE).await;
    let got = errors(&doc);
    assert_eq!(got.len(), 1, "{got:?}");
    // 1e200 mph = 4.4704e199 m/s.
    assert!(got[0].1.contains("4.4704e199"), "{got:?}");
    let longest_digits = got[0]
        .1
        .split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0);
    assert!(longest_digits < 18, "{got:?}");
}

#[tokio::test]
async fn get_and_post_couples_refuse_a_figure_in_the_same_words() {
    let app = spawn_app().await;
    let got_get = queried(&app, "club_speed_mph=100&xi=1&y_frac=0.5&figure=couples").await;
    let response = app
        .post_json(
            "/couples?figure=couples",
            &json!({"swing": {"club_speed_mph": 100}}),
        )
        .await;
    let got_post = errors(&problem(response, UNPROCESSABLE).await);
    let expected = pair(
        "figure",
        "this route draws no figures: it answers JSON or a CSV table, by `Accept`",
    );
    assert_eq!(got_get, std::slice::from_ref(&expected));
    assert_eq!(got_post, [expected]);
}
