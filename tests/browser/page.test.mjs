// The coach's page in a real browser: Debian's chromium, headless, driven by playwright-core.
// Run by tests/page.rs, which starts the service on 127.0.0.1:0 and passes
//   NEARIMPACT_BASE_URL      the service, e.g. http://127.0.0.1:41234
//   NEARIMPACT_SCREENSHOTS   where to save the screenshots
//   NEARIMPACT_CHROMIUM      the browser (default /usr/bin/chromium)
// Every expected number is the API's own answer for the same swing, asked here directly, or
// the paper's (model.md §5: Kα = −43.4 N m at 100 mph, ξ = 1, y = 0.5 y_max); a recorded
// swing's is the API's answer for the same file and request, posted here as the same
// multipart form.

import assert from "node:assert/strict";
import { mkdirSync, readFileSync } from "node:fs";
import { createRequire } from "node:module";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";
import { chromium } from "playwright-core";

const base = process.env.NEARIMPACT_BASE_URL;
const shots = process.env.NEARIMPACT_SCREENSHOTS;
const executablePath = process.env.NEARIMPACT_CHROMIUM || "/usr/bin/chromium";
if (!base || !shots) {
  console.error("set NEARIMPACT_BASE_URL and NEARIMPACT_SCREENSHOTS");
  process.exit(2);
}
const origin = new URL(base).origin;
const root = join(dirname(fileURLToPath(import.meta.url)), "../..");
const SWING_C3D = join(root, "examples/recordings/swing.c3d");
const fixture = (name) => join(root, "tests/fixtures/c3d", name);
const SESSION_MPH = join(root, "examples/shots/session-mph.csv");
const OPEN_CONNECT = join(root, "examples/shots/open-connect-session.json");
// The service's upload limit (src/config.rs, UPLOAD_LIMIT_BYTES).
const UPLOAD_LIMIT_BYTES = 32 * 1024 * 1024;
const axeSource = readFileSync(createRequire(import.meta.url).resolve("axe-core/axe.min.js"), "utf8");

// --- What the browser itself records -------------------------------------------------------

const requests = []; // every URL the browser asked for, from its own network events
const problems = []; // console errors and uncaught exceptions
// Console errors a step provokes on purpose (the browser reports a 4xx answer to fetch as
// one); each is `(message) => boolean`, active during that step only.
let expected = [];

function watch(page) {
  page.on("console", (message) => {
    if (message.type() !== "error") return;
    const at = message.location().url || "";
    if (expected.some((allowed) => allowed(message.text(), at))) return;
    problems.push(`console error: ${message.text()} (${at})`);
  });
  page.on("pageerror", (err) => problems.push(`uncaught: ${err.message}`));
  return page;
}

// --- The API, asked directly ------------------------------------------------------------------

async function api(path, body) {
  const response = await fetch(new URL(path, base), {
    method: "POST",
    headers: { "content-type": "application/json" },
    body: JSON.stringify(body),
  });
  return { status: response.status, body: await response.json() };
}

/** POST /inverse with `file` (bytes) and the `request` part, as a multipart form. */
async function inverse(bytes, name, request) {
  const form = new FormData();
  form.append("file", new Blob([bytes]), name);
  form.append("request", JSON.stringify(request));
  const response = await fetch(new URL("/inverse", base), { method: "POST", body: form });
  return { status: response.status, body: await response.json() };
}

/** What the service reads in a file (POST /inspect, the form's `file` part). */
async function inspected(bytes, name) {
  const form = new FormData();
  form.append("file", new Blob([bytes]), name);
  const response = await fetch(new URL("/inspect", base), { method: "POST", body: form });
  return { status: response.status, body: await response.json() };
}

async function couples(swing) {
  const { status, body } = await api("/couples", { swing });
  assert.equal(status, 200, JSON.stringify(body));
  return body;
}

/** A number as the page writes it with `decimals` decimals: a true minus sign. */
/** A small length as the page writes it: in mm, or in µm below 0.1 mm. */
function lengthInWords(m) {
  return m < 1e-4 ? `${written(m * 1e6, 2)} µm` : `${written(m * 1000, 1)} mm`;
}

function written(value, decimals) {
  const text = value.toFixed(decimals);
  // A value that rounds to zero is written without a sign, as the page writes it.
  const unsigned = /^-0(\.0*)?$/.test(text) ? text.slice(1) : text;
  return unsigned.replace("-", "\u2212");
}

// --- The page -----------------------------------------------------------------------------

/** Waits until the page shows the impact state whose Kα is `kAlpha`, figures drawn. */
async function waitForSwing(page, kAlpha) {
  await page.waitForFunction(
    (want) => document.getElementById("value-k-alpha")?.dataset.value === want,
    String(kAlpha),
    { timeout: 60_000 },
  );
  await page.waitForFunction(
    () =>
      [...document.querySelectorAll("#swing-pictures .frame")].every(
        (f) => !f.hasAttribute("aria-busy") && f.querySelector("img, .figure-status.problem"),
      ),
    null,
    { timeout: 60_000 },
  );
  // No figure failed.
  const failed = await page.$$eval("#swing-pictures .figure-status.problem", (els) => els.map((e) => e.textContent));
  assert.deepEqual(failed, []);
}

async function shownKAlpha(page) {
  return page.$eval("#value-k-alpha", (el) => ({ value: Number(el.dataset.value), text: el.textContent }));
}

async function fields(page, prefix) {
  return page.$$eval(`#${prefix}-form input[inputmode], #${prefix}-form select`, (els) =>
    Object.fromEntries(els.map((e) => [e.id, e.value])),
  );
}

