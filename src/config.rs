//! The service's configuration: what the binary reads from its command line and environment.

use std::time::Duration;

use clap::{Parser, ValueEnum};

/// Default cap on swings in one batch `POST /couples`, and on rows in one `POST /couples/sweep`.
pub const DEFAULT_MAX_BATCH: usize = 10_000;
/// Default cap on samples in one `POST /simulate`.
pub const DEFAULT_MAX_SAMPLES: usize = nearimpact_solver::DEFAULT_MAX_SAMPLES;
/// Default cap on grid cells (δ values × ξ steps × y steps) in one `POST /fit`.
pub const DEFAULT_MAX_FIT_CELLS: usize = nearimpact_solver::DEFAULT_MAX_FIT_CELLS;
/// Default time a request may take before the service answers 503, s.
pub const DEFAULT_REQUEST_TIMEOUT_S: u64 = 30;
/// Largest request body accepted, bytes (8 MiB); larger bodies get a 413.
pub const BODY_LIMIT_BYTES: usize = 8 * 1024 * 1024;
/// Largest body of `POST /inverse`, bytes (32 MiB): a recording, as JSON or an uploaded file.
pub const UPLOAD_LIMIT_BYTES: usize = 32 * 1024 * 1024;
/// Default cap on the frames of one recording in `POST /inverse`.
pub const DEFAULT_MAX_FRAMES: usize = nearimpact_solver::recorded::DEFAULT_MAX_FRAMES;
/// Default time a client has to send a request's head, s.
pub const DEFAULT_HEADER_READ_TIMEOUT_S: u64 = 10;
/// Default time requests in flight have to finish once the listener is closed, s.
pub const DEFAULT_SHUTDOWN_GRACE_S: u64 = 30;
/// Default time between SIGTERM and closing the listener, s: the service goes on serving,
/// with `/readyz` at 503, while load balancers take it out of their rotation.
pub const DEFAULT_DRAIN_DELAY_S: u64 = 5;
/// Default cap on open connections.
pub const DEFAULT_MAX_CONNECTIONS: usize = 1024;

/// What the service needs to know to build its router.
///
/// # Example
/// ```
/// let config = nearimpact::Config::default();
/// assert_eq!(config.max_batch, 10_000);
/// let app = nearimpact::app(&config);
/// # let _ = app;
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// Most swings in one batch `POST /couples`, and rows (`ξ` values × `y` steps) in one
    /// `POST /couples/sweep` (default: `10000`).
    pub max_batch: usize,
    /// Most samples in one `POST /simulate` (default: `200000`).
    pub max_samples: usize,
    /// Most grid cells in one `POST /fit` (default: `4000000`).
    pub max_fit_cells: usize,
    /// Most frames in one recording of `POST /inverse` (default: `200000`).
    pub max_frames: usize,
    /// Time a request may take before it is answered with a 503 (default: 30 s).
    pub request_timeout: Duration,
    /// Largest request body, bytes (default: 8 MiB).
    pub body_limit_bytes: usize,
    /// Origins allowed by CORS; `*` allows any; empty sends no CORS headers (default: empty).
    pub cors_origins: Vec<String>,
    /// Heavy computations (batches, sweeps, simulations, fits) that may run at once
    /// (default: the cores available).
    pub heavy_running: usize,
    /// Heavy requests that may wait for a turn; past running + waiting, a heavy request gets
    /// a 503 with `Retry-After` at once (default: twice `heavy_running`).
    pub heavy_queue: usize,
    /// Time a client has to send a request's head (default: 10 s).
    pub header_read_timeout: Duration,
    /// Time from the first shutdown signal to closing the listener (default: 5 s). Meanwhile
    /// `/readyz` answers 503 and every request is served as usual, so that a load balancer
    /// that has not yet taken the service out of its rotation still finds it answering; each
    /// HTTP/1 answer carries `Connection: close` and HTTP/2 connections are sent GOAWAY, so
    /// that clients reconnect (through the balancer, to another replica). A second signal
    /// ends the delay at once.
    pub drain_delay: Duration,
    /// Time the requests in flight have to finish once the listener is closed (default:
    /// 30 s).
    pub shutdown_grace: Duration,
    /// Most connections open at once; past it, new connections wait in the listen backlog
    /// (default: 1024).
    pub max_connections: usize,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            max_batch: DEFAULT_MAX_BATCH,
            max_samples: DEFAULT_MAX_SAMPLES,
            max_fit_cells: DEFAULT_MAX_FIT_CELLS,
            max_frames: DEFAULT_MAX_FRAMES,
            request_timeout: Duration::from_secs(DEFAULT_REQUEST_TIMEOUT_S),
            body_limit_bytes: BODY_LIMIT_BYTES,
            cors_origins: Vec::new(),
            heavy_running: crate::overload::default_heavy_running(),
            heavy_queue: crate::overload::default_heavy_queue(),
            header_read_timeout: Duration::from_secs(DEFAULT_HEADER_READ_TIMEOUT_S),
            drain_delay: Duration::from_secs(DEFAULT_DRAIN_DELAY_S),
            shutdown_grace: Duration::from_secs(DEFAULT_SHUTDOWN_GRACE_S),
            max_connections: DEFAULT_MAX_CONNECTIONS,
        }
    }
}

