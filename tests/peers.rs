//! The C3D reader against the peer readers: every file of the shared corpus and samples
//! through `POST /inspect?points=true`, compared with what ezc3d and c3d (PyPI) report of it
//! (`tests/peers/dump.py`).
//!
//! A file a peer reads must be read with that peer's labels, frame count, rate (to single
//! precision), every coordinate (to single precision) and every point's validity: ezc3d's
//! where they agree with ours, else c3d's (the two disagree on a few files, where one of them
//! does not skip the analog samples between frames). A file no peer reads must be a 422
//! `unreadable-file` naming why. The table of what each reader makes of each file is written
//! to `target/c3d-corpus.md`, and to `docs/c3d-corpus.md` with `UPDATE_C3D_CORPUS=1`.
//!
//! Needs `../shared/fixtures/c3d` (else skips, or fails with `NEARIMPACT_REQUIRE_SHARED=1`)
//! and Python with `ezc3d` and `c3d` (else skips, or fails with
//! `NEARIMPACT_PEER_TESTS=require`).

#[allow(dead_code)] // each test binary uses its own part of the shared helper
mod common;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use common::spawn_app;
use serde_json::Value;

/// Skips the test with `why`, or fails where the environment requires it (`switch=require`
/// or `=1`).
fn skip(why: &str, switch: &str) {
    let required = std::env::var(switch).is_ok_and(|v| v == "require" || v == "1");
    assert!(!required, "{why}, and {switch} is set");
    eprintln!("skipped: {why} (set {switch} to require it)");
}

/// The peers' view of every file, or why there is none.
fn dump(folder: &Path, out: &Path) -> Result<Vec<Value>, String> {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/peers/dump.py");
    let probe = Command::new("python3")
        .args(["-c", "import ezc3d, c3d"])
        .output()
        .map_err(|e| format!("python3 does not run: {e}"))?;
    if !probe.status.success() {
        return Err(format!(
            "the peer readers are not installed (pip install ezc3d c3d): {}",
            String::from_utf8_lossy(&probe.stderr).trim()
        ));
    }
    let run = Command::new("python3")
        .arg(script)
        .arg(out)
        .arg(folder)
        .output()
        .map_err(|e| format!("dump.py does not run: {e}"))?;
    assert!(
        run.status.success(),
        "dump.py failed: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    let index = std::fs::read_to_string(out.join("index.json")).expect("the index");
    Ok(serde_json::from_str::<Value>(&index)
        .expect("the index is JSON")
        .as_array()
        .expect("a list")
        .clone())
}

/// Whether two single-precision numbers agree to their precision.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-6 * b.abs().max(1e-3)
}

/// How `ours` (an `/inspect` answer with points) differs from a peer's dump; empty when not.
fn differences(ours: &Value, peer: &Value) -> Vec<String> {
    let mut out = Vec::new();
    if ours["frames"] != peer["frames"] {
        out.push(format!(
            "frames {} against {}",
            ours["frames"], peer["frames"]
        ));
    }
    let (rate, peer_rate) = (ours["rate_hz"].as_f64(), peer["rate_hz"].as_f64());
    if !matches!((rate, peer_rate), (Some(a), Some(b)) if close(a, b)) {
        out.push(format!(
            "rate {} against {}",
            ours["rate_hz"], peer["rate_hz"]
        ));
    }
    if !peer["labels"].is_null() && ours["labels"] != peer["labels"] {
        out.push(format!(
            "labels {} against {}",
            ours["labels"], peer["labels"]
        ));
    }
    let empty = Vec::new();
    let points = ours["points"].as_array().unwrap_or(&empty);
    let peer_points = peer["points"].as_array().unwrap_or(&empty);
    if points.len() != peer_points.len() {
        out.push(format!(
            "{} points against {}",
            points.len(),
            peer_points.len()
        ));
    }
    let (mut validity, mut coordinates) = (0usize, 0usize);
    let mut first = None;
    for (m, (track, peer_track)) in points.iter().zip(peer_points).enumerate() {
        let (track, peer_track) = (
            track.as_array().unwrap_or(&empty),
            peer_track.as_array().unwrap_or(&empty),
        );
        for (f, (p, q)) in track.iter().zip(peer_track).enumerate() {
            match (p.as_array(), q.as_array()) {
                (None, None) => {}
                (Some(p), Some(q)) => {
                    let same = p
                        .iter()
                        .zip(q)
                        .all(|(a, b)| match (a.as_f64(), b.as_f64()) {
                            (Some(a), Some(b)) => close(a, b),
                            _ => false,
                        });
                    if !same {
                        coordinates += 1;
                        first.get_or_insert(format!("point {m} frame {f}: {p:?} against {q:?}"));
                    }
                }
                _ => {
                    validity += 1;
                    first.get_or_insert(format!("point {m} frame {f}: {p} against {q}"));
                }
            }
        }
    }
    if validity > 0 {
        out.push(format!("validity of {validity} points"));
    }
    if coordinates > 0 {
        out.push(format!("coordinates of {coordinates} points"));
    }
    out.extend(first);
    out
}

