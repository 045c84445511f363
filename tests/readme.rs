//! The README is short, and every document renders as written: every line that looks like a table row belongs to a table
//! that a CommonMark + GFM parser (pulldown-cmark) recognises, so no row falls out of its table
//! as plain text (a blank line inside a table does that silently).

use std::ops::Range;

use pulldown_cmark::{Event, Options, Parser, Tag};

/// The byte ranges of the tables pulldown-cmark finds in `markdown`, and of its code blocks.
fn tables_and_code(markdown: &str) -> (Vec<Range<usize>>, Vec<Range<usize>>) {
    let mut tables = Vec::new();
    let mut code = Vec::new();
    let parser = Parser::new_ext(markdown, Options::ENABLE_TABLES).into_offset_iter();
    for (event, range) in parser {
        match event {
            Event::Start(Tag::Table(_)) => tables.push(range),
            Event::Start(Tag::CodeBlock(_)) => code.push(range),
            _ => {}
        }
    }
    (tables, code)
}

/// The lines of `markdown` that start with `|` outside code blocks but are in no table.
fn stray_rows(markdown: &str) -> Vec<(usize, String)> {
    let (tables, code) = tables_and_code(markdown);
    let inside = |ranges: &[Range<usize>], at: usize| ranges.iter().any(|r| r.contains(&at));
    let mut stray = Vec::new();
    let mut offset = 0;
    for (number, line) in markdown.split_inclusive('\n').enumerate() {
        let start = offset + (line.len() - line.trim_start().len());
        if line.trim_start().starts_with('|') && !inside(&code, start) && !inside(&tables, start) {
            stray.push((number + 1, line.trim_end().to_string()));
        }
        offset += line.len();
    }
    stray
}

/// The README is the front door; the manual is in `docs/`.
const README_BUDGET_CHARS: usize = 15_000;

/// The Markdown files of the project a reader meets: the README, `CONTRIBUTING.md`,
/// `BENCHMARKS.md` and `docs/`.
fn documents() -> Vec<(String, String)> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut paths = vec![
        root.join("README.md"),
        root.join("CONTRIBUTING.md"),
        root.join("BENCHMARKS.md"),
    ];
    let mut docs: Vec<_> = std::fs::read_dir(root.join("docs"))
        .expect("docs/ exists")
        .map(|entry| entry.expect("a docs/ entry").path())
        .filter(|path| path.extension().is_some_and(|ext| ext == "md"))
        .collect();
    docs.sort();
    paths.extend(docs);
    paths
        .into_iter()
        .map(|path| {
            let text = std::fs::read_to_string(&path).expect("read a document");
            (path.display().to_string(), text)
        })
        .collect()
}

#[test]
fn the_readme_is_a_front_door_of_at_most_15000_characters() {
    let readme = include_str!("../README.md");
    let chars = readme.chars().count();
    assert!(
        chars <= README_BUDGET_CHARS,
        "the README has {chars} characters, over {README_BUDGET_CHARS}: move detail into docs/"
    );
}

#[test]
fn a_blank_line_inside_a_table_is_caught() {
    let broken = "| a | b |\n|---|---|\n| 1 | 2 |\n\n| 3 | 4 |\n";
    assert_eq!(stray_rows(broken), vec![(5, "| 3 | 4 |".to_string())]);
    let whole = "| a | b |\n|---|---|\n| 1 | 2 |\n| 3 | 4 |\n";
    assert!(stray_rows(whole).is_empty());
}

#[test]
fn every_table_row_of_every_document_is_in_a_table() {
    let found = documents();
    assert!(found.len() >= 8, "the documents were not found");
    let mut tables = 0;
    for (name, text) in &found {
        tables += tables_and_code(text).0.len();
        let stray = stray_rows(text);
        assert!(
            stray.is_empty(),
            "{name}: lines outside any table: {stray:#?}"
        );
    }
    assert!(tables >= 10, "the documents' tables were not found");
}
