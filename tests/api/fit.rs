//! `POST /fit`: the paper's Fig. 15 through the API, and the fit's own errors.

use approx::assert_relative_eq;
use nearimpact::Config;
use reqwest::StatusCode;
use serde_json::{json, Value};

use crate::common::{fields, num, ok_json, problem, spawn_app, spawn_app_with};

/// MacKenzie's golfer, last frame before impact (model.md §6).
fn mackenzie() -> Value {
    json!({"force_n": 456.0, "moment_of_force_n_m": 55.8, "k_alpha_n_m": -59.1, "club_speed_mph": 116.5})
}

fn per_delta(result: &Value) -> &Vec<Value> {
    result["per_delta"].as_array().expect("per_delta")
}

/// `E` of model.md §6, computed here from a fit's reported `F`, `M`, `K`.
fn error_of(fit: &Value) -> f64 {
    let (f0, m0, k0) = (456.0, 55.8, -59.1);
    let (f, m, k) = (
        num(fit, "force_n"),
        num(fit, "moment_of_force_n_m"),
        num(fit, "k_alpha_n_m"),
    );
    let ratio = (m / f - m0 / f0) / (m0 / f0);
    (((f - f0) / f0).powi(2) + ratio.powi(2) + ((k - k0) / k0).powi(2)) / 3.0
}

#[tokio::test]
async fn the_default_search_matches_or_beats_every_panel_of_fig_15() {
    let app = spawn_app().await;
    let result = ok_json(app.fit(&json!({"measured": mackenzie()})).await).await;
    let panels = per_delta(&result);
    // The paper's printed best cells: δ = 2, 3, 4, 5 in → E = 3.9 %, 5.4 %, 5.0 %, 3.4 %.
    let printed = [(2.0, 0.039), (3.0, 0.054), (4.0, 0.050), (5.0, 0.034)];
    assert_eq!(panels.len(), printed.len());
    for (panel, (delta_in, e_paper)) in panels.iter().zip(printed) {
        assert_relative_eq!(
            num(panel, "delta_m"),
            delta_in * 0.0254,
            max_relative = 1e-12
        );
        assert!(
            num(panel, "error") <= e_paper,
            "δ = {delta_in} in: E = {} > {e_paper}",
            num(panel, "error")
        );
        // The reported E is the §6 formula applied to the reported F, M, K.
        assert_relative_eq!(
            num(panel, "error").powi(2),
            error_of(panel),
            max_relative = 1e-9
        );
        assert_relative_eq!(
            num(panel, "club_speed_m_s"),
            116.5 * 0.44704,
            max_relative = 1e-12
        );
    }
    let best = num(&result["best"], "error");
    let lowest = panels
        .iter()
        .map(|p| num(p, "error"))
        .fold(f64::INFINITY, f64::min);
    assert_eq!(best, lowest);
    assert_eq!(num(&result, "cells_evaluated"), (4 * 81 * 101) as f64);
    assert!(result.get("grid").is_none(), "no grid unless asked for");
}

#[tokio::test]
async fn the_grid_is_the_error_surface_of_each_panel() {
    let app = spawn_app().await;
    let body = json!({
        "measured": mackenzie(),
        "search": {"delta_in": [2.0, 5.0], "xi": {"min": 0.6, "max": 1.4, "steps": 17},
                   "y_frac": {"min": 0.0, "max": 1.0, "steps": 11}},
        "refine": false,
        "include_grid": true
    });
    let result = ok_json(app.fit(&body).await).await;
    let grid = result["grid"].as_array().expect("grid");
    assert_eq!(grid.len(), 2);
    for (panel, fit) in grid.iter().zip(per_delta(&result)) {
        let rows = panel["log10_error"].as_array().unwrap();
        assert_eq!(rows.len(), 17);
        assert!(rows.iter().all(|r| r.as_array().unwrap().len() == 11));
        assert_eq!(panel["xi"][0].as_f64(), Some(0.6));
        assert_eq!(panel["y_frac"][10].as_f64(), Some(1.0));
        // Without refinement each panel's fit is its grid's lowest cell.
        let lowest = rows
            .iter()
            .flat_map(|r| r.as_array().unwrap())
            .filter_map(Value::as_f64)
            .fold(f64::INFINITY, f64::min);
        assert_relative_eq!(10f64.powf(lowest), num(fit, "error"), max_relative = 1e-9);
    }
}

#[tokio::test]
async fn refinement_never_does_worse_than_the_grid() {
    let app = spawn_app().await;
    let search = json!({"delta_in": [3.0], "xi": {"min": 0.6, "max": 1.4, "steps": 9},
                        "y_frac": {"min": 0.0, "max": 1.0, "steps": 6}});
    let coarse = ok_json(
        app.fit(&json!({"measured": mackenzie(), "search": search, "refine": false}))
            .await,
    )
    .await;
    let refined = ok_json(
        app.fit(&json!({"measured": mackenzie(), "search": search}))
            .await,
    )
    .await;
    assert!(num(&refined["best"], "error") <= num(&coarse["best"], "error"));
    let xi = num(&refined["best"], "xi");
    assert!(
        (0.6..=1.4).contains(&xi),
        "refinement stays in the box: ξ = {xi}"
    );
}

#[tokio::test]
async fn realizable_only_keeps_only_realizable_states() {
    let app = spawn_app().await;
    let body = json!({"measured": mackenzie(), "realizable_only": true, "refine": false});
    let result = ok_json(app.fit(&body).await).await;
    for panel in per_delta(&result) {
        assert_eq!(panel["realizable"], true);
        assert!(num(panel, "theta_ddot_rad_s2") <= 1e-6);
        assert!(num(panel, "phi_ddot_rad_s2") >= -1e-6);
    }
}

