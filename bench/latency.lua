-- wrk script: report the latency percentiles and the count of answers with a status of 400 or
-- more. With the environment variable BODY naming a file, each request POSTs that document, as
-- JSON unless CONTENT_TYPE names another type (`text/csv`).
--
-- The answers are counted by wrk itself (`summary.errors.status`), not by a Lua `response`
-- function: with one, wrk copies every answer's headers and body into Lua strings, which cost
-- 0.1–0.2 ms per POST /inverse answer of 751 kB on the shared 2 cores (bench/inverse.sh,
-- p50 1.91–2.03 ms with it against 1.78–1.88 ms without, rounds alternating).

local body_file = os.getenv("BODY")
if body_file then
   local file = assert(io.open(body_file, "r"))
   wrk.method = "POST"
   wrk.headers["Content-Type"] = os.getenv("CONTENT_TYPE") or "application/json"
   wrk.body = file:read("*a")
   file:close()
end

function done(summary, latency, requests)
   local label = os.getenv("LABEL") or "requests"
   io.write(string.format("%s: %d requests, %.0f per second, %d of status 400 or more, %d socket errors\n",
                          label, summary.requests, summary.requests / (summary.duration / 1e6),
                          summary.errors.status,
                          summary.errors.connect + summary.errors.read + summary.errors.write
                             + summary.errors.timeout))
   io.write(string.format("%s: latency p50 %.2f ms, p95 %.2f ms, p99 %.2f ms, max %.2f ms\n",
                          label, latency:percentile(50) / 1000, latency:percentile(95) / 1000,
                          latency:percentile(99) / 1000, latency.max / 1000))
end