/** Presses Tab until `id` has the focus. */
async function tabTo(page, id, most = 30) {
  for (let i = 0; i < most; i += 1) {
    if ((await page.evaluate(() => document.activeElement?.id)) === id) return;
    await page.keyboard.press("Tab");
  }
  assert.fail(`Tab never reached #${id}`);
}

/** Replaces the text of the focused input by `text`, from the keyboard. */
async function retype(page, text) {
  await page.keyboard.press("Control+A");
  await page.keyboard.press("Backspace");
  if (text) await page.keyboard.type(text);
}

async function axe(page, label) {
  await page.evaluate(axeSource);
  const result = await page.evaluate(() =>
    // eslint-disable-next-line no-undef
    axe.run(document, { runOnly: { type: "tag", values: ["wcag2a", "wcag2aa", "wcag21a", "wcag21aa"] } }),
  );
  const violations = result.violations.map(
    (v) => `${v.id}: ${v.help} — ${v.nodes.map((n) => n.target.join(" ")).join(", ")}`,
  );
  assert.deepEqual(violations, [], `axe at ${label}`);
}

async function noHorizontalScroll(page, width) {
  const scroll = await page.evaluate(() => document.documentElement.scrollWidth);
  assert.ok(scroll <= width, `the page is ${scroll} px wide in a ${width} px window`);
}

// --- The checks ------------------------------------------------------------------------------

const checks = [];
const check = (name, run) => checks.push({ name, run });

const browser = await chromium.launch({
  executablePath,
  headless: true,
  // Playwright gives each launch a fresh temporary profile (user-data-dir) and, with its
  // default chromiumSandbox: false, --no-sandbox. Without the background-networking flags
  // chromium calls Google's services, which this closed network refuses.
  args: [
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
  ],
});
const context = await browser.newContext({ viewport: { width: 1280, height: 900 } });
context.on("request", (request) => requests.push(request.url()));
const page = watch(await context.newPage());

const paper = await couples({ club_speed_mph: 100 });
const first = { club_speed_mph: 95, delta_in: 3, xi: 1.1, y_frac: 0.4 };
const second = { ...first, xi: 1.2 };
let firstState;
let secondState;
let shown; // the page of the screenshots
// MacKenzie's golfer, every field left empty (model.md §6).
const MACKENZIE_FIT = "fit_force_n=&fit_moment_of_force_n_m=&fit_k_alpha_n_m=&fit_club_speed_mph=";

check("the page is served with a policy that forbids other origins and inline scripts", async () => {
  const response = await page.goto(base);
  assert.equal(response.status(), 200);
  const csp = response.headers()["content-security-policy"];
  assert.match(csp, /default-src 'self'/);
  assert.doesNotMatch(csp, /unsafe-inline|unsafe-eval|\*/);
});

check("an empty form shows the paper's swing: Kα = −43.4 N m", async () => {
  await waitForSwing(page, paper.k_alpha_n_m);
  const shown = await shownKAlpha(page);
  assert.equal(shown.value, paper.k_alpha_n_m);
  assert.equal(shown.text, "\u221243.4 N m");
});

check("One swing filled by typing and submitted from the keyboard shows the API's Kα", async () => {
  firstState = await couples(first);
  await page.locator("body").focus();
  await tabTo(page, "swing-speed");
  await page.keyboard.type("95");
  await page.keyboard.press("Tab"); // the speed's unit
  await page.keyboard.press("Tab"); // δ, left empty while its unit is chosen
  await page.keyboard.press("Tab");
  assert.equal(await page.evaluate(() => document.activeElement.id), "swing-delta-unit");
  await page.keyboard.press("ArrowDown");
  assert.equal(await page.$eval("#swing-delta-unit", (s) => s.value), "in");
  await page.keyboard.press("Shift+Tab");
  await page.keyboard.type("3");
  await tabTo(page, "swing-xi");
  await page.keyboard.type("1.1");
  await tabTo(page, "swing-y");
  await page.keyboard.type("0.4");
  await page.keyboard.press("Enter");
  await waitForSwing(page, firstState.k_alpha_n_m);
  const shown = await shownKAlpha(page);
  assert.equal(shown.value, firstState.k_alpha_n_m);
  assert.equal(shown.text, `${written(firstState.k_alpha_n_m, 1)} N m`);
  assert.equal(new URL(page.url()).search, "?club_speed_mph=95&delta_in=3&xi=1.1&y_frac=0.4");
});

check("back and forward step through the swings computed", async () => {
  secondState = await couples(second);
  await page.focus("#swing-xi");
  await retype(page, "1.2");
  await page.keyboard.press("Enter");
  await waitForSwing(page, secondState.k_alpha_n_m);
  assert.equal(new URL(page.url()).searchParams.get("xi"), "1.2");
  await page.goBack();
  await waitForSwing(page, firstState.k_alpha_n_m);
  assert.equal((await fields(page, "swing"))["swing-xi"], "1.1");
  await page.goForward();
  await waitForSwing(page, secondState.k_alpha_n_m);
  assert.equal((await fields(page, "swing"))["swing-xi"], "1.2");
});

check("changing a unit converts the typed value, so that it keeps its meaning", async () => {
  await page.focus("#swing-speed-unit");
  await page.keyboard.press("ArrowDown");
  assert.equal(await page.$eval("#swing-speed", (e) => e.value), String(Math.round(95 * 0.44704 * 1000) / 1000));
  await page.keyboard.press("ArrowUp");
  assert.equal(await page.$eval("#swing-speed", (e) => e.value), "95");
  assert.equal(new URL(page.url()).searchParams.get("club_speed_mph"), "95", "nothing computed until asked");
});

