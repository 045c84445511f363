//! The connection loop: accepting, the limits on clients, and graceful shutdown.
//!
//! axum's own `serve` cannot bound the time a client takes to send a request's head, so the
//! service accepts connections itself and serves each with hyper's connection builder:
//!
//! * a client has `header_read_timeout` to send each request's head (a client that opens a
//!   connection and trickles its head a byte at a time is cut off); the body and the answer
//!   are bounded by the request timeout inside the app;
//! * a client that stops reading its answer for `request_timeout` is disconnected, which
//!   frees the answer's memory and the admission place it holds;
//! * at most `max_connections` are open at once; more wait in the kernel's listen backlog;
//! * on shutdown the listener is closed at once, `/readyz` turns 503, idle connections are
//!   closed, and requests in flight have `shutdown_grace` to finish.

use std::future::Future;
use std::io;
use std::pin::Pin;
use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::task::{Context, Poll};
use std::time::Duration;

use std::convert::Infallible;

use axum::body::Body;
use axum::extract::Request;
use axum::response::Response;
use hyper::body::Incoming;
use hyper_util::rt::{TokioExecutor, TokioIo, TokioTimer};
use hyper_util::server::conn::auto;
use hyper_util::server::graceful::GracefulShutdown;
use hyper_util::service::TowerToHyperService;
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio::net::TcpListener;
use tokio::sync::Semaphore;
use tokio::time::Sleep;
use tower::{Service, ServiceBuilder};

use crate::{Config, Ops};

/// Most requests in flight on one HTTP/2 connection.
const MAX_HTTP2_STREAMS: u32 = 64;

/// Serves `app` on `listener` until `shutdown` completes, then drains.
pub(crate) async fn serve<S, F>(
    listener: TcpListener,
    app: S,
    ops: Arc<Ops>,
    config: &Config,
    shutdown: F,
) -> std::io::Result<()>
where
    S: Service<Request, Response = Response, Error = Infallible> + Clone + Send + Sync + 'static,
    S::Future: Send + 'static,
    F: Future<Output = ()> + Send + 'static,
{
    let mut builder = auto::Builder::new(TokioExecutor::new());
    builder
        .http1()
        .timer(TokioTimer::new())
        .header_read_timeout(config.header_read_timeout);
    builder
        .http2()
        .timer(TokioTimer::new())
        .max_concurrent_streams(MAX_HTTP2_STREAMS)
        // A client that stops answering pings is gone; its streams are dropped.
        .keep_alive_interval(config.header_read_timeout)
        .keep_alive_timeout(config.header_read_timeout);
    let builder = Arc::new(builder);
    let graceful = GracefulShutdown::new();
    let connections = Arc::new(Semaphore::new(config.max_connections.max(1)));
    let mut shutdown = std::pin::pin!(shutdown);
    let write_timeout = config.request_timeout;

    loop {
        let slot = tokio::select! {
            slot = Arc::clone(&connections).acquire_owned() => slot,
            () = &mut shutdown => break,
        };
        // The semaphore is never closed.
        let Ok(slot) = slot else { break };
        let accepted = tokio::select! {
            accepted = listener.accept() => accepted,
            () = &mut shutdown => break,
        };
        let stream = match accepted {
            Ok((stream, _peer)) => stream,
            Err(err) => {
                // Per-connection errors (the peer reset before we accepted) are the peer's
                // business; running out of file descriptors passes with time.
                if !is_connection_error(&err) {
                    tracing::warn!(error = %err, "accept failed; retrying in 1 s");
                    tokio::time::sleep(Duration::from_secs(1)).await;
                }
                continue;
            }
        };
        // Responses are written whole; waiting to coalesce small packets only adds latency.
        if let Err(err) = stream.set_nodelay(true) {
            tracing::warn!(error = %err, "could not set TCP_NODELAY");
        }
        let service = TowerToHyperService::new(
            ServiceBuilder::new()
                .map_request(|req: axum::http::Request<Incoming>| req.map(Body::new))
                .service(app.clone()),
        );
        let builder = Arc::clone(&builder);
        let watcher = graceful.watcher();
        tokio::spawn(async move {
            let io = TokioIo::new(WriteTimeout::new(stream, write_timeout));
            let connection = builder.serve_connection_with_upgrades(io, service);
            if let Err(err) = watcher.watch(connection).await {
                tracing::debug!(error = %err, "connection ended with an error");
            }
            drop(slot);
        });
    }

    // Closing the listener now makes new connections fail at once rather than wait in a
    // backlog no one will read.
    drop(listener);
    ops.draining.store(true, Ordering::Release);
    let open = graceful.count();
    tracing::info!(
        connections = open,
        grace_s = config.shutdown_grace.as_secs_f64(),
        "draining: the listener is closed, requests in flight are finishing"
    );
    tokio::select! {
        () = graceful.shutdown() => {
            tracing::info!("drained: every request in flight was answered");
        }
        () = tokio::time::sleep(config.shutdown_grace) => {
            tracing::warn!(
                "the shutdown grace period is over; connections still open are dropped"
            );
        }
    }
    Ok(())
}

