//! The connection loop: axum's `serve` cannot bound the time a client takes to send a request's
//! head, so the service serves each connection with hyper's builder: `header_read_timeout` for
//! each head, a write timeout (`request_timeout` without progress: a client that stops reading
//! its answer frees its memory and admission place), and at most `max_connections` at once.
//!
//! Shutdown comes in two steps, for a load balancer that takes a replica out of rotation some
//! seconds after it is told to stop. 1. **Draining**, from the first signal for `drain_delay`
//! (a second signal ends it): `/readyz` answers 503, requests are served as usual, HTTP/1
//! answers carry `Connection: close` and HTTP/2 connections are sent GOAWAY (at their first
//! request); idle connections are left open. 2. **Closing**: the listener and idle connections
//! are closed; requests in flight have `shutdown_grace` to finish.

use std::convert::Infallible;
use std::future::Future;
use std::pin::{pin, Pin};
use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::time::Duration;

use axum::body::Body;
use axum::extract::Request;
use axum::http::{header, HeaderValue, Version};
use axum::response::Response;
use futures_util::{Stream, StreamExt};
use hyper::body::Incoming;
use hyper_util::rt::{TokioExecutor, TokioIo, TokioTimer};
use hyper_util::server::conn::auto;
use hyper_util::service::TowerToHyperService;
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::{watch, Notify, OwnedSemaphorePermit, Semaphore};
use tower::{Service, ServiceBuilder};
use tower_http::set_header::SetResponseHeaderLayer;

use crate::{Config, Ops};

/// Most requests in flight on one HTTP/2 connection.
const MAX_HTTP2_STREAMS: u32 = 64;

/// Where the service is in its shutdown; every connection follows it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    Serving,
    /// The drain delay: still accepting, `/readyz` 503, connections asked to close.
    Draining,
    /// The listener is closed; the requests in flight are finishing.
    Closing,
}

/// Serves `app` on `listener`, draining at the first item of `shutdown` and closing at the end
/// of `config.drain_delay` or at a second item. A stream that ends sends no more signals.
pub(crate) async fn serve<S, T>(
    listener: TcpListener,
    app: S,
    ops: Arc<Ops>,
    config: &Config,
    shutdown: T,
) -> std::io::Result<()>
where
    S: Service<Request, Response = Response, Error = Infallible> + Clone + Send + Sync + 'static,
    S::Future: Send + 'static,
    T: Stream + Send + 'static,
{
    let acceptor = Acceptor::new(app, Arc::clone(&ops), config);
    let mut signals = pin!(shutdown);

    acceptor
        .accept_until(&listener, next_signal(signals.as_mut()))
        .await;
    ops.draining.store(true, Ordering::Release);
    acceptor.phase.send_replace(Phase::Draining);
    tracing::info!(
        connections = acceptor.phase.receiver_count(),
        drain_delay_s = config.drain_delay.as_secs_f64(),
        "draining: /readyz answers 503, new connections are still served until the drain \
         delay ends (a second signal ends it now)"
    );
    let cut_short = acceptor
        .accept_until(&listener, async {
            tokio::select! {
                () = tokio::time::sleep(config.drain_delay) => false,
                () = next_signal(signals.as_mut()) => true,
            }
        })
        .await;
    if cut_short {
        tracing::info!("a second signal: the drain delay is cut short");
    }

    // Closing the listener now makes new connections fail at once rather than wait in a
    // backlog no one will read.
    drop(listener);
    acceptor.phase.send_replace(Phase::Closing);
    tracing::info!(
        connections = acceptor.phase.receiver_count(),
        grace_s = config.shutdown_grace.as_secs_f64(),
        "the listener is closed: idle connections are closed, requests in flight are finishing"
    );
    tokio::select! {
        // Every connection holds a receiver of the phase until it ends.
        () = acceptor.phase.closed() => {
            tracing::info!("drained: every request in flight was answered");
        }
        () = tokio::time::sleep(config.shutdown_grace) => {
            tracing::warn!(
                "the shutdown grace period is over; connections still open are dropped"
            );
        }
    }
    // Dropping the phase's sender (with `acceptor`) makes every connection still open end.
    Ok(())
}

/// Completes at the next item of `signals`; never, once the stream has ended.
async fn next_signal<T: Stream>(mut signals: Pin<&mut T>) {
    if signals.next().await.is_none() {
        std::future::pending::<()>().await;
    }
}

/// What every accepted connection is served with.
struct Acceptor<S> {
    app: S,
    ops: Arc<Ops>,
    builder: Arc<auto::Builder<TokioExecutor>>,
    /// One permit per open connection.
    connections: Arc<Semaphore>,
    phase: watch::Sender<Phase>,
    write_timeout: Duration,
}

