// The coach's page in a real browser: Debian's chromium, headless, driven by playwright-core.
// Run by tests/page.rs, which starts the service on 127.0.0.1:0 and passes
//   NEARIMPACT_BASE_URL      the service, e.g. http://127.0.0.1:41234
//   NEARIMPACT_SCREENSHOTS   where to save the screenshots
//   NEARIMPACT_CHROMIUM      the browser (default /usr/bin/chromium)
// Every expected number is the API's own answer for the same swing, asked here directly, or
// the paper's (model.md §5: Kα = −43.4 N m at 100 mph, ξ = 1, y = 0.5 y_max).

import assert from "node:assert/strict";
import { mkdirSync, readFileSync } from "node:fs";
import { createRequire } from "node:module";
import { join } from "node:path";
import { chromium } from "playwright-core";

const base = process.env.NEARIMPACT_BASE_URL;
const shots = process.env.NEARIMPACT_SCREENSHOTS;
const executablePath = process.env.NEARIMPACT_CHROMIUM || "/usr/bin/chromium";
if (!base || !shots) {
  console.error("set NEARIMPACT_BASE_URL and NEARIMPACT_SCREENSHOTS");
  process.exit(2);
}
const origin = new URL(base).origin;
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

async function couples(swing) {
  const { status, body } = await api("/couples", { swing });
  assert.equal(status, 200, JSON.stringify(body));
  return body;
}

/** A number as the page writes it with `decimals` decimals: a true minus sign. */
function written(value, decimals) {
  return value.toFixed(decimals).replace("-", "\u2212");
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

check("at 1280 px: no accessibility violation (WCAG 2.1 A and AA, contrast included)", async () => {
  await axe(page, "1280 px, after the steps above");
  // The pictures of the README: a swing and a fit, opened from their URL.
  shown = watch(await context.newPage());
  await shown.goto(`${base}/?club_speed_mph=95&delta_in=3&xi=1.1&y_frac=0.4&${MACKENZIE_FIT}`);
  await waitForSwing(shown, firstState.k_alpha_n_m);
  await shown.waitForFunction(() => document.querySelector("#figure-error-map img")?.naturalWidth > 0, null, {
    timeout: 60_000,
  });
  await axe(shown, "1280 px");
  await noHorizontalScroll(shown, 1280);
  mkdirSync(shots, { recursive: true });
  await shown.screenshot({ path: join(shots, "page-1280.png") });
  await shown.screenshot({ path: join(shots, "page-1280-full.png"), fullPage: true });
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