/// How log lines are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LogFormat {
    /// One human-readable line per event.
    Text,
    /// One JSON object per line, for log collectors.
    Json,
}

/// The command line of the `nearimpact` binary.
///
/// # Example
/// ```
/// use clap::Parser;
/// let cli = nearimpact::Cli::try_parse_from(["nearimpact", "--bind", "127.0.0.1:0"]).unwrap();
/// assert_eq!(cli.bind.port(), 0);
/// assert_eq!(cli.config().max_fit_cells, 4_000_000);
/// let busy = nearimpact::Cli::try_parse_from(["nearimpact", "--heavy-running", "3"]).unwrap();
/// assert_eq!((busy.config().heavy_running, busy.config().heavy_queue), (3, 6));
/// assert!(nearimpact::Cli::try_parse_from(["nearimpact", "--heavy-running", "0"]).is_err());
/// assert!(nearimpact::Cli::try_parse_from(["nearimpact", "--cors-origin", "example/"]).is_err());
/// ```
#[derive(Debug, Clone, Parser)]
// `long_about = None`: `--help` opens with `about`, not with this doc comment and its example.
#[command(
    name = "nearimpact",
    version,
    about = "HTTP service for the forces and torques on a golf club near impact (Grober 2020)",
    long_about = None
)]
pub struct Cli {
    /// Host and port to listen on: an IP address or a name (`localhost:8080`, resolved at
    /// start; the first of its addresses that can be bound).
    #[arg(long, env = "NEARIMPACT_BIND", default_value = "127.0.0.1:8080")]
    pub bind: crate::bind::BindAddr,
    /// Log line format.
    #[arg(
        long,
        value_enum,
        env = "NEARIMPACT_LOG_FORMAT",
        default_value = "text"
    )]
    pub log_format: LogFormat,
    /// An origin allowed to call the API from a browser (repeatable; `*` allows any).
    #[arg(
        long = "cors-origin",
        env = "NEARIMPACT_CORS_ORIGINS",
        value_delimiter = ',',
        value_parser = parse_origin
    )]
    pub cors_origins: Vec<String>,
    /// Most swings in one batch POST /couples, and rows in one POST /couples/sweep.
    #[arg(long, env = "NEARIMPACT_MAX_BATCH", default_value_t = DEFAULT_MAX_BATCH)]
    pub max_batch: usize,
    /// Most samples in one POST /simulate.
    #[arg(long, env = "NEARIMPACT_MAX_SAMPLES", default_value_t = DEFAULT_MAX_SAMPLES)]
    pub max_samples: usize,
    /// Most grid cells (δ values × ξ steps × y steps) in one POST /fit.
    #[arg(long, env = "NEARIMPACT_MAX_FIT_CELLS", default_value_t = DEFAULT_MAX_FIT_CELLS)]
    pub max_fit_cells: usize,
    /// Most frames in one recording of POST /inverse.
    #[arg(long, env = "NEARIMPACT_MAX_FRAMES", default_value_t = DEFAULT_MAX_FRAMES)]
    pub max_frames: usize,
    /// Seconds a request may take before it is answered with a 503.
    #[arg(long, env = "NEARIMPACT_REQUEST_TIMEOUT_S", default_value_t = DEFAULT_REQUEST_TIMEOUT_S,
          value_parser = clap::value_parser!(u64).range(1..))]
    pub request_timeout_s: u64,
    /// Heavy computations (batches, sweeps, simulations, fits) that may run at once
    /// [default: the cores available].
    #[arg(long, env = "NEARIMPACT_HEAVY_RUNNING",
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    pub heavy_running: Option<usize>,
    /// Heavy requests that may wait for a turn; past running + waiting, a heavy request gets
    /// a 503 with Retry-After at once [default: twice --heavy-running].
    #[arg(long, env = "NEARIMPACT_HEAVY_QUEUE")]
    pub heavy_queue: Option<usize>,
    /// Seconds a client has to send a request's head before its connection is closed.
    #[arg(long, env = "NEARIMPACT_HEADER_READ_TIMEOUT_S", default_value_t = DEFAULT_HEADER_READ_TIMEOUT_S,
          value_parser = clap::value_parser!(u64).range(1..))]
    pub header_read_timeout_s: u64,
    /// Seconds from SIGTERM or Ctrl-C to closing the listener, for load balancers to take the
    /// service out of rotation: /readyz answers 503, requests are served as usual, answers
    /// carry Connection: close. A second signal ends the delay at once.
    #[arg(long, env = "NEARIMPACT_DRAIN_DELAY_S", default_value_t = DEFAULT_DRAIN_DELAY_S)]
    pub drain_delay_s: u64,
    /// Seconds the requests in flight have to finish once the listener is closed.
    #[arg(long, env = "NEARIMPACT_SHUTDOWN_GRACE_S", default_value_t = DEFAULT_SHUTDOWN_GRACE_S)]
    pub shutdown_grace_s: u64,
    /// Most connections open at once; more wait in the listen backlog.
    #[arg(long, env = "NEARIMPACT_MAX_CONNECTIONS", default_value_t = DEFAULT_MAX_CONNECTIONS,
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    pub max_connections: usize,
    /// Instead of serving, ask a server at `--bind` for GET /healthz and exit 0 if it answers
    /// 200 (for container health checks, where no HTTP client is installed).
    #[arg(long)]
    pub healthcheck: bool,
}

