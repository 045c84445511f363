//! Every shell example of the README, `CONTRIBUTING.md` and `docs/` runs as shown: each
//! `$ ` command of a `sh` block that calls the service runs against a real server (one fresh
//! server per block, so that a block's counts start from zero), and its output is compared
//! with the lines shown under it — the text exactly, every number to the digits shown (at most
//! twelve significant digits: the last of a double's depend on the build), `…`
//! standing for any text (a commit hash, a count that depends on the machine).
//!
//! A command's output that is not shown (nothing under it) is not compared, but the command
//! must succeed. The examples need `curl`, `jq` and `file`; where one is missing the test says
//! so and passes, unless `NEARIMPACT_DOCS_TESTS=require` (set by CI), when it fails.
//! `UPDATE_DOCS_EXAMPLES=1` writes the outputs the commands give into the files, in place of
//! those that differ, for a deliberate change of the service: review the diff.

#[allow(dead_code)] // each test binary uses its own part of the shared test code
#[path = "common/mod.rs"]
mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use pulldown_cmark::{CodeBlockKind, Event, Options, Parser, Tag};
use regex::Regex;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The address the examples are written against.
const SHOWN_ADDRESS: &str = "localhost:8080";

/// One `$ ` command of a block, with the output shown under it.
#[derive(Debug)]
struct Step {
    /// The command's lines, as written (without the `$ `).
    command: String,
    /// The output's lines, as written.
    shown: Vec<String>,
    /// The block's line (0-based, within the file) of the command's first line.
    first_line: usize,
    /// The block's lines of the output, `first..end`.
    output_lines: (usize, usize),
}

/// A shell block of a Markdown file.
#[derive(Debug)]
struct Block {
    /// The file's line (1-based) of the opening fence, for messages.
    fence_line: usize,
    /// The indentation of the fence (blocks inside list items are indented).
    indent: usize,
    steps: Vec<Step>,
}