/// A peer's reading in the table: `points × frames`, or its error.
fn peer_cell(entry: &Value, peer: &str, dumps: &Path) -> String {
    if let Some(name) = entry["dumps"][peer].as_str() {
        let dump = read_dump(dumps, name);
        let points = dump["points"].as_array().map_or(0, Vec::len);
        format!("{points} × {}", dump["frames"])
    } else {
        let error = entry["errors"][peer].as_str().unwrap_or("fails");
        let short: String = error.chars().take(70).collect();
        format!("fails: {}", short.replace('|', "/"))
    }
}

fn read_dump(dumps: &Path, name: &str) -> Value {
    let text = std::fs::read_to_string(dumps.join(name)).expect("a dump");
    serde_json::from_str(&text).expect("a dump is JSON")
}

/// The system that wrote a file: its `MANUFACTURER` as a peer reports it, else what the
/// corpus's own notes say of its folder.
fn system(entry: &Value, dumps: &Path, file: &str) -> String {
    let named = ["ezc3d", "c3d"]
        .iter()
        .filter_map(|peer| entry["dumps"][peer].as_str())
        .map(|name| {
            read_dump(dumps, name)["system"]
                .as_str()
                .unwrap_or("")
                .to_string()
        })
        .find(|s| !s.is_empty());
    if let Some(named) = named {
        return named;
    }
    let folders = [
        ("PiG/", "Vicon (Plug-in Gait)"),
        ("sample06/", "Motion Analysis"),
        ("sample20/", "PhaseSpace"),
        ("sample22/", "BKIN Technologies"),
        ("sample24/", "The MotionMonitor"),
        ("sample28/", "BTS"),
    ];
    folders
        .iter()
        .find(|(folder, _)| file.contains(folder))
        .map_or("—".to_string(), |(_, s)| s.to_string())
}

