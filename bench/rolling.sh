#!/usr/bin/env bash
# A rolling restart under load: two replicas behind a load balancer that behaves like a
# Kubernetes Service, each replaced in turn while wrk drives GET /couples and POST /fit
# through the balancer. Every failed request fails the script.
#
#   bench/rolling.sh                          # 20 s of load, the replicas' default drain delay
#   DRAIN_DELAY_S=0 bench/rolling.sh          # the same without a drain delay: it fails
#   DURATION=30 bench/rolling.sh
#
# Needs HAProxy and wrk (Debian: `apt-get install -y haproxy wrk`). The balancer is HAProxy on
# loopback, set up as a Kubernetes Service acts: it never retries a failed request on another
# replica (`retries 0`, no redispatch), it takes a replica out of its rotation only a moment
# AFTER the replica was told to stop (the endpoint of a terminating pod is removed
# asynchronously, seconds after its SIGTERM), and it puts a replacement in once its /readyz is
# 200. Each replacement is started and ready before the replica it replaces is stopped, as a
# Deployment's rolling update with `maxUnavailable: 0` does. The script plays the endpoint
# controller on HAProxy's admin socket: `set server app/NAME state maint` 1 s after the
# replica's SIGTERM, then `set server app/NAME addr …` (the replacement's port) and
# `state ready`.
#
# Load: GET /couples (the section VII swing) on 16 connections and POST /fit (bench/fit.lua:
# MacKenzie's measurement over 4,000,000 cells, refined; about 0.1 s of work each) on 4
# connections, fewer than the admission gate of one replica holds (2 running + 4 waiting on 2
# cores), so that no fit is shed even while one replica carries everything. A failed request
# is a non-2xx answer or any socket error wrk counts (connect, read, write, timeout); so is a
# replica that does not exit 0.
set -euo pipefail
cd "$(dirname "$0")/.."

. bench/common.sh

duration=${DURATION:-20}
need_tools haproxy wrk curl python3
if [ "$duration" -lt 16 ]; then
    echo "DURATION is at least 16 s: both restarts must fit inside the load" >&2
    exit 2
fi
release_binary
drain_args=()
if [ -n "${DRAIN_DELAY_S:-}" ]; then
    drain_args=(--drain-delay-s "$DRAIN_DELAY_S")
fi

work=$(mktemp -d)
pids=()
cleanup() {
    for pid in "${pids[@]}"; do
        kill -KILL "$pid" || true
    done
    wait || true
    rm -rf "$work"
} 2>/dev/null
trap cleanup EXIT

# The interpreter itself, not a version manager's shim in front of it, which is slow to start.
python=$(python3 -c 'import sys; print(sys.executable)')

# Starts a replica on 127.0.0.1:$2 under the name $1; its pid in $replica_pid.
start_replica() {
    # Only the drain's own lines, not a line per request.
    RUST_LOG=warn,nearimpact::serve=info "$bin" --bind "127.0.0.1:$2" "${drain_args[@]}" \
        >>"$work/$1.log" 2>&1 &
    replica_pid=$!
    pids+=("$replica_pid")
}

port_a=$(free_port)
port_b=$(free_port)
front=$(free_port)
declare -A replica
start_replica a "$port_a"
replica[a]=$replica_pid
start_replica b "$port_b"
replica[b]=$replica_pid
wait_ready "$port_a"
wait_ready "$port_b"

cat >"$work/haproxy.cfg" <<EOF
global
    stats socket $work/admin.sock mode 600 level admin
    nbthread 1
    maxconn 4096
defaults
    mode http
    timeout connect 5s
    timeout client 60s
    timeout server 60s
    # A Kubernetes Service does not retry a request, nor send it to another replica.
    retries 0
    retry-on none
    no option redispatch
frontend front
    bind 127.0.0.1:$front
    default_backend app
backend app
    balance roundrobin
    server a 127.0.0.1:$port_a
    server b 127.0.0.1:$port_b
EOF
haproxy -db -f "$work/haproxy.cfg" >"$work/haproxy.log" 2>&1 &
pids+=("$!")
wait_ready "$front"
base="http://127.0.0.1:$front"

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo "replicas: the release build, ${drain_args[*]:-the default drain delay}, behind HAProxy $(haproxy -v | head -1 | cut -d' ' -f3) with retries 0"
echo "load: ${duration} s of GET /couples (16 connections) and POST /fit (4 connections);"
echo "      replica a replaced at 4 s, replica b 5 s later"
echo