/// An origin as a browser sends it (`https://dashboard.example:8443`), or `*`.
fn parse_origin(origin: &str) -> Result<String, String> {
    let is_origin = origin == "*"
        || ((origin.starts_with("http://") || origin.starts_with("https://"))
            && !origin.ends_with('/')
            && axum::http::HeaderValue::from_str(origin).is_ok());
    if is_origin {
        Ok(origin.to_string())
    } else {
        Err(format!(
            "`{origin}` is not an origin: give scheme, host and optional port, such as \
             `https://dashboard.example`, with no path, or `*` for any"
        ))
    }
}

impl Cli {
    /// The service configuration this command line asks for.
    pub fn config(&self) -> Config {
        Config {
            max_batch: self.max_batch,
            max_samples: self.max_samples,
            max_fit_cells: self.max_fit_cells,
            max_frames: self.max_frames,
            request_timeout: Duration::from_secs(self.request_timeout_s),
            body_limit_bytes: BODY_LIMIT_BYTES,
            cors_origins: self.cors_origins.clone(),
            heavy_running: self
                .heavy_running
                .unwrap_or_else(crate::overload::default_heavy_running),
            heavy_queue: match (self.heavy_queue, self.heavy_running) {
                (Some(queue), _) => queue,
                (None, Some(running)) => running.saturating_mul(2),
                (None, None) => crate::overload::default_heavy_queue(),
            },
            header_read_timeout: Duration::from_secs(self.header_read_timeout_s),
            drain_delay: Duration::from_secs(self.drain_delay_s),
            shutdown_grace: Duration::from_secs(self.shutdown_grace_s),
            max_connections: self.max_connections,
        }
    }
}
