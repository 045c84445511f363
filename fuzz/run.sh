#!/usr/bin/env bash
# Runs each fuzz target for SECONDS (default 30), seeded from the C3D samples and fixtures (and
# the shared corpus's smaller files, where ../shared is there) and the example recordings;
# prints each target's executions, peak memory and slowest input. A crash, an input slower
# than FUZZ_TIMEOUT_S (default 10; the campaign uses 1) or memory beyond 2 GB leaves its input
# in fuzz/artifacts/<target>/ and fails the script: keep it under fuzz/regressions/<target>/
# once fixed. TARGETS= runs some of them (default: all).
#
#   fuzz/run.sh 30                                 # CI
#   TARGETS=c3d FUZZ_TIMEOUT_S=1 fuzz/run.sh 1800  # the campaign, one target
set -euo pipefail
cd "$(dirname "$0")"
seconds="${1:-30}"

seed() {
    local target="$1"
    shift
    mkdir -p "corpus/$target"
    for file in "$@"; do
        [ -f "$file" ] && cp -n "$file" "corpus/$target/" 2>/dev/null || true
    done
}
seed c3d ../examples/recordings/swing.c3d ../tests/fixtures/c3d/*.c3d regressions/c3d/*
if [ -d ../../shared/fixtures/c3d ]; then
    # The real files under 64 kB: the fuzzer mutates small inputs fastest.
    while IFS= read -r file; do seed c3d "$file"; done \
        < <(find ../../shared/fixtures/c3d -iname '*.c3d' -size -64k)
fi
seed csv ../examples/recordings/swing.csv
python3 seed_requests.py

status=0
for target in ${TARGETS:-c3d csv json multipart}; do
    log="$(mktemp)"
    # The request targets need the service built in; the readers' do not.
    features=()
    case "$target" in json | multipart) features=(--features service) ;; esac
    if cargo +nightly fuzz run "${features[@]}" "$target" "corpus/$target" -- \
        -max_total_time="$seconds" -max_len=65536 -rss_limit_mb=2048 -timeout="${FUZZ_TIMEOUT_S:-10}" \
        -print_final_stats=1 >"$log" 2>&1; then
        verdict="no findings"
    else
        verdict="FINDING (see fuzz/artifacts/$target/)"
        status=1
    fi
    runs="$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo '?')"
    stat() { grep -o "stat::$1: *[0-9.]*" "$log" | grep -o '[0-9.]*$' || echo '?'; }
    echo "$target: $runs executions in $seconds s, peak RSS $(stat peak_rss_mb) MB," \
        "slowest input $(stat slowest_unit_time_sec) s, $verdict"
    [ "$status" -eq 0 ] || tail -40 "$log"
    rm -f "$log"
done
exit "$status"
