-- wrk script: report the latency percentiles and the count of answers other than 200.
-- With the environment variable BODY naming a file, each request POSTs that JSON document.

local body_file = os.getenv("BODY")
if body_file then
   local file = assert(io.open(body_file, "r"))
   wrk.method = "POST"
   wrk.headers["Content-Type"] = "application/json"
   wrk.body = file:read("*a")
   file:close()
end

local threads = {}

function setup(thread)
   table.insert(threads, thread)
end

function init(args)
   not_ok = 0
end

function response(status, headers, body)
   if status ~= 200 then
      not_ok = not_ok + 1
   end
end

function done(summary, latency, requests)
   local errors = 0
   for _, t in ipairs(threads) do
      errors = errors + t:get("not_ok")
   end
   local label = os.getenv("LABEL") or "requests"
   io.write(string.format("%s: %d requests, %.0f per second, %d not 200, %d socket errors\n",
                          label, summary.requests, summary.requests / (summary.duration / 1e6),
                          errors,
                          summary.errors.connect + summary.errors.read + summary.errors.write
                             + summary.errors.timeout))
   io.write(string.format("%s: latency p50 %.2f ms, p95 %.2f ms, p99 %.2f ms, max %.2f ms\n",
                          label, latency:percentile(50) / 1000, latency:percentile(95) / 1000,
                          latency:percentile(99) / 1000, latency.max / 1000))
end
