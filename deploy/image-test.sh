#!/usr/bin/env bash
# Proves the container image: the Dockerfile builds; the image answers GET /healthz and one
# GET /couples with the paper's numbers, passes its own HEALTHCHECK and runs as a non-root
# user; and `docker stop`, with the stop timeout docs/operations.md documents, while more heavy
# requests are in flight than the drain delay can finish, answers every one of them in full
# and exits 0.
#
#   deploy/image-test.sh                   # what the engine's `docker build` does by default
#   DOCKER_BUILDKIT=0 deploy/image-test.sh # the classic builder
#   DOCKER_BUILDKIT=1 deploy/image-test.sh # BuildKit
#   IMAGE=nearimpact:1 deploy/image-test.sh   # an image already built: no build
#   STOP_TIMEOUT=3 deploy/image-test.sh       # docker stop too impatient: fails
#
# Uses the machine's Docker engine, or starts one (deploy/docker-daemon.sh: no bridge, host
# networking only). Where the base images cannot be pulled, builds local stand-ins first
# (deploy/base-images.sh). Exits 2, saying why, where no engine can be had.
set -euo pipefail
cd "$(dirname "$0")/.."
. deploy/docker-daemon.sh

# The documented stop timeout: the drain delay (5 s) and the shutdown grace (30 s), with room.
# (STOP_TIMEOUT=3 shows what a shorter one does: the script fails.)
stop_timeout=${STOP_TIMEOUT:-40}
image=${IMAGE:-nearimpact:image-test}
name=nearimpact-image-test-$$

docker_daemon || { echo "no Docker engine: the image was not tested" >&2; exit 2; }
work=$(mktemp -d)
cleanup() {
    docker rm -f "$name" >/dev/null 2>&1 || true
    if [ -z "${IMAGE:-}" ]; then
        # The image and the build's intermediate layers (its target directory, about 1 GB)
        # are not kept; the base images are, for the next run.
        docker image rm -f "$image" >/dev/null 2>&1 || true
        docker image prune -f >/dev/null 2>&1 || true
        docker builder prune -af >/dev/null 2>&1 || true
    fi
    rm -rf "$work"
    docker_daemon_stop
}
trap cleanup EXIT

# The base images, the build and the image take about 4 GB at their peak; on a disk with
# less room than that and a margin, the build would fail half-way and starve everything else.
root_dir=$(docker info -f '{{.DockerRootDir}}' 2>/dev/null || echo "${TMPDIR:-/tmp}")
free_gb=$(df -P -BG "$root_dir" 2>/dev/null | awk 'NR == 2 {sub("G", "", $4); print $4}')
if [ -n "$free_gb" ] && [ "$free_gb" -lt "${MIN_FREE_GB:-8}" ]; then
    echo "only $free_gb GB free where the Docker engine keeps its data: the image was not tested" >&2
    exit 2
fi

if [ -z "${IMAGE:-}" ]; then
    # Docker Hub's base images, or the local stand-ins of deploy/base-images.sh (which bring
    # their own up to date with Cargo.lock).
    stand_in=$(docker image inspect -f '{{index .Config.Labels "nearimpact.cargo-lock"}}' \
        rust:1-bookworm 2>/dev/null || true)
    if [ -n "$stand_in" ] || ! docker image inspect debian:bookworm-slim >/dev/null 2>&1 \
        || ! docker image inspect rust:1-bookworm >/dev/null 2>&1; then
        if [ -n "$stand_in" ] \
            || ! { timeout 60 docker pull -q rust:1-bookworm \
                   && timeout 60 docker pull -q debian:bookworm-slim; } >/dev/null 2>&1; then
            deploy/base-images.sh
        fi
    fi

    echo "building the image (DOCKER_BUILDKIT=${DOCKER_BUILDKIT:-unset})"
    started=$(date +%s)
    # The engine may have no bridge network; with Docker Hub's Rust image the build fetches
    # its crates over the host's (the stand-in brings its own).
    if ! docker build --network host -t "$image" . >"$work/build.log" 2>&1; then
        tail -n 30 "$work/build.log"
        echo "FAILED: the image does not build"
        exit 1
    fi
    echo "built in $(($(date +%s) - started)) s, $(docker image inspect -f '{{.Size}}' "$image" | awk '{printf "%.0f MB", $1 / 1e6}')"
else
    docker image inspect "$image" >/dev/null || exit 1
    echo "testing $image as it is"
fi

port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
base="http://127.0.0.1:$port"
# A health check every second rather than every 30 s, to see it pass without waiting; room
# at the gate for the fits below.
docker run -d --name "$name" --network host --stop-timeout "$stop_timeout" \
    --health-interval 1s -e NEARIMPACT_BIND="127.0.0.1:$port" -e NEARIMPACT_HEAVY_QUEUE=16 \
    "$image" >/dev/null