/// Errors of one connection, not of the listener.
fn is_connection_error(err: &std::io::Error) -> bool {
    use std::io::ErrorKind;
    matches!(
        err.kind(),
        ErrorKind::ConnectionRefused | ErrorKind::ConnectionAborted | ErrorKind::ConnectionReset
    )
}

/// A connection whose writes fail once the peer has accepted no byte for `timeout`: hyper has
/// no write timeout, and a client that stops reading would otherwise keep its answer in
/// memory for as long as it keeps the connection open.
struct WriteTimeout<IO> {
    io: IO,
    timeout: Duration,
    /// Armed when a write first finds the socket full; disarmed by any progress.
    stalled: Option<Pin<Box<Sleep>>>,
}

impl<IO> WriteTimeout<IO> {
    fn new(io: IO, timeout: Duration) -> Self {
        WriteTimeout {
            io,
            timeout,
            stalled: None,
        }
    }

    /// `poll` is the result of a write or flush: progress disarms the timer, a stall arms it
    /// or, once it has run out, fails.
    fn watch<T>(&mut self, cx: &mut Context<'_>, poll: Poll<io::Result<T>>) -> Poll<io::Result<T>> {
        if poll.is_ready() {
            self.stalled = None;
            return poll;
        }
        let timeout = self.timeout;
        let stalled = self
            .stalled
            .get_or_insert_with(|| Box::pin(tokio::time::sleep(timeout)));
        match stalled.as_mut().poll(cx) {
            Poll::Ready(()) => Poll::Ready(Err(io::Error::new(
                io::ErrorKind::TimedOut,
                "the client stopped reading its answer",
            ))),
            Poll::Pending => Poll::Pending,
        }
    }
}

impl<IO: AsyncRead + Unpin> AsyncRead for WriteTimeout<IO> {
    fn poll_read(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &mut ReadBuf<'_>,
    ) -> Poll<io::Result<()>> {
        Pin::new(&mut self.io).poll_read(cx, buf)
    }
}

impl<IO: AsyncWrite + Unpin> AsyncWrite for WriteTimeout<IO> {
    fn poll_write(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &[u8],
    ) -> Poll<io::Result<usize>> {
        let poll = Pin::new(&mut self.io).poll_write(cx, buf);
        self.watch(cx, poll)
    }

    fn poll_write_vectored(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        bufs: &[io::IoSlice<'_>],
    ) -> Poll<io::Result<usize>> {
        let poll = Pin::new(&mut self.io).poll_write_vectored(cx, bufs);
        self.watch(cx, poll)
    }

    fn is_write_vectored(&self) -> bool {
        self.io.is_write_vectored()
    }

    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        let poll = Pin::new(&mut self.io).poll_flush(cx);
        self.watch(cx, poll)
    }

    fn poll_shutdown(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.io).poll_shutdown(cx)
    }
}
