"""The documented examples of every endpoint, through a client generated from the document.

Generate the client (not committed) and run this against a server:

    python3 -m openapi_python_client generate --path openapi/openapi.json \
        --output-path /tmp/clients/nearimpact_client --meta none
    PYTHONPATH=/tmp/clients python3 examples/clients/python/examples.py http://127.0.0.1:8080

Each answer is checked against the paper (Grober 2020, as restated in docs/model.md) or an
identity that must hold, not against the service's own output; the script exits non-zero on
the first mismatch.
"""

import json
import math
import pathlib
import sys

from nearimpact_client import Client
from nearimpact_client.api.couples import get_couples, post_couples, sweep_couples
from nearimpact_client.api.fit import fit
from nearimpact_client.api.inverse import inverse
from nearimpact_client.api.model import model
from nearimpact_client.api.service import healthz, metrics, openapi, readyz
from nearimpact_client.api.shots import shots
from nearimpact_client.api.simulate import simulate
from nearimpact_client.models import (
    BatchError,
    BatchSwing,
    CouplesBatch,
    CouplesRequest,
    FitRequest,
    FitSearchSpec,
    FractionRange,
    ImpactAnswer,
    ImpactState,
    InverseRequest,
    InverseResponse,
    MeasuredSpec,
    ModelSpec,
    ShotsQuery,
    SimulateRequest,
    StateWithSensitivity,
    SweepRequest,
    SweepSwingSpec,
    SwingSpec,
    XiRange,
)

# docs/model.md, section VII: Kα for 100 mph, ξ = 1, y = y_max / 2, δ = 0.0784 m.
PAPER_K_ALPHA_N_M = -43.39
# docs/model.md: y_max = sqrt(2 R1 δ − δ²) for the default model.
PAPER_Y_MAX_M = 0.33721
# docs/model.md §8: the section VII swing's force and moment at impact.
PAPER_FORCE_N = 271.24
PAPER_MOMENT_N_M = 52.92
# The project's example recording: that swing at 1000 Hz for the 40 ms up to impact.
RECORDING = pathlib.Path(__file__).resolve().parents[2] / "recordings" / "swing.json"
# The project's launch-monitor sessions: Open Connect messages and a session CSV.
SHOTS = pathlib.Path(__file__).resolve().parents[2] / "shots"
# Fig. 15's printed errors for δ = 2, 3, 4, 5 in.
PAPER_FIT_ERRORS = [0.039, 0.054, 0.050, 0.034]
MPH = 0.44704


def check(condition, what):
    if not condition:
        sys.exit(f"FAILED: {what}")
    print(f"ok: {what}")


def close(value, expected, tolerance):
    return abs(value - expected) <= tolerance


