//! The service's configuration: what the binary reads from its command line and environment.

use std::net::SocketAddr;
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
    /// Time a request may take before it is answered with a 503 (default: 30 s).
    pub request_timeout: Duration,
    /// Largest request body, bytes (default: 8 MiB).
    pub body_limit_bytes: usize,
    /// Origins allowed by CORS; `*` allows any; empty sends no CORS headers (default: empty).
    pub cors_origins: Vec<String>,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            max_batch: DEFAULT_MAX_BATCH,
            max_samples: DEFAULT_MAX_SAMPLES,
            max_fit_cells: DEFAULT_MAX_FIT_CELLS,
            request_timeout: Duration::from_secs(DEFAULT_REQUEST_TIMEOUT_S),
            body_limit_bytes: BODY_LIMIT_BYTES,
            cors_origins: Vec::new(),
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
/// assert!(nearimpact::Cli::try_parse_from(["nearimpact", "--cors-origin", "example/"]).is_err());
/// ```
#[derive(Debug, Clone, Parser)]
#[command(
    name = "nearimpact",
    version,
    about = "HTTP service for the forces and torques on a golf club near impact (Grober 2020)"
)]
pub struct Cli {
    /// Address and port to listen on.
    #[arg(long, env = "NEARIMPACT_BIND", default_value = "127.0.0.1:8080")]
    pub bind: SocketAddr,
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
    /// Seconds a request may take before it is answered with a 503.
    #[arg(long, env = "NEARIMPACT_REQUEST_TIMEOUT_S", default_value_t = DEFAULT_REQUEST_TIMEOUT_S,
          value_parser = clap::value_parser!(u64).range(1..))]
    pub request_timeout_s: u64,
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
            request_timeout: Duration::from_secs(self.request_timeout_s),
            body_limit_bytes: BODY_LIMIT_BYTES,
            cors_origins: self.cors_origins.clone(),
        }
    }
}
