//! The documentation's figures under `docs/figures/` are what the code draws today.

use std::path::PathBuf;

use nearimpact_render::gallery::readme_figures;

fn committed_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../docs/figures")
}

#[test]
fn the_committed_readme_figures_are_the_ones_the_code_draws() {
    let figures = readme_figures().expect("the paper's cases draw");
    let dir = committed_dir();
    if std::env::var_os("UPDATE_FIGURES").is_some() {
        std::fs::create_dir_all(&dir).expect("create docs/figures");
        for figure in &figures {
            std::fs::write(dir.join(figure.file_name), &figure.png).expect("rewrite a figure");
        }
    }
    let stale: Vec<&str> = figures
        .iter()
        .filter(|f| std::fs::read(dir.join(f.file_name)).ok().as_deref() != Some(&f.png[..]))
        .map(|f| f.file_name)
        .collect();
    assert!(
        stale.is_empty(),
        "docs/figures/{{{}}} differ from what the code draws: run `cargo run -p \
         nearimpact-render --example figures` (or `UPDATE_FIGURES=1 cargo test -p \
         nearimpact-render --test gallery`) and look at the new figures before committing them",
        stale.join(",")
    );
}

#[test]
fn every_committed_figure_is_one_the_code_draws() {
    // A figure dropped from the gallery must not linger in the documentation's folder.
    let names: Vec<&str> = readme_figures()
        .expect("the paper's cases draw")
        .iter()
        .map(|f| f.file_name)
        .collect();
    for entry in std::fs::read_dir(committed_dir()).expect("docs/figures exists") {
        let name = entry.expect("a directory entry").file_name();
        let name = name.to_string_lossy();
        assert!(
            names.contains(&name.as_ref()),
            "docs/figures/{name} is not drawn by the gallery"
        );
    }
}
