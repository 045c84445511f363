# Sourced by the scripts in deploy/: a Docker engine for the `docker` command, the machine's
# own if one answers, else one started here for as long as the script runs.
#
#   . deploy/docker-daemon.sh
#   docker_daemon || exit 2     # 1 if no engine can be had, with the reason on stderr
#
# The engine started here is Debian's (`apt-get install -y docker.io`, as root), with its
# state in a folder of its own under $TMPDIR, and set up to leave the machine's network as
# it is: no bridge, no iptables rules, no IP forwarding or masquerading. Containers and
# builds therefore use the host's network (`--network host`); a container's server listens
# on 127.0.0.1 like any other process here. The storage driver is overlay2 where the kernel
# allows it, else vfs (slower, works anywhere).

docker_daemon_pid=
docker_daemon_dir=

# Stops the engine this file started, if any.
docker_daemon_stop() {
    if [ -n "$docker_daemon_pid" ]; then
        kill "$docker_daemon_pid" 2>/dev/null || true
        # dockerd stops its containers first; give it time.
        for _ in $(seq 100); do
            kill -0 "$docker_daemon_pid" 2>/dev/null || break
            sleep 0.2
        done
        docker_daemon_pid=
        # The network namespace it mounts and leaves behind.
        umount "$docker_daemon_dir/exec/netns/default" 2>/dev/null || true
    fi
}

docker_daemon() {
    if docker info >/dev/null 2>&1; then
        return 0
    fi
    if ! command -v dockerd >/dev/null; then
        if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
            echo "installing Debian's Docker engine (docker.io)" >&2
            DEBIAN_FRONTEND=noninteractive apt-get install -y -q docker.io >/dev/null 2>&1 \
                || { apt-get update -q >/dev/null 2>&1 \
                     && DEBIAN_FRONTEND=noninteractive apt-get install -y -q docker.io >/dev/null 2>&1; } \
                || { echo "could not install docker.io" >&2; return 1; }
        else
            echo "no Docker engine runs, and dockerd is not installed (apt-get install -y docker.io)" >&2
            return 1
        fi
    fi
    if [ "$(id -u)" != 0 ]; then
        echo "no Docker engine runs, and starting one needs root" >&2
        return 1
    fi
    # A short path: the socket's must fit in 108 bytes.
    docker_daemon_dir=${DOCKER_DAEMON_DIR:-${TMPDIR:-/tmp}/nearimpact-docker}
    mkdir -p "$docker_daemon_dir"
    export DOCKER_HOST="unix://$docker_daemon_dir/docker.sock"
    if docker info >/dev/null 2>&1; then
        return 0 # one started by an earlier run, still running
    fi
    local driver
    for driver in overlay2 vfs; do
        dockerd --data-root "$docker_daemon_dir/root" --exec-root "$docker_daemon_dir/exec" \
            --pidfile "$docker_daemon_dir/dockerd.pid" --host "$DOCKER_HOST" \
            --storage-driver "$driver" --bridge none --iptables=false --ip6tables=false \
            --ip-forward=false --ip-masq=false \
            >"$docker_daemon_dir/dockerd-$driver.log" 2>&1 &
        docker_daemon_pid=$!
        for _ in $(seq 150); do
            docker info >/dev/null 2>&1 && break
            kill -0 "$docker_daemon_pid" 2>/dev/null || break
            sleep 0.2
        done
        if docker info >/dev/null 2>&1; then
            echo "started dockerd (storage driver $driver), state in $docker_daemon_dir" >&2
            return 0
        fi
        docker_daemon_stop
    done
    echo "dockerd would not start; its last lines:" >&2
    tail -n 5 "$docker_daemon_dir"/dockerd-*.log >&2
    return 1
}
