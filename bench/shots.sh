#!/usr/bin/env bash
# POST /shots over HTTP, one request at a time on loopback: a session of 1,000 shots, as a
# session CSV with a units row and as an array of 1,000 GSPro Open Connect messages, answered
# in JSON with every shot's impact state and sensitivities (target: a median of at most 10 ms).
#
#   bench/shots.sh                    # 3 rounds of 10 s for each body
#   ROUNDS=5 DURATION=20 bench/shots.sh
#
# The sessions are written here: speeds from 70 to 120 mph spread by the golden ratio, shot
# 100 of each without club data (an empty cell, `ContainsClubData: false`), and a heartbeat
# after every 50th message. Each round prints its percentiles and the load average beside
# them: the machine is shared and its speed drifts.
#
# Needs wrk (Debian: `apt-get install -y wrk`).
set -euo pipefail
cd "$(dirname "$0")/.."
. bench/common.sh

duration=${DURATION:-10}
rounds=${ROUNDS:-3}
need_tools wrk curl python3
release_binary
out=$(mktemp -d)
python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
speeds = [70 + 50 * ((i * 0.6180339887498949) % 1) for i in range(1000)]
with open(f"{out}/session.csv", "w") as f:
    f.write("Date,Club,Club Speed,Attack Angle,Ball Speed,Launch Angle,Backspin,Carry Distance\r\n")
    f.write(",,[mph],[deg],[mph],[deg],[rpm],[yds]\r\n")
    for i, v in enumerate(speeds):
        cell = "" if i == 99 else f"{v:.1f}"
        f.write(f"2026-05-02 10:{i // 60 % 60:02d}:{i % 60:02d},Driver,{cell},-1.2,{1.45 * v:.1f},12.1,2650,{2.4 * v:.1f}\r\n")
messages = []
for i, v in enumerate(speeds):
    messages.append({
        "DeviceID": "Bench", "Units": "Yards", "ShotNumber": i + 1, "APIversion": "1",
        "BallData": {"Speed": round(1.45 * v, 1), "SpinAxis": -2.0, "TotalSpin": 2650.0, "HLA": 0.5, "VLA": 12.1},
        "ClubData": {"Speed": 0.0 if i == 99 else round(v, 1), "AngleOfAttack": -1.2, "FaceToTarget": 0.4,
                     "Lie": 0.0, "Loft": 12.9, "Path": 1.1, "SpeedAtImpact": 0.0},
        "ShotDataOptions": {"ContainsBallData": True, "ContainsClubData": i != 99,
                            "LaunchMonitorIsReady": True, "IsHeartBeat": False},
    })
    if i % 50 == 49:
        messages.append({"DeviceID": "Bench", "ShotNumber": i + 1, "APIversion": "1",
                         "ShotDataOptions": {"ContainsBallData": False, "ContainsClubData": False, "IsHeartBeat": True}})
with open(f"{out}/session.json", "w") as f:
    json.dump(messages, f)
PY
port=$(free_port)
"$bin" --bind "127.0.0.1:$port" 2>/dev/null &
pid=$!
cleanup() {
    # Twice: the first SIGTERM begins the drain, the second ends its delay.
    kill $pid 2>/dev/null || true
    sleep 0.2
    kill $pid 2>/dev/null || true
    wait 2>/dev/null || true
    rm -rf "$out"
}
trap cleanup EXIT
wait_ready "$port"
url="http://127.0.0.1:$port/shots?delta_in=3&xi=1.1"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
for kind in csv json; do
    type=$([ "$kind" = csv ] && echo text/csv || echo application/json)
    curl -s -H "content-type: $type" --data-binary @"$out/session.$kind" -o "$out/answer.json" "$url"
    python3 - "$out/answer.json" "$kind" "$(wc -c <"$out/session.$kind")" <<'PY'
import json, sys
answer = json.load(open(sys.argv[1]))
shots = answer["shots"]
answered = sum(1 for s in shots if "impact" in s)
print(f"{sys.argv[2]}: body {sys.argv[3]} bytes, {len(shots)} shots ({answered} answered), {answer['heartbeats']} heartbeats")
assert len(shots) == 1000 and answered == 999, "the session is not answered as written"
PY
done
# The server's CPU time, user and system, in clock ticks (fields 14 and 15 of /proc/PID/stat):
# per request, a figure less at the mercy of the machine's other work than the latency.
cpu_ticks() { awk '{print $14 + $15}' "/proc/$pid/stat"; }
ticks_per_s=$(getconf CLK_TCK)
# One wrk run of `duration` seconds: its two lines, and the server's CPU per request.
measure() {
    local label=$1 body=$2 type=$3 before after requests
    before=$(cpu_ticks)
    LABEL="$label" BODY="$body" CONTENT_TYPE="$type" \
        wrk -t1 -c1 -d"${duration}s" -s bench/latency.lua "$url" | tail -2 | tee "$out/round"
    after=$(cpu_ticks)
    requests=$(sed -n "s|^$label: \([0-9]*\) requests.*|\1|p" "$out/round")
    python3 -c "print('$label: server CPU %.2f ms per request' % (1000 * ($after - $before) / $ticks_per_s / $requests))"
}
for round in $(seq "$rounds"); do
    echo "round $round, load average $(cut -d' ' -f1-3 /proc/loadavg)"
    measure "POST /shots, 1000-shot CSV" "$out/session.csv" text/csv
    measure "POST /shots, 1000 Open Connect messages" "$out/session.json" application/json
done
