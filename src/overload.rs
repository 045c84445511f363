//! Admission of CPU-heavy work: a bounded gate sized to the machine.
//!
//! Every computation that runs on the blocking pool (a batch `POST /couples`, a sweep, a
//! simulation, a fit) first takes a place at the [`Admission`] gate: at most `running` of them
//! compute at once and at most `queue` more wait for a turn. A request that finds every place
//! taken is answered at once with a 503 and `Retry-After`, instead of waiting without bound
//! behind work the machine cannot finish in time. Light requests (`/healthz`, `/readyz`,
//! `/metrics`, `GET /couples`, a single-swing `POST /couples`) never go through the gate, so
//! they stay fast while heavy work is shed.
//!
//! The gate reaches the handlers through a task-local set by the service's middleware, so that
//! the one function that starts heavy work (`routes::run_blocking`) finds it without every
//! handler passing it along.

use std::future::Future;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::Arc;

use tokio::sync::{OwnedSemaphorePermit, Semaphore};

use crate::error::ApiError;

/// Seconds a shed client is asked to wait before retrying (the `Retry-After` header).
pub const RETRY_AFTER_S: u64 = 1;

/// How many heavy computations may run at once by default: one per core the process may use.
///
/// # Example
/// ```
/// assert!(nearimpact::overload::default_heavy_running() >= 1);
/// ```
pub fn default_heavy_running() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

/// How many heavy computations may wait for a turn by default: two per running place, enough
/// to keep the cores busy between one computation and the next without letting a backlog
/// grow that the request timeout would cut off anyway.
///
/// # Example
/// ```
/// use nearimpact::overload::{default_heavy_queue, default_heavy_running};
/// assert_eq!(default_heavy_queue(), 2 * default_heavy_running());
/// ```
pub fn default_heavy_queue() -> usize {
    2 * default_heavy_running()
}

/// The gate: `running` places to compute and `queue` places to wait.
///
/// # Example
/// ```
/// # tokio::runtime::Runtime::new().unwrap().block_on(async {
/// use nearimpact::overload::Admission;
/// let gate = Admission::new(1, 0);
/// let first = gate.admit().await.expect("a free place");
/// assert!(gate.admit().await.is_err(), "no place left: shed");
/// drop(first);
/// assert!(gate.admit().await.is_ok());
/// assert_eq!(gate.shed_total(), 1);
/// # });
/// ```
#[derive(Debug)]
pub struct Admission {
    running: Arc<Semaphore>,
    running_places: usize,
    /// Requests holding a place, running or waiting.
    admitted: Arc<AtomicUsize>,
    /// `running` + `queue`.
    places: usize,
    shed: AtomicU64,
}

/// A place at the gate, held while the computation runs; dropping it lets the next one in.
#[derive(Debug)]
pub struct Permit {
    _running: OwnedSemaphorePermit,
    _place: Place,
}

/// A request's place in the gate (running or waiting), given back on drop, including when
/// the waiting request is cancelled by its timeout or by the client going away.
#[derive(Debug)]
struct Place {
    admitted: Arc<AtomicUsize>,
}

impl Drop for Place {
    fn drop(&mut self) {
        self.admitted.fetch_sub(1, Ordering::AcqRel);
    }
}

impl Admission {
    /// A gate with `running` places to compute (at least 1) and `queue` places to wait.
    pub fn new(running: usize, queue: usize) -> Self {
        let running = running.max(1);
        Admission {
            running: Arc::new(Semaphore::new(running)),
            running_places: running,
            admitted: Arc::new(AtomicUsize::new(0)),
            places: running.saturating_add(queue),
            shed: AtomicU64::new(0),
        }
    }

    /// Takes a place and waits for a turn to compute.
    ///
    /// # Errors
    /// [`ApiError::Overloaded`] at once when every place, running and waiting, is taken.
    pub async fn admit(&self) -> Result<Permit, ApiError> {
        // Count first and check after: two requests racing for the last place cannot both
        // get it.
        let before = self.admitted.fetch_add(1, Ordering::AcqRel);
        let place = Place {
            admitted: Arc::clone(&self.admitted),
        };
        if before >= self.places {
            drop(place);
            self.shed.fetch_add(1, Ordering::Relaxed);
            return Err(ApiError::Overloaded {
                retry_after_s: RETRY_AFTER_S,
            });
        }
        // The semaphore is never closed, so waiting on it cannot fail.
        let running = Arc::clone(&self.running)
            .acquire_owned()
            .await
            .map_err(|_| ApiError::Internal)?;
        Ok(Permit {
            _running: running,
            _place: place,
        })
    }

