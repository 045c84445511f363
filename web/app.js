// The page: its sections, and their state in the URL, so that a coach can bookmark or send a
// swing and back/forward step through what was computed.
//
// Each section (One swing, Fit a measurement, A recorded swing, A launch-monitor session) is
// an object with
//   owns(name)      whether a URL parameter is the section's
//   key(params)     the section's part of the URL, canonical; null when it shows nothing
//   fill(params)    puts that state into the section's form
//   read()          the form as URL parameters, or null after marking what is wrong in it
//   run(signal, {reveal})  computes from the form and shows the result (reveal: move focus
//                   to it); abandoned when `signal` aborts
//   clear()         hides the section's results
// and is handed `submit(section, params)`, which records a new state in the history and
// computes it.

import { createSwingSection } from "./swing.js";
import { createFitSection } from "./fit.js";
import { createRecordedSection } from "./recorded.js";
import { createShotsSection } from "./shots.js";

const sections = [];
// What each section shows or is computing: its key and the controller that cancels it.
const shown = new Map();

/** Brings every section to the state of `params`; `forced` recomputes even when unchanged. */
function apply(params, forced = null, reveal = false) {
  for (const section of sections) {
    const key = section.key(params);
    const current = shown.get(section);
    if (section !== forced && current && current.key === key) continue;
    current?.controller.abort();
    section.fill(params);
    if (key === null) {
      shown.delete(section);
      section.clear();
      continue;
    }
    const controller = new AbortController();
    shown.set(section, { key, controller });
    Promise.resolve()
      .then(() => section.run(controller.signal, { reveal: section === forced && reveal }))
      .catch(failed);
  }
}

/** The URL of the page with `params`, each section's in the order of the sections. */
function urlOf(params) {
  const ordered = new URLSearchParams();
  for (const section of sections) {
    for (const [name, value] of params) {
      if (section.owns(name)) ordered.append(name, value);
    }
  }
  const query = ordered.toString();
  return { url: query ? `/?${query}` : "/", params: ordered };
}

/** A section's new state `own`: recorded as a new history entry, then computed. */
function submit(section, own, { reveal = false } = {}) {
  const merged = new URLSearchParams();
  for (const [name, value] of new URLSearchParams(location.search)) {
    if (!section.owns(name)) merged.append(name, value);
  }
  for (const [name, value] of own) merged.append(name, value);
  const { url, params } = urlOf(merged);
  if (url !== location.pathname + location.search) {
    history.pushState(null, "", url);
  }
  apply(params, section, reveal);
}

/** A failure of the page itself (a bug, not an answer of the service): said, not swallowed. */
function failed(err) {
  const el = document.getElementById("page-error");
  el.textContent = `Something went wrong on this page (${err?.message ?? err}). Reload it to try again.`;
  el.hidden = false;
}

function start() {
  window.addEventListener("error", (event) => failed(event.error ?? event.message));
  window.addEventListener("unhandledrejection", (event) => failed(event.reason));
  const swing = createSwingSection({ submit });
  const fit = createFitSection({ submit, takeIntoSwing: (cell) => swing.take(cell) });
  const shots = createShotsSection();
  const recorded = createRecordedSection({
    submit,
    takeIntoSwing: (cell) => swing.take(cell),
    takeIntoFit: (measured) => fit.take(measured),
    takeIntoShots: (geometry) => shots.take(geometry),
  });
  sections.push(swing, fit, recorded, shots);
  window.addEventListener("popstate", () => apply(new URLSearchParams(location.search)));
  apply(new URLSearchParams(location.search));
}

start();
