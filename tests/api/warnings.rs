//! Inputs far outside golf are answered all the same, with `warnings` naming each one as the
//! request sent it; the paper's cases have none.

use serde_json::{json, Value};

use crate::common::{num, ok_json, spawn_app};

/// The fields of an answer's `warnings`, in order; empty when it has none.
fn warned(answer: &Value) -> Vec<String> {
    answer["warnings"]
        .as_array()
        .map(|warnings| {
            warnings
                .iter()
                .map(|w| w["field"].as_str().unwrap_or_default().to_string())
                .collect()
        })
        .unwrap_or_default()
}

#[tokio::test]
async fn a_speed_of_a_million_mph_is_computed_with_a_warning_naming_it() {
    let app = spawn_app().await;
    let answer = ok_json(
        app.post_couples(&json!({"swing": {"club_speed_mph": 1e6}}))
            .await,
    )
    .await;
    // The model has no speed limit: at one place on the line every acceleration, and so Kα,
    // scales as v² (model.md §2–3), (10⁴)² from 100 mph.
    let paper = ok_json(
        app.post_couples(&json!({"swing": {"club_speed_mph": 100}}))
            .await,
    )
    .await;
    let expected = num(&paper, "k_alpha_n_m") * 1e8;
    assert!(
        (num(&answer, "k_alpha_n_m") / expected - 1.0).abs() < 1e-9,
        "{answer}"
    );
    assert_eq!(warned(&answer), ["swing.club_speed_mph"]);
    let message = answer["warnings"][0]["message"].as_str().unwrap();
    assert!(
        message.starts_with("club_speed_mph = 1000000: far outside golf"),
        "{message}"
    );
    assert!(message.contains("20–70 m/s"), "{message}");
    let query = ok_json(app.get_couples("club_speed_m_s=2&xi=9").await).await;
    assert_eq!(warned(&query), ["club_speed_m_s", "xi"]);
}

#[tokio::test]
async fn the_papers_cases_carry_no_warnings() {
    let app = spawn_app().await;
    let swing = ok_json(app.get_couples("club_speed_mph=100&xi=1&y_frac=0.5").await).await;
    assert!(swing.get("warnings").is_none(), "{swing}");
    let measured = json!({"force_n": 456, "moment_of_force_n_m": 55.8, "k_alpha_n_m": -59.1, "club_speed_mph": 116.5});
    let search = json!({"delta_in": [2, 5], "xi": {"min": 0.6, "max": 1.4, "steps": 3}, "y_frac": {"min": 0, "max": 1, "steps": 3}});
    let fit = ok_json(
        app.fit(&json!({"measured": measured, "search": search}))
            .await,
    )
    .await;
    assert!(fit.get("warnings").is_none(), "{fit}");
}

#[tokio::test]
async fn every_route_names_its_inputs_far_outside_golf() {
    let app = spawn_app().await;
    let batch = json!({
        "model": {"club_length_m": 5, "club_mass_kg": 3},
        "swings": [{"club_speed_mph": 100}, {"club_speed_mph": 1000, "delta_in": 40}, {"club_speed_mph": 100, "y_frac": 2}]
    });
    let answer = ok_json(app.post_couples(&batch).await).await;
    assert_eq!(
        warned(&answer),
        [
            "model.club_length_m",
            "model.club_mass_kg",
            "swings[1].club_speed_mph",
            "swings[1].delta_in"
        ]
    );
    let sweep = json!({"swing": {"club_speed_mph": 100}, "xi": [1, 30], "y_frac": {"min": 0, "max": 1, "steps": 3}, "mark": {"xi": 0.1, "y_frac": 0.5}});
    let answer = ok_json(app.sweep(&sweep).await).await;
    assert_eq!(warned(&answer), ["xi[1]", "mark.xi"]);
    let simulate = json!({"swing": {"club_speed_m_s": 5}, "model": {"arm_length_m": 3}});
    let answer = ok_json(app.simulate(&simulate).await).await;
    assert_eq!(
        warned(&answer),
        ["model.arm_length_m", "swing.club_speed_m_s"]
    );
    let measured = json!({"force_n": 456, "moment_of_force_n_m": 55.8, "k_alpha_n_m": -59.1, "club_speed_mph": 400});
    let search = json!({"delta_m": [0.05, 0.5], "xi": {"min": 0.6, "max": 3, "steps": 3}, "y_frac": {"min": 0, "max": 1, "steps": 3}});
    let answer = ok_json(
        app.fit(&json!({"measured": measured, "search": search}))
            .await,
    )
    .await;
    assert_eq!(
        warned(&answer),
        [
            "measured.club_speed_mph",
            "search.delta_m[1]",
            "search.xi.max"
        ]
    );
}
