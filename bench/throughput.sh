#!/usr/bin/env bash
# GET /couples throughput against a bare axum handler with a fixed body of the same size
# (examples/bare_axum.rs --no-layers), on loopback, each server measured the same way.
#
#   bench/throughput.sh                      # 3 rounds of 5 s runs, wrk -t1 -c32
#   DURATION=10 ROUNDS=5 bench/throughput.sh
#   THREADS=2 CONNECTIONS=64 bench/throughput.sh
#
# Needs wrk (Debian: `apt-get install -y wrk`). Builds both release binaries, starts them on
# free ports, checks that the two bodies have the same size, then in each round runs
# `wrk -t$THREADS -c$CONNECTIONS` against the service and then against the bare handler
# (alone: one server under load at a time), and finally both at once (two wrk in parallel,
# the servers competing for the same cores). For each run it prints the throughput and the
# server's CPU time per request (user + system, from /proc), and the ratio service / bare.
set -euo pipefail
cd "$(dirname "$0")/.."

duration=${DURATION:-5}
rounds=${ROUNDS:-3}
threads=${THREADS:-1}
connections=${CONNECTIONS:-32}
command -v wrk >/dev/null || { echo "wrk is not installed (apt-get install -y wrk)" >&2; exit 2; }

cargo build --release --quiet --bin nearimpact --example bare_axum
target_dir=$(cargo metadata --format-version 1 --no-deps \
    | python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')

query='/couples?club_speed_mph=100&xi=1&y_frac=0.5'
out=$(mktemp -d)
# Two free ports. The servers' logs (a line per request) go to /dev/null, as a collector
# reading them would not slow the server down either.
read -r service_port bare_port <<<"$(python3 -c '
import socket
socks = [socket.socket() for _ in range(2)]
for s in socks: s.bind(("127.0.0.1", 0))
print(*(s.getsockname()[1] for s in socks))')"
"$target_dir/release/nearimpact" --bind "127.0.0.1:$service_port" 2>/dev/null &
service=$!
"$target_dir/release/examples/bare_axum" --bind "127.0.0.1:$bare_port" --no-layers 2>/dev/null &
bare=$!
cleanup() {
    kill "$service" "$bare" 2>/dev/null || true
    wait "$service" "$bare" 2>/dev/null || true
    rm -rf "$out"
}
trap cleanup EXIT
service_url="http://127.0.0.1:$service_port"
bare_url="http://127.0.0.1:$bare_port"
for url in "$service_url" "$bare_url"; do
    for _ in $(seq 100); do
        curl -sf "$url$query" -o /dev/null && break
        sleep 0.1
    done
done
service_bytes=$(curl -s "$service_url$query" | wc -c)
bare_bytes=$(curl -s "$bare_url$query" | wc -c)
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo "bodies: service $service_bytes bytes, bare $bare_bytes bytes; wrk -t$threads -c$connections, ${duration} s runs"
[ "$service_bytes" = "$bare_bytes" ] || { echo "the bodies differ in size" >&2; exit 1; }

cpu_ticks() { awk '{print $14 + $15}' "/proc/$1/stat"; }
ticks_per_s=$(getconf CLK_TCK)

# One wrk run against $2 (pid $1); prints "requests/s cpu-µs-per-request".
run() {
    local before after rate
    before=$(cpu_ticks "$1")
    rate=$(wrk -t"$threads" -c"$connections" -d"${duration}s" "$2$query" | awk '/Requests\/sec/ {print $2}')
    after=$(cpu_ticks "$1")
    python3 -c "r=$rate; print(f'{r:.0f} {($after-$before)/$ticks_per_s*1e6/(r*$duration):.2f}')"
}

for round in $(seq "$rounds"); do
    read -r s s_cpu <<<"$(run "$service" "$service_url")"
    read -r b b_cpu <<<"$(run "$bare" "$bare_url")"
    python3 -c "print(f'alone {$round}: service {$s} req/s ({$s_cpu} µs CPU/req), bare {$b} req/s ({$b_cpu} µs CPU/req), ratio {$s/$b:.1%}')"
done
for round in $(seq "$rounds"); do
    wrk -t"$threads" -c"$connections" -d"${duration}s" "$service_url$query" >"$out/s" &
    w1=$!
    wrk -t"$threads" -c"$connections" -d"${duration}s" "$bare_url$query" >"$out/b" &
    w2=$!
    wait "$w1" "$w2"
    s=$(awk '/Requests\/sec/ {print $2}' "$out/s")
    b=$(awk '/Requests\/sec/ {print $2}' "$out/b")
    python3 -c "print(f'both at once {$round}: service {$s:.0f} req/s, bare {$b:.0f} req/s, ratio {$s/$b:.1%}')"
done
