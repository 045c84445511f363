//! The log set-up: `tracing` lines, text or JSON, on standard error.
//!
//! `tracing_subscriber::fmt()` over `tracing_appender::non_blocking`: a request's task only
//! hands its line to a channel, and a thread of its own writes them, each batch the channel
//! holds with one system call (the buffer is flushed once per batch). The channel is not lossy:
//! past its 128,000 lines a task that logs waits for the writer rather than drop a line.
//! Lines are plain text, without colours even at a terminal: `tracing-subscriber` is built
//! without its `ansi` feature, whose styling code costs every line (see `Cargo.toml`).

use std::io::BufWriter;

use tracing_appender::non_blocking::{NonBlockingBuilder, WorkerGuard};
use tracing_subscriber::EnvFilter;

use crate::LogFormat;

/// Keeps the writer thread; dropping it writes the lines still queued, waiting at most about
/// a second for a standard error that takes nothing. Hold it until the process is about to
/// exit.
pub type LogGuard = WorkerGuard;

/// Installs the global subscriber: lines in `format` to standard error, filtered by
/// `RUST_LOG` (default `info`).
///
/// # Errors
/// None: a second call in one process leaves the first subscriber in place.
///
/// # Example
/// ```
/// let guard = nearimpact::logging::init(nearimpact::LogFormat::Text);
/// tracing::info!("a line, written by the log thread");
/// drop(guard); // writes what is queued
/// ```
pub fn init(format: LogFormat) -> LogGuard {
    let filter = EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("info"));
    let (writer, guard) = NonBlockingBuilder::default()
        .lossy(false)
        .thread_name("nearimpact-log")
        .finish(BufWriter::new(std::io::stderr()));
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(writer);
    let _ = match format {
        // The request's span once, as `span`, not again in a list of one.
        LogFormat::Json => builder.json().with_span_list(false).try_init(),
        LogFormat::Text => builder.try_init(),
    };
    guard
}
