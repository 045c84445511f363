-- wrk script: POST /fit with a heavy search, counting answers by kind.
-- 200 is a fit, 503 a deliberate shed by the admission gate; anything else is an error.

wrk.method = "POST"
wrk.headers["Content-Type"] = "application/json"
-- MacKenzie's golfer over 4 δ × 1000 ξ × 1000 y = 4,000,000 cells (the default limit), each δ
-- panel refined.
wrk.body = [[{"measured": {"force_n": 456.0, "moment_of_force_n_m": 55.8, "k_alpha_n_m": -59.1, "club_speed_mph": 116.5},
 "search": {"delta_in": [2.0, 3.0, 4.0, 5.0],
            "xi": {"min": 0.6, "max": 1.4, "steps": 1000},
            "y_frac": {"min": 0.0, "max": 1.0, "steps": 1000}},
 "refine": true}]]

local threads = {}

function setup(thread)
   table.insert(threads, thread)
end

function init(args)
   ok, shed, other = 0, 0, 0
end

function response(status, headers, body)
   if status == 200 then
      ok = ok + 1
   elseif status == 503 then
      shed = shed + 1
   else
      other = other + 1
   end
end

function done(summary, latency, requests)
   local o, s, x = 0, 0, 0
   for _, t in ipairs(threads) do
      o = o + t:get("ok")
      s = s + t:get("shed")
      x = x + t:get("other")
   end
   io.write(string.format("fit: %d answered 200, %d shed with 503, %d other statuses\n", o, s, x))
   io.write(string.format("fit: latency p50 %.1f ms, p95 %.1f ms (200s and 503s together)\n",
                          latency:percentile(50) / 1000, latency:percentile(95) / 1000))
end