/// The Markdown files whose examples run.
fn documents() -> Vec<PathBuf> {
    let mut files = vec![
        Path::new(ROOT).join("README.md"),
        Path::new(ROOT).join("CONTRIBUTING.md"),
    ];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(Path::new(ROOT).join("docs"))
        .expect("docs/ exists")
        .map(|entry| entry.expect("a docs/ entry").path())
        .filter(|path| path.extension().is_some_and(|ext| ext == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    files
}

/// Whether a command's lines so far leave it open: a trailing backslash, or a quote not closed.
fn continues(command: &str) -> bool {
    let single_quotes = command.chars().filter(|&c| c == '\'').count();
    command.ends_with('\\') || single_quotes % 2 == 1
}

/// The shell blocks of `markdown` that call the service.
fn blocks(markdown: &str) -> Vec<Block> {
    let lines: Vec<&str> = markdown.lines().collect();
    let line_of = |offset: usize| markdown[..offset].matches('\n').count();
    let mut out = Vec::new();
    for (event, range) in Parser::new_ext(markdown, Options::ENABLE_TABLES).into_offset_iter() {
        let Event::Start(Tag::CodeBlock(CodeBlockKind::Fenced(info))) = event else {
            continue;
        };
        if !matches!(&*info, "sh" | "console" | "shell" | "bash") {
            continue;
        }
        let fence = line_of(range.start);
        let last = line_of(range.end.saturating_sub(1));
        let indent = lines[fence].len() - lines[fence].trim_start().len();
        let body: Vec<&str> = lines[fence + 1..last]
            .iter()
            .map(|line| line.get(indent..).unwrap_or_else(|| line.trim_start()))
            .collect();
        let mut steps: Vec<Step> = Vec::new();
        let mut i = 0;
        while i < body.len() {
            let Some(first) = body[i].strip_prefix("$ ") else {
                i += 1;
                continue;
            };
            let first_line = fence + 1 + i;
            let mut command = first.to_string();
            i += 1;
            while continues(&command) && i < body.len() {
                command.push('\n');
                command.push_str(body[i]);
                i += 1;
            }
            let start = i;
            while i < body.len() && !body[i].starts_with("$ ") && !body[i].starts_with("# ") {
                i += 1;
            }
            steps.push(Step {
                command,
                shown: body[start..i].iter().map(|s| s.to_string()).collect(),
                first_line,
                output_lines: (fence + 1 + start, fence + 1 + i),
            });
        }
        if steps.iter().any(|s| s.command.contains(SHOWN_ADDRESS)) {
            out.push(Block {
                fence_line: fence + 1,
                indent,
                steps,
            });
        }
    }
    out
}

/// The pattern a number is written in.
const NUMBER: &str = r"-?[0-9]+(?:\.[0-9]+)?(?:[eE][-+]?[0-9]+)?";

/// The most significant digits a number shown is held to.
const SIGNIFICANT: i32 = 12;

/// Whether `actual` is `shown` to the digits shown (at most [`SIGNIFICANT`]): within half a
/// unit of its last digit.
fn same_number(shown: &str, actual: &str) -> bool {
    if shown == actual {
        return true;
    }
    let (Ok(s), Ok(a)) = (shown.parse::<f64>(), actual.parse::<f64>()) else {
        return false;
    };
    let (mantissa, exponent) = match shown.find(['e', 'E']) {
        Some(at) => (&shown[..at], shown[at + 1..].parse::<i32>().unwrap_or(0)),
        None => (shown, 0),
    };
    let decimals = mantissa.find('.').map_or(0, |dot| mantissa.len() - dot - 1) as i32;
    let half_unit = 0.5 * 10f64.powi(exponent - decimals);
    // The last digits of a double depend on the order of its operations, which a build may
    // change: a number is held to its first SIGNIFICANT digits at most.
    let significant = half_unit.max(s.abs() * 0.5 * 10f64.powi(1 - SIGNIFICANT));
    (a - s).abs() <= significant * (1.0 + 1e-9)
}

/// Whether `actual` reads as `shown`: the text equal, `…` any text, each number to its digits.
fn matches_shown(shown: &str, actual: &str) -> Result<(), String> {
    let number = Regex::new(NUMBER).expect("the number pattern");
    let mut pattern = String::from("(?s)^");
    let mut numbers = Vec::new();
    for (k, piece) in shown.split('…').enumerate() {
        if k > 0 {
            pattern.push_str(".*?");
        }
        let mut at = 0;
        for found in number.find_iter(piece) {
            pattern.push_str(&regex::escape(&piece[at..found.start()]));
            pattern.push('(');
            pattern.push_str(NUMBER);
            pattern.push(')');
            numbers.push(found.as_str().to_string());
            at = found.end();
        }
        pattern.push_str(&regex::escape(&piece[at..]));
    }
    pattern.push('$');
    let whole = Regex::new(&pattern).map_err(|e| format!("the shown output as a pattern: {e}"))?;
    let captures = whole
        .captures(actual)
        .ok_or_else(|| "the text differs".to_string())?;
    for (k, shown_number) in numbers.iter().enumerate() {
        let got = &captures[k + 1];
        if !same_number(shown_number, got) {
            return Err(format!("{got} is not {shown_number} to the digits shown"));
        }
    }
    Ok(())
}

/// A folder in which the examples' relative paths (`examples/…`, `openapi/…`) resolve, and
/// the files they write (`-o torques.png`) land outside the repository.
fn scratch_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("nearimpact-docs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("create the scratch folder");
    for entry in std::fs::read_dir(ROOT).expect("the repository") {
        let entry = entry.expect("an entry");
        let link = dir.join(entry.file_name());
        if !link.exists() {
            #[cfg(unix)]
            std::os::unix::fs::symlink(entry.path(), &link).expect("link a repository entry");
        }
    }
    dir
}

/// Runs `command` with the service at `address`; its standard output, or why it failed.
fn run(command: &str, address: &str, dir: &Path) -> Result<String, String> {
    let script = command.replace(SHOWN_ADDRESS, address);
    let out = Command::new("bash")
        .args(["-c", &script])
        .current_dir(dir)
        .output()
        .map_err(|e| format!("bash could not start: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "exited with {}: {}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    // CSV answers end their lines in CRLF (RFC 4180); the docs show lines.
    Ok(String::from_utf8_lossy(&out.stdout).replace("\r\n", "\n"))
}

/// The tools the examples call that are not on this machine.
fn missing_tools() -> Vec<&'static str> {
    ["curl", "jq", "file", "bash"]
        .into_iter()
        .filter(|tool| {
            Command::new("sh")
                .args(["-c", &format!("command -v {tool}")])
                .output()
                .map_or(true, |out| !out.status.success())
        })
        .collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_shell_example_of_the_docs_gives_the_output_shown() {
    let missing = missing_tools();
    if !missing.is_empty() {
        let why = format!("the docs' examples need {}", missing.join(", "));
        assert!(
            std::env::var("NEARIMPACT_DOCS_TESTS").as_deref() != Ok("require"),
            "{why}, and NEARIMPACT_DOCS_TESTS=require"
        );
        eprintln!("SKIPPED: {why}");
        return;
    }
    let update = std::env::var_os("UPDATE_DOCS_EXAMPLES").is_some();
    let dir = scratch_dir();
    let mut failures = Vec::new();
    let mut ran = 0;
    for file in documents() {
        let text = std::fs::read_to_string(&file).expect("read a document");
        let name = file
            .strip_prefix(ROOT)
            .unwrap_or(&file)
            .display()
            .to_string();
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        // Rewrites are applied from the end, so that earlier line numbers stay valid.
        let mut rewrites: Vec<((usize, usize), Vec<String>)> = Vec::new();
        for block in blocks(&text) {
            let app = common::spawn_app().await;
            let address = app.base.trim_start_matches("http://").to_string();
            for step in &block.steps {
                ran += 1;
                let command = step.command.clone();
                let (address, cwd) = (address.clone(), dir.clone());
                let result = tokio::task::spawn_blocking(move || run(&command, &address, &cwd))
                    .await
                    .expect("the command's thread");
                let place = format!(
                    "{name}:{} (block at line {})",
                    step.first_line + 1,
                    block.fence_line
                );
                let actual = match result {
                    Ok(actual) => actual,
                    Err(why) => {
                        failures.push(format!("{place}: `{}` {why}", step.command));
                        continue;
                    }
                };
                if step.shown.is_empty() {
                    continue;
                }
                let shown = step.shown.join("\n");
                let actual = actual.trim_end().to_string();
                if let Err(why) = matches_shown(shown.trim_end(), &actual) {
                    if update {
                        let pad = " ".repeat(block.indent);
                        let new = actual.lines().map(|l| format!("{pad}{l}")).collect();
                        rewrites.push((step.output_lines, new));
                    } else {
                        failures.push(format!(
                            "{place}: `{}`: {why}\n--- shown\n{shown}\n--- got\n{actual}",
                            step.command
                        ));
                    }
                }
            }
        }
        if !rewrites.is_empty() {
            rewrites.sort_by_key(|((start, _), _)| std::cmp::Reverse(*start));
            for ((start, end), new) in rewrites {
                lines.splice(start..end, new);
            }
            std::fs::write(&file, lines.join("\n") + "\n").expect("rewrite a document");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(ran >= 20, "only {ran} examples were found");
    assert!(
        failures.is_empty(),
        "{} of {ran} examples differ from their docs:\n\n{}",
        failures.len(),
        failures.join("\n\n")
    );
}

#[test]
fn a_number_matches_to_the_digits_shown_and_no_further() {
    assert!(matches_shown(r#"{"f":271.24}"#, r#"{"f":271.2381395337497}"#).is_ok());
    assert!(matches_shown(r#"{"f":271.23}"#, r#"{"f":271.2381395337497}"#).is_err());
    assert!(matches_shown("1.2e-5", "1.24e-5").is_ok());
    assert!(matches_shown("1.2e-5", "1.26e-5").is_err());
    assert!(matches_shown("-43.39446199125959", "-43.39446199125959").is_ok());
    assert!(matches_shown("-43.39446199125959", "-43.39446199125958").is_ok());
    assert!(matches_shown("-43.39446199125959", "-43.39446199225959").is_err());
}

#[test]
fn the_ellipsis_stands_for_any_text_and_the_rest_must_be_equal() {
    assert!(matches_shown(r#"{"commit":"…"}"#, r#"{"commit":"9bf9f38"}"#).is_ok());
    assert!(matches_shown(r#"{"status":"ok"}"#, r#"{"status":"ready"}"#).is_err());
    assert!(matches_shown("a\nb", "a\nb\nc").is_err());
}

#[test]
fn a_command_runs_on_while_a_line_ends_in_a_backslash_or_a_quote_is_open() {
    let markdown = "```sh\n$ curl -s localhost:8080/fit \\\n    -d '{\"a\": 1,\n    \"b\": 2}' | jq .a\n1\n$ curl -s localhost:8080/healthz\n{\"status\":\"ok\"}\n```\n";
    let found = blocks(markdown);
    assert_eq!(found.len(), 1);
    let steps = &found[0].steps;
    assert_eq!(steps.len(), 2);
    assert!(
        steps[0].command.ends_with("jq .a"),
        "{:?}",
        steps[0].command
    );
    assert_eq!(steps[0].shown, ["1"]);
    assert_eq!(steps[1].shown, [r#"{"status":"ok"}"#]);
}
