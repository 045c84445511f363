//! The log set-up: `tracing` lines, text or JSON, on standard error, written by a thread of
//! their own in batches.
//!
//! The service logs one line per request. Written from the request's task, each line would
//! take the standard-error lock and make a `write` system call on the path of the answer; and
//! handed to a writer thread one by one, each line would wake that thread, a system call and a
//! context switch per request. Here a line is formatted on the request's task and appended to
//! a shared buffer; the writer thread is woken only when the buffer goes from empty to not
//! empty, waits [`GATHER`] for more lines to gather, and writes them all with one call. So under
//! load the writer wakes at most once per [`GATHER`], however many requests there are.
//!
//! No line is lost: when [`MAX_QUEUED_BYTES`] are waiting, a thread that logs waits for the
//! writer rather than drop its line. Dropping the [`LogGuard`] writes what is queued, waiting
//! at most [`FINAL_WRITE`] for it.

use std::io::{IsTerminal, Write};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::Duration;

use tracing_subscriber::fmt::MakeWriter;
use tracing_subscriber::EnvFilter;

use crate::LogFormat;

mod text;

/// How long the writer lets lines gather after the first of a batch: the most a line waits to
/// be written while the service runs.
pub const GATHER: Duration = Duration::from_millis(10);

/// Lines queued before the writer is woken early, bytes.
const WAKE_BYTES: usize = 256 * 1024;

/// Lines queued before the threads that log wait for the writer, bytes.
pub const MAX_QUEUED_BYTES: usize = 8 * 1024 * 1024;

/// Keeps the writer thread running; dropping it writes the lines still queued and stops it.
/// Hold it until the process is about to exit.
#[derive(Debug)]
#[must_use = "dropping the guard stops the log writer"]
pub struct LogGuard {
    queue: Arc<Queue>,
    writer: Option<JoinHandle<()>>,
}

impl Drop for LogGuard {
    /// Writes what is queued and stops the writer; waits at most [`FINAL_WRITE`] for it, so
    /// that a standard error nobody reads cannot keep the process from exiting.
    fn drop(&mut self) {
        self.queue.close();
        let written = self.queue.wait_until_written(FINAL_WRITE);
        if let Some(writer) = self.writer.take() {
            if written {
                let _ = writer.join();
            }
        }
    }
}

/// How long the last lines may take to be written when the guard is dropped.
pub const FINAL_WRITE: Duration = Duration::from_secs(1);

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
    let (writer, guard) = batched(std::io::stderr);
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(writer)
        .with_ansi(ansi);
    let _ = match (format, ansi) {
        (LogFormat::Json, _) => builder.json().try_init(),
        (LogFormat::Text, true) => builder.try_init(),
        // The same lines as the default format's without colours, written faster.
        (LogFormat::Text, false) => builder
            .fmt_fields(text::TextFields)
            .event_format(text::TextLine::default())
            .try_init(),
    };
    guard
}

/// A writer for the log subscriber whose lines `sink` gets in batches, from a thread of its
/// own, and the guard that keeps that thread.
pub fn batched<W, S>(sink: S) -> (BatchedWriter, LogGuard)
where
    W: Write,
    S: Fn() -> W + Send + 'static,
{
    let queue = Arc::new(Queue::default());
    let writer = {
        let queue = Arc::clone(&queue);
        std::thread::Builder::new()
            .name("nearimpact-log".into())
            .spawn(move || queue.drain_into(&sink))
    };
    // Without a thread (the system refused one), lines are written by the threads that log.
    let writer = writer.ok();
    if writer.is_none() {
        queue.close();
        queue.lock().finished = true;
    }
    (
        BatchedWriter {
            queue: Arc::clone(&queue),
        },
        LogGuard { queue, writer },
    )
}

/// Where the threads that log put their lines: see [`batched`].
#[derive(Debug, Clone)]
pub struct BatchedWriter {
    queue: Arc<Queue>,
}

impl<'a> MakeWriter<'a> for BatchedWriter {
    // A borrow, not a clone: cloning would touch the queue's shared reference count on every
    // line, from every thread that logs.
    type Writer = &'a BatchedWriter;

    fn make_writer(&'a self) -> Self::Writer {
        self
    }
}