check("a shared URL opens on the same swing, in its units", async () => {
  const shared = watch(await context.newPage());
  const expectedState = await couples({ club_speed_m_s: 40, delta_m: 0.08, xi: 0.9, y_in: 5 });
  await shared.goto(`${base}/?club_speed_m_s=40&delta_cm=8&xi=0.9&y_in=5`);
  await waitForSwing(shared, expectedState.k_alpha_n_m);
  assert.deepEqual(await fields(shared, "swing"), {
    "swing-speed": "40",
    "swing-speed-unit": "m_s",
    "swing-delta": "8",
    "swing-delta-unit": "cm",
    "swing-xi": "0.9",
    "swing-y": "5",
    "swing-y-unit": "in",
  });
  await shared.close();
});

check("an API error is shown next to the field it names", async () => {
  const bad = { ...second, y_frac: 1.5 };
  const { status, body } = await api("/couples", { swing: bad });
  assert.equal(status, 422);
  const error = body.errors.find((e) => e.field === "swing.y_frac");
  assert.ok(error, JSON.stringify(body));
  expected = [(text, at) => text.includes("422") && at.endsWith("/couples")];
  await page.focus("#swing-y");
  await retype(page, "1.5");
  await page.keyboard.press("Enter");
  await page.waitForSelector("#swing-y-error:not([hidden])");
  assert.equal(await page.$eval("#swing-y-error", (e) => e.textContent), error.message);
  assert.equal(await page.$eval("#swing-y", (e) => e.getAttribute("aria-invalid")), "true");
  assert.match(await page.$eval("#swing-y", (e) => e.getAttribute("aria-describedby")), /swing-y-error/);
  assert.equal(await page.evaluate(() => document.activeElement.id), "swing-y");
  assert.equal(await page.isVisible("#swing-results"), false, "no stale numbers beside the error");
  assert.equal(await page.isVisible("#swing-pictures"), false, "nor stale pictures");
  expected = [];
});

check("text that is not a number is marked without asking the service", async () => {
  const before = requests.length;
  await page.focus("#swing-xi");
  await retype(page, "abc");
  await page.keyboard.press("Enter");
  await page.waitForSelector("#swing-xi-error:not([hidden])");
  assert.equal(await page.$eval("#swing-xi-error", (e) => e.textContent), "“abc” is not a number.");
  assert.equal(requests.length, before);
  await retype(page, "1.2");
  await page.focus("#swing-y");
  await retype(page, "0.4");
  await page.keyboard.press("Enter");
  await waitForSwing(page, secondState.k_alpha_n_m);
});

check("a service that cannot be reached is said so, in words", async () => {
  expected = [(text) => text.includes("net::ERR_FAILED")];
  await page.route("**/couples", (route) => route.abort("failed"));
  await page.click("#swing-form button[type=submit]");
  await page.waitForFunction(() => document.getElementById("swing-status").textContent.startsWith("Could not reach"));
  assert.equal(await page.$eval("#swing-status", (e) => e.classList.contains("problem")), true);
  await page.unroute("**/couples");
  expected = [];
});

check("a busy service is asked again after its Retry-After", async () => {
  expected = [(text, at) => text.includes("503") && at.endsWith("/couples")];
  let refused = 0;
  await page.route("**/couples", (route) => {
    if (refused > 0) return route.continue();
    refused += 1;
    return route.fulfill({
      status: 503,
      headers: { "retry-after": "1", "content-type": "application/problem+json" },
      body: JSON.stringify({ type: "urn:nearimpact:problem:overloaded", title: "Overloaded", status: 503, detail: "busy", errors: [] }),
    });
  });
  await page.click("#swing-form button[type=submit]");
  await page.waitForFunction(() => document.getElementById("swing-status").textContent.includes("busy"));
  await waitForSwing(page, secondState.k_alpha_n_m);
  assert.equal(refused, 1);
  await page.unroute("**/couples");
  expected = [];
});

let fit;
check("a fit typed in and submitted shows the best swing per δ and the error map", async () => {
  const measured = { force_n: 456, moment_of_force_n_m: 55.8, k_alpha_n_m: -59.1, club_speed_mph: 116.5 };
  const { status, body } = await api("/fit", { measured, realizable_only: false });
  assert.equal(status, 200);
  fit = body;
  await page.focus("#fit-force");
  await page.keyboard.type("456");
  await tabTo(page, "fit-moment");
  await page.keyboard.type("55.8");
  await tabTo(page, "fit-couple");
  await page.keyboard.type("-59.1");
  await tabTo(page, "fit-speed");
  await page.keyboard.type("116.5");
  await page.keyboard.press("Enter");
  await page.waitForFunction((n) => document.querySelectorAll("#fit-table tbody tr").length === n, fit.per_delta.length, {
    timeout: 60_000,
  });
  const rows = await page.$$eval("#fit-table tbody tr", (trs) =>
    trs.map((tr) => [...tr.children].map((c) => c.textContent)),
  );
  assert.equal(rows.length, 4);
  fit.per_delta.forEach((cell, i) => {
    assert.equal(rows[i][1], cell.xi.toFixed(3));
    assert.equal(rows[i][2], cell.y_frac.toFixed(3));
    assert.equal(rows[i][3], `${(100 * cell.error).toFixed(1)} %`);
    assert.equal(rows[i][6], `${written(cell.k_alpha_n_m, 1)} N m`);
  });
  await page.waitForFunction(() => document.querySelector("#figure-error-map img")?.naturalWidth > 0, null, {
    timeout: 60_000,
  });
  const search = new URL(page.url()).searchParams;
  assert.equal(search.get("fit_force_n"), "456");
  assert.equal(search.get("fit_k_alpha_n_m"), "-59.1");
  assert.equal(search.get("xi"), "1.2", "the swing stays in the URL beside the fit");
});

