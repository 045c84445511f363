//! The service's configuration: what the binary reads from its command line and environment.

use std::time::Duration;

use clap::{Args, FromArgMatches, Parser, ValueEnum};

/// Default cap on swings in one batch `POST /couples`, and on rows in one `POST /couples/sweep`.
pub const DEFAULT_MAX_BATCH: usize = 10_000;
/// Default cap on samples in one `POST /simulate`.
pub const DEFAULT_MAX_SAMPLES: usize = nearimpact_solver::DEFAULT_MAX_SAMPLES;
/// Default cap on grid cells (δ values × ξ steps × y steps) in one `POST /fit`.
pub const DEFAULT_MAX_FIT_CELLS: usize = nearimpact_solver::DEFAULT_MAX_FIT_CELLS;
/// Largest request body accepted, bytes (8 MiB); larger bodies get a 413.
pub const BODY_LIMIT_BYTES: usize = 8 * 1024 * 1024;
/// Largest body of `POST /inverse`, bytes (32 MiB): a recording, as JSON or an uploaded file.
pub const UPLOAD_LIMIT_BYTES: usize = 32 * 1024 * 1024;
/// Default cap on the frames of one recording in `POST /inverse`.
pub const DEFAULT_MAX_FRAMES: usize = nearimpact_solver::recorded::DEFAULT_MAX_FRAMES;
/// Default cap on open connections.
pub const DEFAULT_MAX_CONNECTIONS: usize = 1024;

/// What the service needs to know to build its router: the options of the command line
/// and their environment variables, each stated once here.
///
/// # Example
/// ```
/// let config = nearimpact::Config::default();
/// assert_eq!(config.max_batch, 10_000);
/// let app = nearimpact::app(&config);
/// # let _ = app;
/// ```
#[derive(Debug, Clone, PartialEq, Args)]
pub struct Config {
    /// Most swings in one batch POST /couples, and rows (ξ values × y steps) in one
    /// POST /couples/sweep.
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
    #[arg(long = "request-timeout-s", env = "NEARIMPACT_REQUEST_TIMEOUT_S",
          default_value = "30", value_parser = positive_seconds)]
    pub request_timeout: Duration,
    /// Largest request body, bytes (8 MiB; not an option).
    #[arg(skip = BODY_LIMIT_BYTES)]
    pub body_limit_bytes: usize,
    /// An origin allowed to call the API from a browser (repeatable; `*` allows any; none
    /// sends no CORS headers).
    #[arg(
        long = "cors-origin",
        env = "NEARIMPACT_CORS_ORIGINS",
        value_delimiter = ',',
        value_parser = parse_origin
    )]
    pub cors_origins: Vec<String>,
    /// Heavy computations (batches, sweeps, simulations, fits) that may run at once
    /// [default: the cores available].
    #[arg(long, env = "NEARIMPACT_HEAVY_RUNNING",
          default_value_t = crate::overload::default_heavy_running(),
          hide_default_value = true,
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    pub heavy_running: usize,
    /// Heavy requests that may wait for a turn; past running + waiting, a heavy request gets
    /// a 503 with Retry-After at once [default: twice --heavy-running].
    #[arg(long, env = "NEARIMPACT_HEAVY_QUEUE")]
    pub heavy_queue: Option<usize>,
    /// Seconds a client has to send a request's head before its connection is closed.
    #[arg(long = "header-read-timeout-s", env = "NEARIMPACT_HEADER_READ_TIMEOUT_S",
          default_value = "10", value_parser = positive_seconds)]
    pub header_read_timeout: Duration,
    /// Seconds from SIGTERM or Ctrl-C to closing the listener, for load balancers to take the
    /// service out of rotation: /readyz answers 503, requests are served as usual, answers
    /// carry Connection: close (HTTP/2 connections are sent GOAWAY). A second signal ends the
    /// delay at once.
    #[arg(long = "drain-delay-s", env = "NEARIMPACT_DRAIN_DELAY_S",
          default_value = "5", value_parser = seconds)]
    pub drain_delay: Duration,
    /// Seconds the requests in flight have to finish once the listener is closed.
    #[arg(long = "shutdown-grace-s", env = "NEARIMPACT_SHUTDOWN_GRACE_S",
          default_value = "30", value_parser = seconds)]
    pub shutdown_grace: Duration,
    /// Most connections open at once; more wait in the listen backlog.
    #[arg(long, env = "NEARIMPACT_MAX_CONNECTIONS", default_value_t = DEFAULT_MAX_CONNECTIONS,
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    pub max_connections: usize,
}

impl Config {
    /// Heavy requests that may wait for a turn: `--heavy-queue`, or twice `heavy_running`.
    pub fn heavy_queue_places(&self) -> usize {
        self.heavy_queue
            .unwrap_or(self.heavy_running.saturating_mul(2))
    }
}

impl Default for Config {
    /// The configuration of a command line without options, whatever the environment says.
    fn default() -> Self {
        let command =
            Config::augment_args(clap::Command::new("nearimpact")).mut_args(|arg| arg.env(None));
        command
            .try_get_matches_from(["nearimpact"])
            .map_err(|e| e.to_string())
            .and_then(|m| Config::from_arg_matches(&m).map_err(|e| e.to_string()))
            .unwrap_or_else(|err| unreachable!("the defaults parse: {err}"))
    }
}

/// A whole number of seconds.
fn seconds(text: &str) -> Result<Duration, String> {
    text.parse::<u64>()
        .map(Duration::from_secs)
        .map_err(|_| format!("`{text}` is not a whole number of seconds"))
}

/// A whole number of seconds, 1 or more.
fn positive_seconds(text: &str) -> Result<Duration, String> {
    match seconds(text)? {
        d if d.is_zero() => Err("must be at least 1 s".to_string()),
        d => Ok(d),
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

/// The command line of the `nearimpact` binary: where to listen and how to log, and the
/// service's [`Config`].
///
/// # Example
/// ```
/// use clap::Parser;
/// let cli = nearimpact::Cli::try_parse_from(["nearimpact", "--bind", "127.0.0.1:0"]).unwrap();
/// assert_eq!(cli.bind.port(), 0);
/// assert_eq!(cli.config.max_fit_cells, 4_000_000);
/// let busy = nearimpact::Cli::try_parse_from(["nearimpact", "--heavy-running", "3"]).unwrap();
/// assert_eq!((busy.config.heavy_running, busy.config.heavy_queue_places()), (3, 6));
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
    /// The service's configuration.
    #[command(flatten)]
    pub config: Config,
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
