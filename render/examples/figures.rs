//! Regenerates the figures shown in the documentation, under `docs/figures/`, from the paper's cases
//! (the list is in [`nearimpact_render::gallery::readme_figures`]):
//!
//! ```text
//! cargo run -p nearimpact-render --example figures [-- OUTPUT_DIR]
//! ```
//!
//! The output depends only on the code: the same commit writes the same bytes, and the test
//! `render/tests/gallery.rs` checks that the committed files are what it writes.

use std::error::Error;
use std::path::PathBuf;

use nearimpact_render::gallery::readme_figures;

fn main() -> Result<(), Box<dyn Error>> {
    let out = std::env::args_os().nth(1).map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../docs/figures"),
        PathBuf::from,
    );
    std::fs::create_dir_all(&out)?;
    for figure in readme_figures()? {
        let path = out.join(figure.file_name);
        std::fs::write(&path, figure.png)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