check("one click takes a fitted row into One swing", async () => {
  const cell = fit.per_delta[0];
  const round = (v, d) => String(Math.round(v * 10 ** d) / 10 ** d);
  const taken = await couples({
    club_speed_mph: 116.5,
    delta_in: Number(round(cell.delta_m / 0.0254, 4)),
    xi: Number(round(cell.xi, 3)),
    y_frac: Number(round(cell.y_frac, 3)),
  });
  await page.click("#fit-table tbody tr:first-child button");
  await waitForSwing(page, taken.k_alpha_n_m);
  assert.deepEqual(await fields(page, "swing"), {
    "swing-speed": "116.5",
    "swing-speed-unit": "mph",
    "swing-delta": round(cell.delta_m / 0.0254, 4),
    "swing-delta-unit": "in",
    "swing-xi": round(cell.xi, 3),
    "swing-y": round(cell.y_frac, 3),
    "swing-y-unit": "frac",
  });
  assert.equal((await fields(page, "swing"))["swing-delta"], "2");
  assert.equal(await page.evaluate(() => document.activeElement.id), "swing-results-title");
  // The fitted swing is within a few per cent of the measurement (model.md §6).
  assert.ok(Math.abs(taken.k_alpha_n_m + 59.1) / 59.1 < 0.06, `Kα = ${taken.k_alpha_n_m}`);
  assert.equal(new URL(page.url()).searchParams.get("fit_force_n"), "456", "the fit stays in the URL");
});

// --- A recorded swing ---------------------------------------------------------------------

const SWING_REQUEST = { filter: "auto", markers: { hands: ["LGRIP", "RGRIP"], head: ["HEAD"], hub: ["STRN"] } };
let recorded; // the API's answer for swing.c3d and SWING_REQUEST

/** Waits until the recorded section shows the answer whose Kα is `kAlpha`, its figure drawn. */
async function waitForRecorded(p, kAlpha) {
  await p.waitForFunction(
    (want) => document.getElementById("rec-value-k-alpha")?.dataset.value === want,
    String(kAlpha),
    { timeout: 60_000 },
  );
  await p.waitForFunction(() => document.querySelector("#figure-recorded-torques img")?.naturalWidth > 0, null, {
    timeout: 60_000,
  });
}

/** How many recordings the browser has sent. */
const sent = () => requests.filter((url) => new URL(url).pathname === "/inverse").length;

async function markers(p) {
  return p.$$eval("#rec-markers select", (els) => Object.fromEntries(els.map((e) => [e.id, e.value])));
}

check("the markers offered are the labels the service reads, with their valid frames, and its warnings shown", async () => {
  // examples/recordings/README.md: LGRIP and RGRIP either side of the grip, HEAD, STRN, in mm;
  // tests/fixtures/c3d/README.md: 26 points of sample 1 stored, 36 of sample 2, 49 of short.c3d.
  for (const [path, points] of [[SWING_C3D, 4], [fixture("sample_01_Eb015pr.c3d"), 26], [fixture("sample_02_pc_int.c3d"), 36], [fixture("short.c3d"), 49]]) {
    const { status, body } = await inspected(readFileSync(path), "file.c3d");
    assert.equal(status, 200, JSON.stringify(body));
    assert.equal(body.labels.length, points, path);
    const unique = [...new Set(body.labels)];
    await page.setInputFiles("#rec-file", path);
    await page.waitForFunction(
      (want) => JSON.stringify([...document.querySelectorAll("#rec-hands option")].filter((e) => e.value).map((e) => e.value)) === want,
      JSON.stringify(unique),
    );
    await page.waitForSelector("#rec-markers:not([hidden])");
    const offered = await page.$$eval("#rec-hands option", (els) => els.filter((e) => e.value).map((e) => [e.value, e.textContent]));
    const first = body.labels.indexOf(offered[0][0]);
    assert.ok(offered[0][1].includes(`(${body.valid_frames[first]} of ${body.frames} frames)`), offered[0][1]);
    // The reader's warnings beside the file (short.c3d repeats labels).
    const notes = await page.$$eval("#rec-file-warnings li", (els) => els.map((e) => e.textContent));
    assert.deepEqual(notes, body.warnings.map((w) => w.message), path);
    assert.equal(await page.isVisible("#rec-file-warnings"), body.warnings.length > 0, path);
  }
});

