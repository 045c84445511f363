//! The `nearimpact` binary: reads its configuration, sets up logging, binds, and serves until
//! SIGTERM or Ctrl-C, then drains. Everything else is in the library.

use std::io::{Read, Write};
use std::net::{Ipv4Addr, Ipv6Addr, SocketAddr, TcpStream};
use std::process::ExitCode;
use std::time::Duration;

use clap::Parser;
use nearimpact::Cli;

fn main() -> ExitCode {
    let cli = Cli::parse();
    if cli.healthcheck {
        return healthcheck(cli.bind);
    }
    // Held to the end of `main`, so that the last lines ("stopped") are written.
    let _log = nearimpact::logging::init(cli.log_format);
    let runtime = match tokio::runtime::Runtime::new() {
        Ok(runtime) => runtime,
        Err(err) => {
            tracing::error!(error = %err, "could not start the async runtime");
            return ExitCode::FAILURE;
        }
    };
    let served = runtime.block_on(serve(cli));
    // A computation whose request was dropped at the end of the grace period may still be
    // running on the blocking pool; it has no one to answer, so it is not waited for.
    runtime.shutdown_timeout(Duration::from_millis(100));
    match served {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            tracing::error!(error = %err, "the server stopped");
            ExitCode::FAILURE
        }
    }
}

async fn serve(cli: Cli) -> std::io::Result<()> {
    // The handlers are installed before the listening line, so that a SIGTERM sent as soon
    // as a supervisor reads it still drains and exits 0 instead of killing the process.
    let signals = shutdown_signals()?;
    let listener = tokio::net::TcpListener::bind(cli.bind).await?;
    let addr = listener.local_addr()?;
    tracing::info!("listening on http://{addr}");
    nearimpact::run(listener, cli.config(), signals).await?;
    tracing::info!("stopped");
    Ok(())
}

/// Every Ctrl-C or SIGTERM (what `docker stop` and orchestrators send) as an item, with both
/// handlers already installed: the first begins the drain, a second ends its delay.
///
/// # Errors
/// The operating system's, if a handler cannot be installed.
#[cfg(unix)]
fn shutdown_signals() -> std::io::Result<impl futures_util::Stream<Item = ()> + Send> {
    use tokio::signal::unix::{signal, SignalKind};
    let interrupt = signal(SignalKind::interrupt())?;
    let terminate = signal(SignalKind::terminate())?;
    Ok(futures_util::stream::unfold(
        (interrupt, terminate),
        |(mut interrupt, mut terminate)| async move {
            let name = tokio::select! {
                Some(()) = interrupt.recv() => "SIGINT",
                Some(()) = terminate.recv() => "SIGTERM",
                // Neither can be received any more: no more signals.
                else => return None,
            };
            tracing::info!(signal = name, "shutting down");
            Some(((), (interrupt, terminate)))
        },
    ))
}

/// Every Ctrl-C as an item.
///
/// # Errors
/// None here; the handler is installed when the stream is first polled.
#[cfg(not(unix))]
fn shutdown_signals() -> std::io::Result<impl futures_util::Stream<Item = ()> + Send> {
    Ok(futures_util::stream::unfold((), |()| async {
        tokio::signal::ctrl_c().await.ok()?;
        tracing::info!(signal = "Ctrl-C", "shutting down");
        Some(((), ()))
    }))
}

/// `GET /healthz` against a server on `bind`'s port, over a bare HTTP/1.1 connection: the
/// container image has no HTTP client, and this is all a health check needs.
fn healthcheck(bind: SocketAddr) -> ExitCode {
    // A server bound to every interface is reached on loopback.
    let target = match bind {
        SocketAddr::V4(a) if a.ip().is_unspecified() => {
            SocketAddr::from((Ipv4Addr::LOCALHOST, a.port()))
        }
        SocketAddr::V6(a) if a.ip().is_unspecified() => {
            SocketAddr::from((Ipv6Addr::LOCALHOST, a.port()))
        }
        other => other,
    };
    let timeout = Duration::from_secs(3);
    let answer = (|| -> std::io::Result<String> {
        let mut stream = TcpStream::connect_timeout(&target, timeout)?;
        stream.set_read_timeout(Some(timeout))?;
        stream.set_write_timeout(Some(timeout))?;
        write!(
            stream,
            "GET /healthz HTTP/1.1\r\nHost: {target}\r\nConnection: close\r\n\r\n"
        )?;
        let mut response = String::new();
        stream.read_to_string(&mut response)?;
        Ok(response)
    })();
    match answer {
        Ok(response) if response.starts_with("HTTP/1.1 200") => ExitCode::SUCCESS,
        Ok(response) => {
            eprintln!(
                "unhealthy: {}",
                response.lines().next().unwrap_or("(empty answer)")
            );
            ExitCode::FAILURE
        }
        Err(err) => {
            eprintln!("unhealthy: {err}");
            ExitCode::FAILURE
        }
    }
}
