#!/usr/bin/env python3
"""Writes the first inputs of the `json` and `multipart` targets from the documented requests
and the example files: `corpus/json/` and `corpus/multipart/` (see the targets for the layout)."""

import pathlib

here = pathlib.Path(__file__).resolve().parent
examples = here.parent / "examples"

# Route numbers as the `json` target's ROUTES lists them; the high nibble picks `Accept`.
JSON, CSV = 0x00, 0x10
requests = [
    (0, JSON, "club_speed_mph=100&xi=1&y_frac=0.5&sensitivity=true", ""),
    (0, CSV, "club_speed_mph=100&delta_in=3&y_in=6", ""),
    (1, JSON, "", '{"swing": {"club_speed_mph": 100, "delta_in": 3, "xi": 1.1, "y_in": 6}}'),
    (1, CSV, "sensitivity=true", '{"model": {"club_length_m": 1.092}, "swings": [{"club_speed_mph": 100, "y_frac": 0.5}, {"club_speed_mph": 100, "y_frac": 1.5}]}'),
    (1, JSON, "", '{"model": {"club_mass_kg": 0}, "swing": {"club_speed_mph": "100", "xi": -1, "y_m": 0.1, "y_frac": 2}}'),
    (2, JSON, "", '{"swing": {"club_speed_mph": 100}, "xi": [0.8, 1.0], "y_frac": {"min": 0, "max": 1, "steps": 3}}'),
    (3, JSON, "", '{"swing": {"club_speed_mph": 100}, "t_start_s": -0.002, "t_end_s": 0.002, "sample_interval_s": 0.001}'),
    (3, CSV, "", '{"swing": {"club_speed_mph": 100, "xi": 1.0, "y_frac": 0.5}}'),
    (4, JSON, "", '{"measured": {"force_n": 456, "moment_of_force_n_m": 55.8, "k_alpha_n_m": -59.1, "club_speed_mph": 116.5}}'),
    (5, JSON, "delta_in=3&xi=1.1", (examples / "shots/open-connect-session.json").read_text()),
    (6, CSV, "delta_in=3&xi=1.1", (examples / "shots/session-mph.csv").read_text()),
    (6, JSON, "speed_unit=kmh", (examples / "shots/session-kmh.csv").read_text()),
    (6, JSON, "", (examples / "shots/session-named-units.csv").read_text()),
    (7, JSON, "", (examples / "recordings/swing.json").read_text()),
    (8, JSON, "points=true", (examples / "recordings/swing.csv").read_text()),
    (9, JSON, "", ""),
]
out = here / "corpus/json"
out.mkdir(parents=True, exist_ok=True)
for i, (route, accept, query, body) in enumerate(requests):
    (out / f"seed-{i:02}").write_bytes(bytes([route | accept]) + query.encode() + b"\0" + body.encode())


def form(parts):
    """A multipart/form-data body with boundary `B`."""
    body = b""
    for name, filename, content in parts:
        disposition = f'form-data; name="{name}"' + (f'; filename="{filename}"' if filename else "")
        body += b"--B\r\nContent-Disposition: " + disposition.encode() + b"\r\n\r\n" + content + b"\r\n"
    return body + b"--B--\r\n"


c3d = (examples / "recordings/swing.c3d").read_bytes()
csv = (examples / "recordings/swing.csv").read_bytes()
markers = b'{"hands": ["LGRIP", "RGRIP"], "head": ["HEAD"], "hub": ["STRN"]}'
forms = [
    (0, [("file", "swing.c3d", c3d)]),
    (0, [("file", "swing.c3d", c3d), ("request", None, b'{"markers": ' + markers + b', "residuals": "ignore", "club": {"rigid": true}}')]),
    (0, [("file", "swing.csv", csv), ("request", None, b'{"frame_rate_hz": 1000, "filter": {"cutoff_hz": 60}}')]),
    (3, [("file", "swing.c3d", c3d), ("request", None, b'{"residuals": "ignore", "units": "mm"}')]),
    (1, [("file", "swing.csv", csv)]),
]
out = here / "corpus/multipart"
out.mkdir(parents=True, exist_ok=True)
for i, (route, parts) in enumerate(forms):
    (out / f"seed-{i:02}").write_bytes(bytes([route]) + form(parts))
