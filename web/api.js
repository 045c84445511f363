// Calls to the service's API, from the page's own origin. Every failure becomes an ApiError
// that says, in words, what went wrong: the problem document's detail and its errors per
// field, a status without one, or the network.

const PROBLEM_JSON = "application/problem+json";
// A heavy request that finds the service busy is answered 503 with Retry-After; the page
// waits and asks again a few times before it reports the service as busy.
const BUSY_RETRIES = 3;

/** An answer that is not the one asked for. `errors` holds the API's `{field, message}`. */
export class ApiError extends Error {
  constructor(message, { status = 0, errors = [] } = {}) {
    super(message);
    this.name = "ApiError";
    this.status = status;
    this.errors = errors;
  }
}

/** Whether `err` is the cancellation of a request the page no longer needs. */
export function isAbort(err) {
  return err && err.name === "AbortError";
}

// A body is sent as JSON, or as it is when it is a FormData (a file upload, whose
// multipart/form-data type and boundary the browser writes) or a Blob (a file sent whole,
// declared as the Blob's type).

/** POST `body` to `path`; the JSON answer. */
export async function postJson(path, body, { signal, onBusy } = {}) {
  const response = await send(path, body, "application/json", { signal, onBusy });
  try {
    return await response.json();
  } catch (err) {
    if (isAbort(err)) throw err;
    throw new ApiError(`The service's answer could not be read (${err.message}).`, { status: response.status });
  }
}

/** POST `body` to `path` asking for an SVG figure; the figure as a Blob. */
export async function postFigure(path, body, { signal, onBusy } = {}) {
  const response = await send(path, body, "image/svg+xml", { signal, onBusy });
  const type = response.headers.get("content-type") || "";
  if (!type.startsWith("image/svg+xml")) {
    throw new ApiError(`the service answered ${type || "no content type"} instead of a figure`, {
      status: response.status,
    });
  }
  return response.blob();
}

async function send(path, body, accept, { signal, onBusy }) {
  for (let attempt = 0; ; attempt += 1) {
    let response;
    try {
      const form = body instanceof FormData;
      const whole = body instanceof Blob;
      response = await fetch(path, {
        method: "POST",
        headers: form ? { accept } : { "content-type": whole ? body.type : "application/json", accept },
        body: form || whole ? body : JSON.stringify(body),
        signal,
      });
    } catch (err) {
      if (isAbort(err)) throw err;
      throw new ApiError(
        `Could not reach the service (${err.message}). Check that it is running, then try again.`,
      );
    }
    if (response.ok) return response;
    const retryAfter = Number(response.headers.get("retry-after"));
    if (response.status === 503 && retryAfter > 0 && attempt < BUSY_RETRIES) {
      // Drain the body so the connection can be reused.
      await response.arrayBuffer().catch(() => {});
      if (onBusy) onBusy(retryAfter);
      await sleep(retryAfter * 1000, signal);
      continue;
    }
    throw await problemOf(response);
  }
}

function sleep(ms, signal) {
  return new Promise((resolve, reject) => {
    if (signal && signal.aborted) {
      reject(new DOMException("aborted", "AbortError"));
      return;
    }
    const timer = setTimeout(resolve, ms);
    if (signal) {
      signal.addEventListener(
        "abort",
        () => {
          clearTimeout(timer);
          reject(new DOMException("aborted", "AbortError"));
        },
        { once: true },
      );
    }
  });
}

/** The ApiError of an answer that is not 2xx. */
async function problemOf(response) {
  const type = response.headers.get("content-type") || "";
  const statusText = `${response.status}${response.statusText ? ` ${response.statusText}` : ""}`;
  if (type.startsWith(PROBLEM_JSON)) {
    try {
      const problem = await response.json();
      const errors = Array.isArray(problem.errors) ? problem.errors : [];
      const detail = problem.detail || problem.title || `the service answered ${statusText}`;
      return new ApiError(detail, { status: response.status, errors });
    } catch {
      // Fall through: a problem document that does not parse is reported by its status.
    }
  }
  return new ApiError(`The service answered ${statusText}.`, { status: response.status });
}
