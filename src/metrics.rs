//! What the service has done, in the Prometheus text format (`GET /metrics`), and the request
//! id every response and log line carries.
//!
//! A small registry of its own rather than a metrics crate: the service has six series, each
//! updated once per request, and their names and labels are part of its documented interface.
//!
//! * `nearimpact_http_requests_total{method, route, status}` — requests answered. `route` is
//!   the template of the route whose path the request's matches (`/couples`,
//!   `/docs/{*rest}`), whether or not the route takes its method, `unmatched` for a path no
//!   route matches, so that clients cannot make up labels; methods other than the standard
//!   ones count as `other`.
//! * `nearimpact_http_request_duration_seconds{route}` — a histogram of the time to answer
//!   (until the response's head is ready; a large body then streams).
//! * `nearimpact_http_requests_in_flight` — requests being answered now.
//! * `nearimpact_requests_shed_total` — heavy requests answered with a 503 because the
//!   admission gate was full.
//! * `nearimpact_heavy_running`, `nearimpact_heavy_waiting` — heavy computations computing and
//!   waiting for a turn now; `nearimpact_heavy_places{kind}` — the gate's size.
//! * `nearimpact_fit_cells_evaluated_total` — grid cells evaluated by `POST /fit`.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::sync::atomic::{AtomicI64, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

use axum::extract::Request;
use axum::http::{HeaderName, HeaderValue, Method};

use crate::overload::Admission;

/// The header that carries a request's id, in the request and in its response.
pub const REQUEST_ID: HeaderName = HeaderName::from_static("x-request-id");

/// Longest request id taken from a client, bytes; a longer one is replaced.
pub const MAX_REQUEST_ID_BYTES: usize = 128;

/// Upper bounds of the latency histogram's buckets, s: from a cached `GET` (well under a
/// millisecond) to a fit near the request timeout.
const LATENCY_BUCKETS_S: [f64; 15] = [
    0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0, 30.0,
];

/// The service's counters, gauges and histograms.
///
/// # Example
/// ```
/// use std::time::Duration;
/// let metrics = nearimpact::metrics::Metrics::default();
/// metrics.count_fit_cells(32_724);
/// let gate = nearimpact::overload::Admission::new(2, 4);
/// let text = metrics.render(&gate);
/// assert!(text.contains("nearimpact_fit_cells_evaluated_total 32724\n"));
/// assert!(text.contains("nearimpact_heavy_places{kind=\"queue\"} 4\n"));
/// ```
#[derive(Debug, Default)]
pub struct Metrics {
    series: Mutex<Series>,
    pub(crate) in_flight: AtomicI64,
    fit_cells: AtomicU64,
}

/// The series with labels, behind one lock: each request takes it once, briefly.
#[derive(Debug, Default)]
struct Series {
    /// `route` → its requests and latencies. Keyed by route first so that a request finds
    /// its entry by the template's `&str`, with no allocation once the route has been seen.
    routes: BTreeMap<Arc<str>, RouteSeries>,
}

#[derive(Debug, Default)]
struct RouteSeries {
    /// `(method, status)` → requests.
    answered: BTreeMap<(&'static str, u16), u64>,
    latency: Histogram,
}

#[derive(Debug, Default)]
struct Histogram {
    /// Requests at or under each bound of [`LATENCY_BUCKETS_S`], not cumulative.
    buckets: [u64; LATENCY_BUCKETS_S.len()],
    count: u64,
    sum_s: f64,
}

impl Histogram {
    fn observe(&mut self, latency: Duration) {
        let seconds = latency.as_secs_f64();
        if let Some(i) = LATENCY_BUCKETS_S.iter().position(|&le| seconds <= le) {
            self.buckets[i] += 1;
        }
        self.count += 1;
        self.sum_s += seconds;
    }
}

impl Metrics {
    /// Counts one answered request.
    pub(crate) fn record(&self, method: &'static str, route: &str, status: u16, latency: Duration) {
        let mut series = self.series.lock().unwrap_or_else(PoisonError::into_inner);
        let entry = match series.routes.get_mut(route) {
            Some(entry) => entry,
            None => series.routes.entry(Arc::from(route)).or_default(),
        };
        entry.latency.observe(latency);
        *entry.answered.entry((method, status)).or_default() += 1;
    }

