// The documented examples of every endpoint, through openapi-fetch and the types openapi-typescript
// generates from openapi/openapi.json (into generated/, not committed):
//
//   npm ci && npm run generate && npm run build
//   NEARIMPACT_URL=http://127.0.0.1:8080 npm run examples
//
// Each answer is checked against the paper (Grober 2020, as restated in docs/model.md) or an
// identity that must hold, not against the service's own output. `npm run build` is
// `tsc --strict`: the `@ts-expect-error` lines below prove that requests breaking the
// document's rules (two speed units, none, `swing` with `swings`) do not compile.

import { readFileSync } from "node:fs";
import createClient from "openapi-fetch";
import type { components, paths } from "./generated/schema.js";

type Swing = components["schemas"]["SwingSpec"];
type Measured = components["schemas"]["MeasuredSpec"];
type CouplesRequest = components["schemas"]["CouplesRequest"];
type ImpactState = components["schemas"]["ImpactState"];
type InverseRequest = components["schemas"]["InverseRequest"];

// docs/model.md, section VII: Kα for 100 mph, ξ = 1, y = y_max / 2, δ = 0.0784 m.
const PAPER_K_ALPHA_N_M = -43.39;
// docs/model.md: y_max = sqrt(2 R1 δ − δ²) for the default model.
const PAPER_Y_MAX_M = 0.33721;
// docs/model.md §8: the section VII swing's force and moment at impact.
const PAPER_FORCE_N = 271.24;
const PAPER_MOMENT_N_M = 52.92;
// The project's example recording: that swing at 1000 Hz for the 40 ms up to impact.
const RECORDING = new URL("../../../recordings/swing.json", import.meta.url);
// Fig. 15's printed errors for δ = 2, 3, 4, 5 in.
const PAPER_FIT_ERRORS = [0.039, 0.054, 0.05, 0.034];
const MPH = 0.44704;

function check(condition: boolean, what: string): void {
  if (!condition) {
    console.error(`FAILED: ${what}`);
    process.exit(1);
  }
  console.log(`ok: ${what}`);
}

function close(value: number, expected: number, tolerance: number): boolean {
  return Math.abs(value - expected) <= tolerance;
}

/** The body of a 200 answer; any other ends the run. */
function ok<T>(result: { data?: T; error?: unknown; response: Response }, what: string): T {
  if (result.data === undefined) {
    console.error(`FAILED: ${what}: ${result.response.status} ${JSON.stringify(result.error)}`);
    process.exit(1);
  }
  return result.data;
}

function isState(entry: object): entry is ImpactState {
  return "k_alpha_n_m" in entry;
}

/** Never called: what the compiler refuses, by the document's rules. */
export function refusedByTheCompiler(): Swing[] {
  // @ts-expect-error: two units of the speed
  const bothSpeeds: Swing = { club_speed_mph: 100, club_speed_m_s: 44.704 };
  // @ts-expect-error: no speed
  const noSpeed: Swing = { xi: 1, y_frac: 0.5 };
  // @ts-expect-error: two units of δ
  const bothDeltas: Swing = { club_speed_mph: 100, delta_m: 0.0762, delta_in: 3 };
  // @ts-expect-error: two forms of the position
  const bothPositions: Swing = { club_speed_mph: 100, y_m: 0.1, y_frac: 0.5 };
  // @ts-expect-error: a measurement with two speeds
  const measured: Measured = { force_n: 456, moment_of_force_n_m: 55.8, k_alpha_n_m: -59.1, club_speed_m_s: 52.08, club_speed_mph: 116.5 };
  // @ts-expect-error: one swing and a batch at once
  const both: CouplesRequest = { swing: { club_speed_mph: 100 }, swings: [] };
  // @ts-expect-error: neither
  const neither: CouplesRequest = { model: { club_length_m: 1.092 } };
  void measured;
  void both;
  void neither;
  return [bothSpeeds, noSpeed, bothDeltas, bothPositions];
}