    /// Heavy computations running now.
    pub fn running(&self) -> usize {
        self.running_places - self.running.available_permits()
    }

    /// Heavy requests waiting for a turn now.
    pub fn waiting(&self) -> usize {
        self.admitted
            .load(Ordering::Acquire)
            .min(self.places)
            .saturating_sub(self.running())
    }

    /// The places to compute.
    pub fn running_places(&self) -> usize {
        self.running_places
    }

    /// The places to wait.
    pub fn queue_places(&self) -> usize {
        self.places - self.running_places
    }

    /// Heavy requests answered with a 503 since the start.
    pub fn shed_total(&self) -> u64 {
        self.shed.load(Ordering::Relaxed)
    }
}

tokio::task_local! {
    static GATE: Arc<Admission>;
}

/// Runs `request` (a request's whole handling) with `gate` as the gate its heavy work goes
/// through.
pub(crate) async fn with_gate<F: Future>(gate: Arc<Admission>, request: F) -> F::Output {
    GATE.scope(gate, request).await
}

/// A place at the gate of the request being handled; `None` outside the service's
/// middleware (a handler called on its own), where there is no gate to go through.
///
/// # Errors
/// [`ApiError::Overloaded`] when the gate is full.
pub(crate) async fn admit() -> Result<Option<Permit>, ApiError> {
    let Ok(gate) = GATE.try_with(Arc::clone) else {
        return Ok(None);
    };
    gate.admit().await.map(Some)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn waiting_requests_take_their_turn_and_the_rest_are_shed() {
        let gate = Arc::new(Admission::new(1, 2));
        let running = gate.admit().await.unwrap();
        // Two requests wait for the running one...
        let waiting: Vec<_> = (0..2)
            .map(|_| {
                let gate = Arc::clone(&gate);
                tokio::spawn(async move { gate.admit().await.map(drop) })
            })
            .collect();
        while gate.waiting() < 2 {
            tokio::task::yield_now().await;
        }
        assert_eq!((gate.running(), gate.waiting()), (1, 2));
        // ...and a fourth finds no place.
        let shed = gate.admit().await.unwrap_err();
        assert_eq!(shed.status(), 503);
        assert_eq!(gate.shed_total(), 1);
        drop(running);
        for w in waiting {
            assert!(w.await.unwrap().is_ok());
        }
        assert_eq!((gate.running(), gate.waiting()), (0, 0));
    }

    #[tokio::test]
    async fn a_cancelled_waiting_request_gives_its_place_back() {
        let gate = Arc::new(Admission::new(1, 1));
        let running = gate.admit().await.unwrap();
        let waiter = {
            let gate = Arc::clone(&gate);
            tokio::spawn(async move { gate.admit().await.map(drop) })
        };
        while gate.waiting() < 1 {
            tokio::task::yield_now().await;
        }
        waiter.abort();
        let _ = waiter.await;
        assert_eq!(gate.waiting(), 0);
        // Its place is free again: one more may wait.
        let again = {
            let gate = Arc::clone(&gate);
            tokio::spawn(async move { gate.admit().await.map(drop) })
        };
        while gate.waiting() < 1 {
            tokio::task::yield_now().await;
        }
        assert_eq!(gate.shed_total(), 0);
        drop(running);
        assert!(again.await.unwrap().is_ok());
    }

    #[tokio::test]
    async fn without_a_gate_in_scope_work_is_admitted() {
        assert!(admit().await.unwrap().is_none());
        let gate = Arc::new(Admission::new(1, 0));
        let inside = with_gate(Arc::clone(&gate), async {
            admit().await.map(|p| p.is_some())
        });
        assert!(inside.await.unwrap());
    }
}