    /// Adds `cells` to the fit cells evaluated.
    pub fn count_fit_cells(&self, cells: usize) {
        self.fit_cells
            .fetch_add(u64::try_from(cells).unwrap_or(u64::MAX), Ordering::Relaxed);
    }

    /// Requests being answered now.
    pub fn in_flight(&self) -> i64 {
        self.in_flight.load(Ordering::Relaxed)
    }

    /// Every series in the Prometheus text exposition format (version 0.0.4), with the gate's
    /// state read now.
    pub fn render(&self, gate: &Admission) -> String {
        let mut out = String::with_capacity(4096);
        {
            let series = self.series.lock().unwrap_or_else(PoisonError::into_inner);
            header(
                &mut out,
                "nearimpact_http_requests_total",
                "counter",
                "Requests answered, by method, route template and status.",
            );
            for (route, entry) in &series.routes {
                let route = escape(route);
                for ((method, status), n) in &entry.answered {
                    let _ = writeln!(
                        out,
                        "nearimpact_http_requests_total{{method=\"{method}\",route=\"{route}\",status=\"{status}\"}} {n}",
                    );
                }
            }
            header(
                &mut out,
                "nearimpact_http_request_duration_seconds",
                "histogram",
                "Time to answer a request (until its head is ready), by route template, s.",
            );
            for (route, entry) in &series.routes {
                let route = escape(route);
                let h = &entry.latency;
                let mut cumulative = 0;
                for (le, n) in LATENCY_BUCKETS_S.iter().zip(h.buckets) {
                    cumulative += n;
                    let _ = writeln!(
                        out,
                        "nearimpact_http_request_duration_seconds_bucket{{route=\"{route}\",le=\"{le}\"}} {cumulative}"
                    );
                }
                let _ = writeln!(
                    out,
                    "nearimpact_http_request_duration_seconds_bucket{{route=\"{route}\",le=\"+Inf\"}} {}\n\
                     nearimpact_http_request_duration_seconds_sum{{route=\"{route}\"}} {}\n\
                     nearimpact_http_request_duration_seconds_count{{route=\"{route}\"}} {}",
                    h.count, h.sum_s, h.count
                );
            }
        }
        let scalars: [(&str, &str, &str, String); 5] = [
            (
                "nearimpact_http_requests_in_flight",
                "gauge",
                "Requests being answered now.",
                self.in_flight().to_string(),
            ),
            (
                "nearimpact_requests_shed_total",
                "counter",
                "Heavy requests answered 503 at once because the admission gate was full.",
                gate.shed_total().to_string(),
            ),
            (
                "nearimpact_heavy_running",
                "gauge",
                "Heavy computations (batches, sweeps, simulations, fits) computing now.",
                gate.running().to_string(),
            ),
            (
                "nearimpact_heavy_waiting",
                "gauge",
                "Heavy requests waiting for a turn now.",
                gate.waiting().to_string(),
            ),
            (
                "nearimpact_fit_cells_evaluated_total",
                "counter",
                "Grid cells evaluated by POST /fit.",
                self.fit_cells.load(Ordering::Relaxed).to_string(),
            ),
        ];
        for (name, kind, help, value) in scalars {
            header(&mut out, name, kind, help);
            let _ = writeln!(out, "{name} {value}");
        }
        header(
            &mut out,
            "nearimpact_heavy_places",
            "gauge",
            "The admission gate's size: places to compute and places to wait.",
        );
        let _ = writeln!(
            out,
            "nearimpact_heavy_places{{kind=\"running\"}} {}\nnearimpact_heavy_places{{kind=\"queue\"}} {}",
            gate.running_places(),
            gate.queue_places()
        );
        out
    }
}

fn header(out: &mut String, name: &str, kind: &str, help: &str) {
    let _ = writeln!(out, "# HELP {name} {help}\n# TYPE {name} {kind}");
}

/// A label value with `\`, `"` and line feeds escaped, as the text format requires.
fn escape(value: &str) -> String {
    value
        .replace('\\', r"\\")
        .replace('"', "\\\"")
        .replace('\n', r"\n")
}

/// The method as a label: one of the standard methods, or `other`, so that a client sending
/// made-up methods cannot grow the registry.
pub(crate) fn method_label(method: &Method) -> &'static str {
    const KNOWN: [(Method, &str); 9] = [
        (Method::GET, "GET"),
        (Method::POST, "POST"),
        (Method::HEAD, "HEAD"),
        (Method::PUT, "PUT"),
        (Method::DELETE, "DELETE"),
        (Method::PATCH, "PATCH"),
        (Method::OPTIONS, "OPTIONS"),
        (Method::TRACE, "TRACE"),
        (Method::CONNECT, "CONNECT"),
    ];
    KNOWN
        .iter()
        .find(|(m, _)| m == method)
        .map_or("other", |(_, label)| label)
}

