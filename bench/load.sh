#!/usr/bin/env bash
# Load test on loopback: sustained GET /couples with heavy POST /fit calls at the same time,
# and GET /healthz latency under that load.
#
#   bench/load.sh                 # 20 s of load
#   DURATION=40 bench/load.sh     # longer (at most 55 s, so that the whole run stays under 60 s)
#
# Needs wrk (Debian: `apt-get install -y wrk`). Builds the release binary first (not counted in
# the time bound: it is cached after the first run), starts it on a free port, runs three wrk
# clients at once, prints what each saw and the server's peak resident memory, then stops the
# server. The fit client opens more connections than the admission gate has places (running +
# waiting), so some fits are shed with 503 on purpose; every other non-200 is an error.
#
# Targets: no errors other than 503 sheds, /healthz p95 <= 250 ms, peak RSS <= 512 MB.
set -euo pipefail
cd "$(dirname "$0")/.."

duration=${DURATION:-20}
if [ "$duration" -gt 55 ]; then
    echo "DURATION is at most 55 s" >&2
    exit 2
fi
command -v wrk >/dev/null || { echo "wrk is not installed (apt-get install -y wrk)" >&2; exit 2; }

cargo build --release --quiet --bin nearimpact
target_dir=$(cargo metadata --format-version 1 --no-deps \
    | python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')

log=$(mktemp)
out=$(mktemp -d)
"$target_dir/release/nearimpact" --bind 127.0.0.1:0 >"$log" 2>&1 &
pid=$!
cleanup() {
    kill "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
    rm -rf "$log" "$out"
}
trap cleanup EXIT

addr=
for _ in $(seq 1 100); do
    addr=$(sed -n 's/.*listening on http:\/\/\([0-9.:]*\).*/\1/p' "$log" | head -n 1)
    [ -n "$addr" ] && break
    sleep 0.1
done
[ -n "$addr" ] || { echo "the server did not start:"; cat "$log"; exit 1; }
base="http://$addr"
ready=$(curl -s "$base/readyz")

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo "server: $base, gate $ready"
echo "load: ${duration} s of GET /couples (16 connections), POST /fit (8 connections),"
echo "      GET /healthz (1 connection), all at once"
echo

LABEL="GET /couples" wrk -t1 -c16 -d"${duration}s" --timeout 10s -s bench/latency.lua \
    "$base/couples?club_speed_mph=100&xi=1&y_frac=0.5" >"$out/couples" 2>&1 &
couples=$!
wrk -t1 -c8 -d"${duration}s" --timeout 30s -s bench/fit.lua "$base/fit" >"$out/fit" 2>&1 &
fit=$!
# Started a moment later, so that it measures /healthz with the other two at full load.
sleep 1
LABEL="GET /healthz" wrk -t1 -c1 -d"$((duration - 2))s" --timeout 10s -s bench/latency.lua \
    "$base/healthz" >"$out/healthz" 2>&1 &
healthz=$!
wait "$couples" "$fit" "$healthz"

for client in couples fit healthz; do
    grep -E '^(GET|fit)' "$out/$client" || { echo "wrk failed:"; cat "$out/$client"; exit 1; }
done
echo
metrics=$(curl -s "$base/metrics")
echo "server: $(echo "$metrics" | grep '^nearimpact_requests_shed_total') (503s sent by the gate)"
echo "server: $(echo "$metrics" | grep '^nearimpact_fit_cells_evaluated_total')"
errors=$(echo "$metrics" | awk '/^nearimpact_http_requests_total/ && !/status="(200|503)"/ && !/route="\/metrics"/ {n += $2} END {print n + 0}')
echo "server: $errors answers other than 200 and 503"
echo "server: peak RSS $(awk '/VmHWM/ {printf "%.1f MB", $2 / 1024}' "/proc/$pid/status")"
