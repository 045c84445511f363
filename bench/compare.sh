#!/usr/bin/env bash
# This build against an older one, in alternating rounds, on the requests whose speed users
# notice: GET /couples throughput (wrk -t1 -c32), and the latency, one request at a time, of
# the paper's POST /fit (MacKenzie's golfer over the default box), the default POST /simulate
# (±10 ms) and POST /inverse (one second of a 3-D recording at 1000 Hz; examples/inverse_body.rs).
#
#   BASELINE=/path/to/older/nearimpact bench/compare.sh
#   BASELINE=… ROUNDS=5 DURATION=10 bench/compare.sh
#
# The machine is shared and its speed drifts from minute to minute, so the two builds answer
# the same requests in turn, round by round, each with the machine to itself: compare the
# figures of one round with each other, not across rounds.
#
# Needs wrk and curl (Debian: `apt-get install -y wrk curl`).
set -euo pipefail
cd "$(dirname "$0")/.."
. bench/common.sh

duration=${DURATION:-5}
rounds=${ROUNDS:-3}
[ -n "${BASELINE:-}" ] || { echo "BASELINE= names the older nearimpact binary" >&2; exit 2; }
need_tools wrk curl python3
release_binary
out=$(mktemp -d)
cargo run --release --quiet --example inverse_body -- "$out/inverse.json"
echo '{"measured": {"force_n": 456, "moment_of_force_n_m": 55.8, "k_alpha_n_m": -59.1, "club_speed_mph": 116.5}}' >"$out/fit.json"
echo '{"swing": {"club_speed_mph": 100, "delta_m": 0.0784, "xi": 1.0, "y_frac": 0.5}}' >"$out/simulate.json"
new_port=$(free_port)
"$bin" --bind "127.0.0.1:$new_port" 2>/dev/null &
new_pid=$!
old_port=$(free_port)
"$BASELINE" --bind "127.0.0.1:$old_port" 2>/dev/null &
old_pid=$!
cleanup() {
    # Twice: the first SIGTERM begins the drain, the second ends its delay.
    kill $new_pid $old_pid 2>/dev/null || true
    sleep 0.2
    kill $new_pid $old_pid 2>/dev/null || true
    wait 2>/dev/null || true
    rm -rf "$out"
}
trap cleanup EXIT
wait_ready "$new_port"
wait_ready "$old_port"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"

# One measurement of one build: LABEL, port, then wrk's arguments after the URL's path.
measure() {
    local label=$1 port=$2 path=$3 body=$4 connections=$5
    if [ -n "$body" ]; then
        LABEL="$label" BODY="$body" wrk -t1 -c"$connections" -d"${duration}s" \
            -s bench/latency.lua "http://127.0.0.1:$port$path" | tail -2
    else
        LABEL="$label" wrk -t1 -c"$connections" -d"${duration}s" \
            -s bench/latency.lua "http://127.0.0.1:$port$path" | tail -2
    fi
}
for round in $(seq "$rounds"); do
    echo "round $round, load average $(cut -d' ' -f1-3 /proc/loadavg)"
    # The order alternates too, so that neither build always runs in the later half.
    order="new old"
    [ $((round % 2)) = 0 ] && order="old new"
    for build in $order; do
        port=$new_port
        [ "$build" = old ] && port=$old_port
        measure "$build GET /couples" "$port" '/couples?club_speed_mph=100&xi=1&y_frac=0.5' '' 32
        measure "$build POST /fit" "$port" /fit "$out/fit.json" 1
        measure "$build POST /simulate" "$port" /simulate "$out/simulate.json" 1
        measure "$build POST /inverse" "$port" /inverse "$out/inverse.json" 1
    done
done