/// The client's request id if it is a sensible one — 1 to [`MAX_REQUEST_ID_BYTES`] bytes of
/// visible ASCII — or a new one from [`new_request_id`].
pub(crate) fn request_id(req: &Request) -> HeaderValue {
    let sent = req.headers().get(&REQUEST_ID).filter(|v| {
        let bytes = v.as_bytes();
        !bytes.is_empty()
            && bytes.len() <= MAX_REQUEST_ID_BYTES
            && bytes.iter().all(|b| b.is_ascii_graphic())
    });
    match sent {
        Some(id) => id.clone(),
        None => new_request_id(),
    }
}

/// A new request id in the form of a version-4 UUID: 128 bits, 122 of them varying, drawn
/// without a system call.
///
/// Ids must differ, not be secret. Each is a bijective mix of a per-process counter under
/// keys drawn once at start (std's hasher keys, which come from the operating system's
/// random source), so no two requests of one process share an id and ids of two processes
/// are unrelated. Asking the operating system for 16 random bytes per request, as a random
/// UUID does, costs a system call on every request.
fn new_request_id() -> HeaderValue {
    use std::hash::{BuildHasher, RandomState};
    use std::sync::OnceLock;
    static KEYS: OnceLock<(u64, u64)> = OnceLock::new();
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let &(k0, k1) = KEYS.get_or_init(|| {
        let state = RandomState::new();
        (state.hash_one(0_u8), state.hash_one(1_u8))
    });
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    // `mix64` is a bijection, so `high` alone differs for every `n`.
    let high = mix64(n ^ k0);
    let low = mix64(n.wrapping_add(k1));
    let bits = (u128::from(high) << 64 | u128::from(low))
        // Version 4 and the RFC 9562 variant, as a random UUID has.
        & !(0xF_u128 << 76 | 0x3_u128 << 62)
        | (0x4_u128 << 76 | 0x2_u128 << 62);
    let mut text = [0_u8; 36];
    const HEX: &[u8; 16] = b"0123456789abcdef";
    let mut nibble = 32;
    for (i, slot) in text.iter_mut().enumerate() {
        if matches!(i, 8 | 13 | 18 | 23) {
            *slot = b'-';
        } else {
            nibble -= 1;
            // Masked to 4 bits, so the index is in range and the cast loses nothing.
            *slot = HEX[((bits >> (4 * nibble)) & 0xF) as usize];
        }
    }
    HeaderValue::from_bytes(&text).unwrap_or_else(|_| HeaderValue::from_static("unknown"))
}

