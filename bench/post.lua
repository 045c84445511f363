-- wrk script: POST the JSON document in the file named by the environment variable BODY,
-- and count the answers other than 200 (reported with the latency by `done`).

wrk.method = "POST"
wrk.headers["Content-Type"] = "application/json"
local file = assert(io.open(assert(os.getenv("BODY"), "BODY names the request body's file"), "r"))
wrk.body = file:read("*a")
file:close()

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
   io.write(string.format("%s: %d requests, %d not 200; latency p50 %.0f µs, p90 %.0f µs, p99 %.0f µs\n",
                          os.getenv("LABEL") or "requests", summary.requests, errors,
                          latency:percentile(50), latency:percentile(90), latency:percentile(99)))
end
