#!/usr/bin/env bash
# POST /inverse over HTTP, one request at a time on loopback: one second of a 3-D recording at
# 1000 Hz (grip, head and hub per frame, 0.2 mm marker noise; examples/inverse_body.rs), the
# default filter, answered in JSON (target: a median of at most 2 ms).
#
#   bench/inverse.sh                  # 3 rounds of 10 s
#   ROUNDS=5 DURATION=20 bench/inverse.sh
#   BASELINE=/path/to/older/nearimpact bench/inverse.sh   # rounds alternate with that binary
#
# The machine is shared and its speed drifts from minute to minute: each round prints its own
# percentiles, and the load average beside them; with BASELINE, another build of the service
# answers the same body in alternate rounds, so that the two are compared in the same minutes.
# The in-process time (no socket) is `cargo bench --bench inverse`.
#
# Needs wrk (Debian: `apt-get install -y wrk`).
set -euo pipefail
cd "$(dirname "$0")/.."
. bench/common.sh

duration=${DURATION:-10}
rounds=${ROUNDS:-3}
need_tools wrk curl python3
release_binary
out=$(mktemp -d)
cargo run --release --quiet --example inverse_body -- "$out/inverse.json"
port=$(free_port)
"$bin" --bind "127.0.0.1:$port" 2>/dev/null &
pid=$!
baseline_pid=
if [ -n "${BASELINE:-}" ]; then
    baseline_port=$(free_port)
    "$BASELINE" --bind "127.0.0.1:$baseline_port" 2>/dev/null &
    baseline_pid=$!
fi
cleanup() {
    # Twice: the first SIGTERM begins the drain, the second ends its delay.
    kill $pid $baseline_pid 2>/dev/null || true
    sleep 0.2
    kill $pid $baseline_pid 2>/dev/null || true
    wait 2>/dev/null || true
    rm -rf "$out"
}
trap cleanup EXIT
wait_ready "$port"
[ -z "$baseline_pid" ] || wait_ready "$baseline_port"
base="http://127.0.0.1:$port"
answer=$(curl -s -H 'content-type: application/json' --data-binary @"$out/inverse.json" \
    -o "$out/answer.json" -w '%{http_code} %{size_download}' "$base/inverse")
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo "body: $(wc -c <"$out/inverse.json") bytes; answer: $answer bytes"
# The server's CPU time, user and system, in clock ticks (fields 14 and 15 of /proc/PID/stat).
cpu_ticks() { awk '{print $14 + $15}' "/proc/$pid/stat"; }
ticks_per_s=$(getconf CLK_TCK)
for round in $(seq "$rounds"); do
    echo "round $round, load average $(cut -d' ' -f1-3 /proc/loadavg)"
    before=$(cpu_ticks)
    LABEL="POST /inverse" BODY="$out/inverse.json" \
        wrk -t1 -c1 -d"${duration}s" -s bench/latency.lua "$base/inverse" | tail -2 | tee "$out/round"
    after=$(cpu_ticks)
    requests=$(sed -n 's/^POST \/inverse: \([0-9]*\) requests.*/\1/p' "$out/round")
    python3 -c "print('POST /inverse: server CPU %.2f ms per request' % (1000 * ($after - $before) / $ticks_per_s / $requests))"
    if [ -n "$baseline_pid" ]; then
        LABEL="baseline" BODY="$out/inverse.json" wrk -t1 -c1 -d"${duration}s" \
            -s bench/latency.lua "http://127.0.0.1:$baseline_port/inverse" | tail -1
    fi
done