/// SplitMix64's finaliser: a bijection of `u64` that spreads every input bit over the output.
fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The value of the sample `line_start` (name and labels) in `text`.
    fn sample(text: &str, line_start: &str) -> Option<f64> {
        text.lines()
            .find_map(|l| l.strip_prefix(line_start)?.strip_prefix(' '))
            .and_then(|v| v.parse().ok())
    }

    #[test]
    fn the_histogram_is_cumulative_and_counts_every_request() {
        let metrics = Metrics::default();
        let route: Arc<str> = Arc::from("/couples");
        // 0.3 ms, 3 ms, 3 ms, 40 s (past the last bound: only in +Inf).
        for ms in [0.3, 3.0, 3.0, 40_000.0] {
            metrics.record("GET", &route, 200, Duration::from_secs_f64(ms / 1e3));
        }
        metrics.record("POST", &route, 422, Duration::from_millis(1));
        let text = metrics.render(&Admission::new(1, 0));
        let bucket = |le: &str| {
            sample(
                &text,
                &format!("nearimpact_http_request_duration_seconds_bucket{{route=\"/couples\",le=\"{le}\"}}"),
            )
        };
        assert_eq!(bucket("0.0005"), Some(1.0));
        assert_eq!(bucket("0.001"), Some(2.0));
        assert_eq!(bucket("0.005"), Some(4.0));
        assert_eq!(bucket("30"), Some(4.0));
        assert_eq!(bucket("+Inf"), Some(5.0));
        let count = "nearimpact_http_request_duration_seconds_count{route=\"/couples\"}";
        assert_eq!(sample(&text, count), Some(5.0));
        let sum = sample(
            &text,
            "nearimpact_http_request_duration_seconds_sum{route=\"/couples\"}",
        )
        .unwrap();
        assert!(
            (sum - (0.0003 + 0.003 + 0.003 + 40.0 + 0.001)).abs() < 1e-9,
            "{sum}"
        );
        let get_200 =
            "nearimpact_http_requests_total{method=\"GET\",route=\"/couples\",status=\"200\"}";
        assert_eq!(sample(&text, get_200), Some(4.0));
        let post_422 =
            "nearimpact_http_requests_total{method=\"POST\",route=\"/couples\",status=\"422\"}";
        assert_eq!(sample(&text, post_422), Some(1.0));
    }

    #[test]
    fn every_series_has_help_and_type_and_label_values_are_escaped() {
        let metrics = Metrics::default();
        metrics.record("GET", "/a\"b\\c", 200, Duration::ZERO);
        let text = metrics.render(&Admission::new(2, 3));
        assert!(text.contains(r#"route="/a\"b\\c""#), "{text}");
        for line in text.lines().filter(|l| !l.starts_with('#')) {
            let name = line.split(['{', ' ']).next().unwrap();
            let family = name
                .trim_end_matches("_bucket")
                .trim_end_matches("_sum")
                .trim_end_matches("_count");
            assert!(
                text.contains(&format!("# TYPE {family} ")),
                "no TYPE for {name}"
            );
            let value = line.rsplit(' ').next().unwrap();
            assert!(value.parse::<f64>().is_ok(), "{line}");
        }
        assert_eq!(
            sample(&text, "nearimpact_heavy_places{kind=\"running\"}"),
            Some(2.0)
        );
    }

    #[test]
    fn only_standard_methods_are_labels() {
        assert_eq!(method_label(&Method::GET), "GET");
        let made_up = Method::from_bytes(b"BREW").unwrap();
        assert_eq!(method_label(&made_up), "other");
    }

    #[test]
    fn a_sensible_request_id_is_kept_and_any_other_replaced() {
        let with = |id: &[u8]| {
            let mut req = Request::new(axum::body::Body::empty());
            req.headers_mut()
                .insert(REQUEST_ID, HeaderValue::from_bytes(id).unwrap());
            request_id(&req)
        };
        assert_eq!(with(b"abc-123"), "abc-123");
        for bad in [&b"has space"[..], &[b'x'; MAX_REQUEST_ID_BYTES + 1], b""] {
            let replaced = with(bad);
            assert_ne!(replaced.as_bytes(), bad);
            // A UUID: 36 characters, 4 hyphens.
            assert_eq!(replaced.len(), 36, "{replaced:?}");
        }
    }

    #[test]
    fn new_request_ids_are_distinct_version_4_uuids() {
        let ids: std::collections::HashSet<String> = (0..10_000)
            .map(|_| new_request_id().to_str().unwrap().to_string())
            .collect();
        assert_eq!(ids.len(), 10_000, "every id differs");
        for id in ids.iter().take(100) {
            let groups: Vec<&str> = id.split('-').collect();
            let lengths: Vec<usize> = groups.iter().map(|g| g.len()).collect();
            assert_eq!(lengths, [8, 4, 4, 4, 12], "{id}");
            assert!(id.bytes().all(|b| b == b'-' || b.is_ascii_hexdigit()));
            // RFC 9562: the version nibble, then the variant's two top bits `10`.
            assert!(groups[2].starts_with('4'), "{id}");
            assert!(groups[3].starts_with(['8', '9', 'a', 'b']), "{id}");
        }
    }
}
