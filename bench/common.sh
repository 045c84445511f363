# Sourced by bench/capacity.sh and bench/rolling.sh: the tools they need and the release
# binary they measure.

# Exits 2, saying how to install it, unless every command named is on PATH.
need_tools() {
    local tool
    for tool in "$@"; do
        command -v "$tool" >/dev/null || {
            echo "$tool is not installed (Debian: apt-get install -y $tool)" >&2
            exit 2
        }
    done
}

# Builds the release binary and sets `bin` to its path.
release_binary() {
    cargo build --release --quiet --bin nearimpact
    local target_dir
    target_dir=$(cargo metadata --format-version 1 --no-deps \
        | python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')
    bin="$target_dir/release/nearimpact"
}

# A TCP port free on loopback now.
free_port() {
    python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

# Waits up to 10 s for GET /readyz on 127.0.0.1:$1 to answer 200; fails otherwise.
wait_ready() {
    for _ in $(seq 200); do
        [ "$(curl -s -o /dev/null -w '%{http_code}' "http://127.0.0.1:$1/readyz")" = 200 ] && return 0
        sleep 0.05
    done
    echo "nothing ready on port $1" >&2
    return 1
}