#[tokio::test]
async fn every_file_a_peer_reads_is_read_as_the_peer_reads_it_and_the_rest_are_unreadable() {
    let shared = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/fixtures/c3d"
    ));
    if !shared.join("corpus").is_dir() {
        return skip(
            &format!("{} is absent", shared.display()),
            "NEARIMPACT_REQUIRE_SHARED",
        );
    }
    let out = std::env::temp_dir().join(format!("nearimpact-peers-{}", std::process::id()));
    let index = match dump(&shared, &out) {
        Ok(index) => index,
        Err(why) => return skip(&why, "NEARIMPACT_PEER_TESTS"),
    };
    assert!(index.len() >= 50, "{} files", index.len());
    let app = spawn_app().await;
    let mut failures = Vec::new();
    let mut table =
        String::from("| file | system | ezc3d | c3d | this service |\n|---|---|---|---|---|\n");
    let (mut read, mut refused) = (0, 0);
    for entry in &index {
        let path = entry["file"].as_str().expect("a path");
        let name = path
            .split("fixtures/c3d/")
            .nth(1)
            .unwrap_or(path)
            .to_string();
        let bytes = std::fs::read(path).expect("the file");
        let response = app
            .inspect_body(bytes, "application/octet-stream", "?points=true")
            .await;
        let status = response.status();
        let answer: Value = response.json().await.expect("a JSON answer");
        let peers: Vec<&str> = ["ezc3d", "c3d"]
            .into_iter()
            .filter(|p| entry["dumps"][p].is_string())
            .collect();
        let ours = if peers.is_empty() {
            let named = answer["errors"][0]["field"] == "file";
            if status != 422 || answer["type"] != "urn:nearimpact:problem:unreadable-file" || !named
            {
                failures.push(format!(
                    "{name}: no peer reads it, but the answer is {status}"
                ));
            }
            refused += 1;
            format!(
                "refused: {}",
                answer["errors"][0]["message"]
                    .as_str()
                    .unwrap_or("")
                    .chars()
                    .take(110)
                    .collect::<String>()
            )
        } else if status != 200 {
            failures.push(format!(
                "{name}: {peers:?} read it, the service answers {answer}"
            ));
            format!("refused ({status})")
        } else {
            let mut verdicts = Vec::new();
            let mut matched = None;
            for peer in &peers {
                let dump = read_dump(&out, entry["dumps"][peer].as_str().unwrap_or_default());
                let diff = differences(&answer, &dump);
                if diff.is_empty() {
                    matched = Some(*peer);
                    break;
                }
                verdicts.push(format!("{peer}: {}", diff.join("; ")));
            }
            let points = answer["labels"].as_array().map_or(0, Vec::len);
            match matched {
                Some(peer) => {
                    read += 1;
                    let codes: Vec<&str> = answer["warnings"]
                        .as_array()
                        .into_iter()
                        .flatten()
                        .filter_map(|w| w["code"].as_str())
                        .collect();
                    let warned = if codes.is_empty() {
                        String::new()
                    } else {
                        format!("; warnings: {}", codes.join(", "))
                    };
                    format!("{points} × {}, as {peer}{warned}", answer["frames"])
                }
                None => {
                    failures.push(format!("{name}: {}", verdicts.join(" | ")));
                    format!("{points} × {}, differs", answer["frames"])
                }
            }
        };
        let _ = writeln!(
            table,
            "| `{name}` | {} | {} | {} | {ours} |",
            system(entry, &out, path),
            peer_cell(entry, "ezc3d", &out),
            peer_cell(entry, "c3d", &out),
        );
    }
    let _ = std::fs::remove_dir_all(&out);
    let document = format!(
        "# The C3D corpus and what each reader makes of it\n\n\
         Written by `tests/peers.rs` (`UPDATE_C3D_CORPUS=1 cargo test --test peers`): each file \
         of `../shared/fixtures/c3d` (the 46 real files of `corpus/` and the 4 samples beside \
         it), as ezc3d and c3d (PyPI) read it (points per frame × frames, or their error) and as \
         `POST /inspect` reads it. \"as ezc3d\" means the same labels, frame count, rate, every \
         coordinate to single precision and every point's validity; the warnings name what the \
         service tolerated. Of {} files, {read} are read as a peer reads them and {refused}, \
         which no peer reads, are refused as `unreadable-file`.\n\n\
         Where the peers disagree the service agrees with one of them, and says which: ezc3d \
         reads the BTS files (`sample28`) with the analog samples per frame of `ANALOG:USED` \
         (0) where the header counts 6 and the file's length bears the header out, so its \
         points there run out of step with the data; c3d, like this service, skips the six \
         samples. ezc3d refuses MIPS files, which c3d reads.\n\n{table}",
        index.len()
    );
    let target = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/target"));
    let _ = std::fs::create_dir_all(&target);
    std::fs::write(target.join("c3d-corpus.md"), &document).expect("write the table");
    if std::env::var("UPDATE_C3D_CORPUS").is_ok_and(|v| v == "1") {
        let docs = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/c3d-corpus.md");
        std::fs::write(docs, &document).expect("write docs/c3d-corpus.md");
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
