//! The README renders as written: every line that looks like a table row belongs to a table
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

#[test]
fn every_table_row_of_the_readme_is_in_a_table() {
    let readme = include_str!("../README.md");
    let (tables, _) = tables_and_code(readme);
    assert!(tables.len() >= 5, "the README's tables were not found");
    let stray = stray_rows(readme);
    assert!(
        stray.is_empty(),
        "README lines outside any table: {stray:#?}"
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
fn docs_tables_are_whole_too() {
    for doc in [
        include_str!("../docs/api.md"),
        include_str!("../docs/model.md"),
    ] {
        assert!(stray_rows(doc).is_empty(), "{:#?}", stray_rows(doc));
    }
}
