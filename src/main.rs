//! The `nearimpact` binary: reads its configuration, sets up logging, binds, and serves until
//! SIGTERM or Ctrl-C, then drains. Everything else is in the library.

use std::io::{Read, Write};
use std::net::{Ipv4Addr, Ipv6Addr, SocketAddr, TcpStream};
use std::process::ExitCode;
use std::time::Duration;

use clap::Parser;
use nearimpact::bind::BindAddr;
use nearimpact::Cli;

/// glibc's mapping (32 MiB) and heap-top trim (64 MiB) thresholds at the ceiling its own
/// dynamic rule reaches, from the start: otherwise each `POST /inverse` gave its 1 MB of answer
/// back to the system and faulted it in again (BENCHMARKS.md, "glibc's allocator thresholds").
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn tune_allocator() -> bool {
    const MMAP_THRESHOLD_BYTES: libc::c_int = 32 << 20;
    const TRIM_THRESHOLD_BYTES: libc::c_int = 64 << 20;
    // SAFETY: `mallopt` only sets parameters of glibc's allocator, and is called first in
    // `main`, before any other thread exists.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, MMAP_THRESHOLD_BYTES) == 1
            && libc::mallopt(libc::M_TRIM_THRESHOLD, TRIM_THRESHOLD_BYTES) == 1
    }
}

/// Other platforms keep their allocator's defaults.
#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
fn tune_allocator() -> bool {
    true
}

fn main() -> ExitCode {
    let tuned = tune_allocator();
    let cli = Cli::parse();
    if cli.healthcheck {
        return healthcheck(&cli.bind);
    }
    // Held to the end of `main`, so that the last lines ("stopped") are written.
    let _log = nearimpact::logging::init(cli.log_format);
    if !tuned {
        tracing::warn!("could not set the allocator's thresholds; running with its defaults");
    }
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
        Err(Failure::Start(message)) => {
            tracing::error!("{message}");
            ExitCode::FAILURE
        }
        Err(Failure::Serve(err)) => {
            tracing::error!(error = %err, "the server stopped");
            ExitCode::FAILURE
        }
    }
}

/// How the binary fails: before it served (it never started), or while it served.
enum Failure {
    Start(String),
    Serve(std::io::Error),
}

async fn serve(cli: Cli) -> Result<(), Failure> {
    // The handlers are installed before the listening line, so that a SIGTERM sent as soon
    // as a supervisor reads it still drains and exits 0 instead of killing the process.
    let signals = shutdown_signals()
        .map_err(|err| Failure::Start(format!("could not install the signal handlers: {err}")))?;
    let listener = cli
        .bind
        .listen()
        .await
        .map_err(|err| Failure::Start(err.to_string()))?;
    let addr = listener.local_addr().map_err(Failure::Serve)?;
    tracing::info!("listening on http://{addr}");
    nearimpact::run(listener, cli.config, signals)
        .await
        .map_err(Failure::Serve)?;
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

/// `GET /healthz` against a server on `bind`'s port over bare HTTP/1.1 (the container image
/// has no HTTP client).
fn healthcheck(bind: &BindAddr) -> ExitCode {
    let first = bind.resolve_now().map(|addrs| addrs.into_iter().next());
    let bind = match first {
        Ok(Some(addr)) => addr,
        Ok(None) => {
            eprintln!("unhealthy: `{}` resolves to no address", bind.host());
            return ExitCode::FAILURE;
        }
        Err(err) => {
            eprintln!("unhealthy: `{}` does not resolve: {err}", bind.host());
            return ExitCode::FAILURE;
        }
    };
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The process's minor page faults so far (field 10 of `/proc/self/stat`).
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    fn minor_faults() -> u64 {
        let stat = std::fs::read_to_string("/proc/self/stat").expect("/proc/self/stat");
        let after_name = &stat[stat.rfind(')').expect("the command's name") + 2..];
        after_name
            .split(' ')
            .nth(7)
            .and_then(|f| f.parse().ok())
            .expect("minflt")
    }

    /// A `POST /inverse`'s heap use (1 MB in pieces of 100 kB, written and freed) serves the
    /// next without page faults (4,241 in 20 with glibc's defaults). The binary's only test.
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    #[test]
    fn memory_freed_by_one_request_serves_the_next_without_page_faults() {
        assert!(tune_allocator(), "glibc took the thresholds");
        let request = || {
            let pieces: Vec<Vec<u8>> = (0..10).map(|i| vec![i as u8; 100_000]).collect();
            std::hint::black_box(pieces);
        };
        request();
        let before = minor_faults();
        for _ in 0..20 {
            request();
        }
        let faults = minor_faults() - before;
        assert!(faults < 50, "{faults} page faults in 20 requests");
    }
}
