//! `/docs`: Swagger UI served from the binary, making no outside requests.

use crate::common::spawn_app;

/// The values of `attr="..."` in an HTML page.
fn attribute_values<'a>(html: &'a str, attr: &str) -> Vec<&'a str> {
    let needle = format!("{attr}=\"");
    html.match_indices(&needle)
        .filter_map(|(i, _)| {
            let rest = &html[i + needle.len()..];
            rest.find('"').map(|end| &rest[..end])
        })
        .collect()
}

#[tokio::test]
async fn the_docs_page_loads_only_local_assets() {
    let app = spawn_app().await;
    // `/docs` redirects to `/docs/`, which reqwest follows.
    let response = app.docs("").await;
    assert_eq!(response.status(), 200);
    assert!(response.url().path().ends_with("/docs/"));
    let html = response.text().await.unwrap();
    assert!(html.contains("swagger-ui"), "{html}");
    let assets: Vec<&str> = attribute_values(&html, "src")
        .into_iter()
        .chain(attribute_values(&html, "href"))
        .collect();
    assert!(
        assets.len() >= 3,
        "the page has its scripts and styles: {assets:?}"
    );
    for asset in assets {
        assert!(
            !asset.contains("://") && !asset.starts_with("//"),
            "the page loads {asset} from outside"
        );
        let path = format!("/{}", asset.trim_start_matches("./"));
        let served = app.docs(&path).await;
        assert_eq!(served.status(), 200, "{asset} is served");
    }
}

#[tokio::test]
async fn the_docs_point_at_the_local_document_with_the_validator_off() {
    let app = spawn_app().await;
    let response = app.docs("/swagger-initializer.js").await;
    assert_eq!(response.status(), 200);
    let js = response.text().await.unwrap();
    assert!(js.contains("\"/openapi.json\""), "{js}");
    assert!(js.contains("\"validatorUrl\": \"none\""), "{js}");
    assert!(!js.contains("http://") && !js.contains("https://"), "{js}");
}