impl<S> Acceptor<S>
where
    S: Service<Request, Response = Response, Error = Infallible> + Clone + Send + Sync + 'static,
    S::Future: Send + 'static,
{
    fn new(app: S, ops: Arc<Ops>, config: &Config) -> Self {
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
        Acceptor {
            app,
            ops,
            builder: Arc::new(builder),
            connections: Arc::new(Semaphore::new(config.max_connections.max(1))),
            phase: watch::channel(Phase::Serving).0,
            write_timeout: config.request_timeout,
        }
    }

    /// Accepts and serves connections until `stop` completes; its output.
    async fn accept_until<T>(&self, listener: &TcpListener, stop: impl Future<Output = T>) -> T {
        let mut stop = pin!(stop);
        loop {
            let slot = tokio::select! {
                slot = Arc::clone(&self.connections).acquire_owned() => slot,
                stopped = &mut stop => return stopped,
            };
            // The semaphore is never closed.
            let Ok(slot) = slot else {
                return stop.await;
            };
            let accepted = tokio::select! {
                accepted = listener.accept() => accepted,
                stopped = &mut stop => return stopped,
            };
            match accepted {
                Ok((stream, _peer)) => self.spawn_connection(stream, slot),
                Err(err) => {
                    // Per-connection errors (the peer reset before we accepted) are the peer's
                    // business; running out of file descriptors passes with time.
                    if !is_connection_error(&err) {
                        tracing::warn!(error = %err, "accept failed; retrying in 1 s");
                        tokio::time::sleep(Duration::from_secs(1)).await;
                    }
                }
            }
        }
    }

    /// Serves `stream` on a task of its own, which holds `slot` until the connection ends.
    fn spawn_connection(&self, stream: TcpStream, slot: OwnedSemaphorePermit) {
        // Responses are written whole; waiting to coalesce small packets only adds latency.
        if let Err(err) = stream.set_nodelay(true) {
            tracing::warn!(error = %err, "could not set TCP_NODELAY");
        }
        // Told of every HTTP/2 request, so that the connection can be sent GOAWAY.
        let http2_request = Arc::new(Notify::new());
        let ops = Arc::clone(&self.ops);
        let service = TowerToHyperService::new(
            ServiceBuilder::new()
                .map_request({
                    let http2_request = Arc::clone(&http2_request);
                    move |req: axum::http::Request<Incoming>| {
                        if req.version() == Version::HTTP_2 {
                            http2_request.notify_one();
                        }
                        req.map(Body::new)
                    }
                })
                // hyper closes an HTTP/1 connection after an answer that says so, and strips
                // the header from HTTP/2 answers, where connection headers are not allowed.
                .layer(SetResponseHeaderLayer::overriding(
                    header::CONNECTION,
                    move |_: &Response| {
                        ops.draining
                            .load(Ordering::Acquire)
                            .then_some(HeaderValue::from_static("close"))
                    },
                ))
                .service(self.app.clone()),
        );
        let builder = Arc::clone(&self.builder);
        let phase = self.phase.subscribe();
        let write_timeout = self.write_timeout;
        tokio::spawn(async move {
            let mut stream = tokio_io_timeout::TimeoutStream::new(stream);
            stream.set_write_timeout(Some(write_timeout));
            let io = TokioIo::new(Box::pin(stream));
            let connection = pin!(builder.serve_connection_with_upgrades(io, service));
            let ended = follow_phase(connection, phase, &http2_request, |c| c.graceful_shutdown());
            if let Some(Err(err)) = ended.await {
                tracing::debug!(error = %err, "connection ended with an error");
            }
            drop(slot);
        });
    }
}

/// Serves `connection` to its end while following the shutdown's `phase`: while draining, an
/// HTTP/2 connection (one that has carried a request, as `http2_request` tells) is shut down
/// gracefully, which sends GOAWAY; once closing, every connection is (idle HTTP/1 ones close
/// at once). The connection's output, or `None` if it was dropped because the phase's sender
/// is gone (the grace period is over).
async fn follow_phase<C: Future>(
    mut connection: Pin<&mut C>,
    mut phase: watch::Receiver<Phase>,
    http2_request: &Notify,
    graceful_shutdown: impl Fn(Pin<&mut C>),
) -> Option<C::Output> {
    let mut told = false;
    loop {
        let now = *phase.borrow_and_update();
        if now == Phase::Closing && !told {
            graceful_shutdown(connection.as_mut());
            told = true;
        }
        tokio::select! {
            output = connection.as_mut() => return Some(output),
            changed = phase.changed() => {
                if changed.is_err() {
                    return None;
                }
            }
            () = http2_request.notified(), if now == Phase::Draining && !told => {
                graceful_shutdown(connection.as_mut());
                told = true;
            }
        }
    }
}

/// Errors of one connection, not of the listener.
fn is_connection_error(err: &std::io::Error) -> bool {
    use std::io::ErrorKind;
    matches!(
        err.kind(),
        ErrorKind::ConnectionRefused | ErrorKind::ConnectionAborted | ErrorKind::ConnectionReset
    )
}
