#!/usr/bin/env bash
# Latency of the heavy endpoints, one request at a time on loopback: POST /fit with
# MacKenzie's measurement and the default search (refined), POST /simulate with the section VII
# swing and the default window.
#
#   bench/heavy.sh               # 10 s each
#   DURATION=20 bench/heavy.sh
#
# Needs wrk (Debian: `apt-get install -y wrk`).
set -euo pipefail
cd "$(dirname "$0")/.."

duration=${DURATION:-10}
command -v wrk >/dev/null || { echo "wrk is not installed (apt-get install -y wrk)" >&2; exit 2; }

cargo build --release --quiet --bin nearimpact
target_dir=$(cargo metadata --format-version 1 --no-deps \
    | python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
"$target_dir/release/nearimpact" --bind "127.0.0.1:$port" 2>/dev/null &
pid=$!
out=$(mktemp -d)
cleanup() {
    kill "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
    rm -rf "$out"
}
trap cleanup EXIT
base="http://127.0.0.1:$port"
for _ in $(seq 100); do
    curl -sf "$base/healthz" -o /dev/null && break
    sleep 0.1
done

echo '{"measured": {"force_n": 456, "moment_of_force_n_m": 55.8, "k_alpha_n_m": -59.1, "club_speed_mph": 116.5}}' >"$out/fit.json"
echo '{"swing": {"club_speed_mph": 100, "delta_m": 0.0784, "xi": 1.0, "y_frac": 0.5}}' >"$out/simulate.json"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
LABEL="POST /fit" BODY="$out/fit.json" wrk -t1 -c1 -d"${duration}s" -s bench/latency.lua "$base/fit" | tail -2
LABEL="POST /simulate" BODY="$out/simulate.json" wrk -t1 -c1 -d"${duration}s" -s bench/latency.lua "$base/simulate" | tail -2
