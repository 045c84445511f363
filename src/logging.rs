//! The log set-up: `tracing` lines, text or JSON, on standard error, written by a thread of
//! their own (`tracing_appender::non_blocking`, not lossy), without colours (`Cargo.toml`).

use std::io::BufWriter;

use tracing_appender::non_blocking::{NonBlockingBuilder, WorkerGuard};
use tracing_subscriber::EnvFilter;

use crate::LogFormat;

/// Keeps the writer thread; dropping it writes the lines still queued. Hold it to the end.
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