async function main(baseUrl: string): Promise<void> {
  // JSON answers (the routes also answer CSV and figures, by `Accept`); a query object's fields
  // are its parameters (`style: form`, `explode: true`).
  const client = createClient<paths, "application/json">({
    baseUrl,
    querySerializer: { object: { style: "form", explode: true } },
  });
  const text = createClient<paths, `text/plain${string}`>({ baseUrl });

  const health = ok(await client.GET("/healthz"), "GET /healthz");
  check(health.status === "ok", "GET /healthz is ok");
  const ready = ok(await client.GET("/readyz"), "GET /readyz");
  check(ready.status === "ready", `GET /readyz is ready (${ready.heavy_running_places} places)`);

  const m = ok(await client.GET("/model"), "GET /model");
  // A = I1 + M2 R1², B = I2,cm + M2 ⟨R2⟩², C = M2 R1 ⟨R2⟩ (model.md, derived constants).
  const a = m.arm_inertia_kg_m2 + m.club_mass_kg * m.arm_length_m ** 2;
  const b = m.club_inertia_cm_kg_m2 + m.club_mass_kg * m.club_cm_distance_m ** 2;
  const c = m.club_mass_kg * m.arm_length_m * m.club_cm_distance_m;
  check(m.club_length_m === 1.092, "GET /model: the Appendix A club, 1.092 m");
  check(
    close(m.a_kg_m2, a, 1e-12) && close(m.b_kg_m2, b, 1e-12) && close(m.c_kg_m2, c, 1e-12),
    `GET /model: A, B, C = ${a.toFixed(5)}, ${b.toFixed(5)}, ${c.toFixed(5)} kg m²`,
  );

  const swing: Swing = { club_speed_mph: 100, xi: 1, y_frac: 0.5 };
  const state = ok(await client.GET("/couples", { params: { query: { swing } } }), "GET /couples");
  check(close(state.club_speed_m_s, 100 * MPH, 1e-12), "GET /couples: 100 mph is 44.704 m/s");
  check(close(state.y_max_m, PAPER_Y_MAX_M, 1e-5), `GET /couples: y_max = ${state.y_max_m.toFixed(5)} m`);
  check(
    close(state.k_alpha_n_m, PAPER_K_ALPHA_N_M, 0.005),
    `GET /couples: Kα = ${state.k_alpha_n_m.toFixed(2)} N m at 100 mph, ξ = 1, y_frac = 0.5`,
  );
  check(close(state.club_torque_n_m, state.moment_of_force_n_m + state.k_alpha_n_m, 1e-9), "GET /couples: Tα = Mα + Kα");
  check(state.warnings === undefined, "GET /couples: the paper's swing is within golf's ranges, no warning");
  const fast = ok(
    await client.GET("/couples", { params: { query: { swing: { club_speed_mph: 1000 } } } }),
    "GET /couples at 1000 mph",
  );
  check(
    JSON.stringify(fast.warnings?.map((w) => w.field)) === JSON.stringify(["club_speed_mph"]),
    "GET /couples: 1000 mph is answered, with a warning naming club_speed_mph",
  );

  const one = ok(
    await client.POST("/couples", { body: { swing: { club_speed_mph: 100, delta_in: 3, xi: 1.1, y_in: 6 } } }),
    "POST /couples with `swing`",
  );
  check(isState(one), "POST /couples with `swing` answers an impact state");
  if (isState(one)) {
    check(close(one.delta_m, 3 * 0.0254, 1e-15) && close(one.y_m, 6 * 0.0254, 1e-15), "POST /couples: δ = 3 in and y = 6 in converted to metres");
    check(close(one.radius_of_curvature_m, 1.1 * one.hub_to_line_m, 1e-12), "POST /couples: R_c = ξ x_L");
  }

  const batch = ok(
    await client.POST("/couples", {
      body: { model: { club_length_m: 1.092 }, swings: [{ club_speed_mph: 100, y_frac: 0.5 }, { club_speed_mph: 100, y_frac: 1.5 }] },
    }),
    "POST /couples with `swings`",
  );
  const results = "results" in batch ? batch.results : [];
  check(results.length === 2, "POST /couples with `swings`: two entries");
  const [first, second] = results;
  check(isState(first) && close(first.k_alpha_n_m, PAPER_K_ALPHA_N_M, 0.005), "POST /couples batch: the first swing is the paper's case");
  check(!isState(second) && second.error.field === "swings[1].y_frac", "POST /couples batch: the second swing's error names swings[1].y_frac");

  const sweep = ok(
    await client.POST("/couples/sweep", { body: { swing: { club_speed_mph: 100 }, xi: [0.8, 1.0], y_frac: { min: 0, max: 1, steps: 3 } } }),
    "POST /couples/sweep",
  );
  check(sweep.rows.length === 6 && sweep.skipped.length === 0, "POST /couples/sweep: 2 ξ × 3 points");
  const middle = sweep.rows[4];
  check(
    middle.xi === 1 && middle.y_frac === 0.5 && close(middle.k_alpha_n_m, PAPER_K_ALPHA_N_M, 0.005),
    "POST /couples/sweep: ξ = 1, y_frac = 0.5 is the paper's case",
  );

  const motion = ok(
    await client.POST("/simulate", { body: { swing: { club_speed_mph: 100 }, t_start_s: -0.002, t_end_s: 0.002, sample_interval_s: 0.001 } }),
    "POST /simulate",
  );
  check(JSON.stringify(motion.samples.map((s) => s.t_s)) === "[-0.002,-0.001,0,0.001,0.002]", "POST /simulate: five samples, one at impact");
  const atImpact = motion.samples[2];
  check(
    close(atImpact.force_n, motion.impact.force_n, 1e-6 * motion.impact.force_n) && close(atImpact.head_offset_m, 0, 1e-12),
    "POST /simulate: the sample at t = 0 is the impact state, on the line",
  );
  check(
    close(atImpact.inv_k_alpha_n_m, motion.k_alpha_n_m, 0.01 * Math.abs(motion.k_alpha_n_m)),
    `POST /simulate: inverse dynamics recover Kα = ${atImpact.inv_k_alpha_n_m.toFixed(2)} N m within 1 %`,
  );

  // MacKenzie's golfer, as the paper fits it (Fig. 15), over the default box.
  const fit = ok(
    await client.POST("/fit", { body: { measured: { force_n: 456, moment_of_force_n_m: 55.8, k_alpha_n_m: -59.1, club_speed_mph: 116.5 } } }),
    "POST /fit",
  );
  const errors = fit.per_delta.map((f) => f.error);
  check(errors.length === 4, "POST /fit: one fit per δ panel");
  check(
    errors.every((e, i) => e <= PAPER_FIT_ERRORS[i] + 0.0005),
    `POST /fit: each panel matches or beats the paper's ${errors.map((e) => (100 * e).toFixed(2) + " %").join(", ")}`,
  );
  check(
    fit.per_delta.every((f) => close(f.error, Math.sqrt((f.force_error ** 2 + f.moment_ratio_error ** 2 + f.couple_error ** 2) / 3), 1e-12)),
    "POST /fit: E is the root-mean-square of the three fractional errors",
  );

  // A recording of the section VII swing: inverse dynamics give back the model's values
  // (model.md §8), within 0.5 %.
  const recording = JSON.parse(readFileSync(RECORDING, "utf8")) as InverseRequest;
  const recorded = ok(await client.POST("/inverse", { body: recording }), "POST /inverse");
  check(recorded.frames.length === 41, "POST /inverse: 41 frames");
  const at = recorded.impact;
  check(
    close(at.force_n, PAPER_FORCE_N, 0.005 * PAPER_FORCE_N) &&
      close(at.moment_of_force_n_m, PAPER_MOMENT_N_M, 0.005 * PAPER_MOMENT_N_M) &&
      close(at.k_alpha_n_m, PAPER_K_ALPHA_N_M, 0.005 * Math.abs(PAPER_K_ALPHA_N_M)),
    `POST /inverse: F = ${at.force_n.toFixed(2)} N, Mα = ${at.moment_of_force_n_m.toFixed(2)} N m, ` +
      `Kα = ${at.k_alpha_n_m.toFixed(2)} N m at impact, the model's`,
  );
  check(close(at.club_torque_n_m, at.moment_of_force_n_m + at.k_alpha_n_m, 1e-9), "POST /inverse: Tα = Mα + Kα at impact");
  // With a hub the values at impact are the pendulum fit's, and the answer says so.
  const fitted = recorded.pendulum;
  check(
    recorded.provenance.estimator === "pendulum_fit" &&
      at.basis === "model_based" &&
      recorded.provenance.model_based.includes("pendulum") &&
      recorded.provenance.model_free.includes("frames") &&
      fitted !== undefined &&
      close(fitted.k_alpha_n_m, at.k_alpha_n_m, 1e-9 * Math.abs(at.k_alpha_n_m)),
    "POST /inverse: the values at impact by the pendulum fit, model-based",
  );
  const found = recorded.identified;
  check(
    found !== undefined && close(found.xi ?? 0, 1, 0.005) && close(found.y_frac ?? 0, 0.5, 0.0025),
    `POST /inverse: the swing identified as ξ = ${found?.xi?.toFixed(4)}, y_frac = ${found?.y_frac?.toFixed(4)}`,
  );
  // The values at impact are /fit's measurement as they are.
  const refit = ok(
    await client.POST("/fit", {
      body: {
        measured: at,
        search: { delta_m: [found?.delta_m ?? 0.0784], xi: { min: 0.9, max: 1.1, steps: 21 }, y_frac: { min: 0.4, max: 0.6, steps: 21 } },
      },
    }),
    "POST /fit of POST /inverse's impact",
  );
  check(
    close(refit.best.xi, 1, 0.01) && close(refit.best.y_frac, 0.5, 0.01),
    `POST /fit of POST /inverse's impact: ξ = ${refit.best.xi.toFixed(3)}, y_frac = ${refit.best.y_frac.toFixed(3)}`,
  );

  const metrics = ok(await text.GET("/metrics", { parseAs: "text" }), "GET /metrics");
  check(metrics.includes('nearimpact_http_requests_total{method="POST",route="/fit",status="200"}'), "GET /metrics counts the fit");
  const doc = ok(await client.GET("/openapi.json"), "GET /openapi.json");
  check((doc as { info?: { title?: string } }).info?.title === "nearimpact", "GET /openapi.json is the document");
  console.log("all examples passed");
}

await main(process.env.NEARIMPACT_URL ?? "http://127.0.0.1:8080");