wrk -t1 -c16 -d"${duration}s" --timeout 30s --latency \
    "$base/couples?club_speed_mph=100&xi=1&y_frac=0.5" >"$work/couples" 2>&1 &
couples=$!
pids+=("$couples")
wrk -t1 -c4 -d"${duration}s" --timeout 30s --latency -s bench/fit.lua "$base/fit" \
    >"$work/fit" 2>&1 &
fit=$!
pids+=("$fit")

# Replaces replica $1: its replacement is started and ready first; then the old one gets
# SIGTERM and, 1 s later, the balancer takes it out and puts the replacement in (one line of
# three commands on the admin socket). Signal, wait and commands come from one process, so
# that the second is kept on busy cores, where starting a program can take longer.
declare -A old
replace() {
    local port
    port=$(free_port)
    start_replica "$1" "$port"
    wait_ready "$port"
    old[$1]=${replica[$1]}
    replica[$1]=$replica_pid
    "$python" - "$work/admin.sock" "${old[$1]}" "$1" "$port" <<'EOF'
import os, signal, socket, sys, time
admin, pid, name, port = sys.argv[1:]
os.kill(int(pid), signal.SIGTERM)
signalled = time.monotonic()
print(f"{time.strftime('%T')} replica {name}: SIGTERM to the old one (pid {pid})", flush=True)
time.sleep(1)
s = socket.socket(socket.AF_UNIX)
s.connect(admin)
s.sendall(f"set server app/{name} state maint; set server app/{name} addr 127.0.0.1 port {port}; "
          f"set server app/{name} state ready\n".encode())
answer = b""
while chunk := s.recv(65536):
    answer += chunk
after = time.monotonic() - signalled
# `set server … addr` says what it changed; the other commands say nothing.
errors = [l for l in answer.decode().splitlines() if l.strip() and "changed from" not in l]
if errors:
    sys.exit(f"haproxy: {errors}")
print(f"{time.strftime('%T')} replica {name}: out of rotation {after:.2f} s after its SIGTERM, "
      f"its replacement (port {port}) in")
EOF
}

sleep 4
replace a
sleep 4
replace b

status=0
for name in a b; do
    if wait "${old[$name]}"; then
        echo "replica $name: the old one exited 0"
    else
        echo "replica $name: the old one exited $? — FAILED"
        status=1
    fi
done
wait "$couples" "$fit"
echo

# Each client's count of requests and failures, and two latency percentiles.
failed=0
for client in couples fit; do
    line=$(python3 - "$work/$client" "$client" <<'EOF'
import re, sys
text = open(sys.argv[1]).read()
label = {"couples": "GET /couples", "fit": "POST /fit"}[sys.argv[2]]
found = re.search(r"(\d+) requests in", text)
if not found:
    sys.exit(f"wrk failed:\n{text}")
requests = int(found.group(1))
non_2xx = re.search(r"Non-2xx or 3xx responses: (\d+)", text)
non_2xx = int(non_2xx.group(1)) if non_2xx else 0
socket = re.search(r"Socket errors: connect (\d+), read (\d+), write (\d+), timeout (\d+)", text)
connect, read, write, timeout = (int(g) for g in socket.groups()) if socket else (0, 0, 0, 0)
def percentile(p):
    value, unit = re.search(rf"^\s+{p}%\s+([\d.]+)(us|ms|s)\s*$", text, re.M).groups()
    return float(value) * {"us": 1e-3, "ms": 1.0, "s": 1e3}[unit]
failed = non_2xx + connect + read + write + timeout
print(f"{failed} {label}: {requests} requests, {failed} failed ({non_2xx} not 2xx; socket errors: "
      f"connect {connect}, read {read}, write {write}, timeout {timeout}); "
      f"latency p50 {percentile(50):.2f} ms, p99 {percentile(99):.2f} ms")
EOF
    )
    echo "${line#* }"
    failed=$((failed + ${line%% *}))
done
echo
for name in a b; do
    sed -n "s/^.*INFO nearimpact::serve: /replica $name (old): /p" "$work/$name.log" | head -4
done
grep -hE 'WARN|ERROR' "$work/a.log" "$work/b.log" "$work/haproxy.log" || true
echo
if [ "$failed" -gt 0 ] || [ "$status" -ne 0 ]; then
    echo "FAILED: $failed failed requests during the rolling restart"
    exit 1
fi
echo "passed: 0 failed requests during the rolling restart"
