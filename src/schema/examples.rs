//! The answers the OpenAPI document shows as examples of its response schemas: each file of
//! `openapi/examples/` is the service's answer to the request the contract test sends for it
//! (which fails when the service's answer changes), so that every number shown comes from the
//! model.

use serde_json::Value;

/// A committed example; `null` if it were not JSON, which the contract test would report.
fn parse(text: &str) -> Value {
    serde_json::from_str(text).unwrap_or(Value::Null)
}

/// `GET /couples?club_speed_mph=100&xi=1&y_frac=0.5`.
pub(crate) fn impact_state() -> Value {
    parse(include_str!("../../openapi/examples/impact_state.json"))
}

/// `GET /model`.
pub(crate) fn model_defaults() -> Value {
    parse(include_str!("../../openapi/examples/model_defaults.json"))
}

/// A batch `POST /couples` of two swings, the second past the end of `y_frac`'s range.
pub(crate) fn couples_batch() -> Value {
    parse(include_str!("../../openapi/examples/couples_batch.json"))
}

/// The first entry of [`couples_batch`].
pub(crate) fn batch_entry() -> Value {
    couples_batch()["results"][0].take()
}

/// `POST /simulate` of the section VII swing from −1 ms to +1 ms every 0.5 ms.
pub(crate) fn simulate_response() -> Value {
    parse(include_str!(
        "../../openapi/examples/simulate_response.json"
    ))
}

/// The sample at impact of [`simulate_response`].
pub(crate) fn sample() -> Value {
    simulate_response()["samples"][2].take()
}

/// `POST /fit` of MacKenzie's golfer over a small box (`δ` = 3 in), with its grid.
pub(crate) fn fit_response() -> Value {
    parse(include_str!("../../openapi/examples/fit_response.json"))
}

/// The best fit of [`fit_response`].
pub(crate) fn fit() -> Value {
    fit_response()["best"].take()
}

/// The error surface of [`fit_response`].
pub(crate) fn error_grid() -> Value {
    fit_response()["grid"][0].take()
}

/// `POST /couples/sweep` of one point: 100 mph, `ξ` = 1, `y_frac` = 0.5.
pub(crate) fn sweep_response() -> Value {
    parse(include_str!("../../openapi/examples/sweep_response.json"))
}

/// The example recording `examples/recordings/swing.json`: `POST /inverse`'s request example.
pub(crate) fn inverse_request() -> Value {
    parse(include_str!("../../examples/recordings/swing.json"))
}

/// `POST /inverse` of [`inverse_request`].
pub(crate) fn inverse_response() -> Value {
    parse(include_str!("../../openapi/examples/inverse_response.json"))
}