check("a C3D file chosen, its markers picked by keyboard and analysed: Kα as the API's", async () => {
  const { status, body } = await inverse(readFileSync(SWING_C3D), "swing.c3d", SWING_REQUEST);
  assert.equal(status, 200, JSON.stringify(body));
  recorded = body;
  await page.setInputFiles("#rec-file", SWING_C3D);
  await page.waitForSelector("#rec-markers:not([hidden])");
  // The pickers may still show the previous file's labels until POST /inspect answers.
  await page.waitForFunction(() => document.getElementById("rec-hands")?.value === "LGRIP", null, { timeout: 60_000 });
  // The usual names are chosen for their roles.
  assert.deepEqual(await markers(page), {
    "rec-hands": "LGRIP", "rec-hands-2": "RGRIP", "rec-head": "HEAD", "rec-head-2": "", "rec-hub": "STRN", "rec-hub-2": "",
  });
  // From the keyboard: the sternum left out, then chosen again; the second grip marker too.
  await page.focus("#rec-file");
  await tabTo(page, "rec-hub");
  await page.keyboard.press("Home");
  assert.equal(await page.$eval("#rec-hub", (s) => s.value), "");
  await page.keyboard.type("STRN");
  await page.keyboard.press("Tab");
  await page.keyboard.press("End");
  assert.equal(await page.$eval("#rec-hub-2", (s) => s.value), "STRN");
  await page.keyboard.press("Home");
  await tabTo(page, "rec-hands-2", 60);
  await page.keyboard.press("Home");
  await page.keyboard.type("RGRIP");
  assert.equal(await page.$eval("#rec-hands-2", (s) => s.value), "RGRIP");
  assert.equal(await page.$eval("#rec-hub", (s) => s.value), "STRN");
  assert.equal(await page.$eval("#rec-hub-2", (s) => s.value), "");
  await page.focus("#rec-impact");
  await page.keyboard.press("Enter");
  await waitForRecorded(page, recorded.impact.k_alpha_n_m);
  const shown = await page.$eval("#rec-value-k-alpha", (el) => el.textContent);
  // The error to two significant digits and the value to the same place (0.000034: 6 decimals).
  const se = recorded.impact.uncertainty.k_alpha_n_m;
  const places = 1 - Math.floor(Math.log10(se));
  assert.equal(shown, `${written(recorded.impact.k_alpha_n_m, places)} ± ${se.toFixed(places)} N m`);
  assert.equal(await page.evaluate(() => document.activeElement.id), "rec-results-title");
  // The model beside the recording, and which is which.
  const row = await page.$$eval("#rec-compare tbody tr", (trs) => trs.map((tr) => [...tr.children].map((c) => c.textContent)));
  assert.equal(row[2][0], "Couple Kα, N m");
  assert.equal(row[2][1], written(recorded.impact.k_alpha_n_m, 2));
  assert.equal(row[2][2], written(recorded.model.k_alpha_n_m, 2));
  assert.equal(row[2][3], `${written(100 * recorded.agreement.couple_error, 2)} %`);
  // How far the model lies from the recording, in the recording's standard errors, in words.
  const apart = Math.abs(recorded.model.k_alpha_n_m - recorded.impact.k_alpha_n_m) / se;
  assert.equal(row[2][4], apart <= 2 ? "within 2 SE" : apart <= 4 ? "2–4 SE" : "beyond 4 SE");
  // Kα is negative by far more than two standard errors here: the words say so.
  assert.ok(recorded.impact.k_alpha_n_m + 2 * se < 0);
  assert.match(await page.$eval("#rec-numbers", (el) => el.textContent), /Negative: the hands hold the club back/);
  const basis = await page.$eval("#rec-basis", (el) => el.textContent);
  // With the sternum marked, auto fits the model's pendulum (docs/api.md): model-based.
  assert.equal(recorded.provenance.impact, "model_based");
  assert.equal(recorded.provenance.estimator, "pendulum_fit");
  assert.match(basis, /values at impact are model-based/);
  assert.match(basis, /pendulum fitted/);
  assert.ok(recorded.provenance.model_based.includes("pendulum"), JSON.stringify(recorded.provenance));
  assert.match(basis, /Model-based: the fitted pendulum, the model's values/);
  // The sternum marker held to the hub the hands circle, in the answer's own millimetres.
  const h = recorded.provenance.hands_hub;
  assert.equal(recorded.provenance.hub, "marker");
  assert.ok(basis.includes(`The sternum marker is ${lengthInWords(h.marker_distance_m)} from the hub the hands circle in frames ${h.first_frame}–${h.last_frame}`), basis);
  // The URL holds the options, not the file.
  const search = new URL(page.url()).searchParams;
  assert.equal(search.get("rec_filter"), "auto");
  assert.deepEqual(search.getAll("rec_hands"), ["LGRIP", "RGRIP"]);
  assert.deepEqual(search.getAll("rec_hub"), ["STRN"]);
  assert.equal(search.get("fit_force_n"), "456", "the other sections stay in the URL");
});

check("the values at impact by a polynomial in time, chosen by keyboard: model-free, Kα as the API's", async () => {
  const { status, body } = await inverse(readFileSync(SWING_C3D), "swing.c3d", { ...SWING_REQUEST, impact_estimator: "local_polynomial" });
  assert.equal(status, 200, JSON.stringify(body));
  assert.equal(body.provenance.impact, "model_free");
  await page.focus("#rec-estimator");
  await page.keyboard.press("End");
  assert.equal(await page.$eval("#rec-estimator", (s) => s.value), "local_polynomial");
  await page.focus("#rec-impact");
  await page.keyboard.press("Enter");
  await waitForRecorded(page, body.impact.k_alpha_n_m);
  assert.match(await page.$eval("#rec-basis", (el) => el.textContent), /values at impact are model-free/);
  assert.equal(new URL(page.url()).searchParams.get("rec_estimator"), "local_polynomial");
  // Back to auto, and to the pendulum fit's answer, for the checks that follow.
  await page.focus("#rec-estimator");
  await page.keyboard.press("Home");
  await page.focus("#rec-impact");
  await page.keyboard.press("Enter");
  await waitForRecorded(page, recorded.impact.k_alpha_n_m);
  assert.equal(new URL(page.url()).searchParams.get("rec_estimator"), null);
});

check("without the sternum, the hub estimated from the hands is said so, and the swing still read off the recording", async () => {
  const { hub, ...roles } = SWING_REQUEST.markers;
  const { status, body } = await inverse(readFileSync(SWING_C3D), "swing.c3d", { ...SWING_REQUEST, markers: roles });
  assert.equal(status, 200, JSON.stringify(body));
  assert.equal(body.provenance.hub, "hands");
  assert.ok(hub.length > 0 && body.identified, JSON.stringify(body.provenance));
  await page.selectOption("#rec-hub", "");
  await page.selectOption("#rec-hub-2", "");
  await page.click("#recorded button[type=submit]");
  await waitForRecorded(page, body.impact.k_alpha_n_m).catch(async (e) => {
    const said = await page.$eval("#rec-status", (el) => el.textContent);
    const shown = await page.$eval("#rec-value-k-alpha", (el) => el.dataset.value).catch(() => "none");
    throw new Error(`${e.message}; the page says “${said}”, Kα shown ${shown}, the API's ${body.impact.k_alpha_n_m}`);
  });
  const h = body.provenance.hands_hub;
  const basis = await page.$eval("#rec-basis", (el) => el.textContent);
  assert.ok(basis.includes(`No sternum marker: the hub was estimated from the hands, the centre of the arc they trace in frames ${h.first_frame}–${h.last_frame}`), basis);
  assert.match(await page.$eval("#rec-identified", (el) => el.textContent), /hub \(estimated from the hands\) to the ball's line/);
  // The sternum chosen again, for the checks that follow.
  await page.selectOption("#rec-hub", "STRN");
  await page.click("#recorded button[type=submit]");
  await waitForRecorded(page, recorded.impact.k_alpha_n_m);
});

check("the recorded values at impact go into Fit a measurement, the swing read off it into One swing", async () => {
  const round = (v, d) => String(Math.round(v * 10 ** d) / 10 ** d);
  const m = recorded.impact;
  await page.click("#rec-to-fit");
  await page.waitForFunction(() => document.activeElement?.id === "fit-results-title", null, { timeout: 60_000 });
  assert.deepEqual(
    [await page.$eval("#fit-force", (e) => e.value), await page.$eval("#fit-couple", (e) => e.value)],
    [round(m.force_n, 1), round(m.k_alpha_n_m, 2)],
  );
  assert.equal(new URL(page.url()).searchParams.get("fit_k_alpha_n_m"), round(m.k_alpha_n_m, 2));
  const id = recorded.identified;
  await page.click("#rec-to-swing");
  await page.waitForFunction((v) => document.getElementById("swing-speed").value === v, round(id.club_speed_m_s / 0.44704, 2));
  const f = await fields(page, "swing");
  assert.equal(f["swing-xi"], round(id.xi, 3));
  assert.equal(f["swing-y"], round(id.y_frac, 3));
  const delta = Number(f["swing-delta"]);
  const taken = await couples({
    club_speed_mph: Number(f["swing-speed"]),
    ...(f["swing-delta-unit"] === "in" ? { delta_in: delta } : { delta_m: delta / 100 }),
    xi: Number(f["swing-xi"]),
    y_frac: Number(f["swing-y"]),
  });
  await waitForSwing(page, taken.k_alpha_n_m);
  // The example is the paper's swing (examples/recordings/README.md): −43.4 N m.
  assert.ok(Math.abs(taken.k_alpha_n_m - paper.k_alpha_n_m) < 0.1, `Kα = ${taken.k_alpha_n_m}`);
});

check("the recorded golfer's geometry goes into A launch-monitor session", async () => {
  const round = (v, d) => String(Math.round(v * 10 ** d) / 10 ** d);
  const id = recorded.identified;
  await page.click("#rec-to-shots");
  await page.waitForFunction(() => document.activeElement?.id === "shots-delta", null, { timeout: 60_000 });
  assert.deepEqual(
    [
      await page.$eval("#shots-delta", (e) => e.value),
      await page.$eval("#shots-delta-unit", (e) => e.value),
      await page.$eval("#shots-xi", (e) => e.value),
      await page.$eval("#shots-y", (e) => e.value),
      await page.$eval("#shots-y-unit", (e) => e.value),
    ],
    [round(id.delta_m * 100, 2), "cm", round(id.xi, 3), round(id.y_frac, 3), "frac"],
  );
});

check("a broken file is refused beside the file input, in the service's words", async () => {
  // A C3D file cut inside its parameter section: the service cannot read it (its words beside
  // the file), and no recording is sent.
  const before = sent();
  const cut = readFileSync(SWING_C3D).subarray(0, 600);
  const refused = await inspected(cut, "cut.c3d");
  assert.equal(refused.status, 422);
  assert.equal(refused.body.type, "urn:nearimpact:problem:unreadable-file");
  expected = [(text, at) => text.includes("422") && at.endsWith("/inspect")];
  await page.setInputFiles("#rec-file", { name: "cut.c3d", mimeType: "application/octet-stream", buffer: cut });
  await page.waitForSelector("#rec-file-error:not([hidden])");
  assert.equal(
    await page.$eval("#rec-file-error", (e) => e.textContent),
    `This C3D file could not be read: ${refused.body.errors[0].message}`,
  );
  assert.equal(await page.isVisible("#rec-markers"), false);
  assert.equal(await page.isVisible("#rec-results"), false, "no stale answer beside the error");
  await page.click("#rec-form button[type=submit]");
  assert.equal(sent(), before);
  // A table that is not a recording: the service's 422 names the file.
  const table = Buffer.from("time,grip\n0,1\n");
  const { status, body } = await inverse(table, "broken.csv", { filter: "auto" });
  assert.equal(status, 422);
  assert.equal(body.errors[0].field, "file");
  expected = [(text, at) => text.includes("422") && at.endsWith("/inverse")];
  await page.setInputFiles("#rec-file", { name: "broken.csv", mimeType: "text/csv", buffer: table });
  await page.waitForSelector("#rec-rate-field:not([hidden])"); // no t_s column: the rate is asked for
  await page.click("#rec-form button[type=submit]");
  await page.waitForFunction(() => document.getElementById("rec-file-error").textContent !== "");
  assert.equal(await page.$eval("#rec-file-error", (e) => e.textContent), body.errors[0].message);
  assert.equal(await page.$eval("#rec-file", (e) => e.getAttribute("aria-invalid")), "true");
  assert.equal(await page.evaluate(() => document.activeElement.id), "rec-file");
  // A C3D file without POINT:UNITS: the unit is asked for, beside its field.
  const noUnits = readFileSync(fixture("no_point_units.c3d"));
  const named = await inverse(noUnits, "no_point_units.c3d", { filter: "auto", markers: { hands: ["A"], head: ["B"] } });
  assert.equal(named.body.errors[0].field, "units");
  await page.setInputFiles("#rec-file", fixture("no_point_units.c3d"));
  await page.waitForSelector("#rec-markers:not([hidden])");
  assert.match(await page.$eval("#rec-units-help", (e) => e.textContent), /does not say its unit/);
  await page.selectOption("#rec-hands", "A");
  await page.selectOption("#rec-head", "B");
  await page.click("#rec-form button[type=submit]");
  await page.waitForSelector("#rec-units-error:not([hidden])");
  assert.equal(await page.$eval("#rec-units-error", (e) => e.textContent), named.body.errors[0].message);
  expected = [];
});

check("a file over the service's 32 MiB is said so plainly, before sending and when the service refuses it", async () => {
  const plain = /the service takes at most 32 MiB at once/;
  const before = sent();
  await page.setInputFiles("#rec-file", { name: "long.csv", mimeType: "text/csv", buffer: Buffer.alloc(UPLOAD_LIMIT_BYTES + 1, 0x20) });
  await page.click("#rec-form button[type=submit]");
  await page.waitForSelector("#rec-file-error:not([hidden])");
  assert.match(await page.$eval("#rec-file-error", (e) => e.textContent), plain);
  assert.equal(sent(), before, "nothing sent");
  // A file of exactly the limit is sent, and the body with it is over: the service's 413.
  expected = [(text, at) => text.includes("413") && at.endsWith("/inverse")];
  await page.setInputFiles("#rec-file", { name: "long.csv", mimeType: "text/csv", buffer: Buffer.alloc(UPLOAD_LIMIT_BYTES, 0x20) });
  await page.click("#rec-form button[type=submit]");
  await page.waitForSelector("#rec-file-error:not([hidden])", { timeout: 60_000 });
  assert.match(await page.$eval("#rec-file-error", (e) => e.textContent), plain);
  assert.equal(sent(), before + 1, "sent");
  expected = [];
});

check("a shared link brings back the recorded swing's options, and asks for the file", async () => {
  const shared = watch(await context.newPage());
  await shared.goto(`${base}/?rec_filter=cutoff&rec_cutoff_hz=30&rec_hands=RGRIP&rec_head=HEAD`);
  await shared.waitForFunction(() => document.getElementById("rec-status").textContent.startsWith("Choose a recording"));
  assert.equal(await shared.$eval("#rec-filter", (e) => e.value), "cutoff");
  assert.equal(await shared.$eval("#rec-cutoff", (e) => e.value), "30");
  assert.equal(await shared.isVisible("#rec-url-note"), true);
  await shared.setInputFiles("#rec-file", SWING_C3D);
  await shared.waitForSelector("#rec-markers:not([hidden])");
  const picked = await markers(shared);
  assert.deepEqual([picked["rec-hands"], picked["rec-hands-2"], picked["rec-head"], picked["rec-hub"]], ["RGRIP", "", "HEAD", "STRN"]);
  await shared.close();
});

/** POST /shots with a file's bytes, as the page sends it. */
async function shotsApi(path, type, file) {
  const response = await fetch(new URL(path, base), { method: "POST", headers: { "content-type": type }, body: readFileSync(file) });
  assert.equal(response.status, 200);
  return response.json();
}

/** Sends the session form and waits for its table. */
async function computeSession(p, file) {
  await p.setInputFiles("#shots-file", file);
  await p.click("#shots-form button[type=submit]");
  await p.waitForFunction((name) => document.getElementById("shots-line").textContent.startsWith(name), file.split("/").pop());
}

async function sessionRows(p) {
  return p.$$eval("#shots-table tbody tr", (trs) => trs.map((tr) => ({ k: tr.dataset.kAlpha ?? null, text: tr.textContent })));
}

check("a session CSV loaded from disk, its geometry from the URL: each shot's Kα as the API's, plotted, its sensitivity in words", async () => {
  const session = watch(await context.newPage());
  await session.goto(`${base}/?delta_in=3&xi=1.1`);
  await session.waitForFunction(() => document.getElementById("shots-delta").value === "3");
  assert.equal(await session.$eval("#shots-delta-unit", (e) => e.value), "in");
  assert.equal(await session.$eval("#shots-xi", (e) => e.value), "1.1");
  const answer = await shotsApi("/shots?delta_in=3&xi=1.1", "text/csv", SESSION_MPH);
  await computeSession(session, SESSION_MPH);
  const rows = await sessionRows(session);
  assert.equal(rows.length, answer.shots.length);
  answer.shots.forEach((shot, i) => {
    if (shot.impact) assert.equal(Number(rows[i].k), shot.impact.k_alpha_n_m);
    else assert.ok(rows[i].text.includes(shot.error.field), rows[i].text);
  });
  const answered = answer.shots.filter((s) => s.impact);
  assert.equal(await session.$$eval("#figure-shots svg circle.shot", (c) => c.length), answered.length);
  const fastest = answered.reduce((a, b) => (b.club_speed_m_s > a.club_speed_m_s ? b : a));
  const change = fastest.sensitivity.k_alpha_n_m.delta_m * 0.01;
  const words = await session.$eval("#shots-sensitivity", (e) => e.textContent);
  assert.ok(
    words.includes(`1 cm more reach past the ball (δ) changes Kα by ${change > 0 ? "+" : ""}${written(change, 2)} N m`),
    words,
  );
  await axe(session, "1280 px, a session computed");
  await noHorizontalScroll(session, 1280);
  mkdirSync(shots, { recursive: true });
  await session.locator("#shots").screenshot({ path: join(shots, "shots-1280.png") });

  // An Open Connect stream: the heartbeat counted, the shot without club data named.
  const stream = await shotsApi("/shots?delta_in=3&xi=1.1", "application/json", OPEN_CONNECT);
  await computeSession(session, OPEN_CONNECT);
  assert.match(await session.$eval("#shots-line", (e) => e.textContent), /3 shots, 2 answered, 1 heartbeat counted/);
  const streamRows = await sessionRows(session);
  assert.equal(Number(streamRows[0].k), stream.shots[0].impact.k_alpha_n_m);
  assert.ok(streamRows[1].text.includes("ShotDataOptions.ContainsClubData"), streamRows[1].text);

  // A file the service cannot read as a session: its reason beside the file, focus there.
  expected = [(text, at) => text.includes("422") && at.includes("/shots?")];
  await session.setInputFiles("#shots-file", { name: "carry.csv", mimeType: "text/csv", buffer: Buffer.from("Date,Carry\n1,230\n") });
  await session.click("#shots-form button[type=submit]");
  await session.waitForSelector("#shots-file-error:not([hidden])");
  assert.match(await session.$eval("#shots-file-error", (e) => e.textContent), /no club-speed column/);
  assert.equal(await session.evaluate(() => document.activeElement.id), "shots-file");
  expected = [];
  await session.close();
});

check("at 1280 px: no accessibility violation (WCAG 2.1 A and AA, contrast included)", async () => {
  await axe(page, "1280 px, after the steps above");
  // The pictures of the README: a swing and a fit, opened from their URL.
  shown = watch(await context.newPage());
  await shown.goto(`${base}/?club_speed_mph=95&delta_in=3&xi=1.1&y_frac=0.4&${MACKENZIE_FIT}`);
  await waitForSwing(shown, firstState.k_alpha_n_m);
  await shown.waitForFunction(() => document.querySelector("#figure-error-map img")?.naturalWidth > 0, null, {
    timeout: 60_000,
  });
  await shown.setInputFiles("#rec-file", SWING_C3D);
  await shown.waitForSelector("#rec-markers:not([hidden])");
  await shown.click("#rec-form button[type=submit]");
  await waitForRecorded(shown, recorded.impact.k_alpha_n_m);
  await shown.evaluate(() => window.scrollTo(0, 0));
  await axe(shown, "1280 px");
  await noHorizontalScroll(shown, 1280);
  mkdirSync(shots, { recursive: true });
  await shown.screenshot({ path: join(shots, "page-1280.png") });
  await shown.screenshot({ path: join(shots, "page-1280-full.png"), fullPage: true });
  await shown.locator("#recorded").screenshot({ path: join(shots, "recorded-1280.png") });
});

check("at 375 px: one column, figures that scroll in their frames, still accessible", async () => {
  await shown.setViewportSize({ width: 375, height: 812 });
  // The frames become sideways-scrolling regions once they have been laid out again.
  await shown.waitForFunction(() =>
    [...document.querySelectorAll(".results:not([hidden]) .frame")].every((f) => f.getAttribute("role") === "region"),
  );
  await noHorizontalScroll(shown, 375);
  await axe(shown, "375 px");
  await shown.evaluate(() => window.scrollTo(0, 0));
  await shown.screenshot({ path: join(shots, "page-375.png") });
  await shown.screenshot({ path: join(shots, "page-375-full.png"), fullPage: true });
  await shown.locator("#recorded").screenshot({ path: join(shots, "recorded-375.png") });
});

check("no console error, and no request to another origin in the browser's own record", async () => {
  const resources = [];
  for (const p of context.pages()) {
    resources.push(...(await p.evaluate(() => performance.getEntriesByType("resource").map((e) => e.name))));
  }
  const elsewhere = [...requests, ...resources].filter((url) => new URL(url).origin !== origin);
  assert.deepEqual(elsewhere, []);
  assert.ok(requests.some((url) => url.endsWith("/page/app.js")), "the record holds the page's requests");
  assert.deepEqual(problems, []);
});

// --- Run -----------------------------------------------------------------------------------

let passed = 0;
let failed = 0;
for (const { name, run } of checks) {
  try {
    await run();
    passed += 1;
    console.log(`ok - ${name}`);
  } catch (err) {
    failed += 1;
    console.log(`not ok - ${name}\n  ${String(err && err.stack ? err.stack : err).replaceAll("\n", "\n  ")}`);
    break; // later checks build on this one's state
  }
}
await browser.close();
const skipped = checks.length - passed - failed;
console.log(`${passed} passed, ${failed} failed${skipped ? `, ${skipped} not run` : ""}`);
process.exit(failed ? 1 : 0);