impl Write for &BatchedWriter {
    fn write(&mut self, line: &[u8]) -> std::io::Result<usize> {
        self.queue.push(line);
        Ok(line.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// The lines waiting for the writer thread.
#[derive(Debug, Default)]
struct Queue {
    state: Mutex<Queued>,
    /// The writer waits here for lines.
    lines: Condvar,
    /// Threads that log wait here for room.
    room: Condvar,
}

#[derive(Debug, Default)]
struct Queued {
    bytes: Vec<u8>,
    /// The writer has stopped or is stopping: lines are written by the threads that log.
    closed: bool,
    /// The writer has written its last batch.
    finished: bool,
}

impl Queue {
    fn lock(&self) -> MutexGuard<'_, Queued> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }

    fn push(&self, line: &[u8]) {
        let mut queued = self.lock();
        while !queued.closed
            && !queued.bytes.is_empty()
            && queued.bytes.len() + line.len() > MAX_QUEUED_BYTES
        {
            queued = self
                .room
                .wait(queued)
                .unwrap_or_else(PoisonError::into_inner);
        }
        if queued.closed {
            drop(queued);
            // Standard error or nothing: a log line has nowhere else to go.
            let _ = std::io::stderr().write_all(line);
            return;
        }
        let before = queued.bytes.len();
        queued.bytes.extend_from_slice(line);
        let after = queued.bytes.len();
        drop(queued);
        // The writer sleeps without a timeout only on an empty queue, and waits for
        // `WAKE_BYTES` while it gathers: those are the two moments to wake it.
        if before == 0 || (before < WAKE_BYTES && after >= WAKE_BYTES) {
            self.lines.notify_one();
        }
    }

    /// Waits up to `timeout` for the writer's last batch; whether it was written.
    fn wait_until_written(&self, timeout: Duration) -> bool {
        let queued = self.lock();
        let (queued, _) = self
            .lines
            .wait_timeout_while(queued, timeout, |q| !q.finished)
            .unwrap_or_else(PoisonError::into_inner);
        queued.finished
    }

    fn close(&self) {
        self.lock().closed = true;
        self.lines.notify_all();
        self.room.notify_all();
    }

    /// The writer thread: takes what has queued and writes it in one call, until closed.
    fn drain_into<W: Write, S: Fn() -> W>(&self, sink: &S) {
        let mut batch = Vec::new();
        loop {
            let mut queued = self.lock();
            while queued.bytes.is_empty() && !queued.closed {
                queued = self
                    .lines
                    .wait(queued)
                    .unwrap_or_else(PoisonError::into_inner);
            }
            // Let more lines gather, unless enough have or the service is stopping.
            if !queued.closed && queued.bytes.len() < WAKE_BYTES {
                queued = self
                    .lines
                    .wait_timeout_while(queued, GATHER, |q| !q.closed && q.bytes.len() < WAKE_BYTES)
                    .unwrap_or_else(PoisonError::into_inner)
                    .0;
            }
            std::mem::swap(&mut queued.bytes, &mut batch);
            let closed = queued.closed;
            drop(queued);
            self.room.notify_all();
            let mut out = sink();
            let _ = out.write_all(&batch);
            let _ = out.flush();
            batch.clear();
            if closed {
                self.lock().finished = true;
                self.lines.notify_all();
                return;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sink that records what it was given, call by call.
    #[derive(Clone, Default)]
    struct Recorder(Arc<Mutex<Vec<Vec<u8>>>>);

    impl Write for Recorder {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            self.0.lock().unwrap().push(buf.to_vec());
            Ok(buf.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn every_line_arrives_in_order_in_few_writes() {
        let recorder = Recorder::default();
        let (writer, guard) = {
            let recorder = recorder.clone();
            batched(move || recorder.clone())
        };
        let threads: Vec<_> = (0..4)
            .map(|t| {
                let writer = writer.clone();
                std::thread::spawn(move || {
                    for i in 0..5_000 {
                        (&writer)
                            .write_all(format!("thread {t} line {i}\n").as_bytes())
                            .unwrap();
                    }
                })
            })
            .collect();
        for t in threads {
            t.join().unwrap();
        }
        drop(guard);
        let writes = recorder.0.lock().unwrap().clone();
        let text = String::from_utf8(writes.concat()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 20_000);
        for t in 0..4 {
            let prefix = format!("thread {t} line ");
            let own: Vec<usize> = lines
                .iter()
                .filter_map(|l| l.strip_prefix(&prefix)?.parse().ok())
                .collect();
            assert_eq!(own, (0..5_000).collect::<Vec<_>>(), "thread {t}");
        }
        assert!(
            writes.len() < 1_000,
            "{} writes for 20,000 lines",
            writes.len()
        );
    }

    /// A sink whose writes never return, as a standard error that nobody reads.
    struct Stuck;

    impl Write for Stuck {
        fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
            loop {
                std::thread::park();
            }
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn a_sink_that_never_takes_its_lines_does_not_keep_the_guard_from_dropping() {
        let (writer, guard) = batched(|| Stuck);
        (&writer).write_all(b"a line no one reads\n").unwrap();
        let started = std::time::Instant::now();
        drop(guard);
        // The guard gave up after `FINAL_WRITE` rather than wait for ever.
        assert!(started.elapsed() >= FINAL_WRITE);
    }

    #[test]
    fn lines_logged_after_the_guard_is_dropped_are_written_directly() {
        let recorder = Recorder::default();
        let (writer, guard) = {
            let recorder = recorder.clone();
            batched(move || recorder.clone())
        };
        (&writer).write_all(b"before\n").unwrap();
        drop(guard);
        assert_eq!(recorder.0.lock().unwrap().concat(), b"before\n");
        // Afterwards a line goes to standard error; it is not lost in a queue no one reads.
        (&writer).write_all(b"after\n").unwrap();
        assert!(writer.queue.lock().bytes.is_empty());
    }
}
