//! The log set-up: `tracing` lines, text or JSON, on standard error, written by a thread of
//! their own.
//!
//! The service logs one line per request. Written from the request's task, each line would
//! take the standard-error lock and make a `write` system call on the path of the answer; here
//! the line is formatted on the request's task and handed over a channel to a writer thread,
//! which writes whatever has queued up in one buffered batch. The channel is not lossy: when
//! the writer falls behind by [`QUEUED_LINES`], requests wait for it rather than lose lines.

use std::io::{BufWriter, IsTerminal};

use tracing_appender::non_blocking::{NonBlockingBuilder, WorkerGuard};
use tracing_subscriber::EnvFilter;

use crate::LogFormat;

/// Lines the writer thread may fall behind by before the request path waits for it.
pub const QUEUED_LINES: usize = 64 * 1024;

/// Keeps the writer thread running; dropping it writes the lines still queued and stops it.
/// Hold it until the process is about to exit.
#[derive(Debug)]
#[must_use = "dropping the guard stops the log writer"]
pub struct LogGuard {
    _writer: WorkerGuard,
}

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
    // Colours only for a person at a terminal; a file or a collector gets plain text.
    let ansi = std::io::stderr().is_terminal();
    let (writer, guard) = NonBlockingBuilder::default()
        .lossy(false)
        .buffered_lines_limit(QUEUED_LINES)
        .thread_name("nearimpact-log")
        // The thread flushes after each batch it takes off the channel: one `write` per batch.
        .finish(BufWriter::new(std::io::stderr()));
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(writer)
        .with_ansi(ansi);
    let _ = match format {
        LogFormat::Text => builder.try_init(),
        LogFormat::Json => builder.json().try_init(),
    };
    LogGuard { _writer: guard }
}
