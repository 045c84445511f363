#!/usr/bin/env python3
"""What the peer C3D readers report for each file: the oracle of the differential tests.

For each C3D file under the given folders and each peer (ezc3d, c3d) that reads it with a
nonempty answer, writes `<out>/<n>-<peer>.json`: the labels of the stored points (`null` for a
file without `POINT:LABELS`), the rate, the frame count, the first frame, and every point as
`[x, y, z]` or `null` where the peer reports it invalid (a negative residual). `<out>/index.json`
lists the files, each with its dumps by peer and each failing peer's error. Both peers are
dumped: where they disagree (an analog block one of them does not skip), the reader must agree
with one of them, and the table says which.

Usage: dump.py OUT_DIR FOLDER...
"""

import json
import math
import os
import sys
import warnings


def strings(value):
    return [str(v).rstrip(" \0") for v in value]


def with_ezc3d(path):
    import ezc3d

    c = ezc3d.c3d(path)
    point = c["parameters"]["POINT"]
    labels = strings(point["LABELS"]["value"])
    n = 2
    while "LABELS%d" % n in point:
        labels += strings(point["LABELS%d" % n]["value"])
        n += 1
    data = c["data"]["points"]
    residuals = c["data"]["meta_points"]["residuals"]
    _, used, frames = data.shape
    if used == 0 or frames == 0:
        raise ValueError("reads %d points x %d frames" % (used, frames))
    points = []
    for m in range(used):
        track = []
        for f in range(frames):
            xyz = [float(data[a, m, f]) for a in range(3)]
            valid = residuals[0, m, f] >= 0 and all(math.isfinite(v) for v in xyz)
            track.append(xyz if valid else None)
        points.append(track)
    header = c["header"]["points"]
    system = []
    for name in ("COMPANY", "SOFTWARE"):
        try:
            system += strings(c["parameters"]["MANUFACTURER"][name]["value"])[:1]
        except (KeyError, IndexError):
            pass
    return {
        "system": " ".join(s for s in system if s),
        "labels": labels[:used],
        "rate_hz": float(header["frame_rate"]),
        "frames": frames,
        "first_frame": int(header["first_frame"]) + 1,
        "points": points,
    }


def with_c3d(path):
    import c3d

    with open(path, "rb") as handle:
        reader = c3d.Reader(handle)
        try:
            labels = [l.rstrip(" \0") for l in reader.point_labels]
        except AttributeError:  # a file without POINT:LABELS
            labels = None
        points = None
        frames = 0
        for _, frame_points, _ in reader.read_frames():
            if points is None:
                points = [[] for _ in range(len(frame_points))]
            for m, row in enumerate(frame_points):
                xyz = [float(v) for v in row[:3]]
                points[m].append(xyz if row[3] >= 0 else None)
            frames += 1
        used = len(points or [])
        system = []
        for name in ("COMPANY", "SOFTWARE"):
            try:
                system.append(reader.get_string("MANUFACTURER:" + name).strip(" \0"))
            except Exception:  # absent: the file names no system
                pass
        return {
            "system": " ".join(s for s in system if s),
            "labels": None if labels is None else labels[:used],
            "rate_hz": float(reader.point_rate),
            "frames": frames,
            "first_frame": int(reader.first_frame),
            "points": points or [],
        }


def main():
    out, folders = sys.argv[1], sys.argv[2:]
    os.makedirs(out, exist_ok=True)
    files = []
    for folder in folders:
        for root, _, names in os.walk(folder):
            files += [os.path.join(root, n) for n in names if n.lower().endswith(".c3d")]
    files.sort()
    index = []
    warnings.simplefilter("ignore")
    for i, path in enumerate(files):
        entry = {"file": path, "dumps": {}, "errors": {}}
        for peer, read in (("ezc3d", with_ezc3d), ("c3d", with_c3d)):
            try:
                answer = read(path)
            except Exception as err:  # every failure of a peer is an answer to record
                entry["errors"][peer] = ("%s: %s" % (type(err).__name__, err))[:200]
                continue
            answer["peer"] = peer
            name = "%d-%s.json" % (i, peer)
            with open(os.path.join(out, name), "w") as handle:
                json.dump(answer, handle)
            entry["dumps"][peer] = name
        index.append(entry)
    with open(os.path.join(out, "index.json"), "w") as handle:
        json.dump(index, handle, indent=1)


if __name__ == "__main__":
    main()
