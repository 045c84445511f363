"""schemathesis hooks for `.ci/run`: the positive-data check, meaning what it says.

schemathesis's own `positive_data_acceptance` accepts only the statuses it is told to; a
blanket 422 there would hide any rule the server enforces and the document leaves out. This
check replaces it: a request generated to satisfy the document must be answered 2xx, or
refused as a 422 whose problem `type` is one the document lists for what JSON Schema cannot
state, `infeasible` (no state of the model for these values together: a ball past the end of
the line, the arms in line, a result beyond double precision), `limit-exceeded` (more work
than the service's limits allow; CI runs the service with lowered limits) or `unreadable-file`
(an uploaded file, typed as bytes, that no reader can read). Any other answer,
`invalid-input` above all, fails CI.
"""

import schemathesis

ALLOWED_PROBLEMS = {
    "urn:nearimpact:problem:infeasible",
    "urn:nearimpact:problem:limit-exceeded",
    "urn:nearimpact:problem:unreadable-file",
}


@schemathesis.check
def positive_data_accepted_unless_infeasible(ctx, response, case):
    meta = case.meta
    if meta is None or not meta.generation.mode.is_positive:
        return None
    if 200 <= response.status_code < 300:
        return None
    problem_type = None
    if response.status_code == 422:
        try:
            problem_type = response.json().get("type")
        except (ValueError, AttributeError):
            problem_type = None
    if problem_type in ALLOWED_PROBLEMS:
        return None
    raise AssertionError(
        "A request valid by the document was refused: "
        f"{response.status_code} {response.text[:600]}"
    )
