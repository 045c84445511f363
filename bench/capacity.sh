#!/usr/bin/env bash
# What one replica sustains: GET /couples, the paper's fit and a 10,000-swing batch, each
# alone against one release server on loopback, with enough connections to keep it busy.
#
#   bench/capacity.sh               # 10 s of each
#   DURATION=20 bench/capacity.sh
#
# Needs wrk (Debian: `apt-get install -y wrk`). The server runs with its defaults (one heavy
# computation per core, twice as many waiting); the heavy clients open 4 connections, fewer
# than the gate's places, so that nothing is shed and every answer is a 200. wrk runs on the
# same cores as the server and takes some of them: the figures are what a replica serves with
# a load generator beside it, a lower bound for one with its cores to itself.
set -euo pipefail
cd "$(dirname "$0")/.."

. bench/common.sh

duration=${DURATION:-10}
need_tools wrk curl
release_binary
out=$(mktemp -d)
port=$(free_port)
"$bin" --bind "127.0.0.1:$port" >/dev/null 2>&1 &
pid=$!
cleanup() {
    kill "$pid" 2>/dev/null || true
    sleep 0.2
    kill "$pid" 2>/dev/null || true # a second signal ends the drain delay
    wait "$pid" 2>/dev/null || true
    rm -rf "$out"
}
trap cleanup EXIT
wait_ready "$port"
base="http://127.0.0.1:$port"

# MacKenzie's measurement over the default search, refined: the README's POST /fit.
echo '{"measured": {"force_n": 456, "moment_of_force_n_m": 55.8, "k_alpha_n_m": -59.1, "club_speed_mph": 116.5}}' >"$out/fit.json"
# 10,000 swings (--max-batch), spread over speeds, curvatures and points of the line.
python3 - "$out/batch.json" <<'EOF'
import json, sys
swings = [{"club_speed_mph": 80 + (i % 41), "xi": 0.8 + 0.4 * ((i // 41) % 11) / 10,
           "y_frac": 0.05 + 0.9 * ((i // 451) % 23) / 22} for i in range(10_000)]
json.dump({"swings": swings}, open(sys.argv[1], "w"))
EOF

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo "server: $base, $(curl -s "$base/readyz")"
echo "batch body: $(wc -c <"$out/batch.json") bytes"
LABEL="GET /couples" wrk -t1 -c32 -d"${duration}s" -s bench/latency.lua \
    "$base/couples?club_speed_mph=100&xi=1&y_frac=0.5" | tail -2
LABEL="POST /fit (the paper's)" BODY="$out/fit.json" wrk -t1 -c4 -d"${duration}s" \
    --timeout 30s -s bench/latency.lua "$base/fit" | tail -2
LABEL="POST /couples (10,000 swings)" BODY="$out/batch.json" wrk -t1 -c4 -d"${duration}s" \
    --timeout 30s -s bench/latency.lua "$base/couples" | tail -2
echo "server: peak RSS $(awk '/VmHWM/ {printf "%.1f MB", $2 / 1024}' "/proc/$pid/status")"