fail() {
    echo "FAILED: $*"
    docker logs --tail 20 "$name" 2>&1 || true
    exit 1
}
for _ in $(seq 100); do
    curl -sf "$base/healthz" -o /dev/null && break
    sleep 0.1
done
[ "$(curl -s "$base/healthz")" = '{"status":"ok"}' ] || fail "GET /healthz"
echo "GET /healthz: 200 {\"status\":\"ok\"}"

# The paper's section VII swing: Kα = −43.39 N m (docs/model.md).
k_alpha=$(curl -sf "$base/couples?club_speed_mph=100&xi=1&y_frac=0.5" \
    | python3 -c 'import json, sys; print(json.load(sys.stdin)["k_alpha_n_m"])') || fail "GET /couples"
python3 -c "import sys; sys.exit(abs($k_alpha + 43.39) > 0.01)" || fail "k_alpha_n_m = $k_alpha"
echo "GET /couples (section VII): k_alpha_n_m = $k_alpha"

for _ in $(seq 100); do
    [ "$(docker inspect -f '{{.State.Health.Status}}' "$name")" = healthy ] && break
    sleep 0.1
done
[ "$(docker inspect -f '{{.State.Health.Status}}' "$name")" = healthy ] || fail "HEALTHCHECK"
echo "HEALTHCHECK (nearimpact --healthcheck): healthy"

# The uid of the process itself, as the kernel sees it.
pid=$(docker inspect -f '{{.State.Pid}}' "$name")
uid=$(awk '/^Uid:/ {print $2}' "/proc/$pid/status")
[ "$uid" != 0 ] || fail "the service runs as root"
echo "runs as uid $uid (image user $(docker inspect -f '{{.Config.User}}' "$image"))"

# Under load: more of the largest fits than the drain delay can finish, so that some are
# still computing when the listener closes and the shutdown grace is needed. The gate is
# widened to hold them all (NEARIMPACT_HEAVY_QUEUE), so that none is shed.
places=$(curl -s "$base/readyz" | python3 -c 'import json, sys; r = json.load(sys.stdin); print(r["heavy_running_places"] + r["heavy_queue_places"])')
cat >"$work/fit.json" <<'EOF'
{"measured": {"force_n": 456.0, "moment_of_force_n_m": 55.8, "k_alpha_n_m": -59.1, "club_speed_mph": 116.5},
 "search": {"delta_in": [2.0, 3.0, 4.0, 5.0], "xi": {"min": 0.6, "max": 1.4, "steps": 1000},
            "y_frac": {"min": 0.0, "max": 1.0, "steps": 1000}},
 "include_grid": true}
EOF
clients=()
for i in $(seq "$places"); do
    # curl exits 0 only with the whole body its framing announced.
    (curl -s -o /dev/null -w '%{http_code}\n' -H 'content-type: application/json' \
        -d @"$work/fit.json" "$base/fit" >"$work/fit-$i.status" 2>/dev/null \
        || echo " curl exit $?" >>"$work/fit-$i.status") &
    clients+=($!)
done
for _ in $(seq 600); do
    admitted=$(curl -s "$base/readyz" | python3 -c 'import json, sys; r = json.load(sys.stdin); print(r["heavy_running"] + r["heavy_waiting"])')
    [ "$admitted" = "$places" ] && break
    sleep 0.05
done
[ "$admitted" = "$places" ] || fail "the fits did not all arrive ($admitted of $places)"
started=$(date +%s.%N)
docker stop -t "$stop_timeout" "$name" >/dev/null
stopped=$(python3 -c "import time; print(f'{time.time() - $started:.1f}')")
wait "${clients[@]}" || true
code=$(docker inspect -f '{{.State.ExitCode}}' "$name")
answered=$(cat "$work"/fit-*.status | grep -cx 200 || true)
echo "docker stop -t $stop_timeout with $places fits of 4,000,000 cells (with their error surface, 81 MB each) in flight: stopped in $stopped s, exit code $code, $answered of $places answered 200 in full"
docker logs "$name" 2>&1 | grep -E 'draining|listener is closed|drained|grace period is over' \
    | sed 's/^.*nearimpact::serve: /  log: /'
[ "$code" = 0 ] || fail "exit code $code"
[ "$answered" = "$places" ] || fail "$((places - answered)) answers dropped or not 200"

if command -v docker-compose >/dev/null; then
    docker-compose -f deploy/compose.yaml config -q && echo "deploy/compose.yaml: valid"
fi
echo "passed: the image builds, answers, runs as uid $uid and stops with 0 under load"
