#!/usr/bin/env python3
"""Writes swing.c3d from swing.json (made by `cargo run --example make_recordings`) with the
`c3d` package from PyPI, the way a motion-capture system would record the swing: markers
LGRIP and RGRIP on the shaft 20 mm either side of the grip point (their mean is the grip),
HEAD at the middle of the face, STRN on the sternum (the hub); floating-point points in mm,
at 1000 Hz; an EVENT "Impact" at the last frame.

    python3 -m pip install 'c3d==0.6.0' numpy
    python3 examples/recordings/swing_to_c3d.py
"""

import io
import json
import os
import warnings

import c3d
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
GRIP_OFFSET_MM = 20.0
RATE_HZ = 1000.0
SCALE = -0.01  # floating-point points; residuals in units of 0.01 mm
RESIDUAL_MM = 0.5
CAMERAS = 0b0011111

warnings.filterwarnings("ignore", "No analog data found in file")


def main():
    with open(os.path.join(HERE, "swing.json")) as handle:
        motion = json.load(handle)["motion"]
    t_s = np.array(motion["t_s"])
    hands = np.array(motion["hands_m"]) * 1000.0
    head = np.array(motion["head_m"]) * 1000.0
    hub = np.array(motion["hub_m"]) * 1000.0
    assert np.allclose(np.diff(t_s), 1.0 / RATE_HZ)

    writer = c3d.Writer(point_rate=RATE_HZ, point_scale=SCALE, point_units="mm  ")
    writer.set_point_labels(["LGRIP", "RGRIP", "HEAD", "STRN"])
    for i in range(len(t_s)):
        shaft = (head[i] - hands[i]) / np.linalg.norm(head[i] - hands[i])
        markers = [hands[i] - GRIP_OFFSET_MM * shaft, hands[i] + GRIP_OFFSET_MM * shaft,
                   head[i], hub[i]]
        points = np.array([[*m, RESIDUAL_MM, CAMERAS] for m in markers], dtype=np.float64)
        writer.add_frames((points, np.zeros((0, 1))))
    events = writer.add_group(writer.numeric_key_next, "EVENT", "Events")
    events.add("USED", "Number of events", 2, "<h", 1)
    # Times count from frame 1 (0.0 s): minutes, then seconds.
    events.add("TIMES", "Event times", 4, None,
               np.array([0.0, t_s[-1]], dtype=np.float32).tobytes(), 2, 1)
    events.add_str("LABELS", "Event labels", "Impact", 6, 1)
    events.add_str("CONTEXTS", "Event contexts", "General", 7, 1)

    buffer = io.BytesIO()
    writer.write(buffer)
    with open(os.path.join(HERE, "swing.c3d"), "wb") as handle:
        handle.write(buffer.getvalue())

    # Read back with the package's reader: the grip is the mean of its two markers.
    reader = c3d.Reader(io.BytesIO(buffer.getvalue()))
    for i, (_, points, _) in enumerate(reader.read_frames()):
        assert (points[:, 3] >= 0).all()
        assert np.allclose((points[0, :3] + points[1, :3]) / 2, hands[i], atol=1e-3)
        assert np.allclose(points[2, :3], head[i], atol=1e-3)
    print("wrote", os.path.join(HERE, "swing.c3d"), "with", len(t_s), "frames")


if __name__ == "__main__":
    main()
