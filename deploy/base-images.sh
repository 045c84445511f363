#!/usr/bin/env bash
# Local stand-ins for the Dockerfile's two base images, for machines that cannot pull from
# Docker Hub, built from Debian's own packages:
#
#   debian:bookworm-slim   a Debian 12 root file system from debootstrap (minbase), without
#                          the package lists, documentation and locales the slim image also
#                          leaves out;
#   rust:1-bookworm        the same with gcc and libc6-dev (what cargo needs to link), plus
#                          this machine's Rust toolchain (`rustc --print sysroot`: its bin/,
#                          lib/ and libexec/ copied into /usr/local, where rustc finds its
#                          libraries relative to itself) and the crates of Cargo.lock (fetched
#                          here with `cargo fetch --locked`, then cargo's registry index and
#                          crate cache copied into the image, which builds offline:
#                          CARGO_NET_OFFLINE=true). rustup cannot download a toolchain here,
#                          and this is the one the project is built and tested with; a
#                          container does not share this machine's way out to crates.io.
#
# Each is imported with `docker import` under the name the Dockerfile uses. An image already
# present is kept, the Rust one only while it holds the crates of the current Cargo.lock (its
# label `nearimpact.cargo-lock` is the lock file's SHA-256); REBUILD=1 builds both again.
#
#   deploy/base-images.sh
#   MIRROR=http://deb.debian.org/debian deploy/base-images.sh
#
# Needs root, debootstrap (apt-get install -y debootstrap) and a Docker engine (started here
# if none runs: deploy/docker-daemon.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
. deploy/docker-daemon.sh

mirror=${MIRROR:-http://deb.debian.org/debian}
suite=bookworm

[ "$(id -u)" = 0 ] || { echo "debootstrap needs root" >&2; exit 2; }
if ! command -v debootstrap >/dev/null; then
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q debootstrap >/dev/null
fi
docker_daemon || exit 2
trap docker_daemon_stop EXIT

lock=$(sha256sum Cargo.lock | cut -d' ' -f1)
have() { [ -z "${REBUILD:-}" ] && docker image inspect "$1" >/dev/null 2>&1; }
have_slim=; have debian:bookworm-slim && have_slim=1
have_rust=
if have rust:1-bookworm \
    && [ "$(docker image inspect -f '{{index .Config.Labels "nearimpact.cargo-lock"}}' rust:1-bookworm)" = "$lock" ]; then
    have_rust=1
fi
if [ -n "$have_slim" ] && [ -n "$have_rust" ]; then
    echo "debian:bookworm-slim and rust:1-bookworm (with the crates of Cargo.lock) are present"
    exit 0
fi

work=$(mktemp -d "${TMPDIR:-/tmp}/base-images.XXXXXX")
trap 'rm -rf "$work"; docker_daemon_stop' EXIT
# Both root file systems share one download of the packages.
cache=${DEBOOTSTRAP_CACHE:-${TMPDIR:-/tmp}/nearimpact-debootstrap-cache}
mkdir -p "$cache"

# A root file system of $suite with the packages $2 (comma-separated) in $1.
bootstrap() {
    debootstrap --variant=minbase --cache-dir="$cache" ${2:+--include="$2"} \
        "$suite" "$1" "$mirror" >"$work/debootstrap.log" 2>&1 \
        || { tail -n 20 "$work/debootstrap.log" >&2; exit 1; }
    # What a container image leaves out.
    rm -rf "$1"/var/lib/apt/lists/* "$1"/var/cache/apt/*.bin "$1"/usr/share/doc/* \
        "$1"/usr/share/man/* "$1"/usr/share/info/* "$1"/usr/share/locale/*
    # Point apt at the mirror in the plain format, as the Docker Hub images do.
    echo "deb $mirror $suite main" >"$1/etc/apt/sources.list"
}

# Imports the root file system $1 as the image $2 with the image settings $3...
import() {
    local root=$1 tag=$2
    shift 2
    local changes=()
    for change in "$@"; do
        changes+=(--change "$change")
    done
    tar -C "$root" --numeric-owner -c . | docker import "${changes[@]}" - "$tag" >/dev/null
    echo "imported $tag ($(docker image inspect -f '{{.Size}}' "$tag" | awk '{printf "%.0f MB", $1 / 1e6}'))"
}

path=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
started=$(date +%s)

if [ -z "$have_slim" ]; then
    bootstrap "$work/slim" ""
    import "$work/slim" debian:bookworm-slim "ENV PATH=$path" 'CMD ["bash"]'
fi

if [ -z "$have_rust" ]; then
    sysroot=$(rustc --print sysroot)
    cargo fetch --locked --quiet
    cargo_home=${CARGO_HOME:-$HOME/.cargo}
    bootstrap "$work/rust" gcc,libc6-dev
    cp -a "$sysroot/bin" "$sysroot/lib" "$sysroot/libexec" "$work/rust/usr/local/"
    mkdir -p "$work/rust/usr/local/cargo/registry"
    cp -a "$cargo_home/registry/index" "$cargo_home/registry/cache" \
        "$work/rust/usr/local/cargo/registry/"
    import "$work/rust" rust:1-bookworm "ENV PATH=/usr/local/cargo/bin:$path" \
        "ENV CARGO_HOME=/usr/local/cargo" "ENV CARGO_NET_OFFLINE=true" \
        "LABEL nearimpact.cargo-lock=$lock" 'CMD ["bash"]'
    docker run --rm --network none rust:1-bookworm cargo --version
fi

echo "base images built in $(($(date +%s) - started)) s"