def main(base_url):
    client = Client(base_url=base_url, raise_on_unexpected_status=True)

    health = healthz.sync(client=client)
    check(health.status == "ok", "GET /healthz is ok")
    ready = readyz.sync(client=client)
    check(ready.status == "ready", f"GET /readyz is ready ({ready.heavy_running_places} places)")

    defaults = model.sync(client=client)
    # A = I1 + M2 R1², B = I2,cm + M2 ⟨R2⟩², C = M2 R1 ⟨R2⟩ (model.md, derived constants).
    a = defaults.arm_inertia_kg_m2 + defaults.club_mass_kg * defaults.arm_length_m**2
    b = defaults.club_inertia_cm_kg_m2 + defaults.club_mass_kg * defaults.club_cm_distance_m**2
    c = defaults.club_mass_kg * defaults.arm_length_m * defaults.club_cm_distance_m
    check(defaults.club_length_m == 1.092, "GET /model: the Appendix A club, 1.092 m")
    check(
        close(defaults.a_kg_m2, a, 1e-12) and close(defaults.b_kg_m2, b, 1e-12)
        and close(defaults.c_kg_m2, c, 1e-12),
        f"GET /model: A, B, C = {a:.5f}, {b:.5f}, {c:.5f} kg m²",
    )

    state = get_couples.sync(client=client, swing=SwingSpec(club_speed_mph=100, xi=1, y_frac=0.5))
    check(isinstance(state, ImpactAnswer), "GET /couples answers an impact state")
    check(not state.warnings, "GET /couples: the paper's swing is within golf's ranges, no warning")
    fast = get_couples.sync(client=client, swing=SwingSpec(club_speed_mph=1000))
    check(
        isinstance(fast, ImpactAnswer) and [w.field for w in fast.warnings] == ["club_speed_mph"],
        "GET /couples: 1000 mph is answered, with a warning naming club_speed_mph",
    )
    check(close(state.club_speed_m_s, 100 * MPH, 1e-12), "GET /couples: 100 mph is 44.704 m/s")
    check(close(state.y_max_m, PAPER_Y_MAX_M, 1e-5), f"GET /couples: y_max = {state.y_max_m:.5f} m")
    check(
        close(state.k_alpha_n_m, PAPER_K_ALPHA_N_M, 0.005),
        f"GET /couples: Kα = {state.k_alpha_n_m:.2f} N m at 100 mph, ξ = 1, y_frac = 0.5",
    )
    check(
        close(state.club_torque_n_m, state.moment_of_force_n_m + state.k_alpha_n_m, 1e-9),
        "GET /couples: Tα = Mα + Kα",
    )

    one = post_couples.sync(
        client=client,
        body=CouplesRequest(swing=SwingSpec(club_speed_mph=100, delta_in=3, xi=1.1, y_in=6)),
    )
    check(isinstance(one, ImpactAnswer), "POST /couples with `swing` answers an impact state")
    check(
        close(one.delta_m, 3 * 0.0254, 1e-15) and close(one.y_m, 6 * 0.0254, 1e-15),
        "POST /couples: δ = 3 in and y = 6 in converted to metres",
    )
    check(close(one.radius_of_curvature_m, 1.1 * one.hub_to_line_m, 1e-12), "POST /couples: R_c = ξ x_L")

    batch = post_couples.sync(
        client=client,
        body=CouplesRequest(
            model=ModelSpec(club_length_m=1.092),
            swings=[BatchSwing(club_speed_mph=100, y_frac=0.5), BatchSwing(club_speed_mph=100, y_frac=1.5)],
        ),
    )
    check(isinstance(batch, CouplesBatch) and len(batch.results) == 2, "POST /couples with `swings`: two entries")
    first, second = batch.results
    check(
        isinstance(first, StateWithSensitivity) and close(first.k_alpha_n_m, PAPER_K_ALPHA_N_M, 0.005),
        "POST /couples batch: the first swing is the paper's case",
    )
    check(
        isinstance(second, BatchError) and second.error.field == "swings[1].y_frac",
        f"POST /couples batch: the second swing's error names {second.error.field}",
    )

    sweep = sweep_couples.sync(
        client=client,
        body=SweepRequest(
            swing=SweepSwingSpec(club_speed_mph=100),
            xi=[0.8, 1.0],
            y_frac=FractionRange(min_=0, max_=1, steps=3),
        ),
    )
    check(len(sweep.rows) == 6 and not sweep.skipped, "POST /couples/sweep: 2 ξ × 3 points")
    middle = sweep.rows[4]
    check(
        middle.xi == 1 and middle.y_frac == 0.5 and close(middle.k_alpha_n_m, PAPER_K_ALPHA_N_M, 0.005),
        "POST /couples/sweep: ξ = 1, y_frac = 0.5 is the paper's case",
    )

    motion = simulate.sync(
        client=client,
        body=SimulateRequest(
            swing=SwingSpec(club_speed_mph=100), t_start_s=-0.002, t_end_s=0.002, sample_interval_s=0.001
        ),
    )
    times = [s.t_s for s in motion.samples]
    check(times == [-0.002, -0.001, 0.0, 0.001, 0.002], "POST /simulate: five samples, one at impact")
    at_impact = motion.samples[2]
    check(
        close(at_impact.force_n, motion.impact.force_n, 1e-6 * motion.impact.force_n)
        and close(at_impact.head_offset_m, 0.0, 1e-12),
        "POST /simulate: the sample at t = 0 is the impact state, on the line",
    )
    check(
        close(at_impact.inv_k_alpha_n_m, motion.k_alpha_n_m, 0.01 * abs(motion.k_alpha_n_m)),
        f"POST /simulate: inverse dynamics recover Kα = {at_impact.inv_k_alpha_n_m:.2f} N m within 1 %",
    )

    # MacKenzie's golfer, as the paper fits it (Fig. 15), over the default box.
    best = fit.sync(
        client=client,
        body=FitRequest(
            measured=MeasuredSpec(force_n=456, moment_of_force_n_m=55.8, k_alpha_n_m=-59.1, club_speed_mph=116.5)
        ),
    )
    errors = [f.error for f in best.per_delta]
    check(len(errors) == 4, "POST /fit: one fit per δ panel")
    check(
        all(e <= paper + 0.0005 for e, paper in zip(errors, PAPER_FIT_ERRORS)),
        "POST /fit: each panel matches or beats the paper's " + ", ".join(f"{e:.2%}" for e in errors),
    )
    check(
        all(math.isclose(f.error, math.sqrt((f.force_error**2 + f.moment_ratio_error**2 + f.couple_error**2) / 3))
            for f in best.per_delta),
        "POST /fit: E is the root-mean-square of the three fractional errors",
    )

    # A recording of the section VII swing: inverse dynamics give back the model's values
    # (model.md §8), within 0.5 %.
    recorded = inverse.sync(
        client=client, body=InverseRequest.from_dict(json.loads(RECORDING.read_text()))
    )
    check(isinstance(recorded, InverseResponse) and len(recorded.frames) == 41, "POST /inverse: 41 frames")
    at = recorded.impact
    check(
        close(at.force_n, PAPER_FORCE_N, 0.005 * PAPER_FORCE_N)
        and close(at.moment_of_force_n_m, PAPER_MOMENT_N_M, 0.005 * PAPER_MOMENT_N_M)
        and close(at.k_alpha_n_m, PAPER_K_ALPHA_N_M, 0.005 * abs(PAPER_K_ALPHA_N_M)),
        f"POST /inverse: F = {at.force_n:.2f} N, Mα = {at.moment_of_force_n_m:.2f} N m, "
        f"Kα = {at.k_alpha_n_m:.2f} N m at impact, the model's",
    )
    check(
        close(at.club_torque_n_m, at.moment_of_force_n_m + at.k_alpha_n_m, 1e-9),
        "POST /inverse: Tα = Mα + Kα at impact",
    )
    # With a hub the values at impact are the pendulum fit's, and the answer says so.
    check(
        recorded.provenance.estimator == "pendulum_fit"
        and recorded.impact.basis == "model_based"
        and "pendulum" in recorded.provenance.model_based
        and "frames" in recorded.provenance.model_free
        and close(recorded.pendulum.k_alpha_n_m, at.k_alpha_n_m, 1e-9 * abs(at.k_alpha_n_m)),
        "POST /inverse: the values at impact by the pendulum fit, model-based",
    )
    found = recorded.identified
    check(
        close(found.xi, 1.0, 0.005) and close(found.y_frac, 0.5, 0.0025),
        f"POST /inverse: the swing identified as ξ = {found.xi:.4f}, y_frac = {found.y_frac:.4f}",
    )
    # The values at impact are /fit's measurement as they are.
    refit = fit.sync(
        client=client,
        body=FitRequest(
            measured=MeasuredSpec.from_dict(at.to_dict()),
            search=FitSearchSpec(
                delta_m=[found.delta_m],
                xi=XiRange(min_=0.9, max_=1.1, steps=21),
                y_frac=FractionRange(min_=0.4, max_=0.6, steps=21),
            ),
        ),
    )
    check(
        close(refit.best.xi, 1.0, 0.01) and close(refit.best.y_frac, 0.5, 0.01),
        f"POST /fit of POST /inverse's impact: ξ = {refit.best.xi:.3f}, y_frac = {refit.best.y_frac:.3f}",
    )

    # A launch monitor's Open Connect stream: a shot, a heartbeat, a shot without club data
    # (padded with zeros) and a shot. At the paper's geometry Kα scales with v² (model.md §2–4):
    # Kα = −43.39 N m × (v / 100 mph)².
    messages = json.loads((SHOTS / "open-connect-session.json").read_text())
    session = shots.sync(
        client=client, body=messages, geometry=ShotsQuery()
    )
    check(
        session.heartbeats == 1 and [s.shot for s in session.shots] == [1, 2, 3],
        "POST /shots: three shots answered, the heartbeat counted",
    )
    first, padded, third = session.shots
    check(
        padded.error.field == "ShotDataOptions.ContainsClubData" and not padded.impact,
        "POST /shots: the shot without club data is an error, not a 0 mph shot",
    )
    for shot in (first, third):
        mph = shot.club_speed_m_s / MPH
        check(
            close(shot.impact.k_alpha_n_m, PAPER_K_ALPHA_N_M * (mph / 100) ** 2, 0.005 * (mph / 100) ** 2)
            and close(
                shot.sensitivity.k_alpha_n_m.club_speed_m_s,
                2 * shot.impact.k_alpha_n_m / shot.club_speed_m_s,
                1e-9 * abs(shot.impact.k_alpha_n_m),
            ),
            f"POST /shots: shot {shot.shot} at {mph:.1f} mph, Kα = {shot.impact.k_alpha_n_m:.2f} N m, "
            "∂Kα/∂v = 2 Kα / v",
        )
    # A session CSV with a units row: the generated client sends JSON only, so through its
    # HTTP client, and the answer read by its model.
    answer = client.get_httpx_client().post(
        "/shots",
        params={"delta_in": 3, "xi": 1.1},
        content=(SHOTS / "session-mph.csv").read_bytes(),
        headers={"content-type": "text/csv"},
    )
    rows = answer.json()["shots"]
    check(
        answer.status_code == 200 and len(rows) == 4 and rows[2]["error"]["field"] == "Club Speed"
        and all(r["impact"]["delta_m"] == 3 * 0.0254 for r in rows if "impact" in r),
        "POST /shots: a session CSV in mph, its empty speed an error, δ = 3 in from the query",
    )
    with_sensitivity = get_couples.sync(
        client=client, swing=SwingSpec(club_speed_mph=103.1), sensitivity=True
    )
    check(
        close(with_sensitivity.k_alpha_n_m, first.impact.k_alpha_n_m, 1e-12)
        and with_sensitivity.sensitivity.to_dict() == first.sensitivity.to_dict(),
        "GET /couples?sensitivity=true: the shot's impact state and sensitivity for its speed",
    )

    text = metrics.sync(client=client)
    check(
        'nearimpact_http_requests_total{method="POST",route="/fit",status="200"}' in text,
        "GET /metrics counts the fit",
    )
    document = openapi.sync(client=client)
    check(document["info"]["title"] == "nearimpact", "GET /openapi.json is the document")
    print("all examples passed")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "http://127.0.0.1:8080")
