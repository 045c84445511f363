//! `GET /`: the coach's page — the model in a browser, for the people the paper's "Summary for
//! Golfers" speaks to — and its assets under `/page/`.
//!
//! The page is plain HTML, CSS and JavaScript modules from `web/`, compiled into the binary, so
//! the service needs no files beside it and no build step. Every answer carries
//!
//! * a `Content-Security-Policy` that lets the page load and call nothing but the service
//!   itself (`default-src 'self'`: no other origin, no inline script or style), with `blob:`
//!   images for the figures the page fetches from the API;
//! * a weak `ETag` (a hash of the asset, computed once) and `Cache-Control: no-cache`, so a
//!   browser keeps the asset and revalidates it, and an unchanged asset costs a 304;
//! * `X-Content-Type-Options: nosniff` and `Referrer-Policy: no-referrer`.
//!
//! These routes are not part of the API, so they are left out of the OpenAPI document; their
//! paths ([`PATHS`]) are the metrics' route labels.

use std::hash::{DefaultHasher, Hash, Hasher};
use std::sync::Arc;

use axum::http::{header, HeaderMap, HeaderName, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use utoipa_axum::router::OpenApiRouter;

use crate::AppState;

/// One file of the page, compiled in.
struct Asset {
    /// Where it is served.
    path: &'static str,
    content_type: &'static str,
    body: &'static [u8],
}

/// The file `web/$file`, served at `/page/$file` (the page itself at `/`).
macro_rules! asset {
    ($file:literal, $content_type:expr) => {
        asset!(concat!("/page/", $file), $file, $content_type)
    };
    ($path:expr, $file:literal, $content_type:expr) => {
        Asset {
            path: $path,
            content_type: $content_type,
            body: include_bytes!(concat!("../../web/", $file)),
        }
    };
}

const JS: &str = "text/javascript; charset=utf-8";

/// The page and every file it loads.
const ASSETS: [Asset; 11] = [
    asset!("/", "index.html", "text/html; charset=utf-8"),
    asset!("style.css", "text/css; charset=utf-8"),
    asset!("icon.svg", "image/svg+xml"),
    asset!("app.js", JS),
    asset!("api.js", JS),
    asset!("form.js", JS),
    asset!("format.js", JS),
    asset!("figures.js", JS),
    asset!("swing.js", JS),
    asset!("fit.js", JS),
    asset!("recorded.js", JS),
];

/// Nothing but the service itself: scripts, styles, fonts, frames, forms and requests from
/// this origin only, no inline code; the figures are shown from `blob:` URLs the page makes
/// of the SVG it fetched.
const CONTENT_SECURITY_POLICY: &str = "default-src 'self'; img-src 'self' blob:; \
    object-src 'none'; base-uri 'none'; form-action 'self'; frame-ancestors 'none'";

/// Every page route; undocumented, since they are not API.
pub(crate) fn router() -> OpenApiRouter<Arc<AppState>> {
    let assets: &'static [Asset] = &ASSETS;
    assets.iter().fold(OpenApiRouter::new(), |router, asset| {
        let etag = etag(asset.body);
        router.route(
            asset.path,
            get(move |headers: HeaderMap| async move { serve(asset, &etag, &headers) }),
        )
    })
}

/// A weak validator: the page's assets are compressed on the way out for clients that ask,
/// so the bytes sent differ from the asset's while its meaning does not.
fn etag(body: &[u8]) -> HeaderValue {
    let mut hasher = DefaultHasher::new();
    body.hash(&mut hasher);
    let tag = format!("W/\"{:016x}\"", hasher.finish());
    // Hex digits between quotes are a valid header value.
    HeaderValue::from_str(&tag).unwrap_or(HeaderValue::from_static("W/\"0\""))
}

fn serve(asset: &Asset, etag: &HeaderValue, request: &HeaderMap) -> Response {
    let headers = [
        (header::ETAG, etag.clone()),
        (header::CACHE_CONTROL, HeaderValue::from_static("no-cache")),
        (
            header::CONTENT_SECURITY_POLICY,
            HeaderValue::from_static(CONTENT_SECURITY_POLICY),
        ),
        (
            header::X_CONTENT_TYPE_OPTIONS,
            HeaderValue::from_static("nosniff"),
        ),
        (
            HeaderName::from_static("referrer-policy"),
            HeaderValue::from_static("no-referrer"),
        ),
    ];
    if matches_etag(request, etag) {
        return (StatusCode::NOT_MODIFIED, headers).into_response();
    }
    (
        headers,
        [(
            header::CONTENT_TYPE,
            HeaderValue::from_static(asset.content_type),
        )],
        asset.body,
    )
        .into_response()
}

/// Whether `If-None-Match` names `etag` (compared weakly, as RFC 9110 §13.1.2 says for this
/// header) or is `*`.
fn matches_etag(request: &HeaderMap, etag: &HeaderValue) -> bool {
    let opaque = |tag: &str| tag.trim().trim_start_matches("W/").to_owned();
    let ours = opaque(etag.to_str().unwrap_or_default());
    request
        .get_all(header::IF_NONE_MATCH)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(','))
        .any(|tag| tag.trim() == "*" || opaque(tag) == ours)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn if_none_match(value: &'static str) -> HeaderMap {
        let mut headers = HeaderMap::new();
        headers.insert(header::IF_NONE_MATCH, HeaderValue::from_static(value));
        headers
    }

    #[test]
    fn if_none_match_compares_weakly_in_a_list_and_takes_a_star() {
        let etag = HeaderValue::from_static("W/\"00ab\"");
        assert!(matches_etag(&if_none_match("W/\"00ab\""), &etag));
        assert!(matches_etag(&if_none_match("\"00ab\""), &etag));
        assert!(matches_etag(&if_none_match("\"x\", W/\"00ab\""), &etag));
        assert!(matches_etag(&if_none_match("*"), &etag));
        assert!(!matches_etag(&if_none_match("W/\"00ac\""), &etag));
        assert!(!matches_etag(&HeaderMap::new(), &etag));
    }

    #[test]
    fn every_asset_has_its_own_path_and_the_page_is_at_the_root() {
        let paths: Vec<&str> = ASSETS.iter().map(|asset| asset.path).collect();
        assert_eq!(paths[0], "/");
        for (i, path) in paths.iter().enumerate() {
            assert!(path.starts_with('/'));
            assert!(!paths[..i].contains(path), "{path} twice");
        }
    }
}