#[tokio::test]
async fn the_measured_speed_and_the_deltas_may_be_given_in_either_unit() {
    let app = spawn_app().await;
    let search_in = json!({"delta_in": [2.0, 4.0], "xi": {"min": 0.8, "max": 1.2, "steps": 5},
                           "y_frac": {"min": 0.0, "max": 1.0, "steps": 5}});
    let search_m = json!({"delta_m": [0.0508, 0.1016], "xi": {"min": 0.8, "max": 1.2, "steps": 5},
                          "y_frac": {"min": 0.0, "max": 1.0, "steps": 5}});
    let mut measured_m_s = mackenzie();
    measured_m_s
        .as_object_mut()
        .unwrap()
        .remove("club_speed_mph");
    measured_m_s["club_speed_m_s"] = json!(116.5 * 0.44704);
    let a = ok_json(
        app.fit(&json!({"measured": mackenzie(), "search": search_in, "refine": false}))
            .await,
    )
    .await;
    let b = ok_json(
        app.fit(&json!({"measured": measured_m_s, "search": search_m, "refine": false}))
            .await,
    )
    .await;
    for (x, y) in per_delta(&a).iter().zip(per_delta(&b)) {
        assert_relative_eq!(num(x, "error"), num(y, "error"), max_relative = 1e-12);
        assert_relative_eq!(num(x, "xi"), num(y, "xi"), max_relative = 1e-12);
    }
}

#[tokio::test]
async fn an_invalid_measurement_is_a_422_under_measured() {
    let app = spawn_app().await;
    let mut zero_force = mackenzie();
    zero_force["force_n"] = json!(0.0);
    let mut no_couple = mackenzie();
    no_couple["k_alpha_n_m"] = json!(0.0);
    let mut missing = mackenzie();
    missing.as_object_mut().unwrap().remove("force_n");
    let mut two_speeds = mackenzie();
    two_speeds["club_speed_m_s"] = json!(52.0);
    for (measured, expected) in [
        (zero_force, vec!["measured.force_n"]),
        (no_couple, vec!["measured.k_alpha_n_m"]),
        (missing, vec!["measured.force_n"]),
        (
            two_speeds,
            vec!["measured.club_speed_m_s", "measured.club_speed_mph"],
        ),
    ] {
        let doc = problem(
            app.fit(&json!({"measured": measured})).await,
            StatusCode::UNPROCESSABLE_ENTITY,
        )
        .await;
        assert_eq!(fields(&doc), expected);
    }
}

#[tokio::test]
async fn an_invalid_search_box_is_a_422_naming_the_field() {
    let app = spawn_app().await;
    for (search, field) in [
        (
            json!({"xi": {"min": 0.6, "max": 1.4, "steps": 0}}),
            "search.xi.steps",
        ),
        (
            json!({"xi": {"min": 0.6, "max": 1.4, "steps": -3}}),
            "search.xi.steps",
        ),
        (
            json!({"xi": {"min": 1.4, "max": 0.6, "steps": 5}}),
            "search.xi.max",
        ),
        (json!({"xi": {"min": 0.6, "steps": 5}}), "search.xi.max"),
        (
            json!({"y_frac": {"min": 0.0, "max": 1.5, "steps": 5}}),
            "search.y_frac.max",
        ),
        (json!({"delta_in": [2.0, 100.0]}), "search.delta_in[1]"),
        (json!({"delta_m": []}), "search.delta_m"),
    ] {
        let body = json!({"measured": mackenzie(), "search": search});
        let doc = problem(app.fit(&body).await, StatusCode::UNPROCESSABLE_ENTITY).await;
        assert_eq!(fields(&doc), [field], "{search}");
    }
    let both = json!({"measured": mackenzie(), "search": {"delta_in": [2.0], "delta_m": [0.05]}});
    let doc = problem(app.fit(&both).await, StatusCode::UNPROCESSABLE_ENTITY).await;
    assert_eq!(fields(&doc), ["search.delta_in", "search.delta_m"]);
}

#[tokio::test]
async fn more_cells_than_the_limit_is_a_422_naming_the_limit_and_its_value() {
    let app = spawn_app_with(Config {
        max_fit_cells: 1000,
        ..Config::default()
    })
    .await;
    let doc = problem(
        app.fit(&json!({"measured": mackenzie()})).await,
        StatusCode::UNPROCESSABLE_ENTITY,
    )
    .await;
    assert_eq!(doc["type"], "urn:nearimpact:problem:limit-exceeded");
    assert_eq!(fields(&doc), ["search"]);
    let message = doc["errors"][0]["message"].as_str().unwrap();
    assert!(message.contains("max_fit_cells = 1000"), "{message}");
    // The default box: 4 × 81 × 101 = 32724 cells.
    assert!(message.contains("32724"), "{message}");
}

#[tokio::test]
async fn an_astronomical_grid_is_refused_before_any_work() {
    let app = spawn_app().await;
    let body = json!({
        "measured": mackenzie(),
        "search": {"xi": {"min": 0.6, "max": 1.4, "steps": usize::MAX},
                   "y_frac": {"min": 0.0, "max": 1.0, "steps": usize::MAX}}
    });
    let doc = problem(app.fit(&body).await, StatusCode::UNPROCESSABLE_ENTITY).await;
    assert_eq!(fields(&doc), ["search"]);
}
