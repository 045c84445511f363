//! The git commit the binary is built from, for `GET /version`: `NEARIMPACT_GIT_COMMIT` at
//! compile time, from the build's environment if it sets it (a build without the repository,
//! such as the Docker image's, can pass it in), else from `git rev-parse HEAD`. Without git or
//! a repository the variable is not set and the service reports no commit.

use std::path::Path;
use std::process::Command;

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=NEARIMPACT_GIT_COMMIT");
    let given = std::env::var("NEARIMPACT_GIT_COMMIT")
        .ok()
        .filter(|commit| is_commit(commit));
    if let Some(commit) = given.or_else(commit_from_git) {
        println!("cargo:rustc-env=NEARIMPACT_GIT_COMMIT={commit}");
    }
}

/// `HEAD`'s commit, and the files whose change moves it (a checkout changes `HEAD`, a commit
/// the branch's ref, a `git gc` packs refs), so that Cargo runs this again when it moves.
fn commit_from_git() -> Option<String> {
    let commit = git(&["rev-parse", "--verify", "HEAD"]).filter(|c| is_commit(c))?;
    let branch = git(&["symbolic-ref", "-q", "HEAD"]);
    let watched = ["HEAD", "packed-refs"]
        .into_iter()
        .map(str::to_string)
        .chain(branch);
    for name in watched {
        // `--git-path` finds the file in a worktree too (its HEAD is its own, its refs shared).
        if let Some(path) = git(&["rev-parse", "--git-path", &name]) {
            if Path::new(&path).exists() {
                println!("cargo:rerun-if-changed={path}");
            }
        }
    }
    Some(commit)
}

/// Git's answer to `args` in the package's directory, trimmed; `None` if git is missing,
/// fails (no repository), or says nothing.
fn git(args: &[&str]) -> Option<String> {
    let dir = std::env::var_os("CARGO_MANIFEST_DIR")?;
    let output = Command::new("git")
        .args(args)
        .current_dir(dir)
        .output()
        .ok()?;
    if !output.status.success() {
        return None;
    }
    let text = String::from_utf8(output.stdout).ok()?;
    let text = text.trim();
    (!text.is_empty()).then(|| text.to_string())
}

/// A full commit hash: 40 hexadecimal digits (SHA-1) or 64 (SHA-256).
fn is_commit(text: &str) -> bool {
    matches!(text.len(), 40 | 64) && text.bytes().all(|b| b.is_ascii_hexdigit())
}
