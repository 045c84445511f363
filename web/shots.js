// "A launch-monitor session": a session file from disk (a CSV export, or Open Connect JSON)
// posted whole to POST /shots with the form's geometry (prefilled from the URL's δ, ξ and y,
// the parameters of One swing), each shot's couples as a table, Kα against the club speed
// drawn here as SVG, and what moves Kα in words. The file is not part of the URL, so the
// section computes when its form is sent, not when the URL changes.

import { scrollsSideways } from "./figures.js";
import { ask, readInputs, showFieldError, statusLine } from "./form.js";
import { M_PER_IN, M_S_PER_MPH, fixed, rounded } from "./format.js";

// The URL parameters of One swing that give the geometry, and the unit each puts in the form.
const GEOMETRY = [
  { param: "delta_cm", input: "shots-delta", unit: ["shots-delta-unit", "cm"] },
  { param: "delta_in", input: "shots-delta", unit: ["shots-delta-unit", "in"] },
  { param: "xi", input: "shots-xi" },
  { param: "y_frac", input: "shots-y", unit: ["shots-y-unit", "frac"] },
  { param: "y_in", input: "shots-y", unit: ["shots-y-unit", "in"] },
];

// The input of each query parameter the service may name in an error.
const QUERY_INPUTS = {
  delta_m: "shots-delta",
  delta_in: "shots-delta",
  xi: "shots-xi",
  y_frac: "shots-y",
  y_in: "shots-y",
  speed_unit: "shots-unit",
};

export function createShotsSection() {
  const el = (id) => document.getElementById(id);
  const form = el("shots-form");
  const status = statusLine(el("shots-status"));
  const results = el("shots-results");
  const file = el("shots-file");
  let controller = null;

  // The query's fields are the form's; whatever else the service names is in the file.
  const inputFor = (field) => el(QUERY_INPUTS[field] ?? "shots-file");

  form.addEventListener("submit", (event) => {
    event.preventDefault();
    compute().catch((err) => status.say(`The session could not be read (${err.message}).`, true));
  });

  async function compute() {
    controller?.abort();
    controller = new AbortController();
    const values = readInputs(form, [el("shots-delta"), el("shots-xi"), el("shots-y")]);
    if (!values) return;
    const chosen = file.files[0];
    if (!chosen) {
      showFieldError(file, "Choose the session's file first.");
      file.focus();
      status.say("Choose a session file, then compute.", true);
      return;
    }
    const text = await chosen.text();
    // An export's header row never starts with a bracket; a JSON document always does.
    const type = /^\s*[[{]/.test(text) ? "application/json" : "text/csv";
    const query = geometryQuery(values);
    const answer = await ask(`/shots${query ? `?${query}` : ""}`, new Blob([text], { type }), {
      signal: controller.signal,
      form,
      status,
      results,
      working: "Computing each shot…",
      what: "compute this session",
      inputFor,
      hide: () => (results.hidden = true),
    });
    if (!answer) return;
    show(answer, chosen.name);
  }

  function geometryQuery([delta, xi, y]) {
    const q = new URLSearchParams();
    if (delta !== null) {
      if (el("shots-delta-unit").value === "in") q.set("delta_in", delta);
      else q.set("delta_m", delta / 100);
    }
    if (xi !== null) q.set("xi", xi);
    if (y !== null) q.set(el("shots-y-unit").value === "in" ? "y_in" : "y_frac", y);
    if (el("shots-unit").value) q.set("speed_unit", el("shots-unit").value);
    return q.toString();
  }

  function show({ shots, heartbeats }, name) {
    const answered = shots.filter((s) => s.impact);
    const tbody = el("shots-table").querySelector("tbody");
    tbody.replaceChildren(...shots.map(row));
    const first = answered[0]?.impact;
    el("shots-line").textContent =
      `${name}: ${shots.length} shot${shots.length === 1 ? "" : "s"}, ${answered.length} answered` +
      (heartbeats ? `, ${heartbeats} heartbeat${heartbeats === 1 ? "" : "s"} counted` : "") +
      (first ? `; δ = ${fixed(first.delta_m * 100, 2)} cm, ξ = ${fixed(first.xi, 2)}, y/y_max = ${fixed(first.y_frac, 2)}.` : ".");
    const fastest = answered.reduce((a, b) => (b.club_speed_m_s > (a?.club_speed_m_s ?? 0) ? b : a), null);
    const svg = el("shots-plot");
    svg.replaceChildren();
    el("figure-shots").hidden = !answered.length;
    if (answered.length) plot(svg, answered, fastest);
    scrollsSideways(el("figure-shots").querySelector(".frame"));
    el("shots-sensitivity").replaceChildren(...(fastest ? sensitivityInWords(fastest) : []));
    results.hidden = false;
    status.say(`Computed ${answered.length} of ${shots.length} shots.`, false, true);
    el("shots-results-title").focus();
  }

  return {
    owns: () => false,
    key: () => null,
    /** The geometry of the URL (One swing's δ, ξ, y), where it gives any. */
    fill(params) {
      for (const g of GEOMETRY) {
        if (!params.has(g.param)) continue;
        el(g.input).value = params.get(g.param);
        if (g.unit) el(g.unit[0]).value = g.unit[1];
      }
    },
    read: () => null,
    run: async () => {},
    // The results are a file's, not the URL's: another section's change leaves them.
    clear: () => {},
    /** A golfer's geometry (a recorded swing's `identified` δ, ξ and y/y_max) into the form. */
    take({ delta_m, xi, y_frac }) {
      el("shots-delta-unit").value = "cm";
      el("shots-delta").value = rounded(delta_m * 100, 2);
      el("shots-xi").value = rounded(xi, 3);
      el("shots-y-unit").value = "frac";
      el("shots-y").value = rounded(y_frac, 3);
      status.say("The recorded golfer's δ, ξ and ball position are set: choose a session file and compute.");
      el("shots-title").scrollIntoView();
      el("shots-delta").focus();
    },
  };
}

function cell(text, header = false) {
  const td = document.createElement(header ? "th" : "td");
  if (header) td.scope = "row";
  td.textContent = text;
  return td;
}

function row(shot) {
  const tr = document.createElement("tr");
  tr.append(cell(String(shot.shot), true));
  if (!shot.impact) {
    const why = cell(`No couples: ${shot.error.field} — ${shot.error.message}`);
    why.colSpan = 5;
    why.className = "shot-error";
    tr.append(why);
    return tr;
  }
  const s = shot.impact;
  tr.dataset.kAlpha = String(s.k_alpha_n_m);
  tr.append(
    cell(`${fixed(s.club_speed_m_s / M_S_PER_MPH, 1)} mph`),
    cell(`${fixed(s.k_alpha_n_m, 1)} N m`),
    cell(`${fixed(s.k_theta_n_m, 1)} N m`),
    cell(`${fixed(s.force_n, 0)} N`),
    cell(`${fixed(s.moment_of_force_n_m, 1)} N m`),
  );
  return tr;
}

/** A change of Kα in words: "by −1.3 N m". */
function by(change) {
  return `by ${change > 0 ? "+" : ""}${fixed(change, 2)} N m`;
}

function sensitivityInWords(shot) {
  const d = shot.sensitivity.k_alpha_n_m;
  const mph = fixed(shot.club_speed_m_s / M_S_PER_MPH, 1);
  const lines = [
    `At shot ${shot.shot} (${mph} mph), Kα = ${fixed(shot.impact.k_alpha_n_m, 1)} N m.`,
    `1 mph more club speed changes Kα ${by(d.club_speed_m_s * M_S_PER_MPH)}.`,
    `1 cm more reach past the ball (δ) changes Kα ${by(d.delta_m * 0.01)}; 1 in, ${by(d.delta_m * M_PER_IN)}.`,
    `A path 0.1 flatter (ξ + 0.1) changes Kα ${by(d.xi * 0.1)}.`,
    `Meeting the ball a tenth of the line later (y/y_max + 0.1) changes Kα ${by(d.y_frac * 0.1)}.`,
  ];
  return lines.map((text) => {
    const li = document.createElement("li");
    li.textContent = text;
    return li;
  });
}

// The plot's elements are made in the namespace of the page's own <svg> (which the HTML parser
// gives it), so that no script names it.
let svgNamespace = "";

function node(name, attributes, text) {
  const n = document.createElementNS(svgNamespace, name);
  for (const [k, v] of Object.entries(attributes)) n.setAttribute(k, String(v));
  if (text !== undefined) n.textContent = text;
  return n;
}

/** About six round steps across [lo, hi]. */
function ticks(lo, hi) {
  const raw = (hi - lo) / 6;
  const step = [1, 2, 5, 10].map((m) => m * 10 ** Math.floor(Math.log10(raw))).find((s) => s >= raw);
  const out = [];
  for (let t = Math.ceil(lo / step) * step; t <= hi + step * 1e-9; t += step) out.push(Math.round(t / step) * step);
  return out;
}

/**
 * Draws into `svg` Kα of each answered shot against its club speed (mph), and Kα ∝ v² through
 * `fastest`: at fixed geometry the couples scale with the speed squared (model.md §2–4).
 */
function plot(svg, answered, fastest) {
  svgNamespace = svg.namespaceURI;
  const [w, h, left, right, top, bottom] = [640, 320, 64, 16, 16, 48];
  const mph = (s) => s.impact.club_speed_m_s / M_S_PER_MPH;
  const speeds = answered.map(mph);
  let [x0, x1] = [Math.min(...speeds), Math.max(...speeds)];
  const padX = Math.max(2, (x1 - x0) * 0.1);
  [x0, x1] = [Math.max(0, x0 - padX), x1 + padX];
  const kAt = (v) => fastest.impact.k_alpha_n_m * (v / mph(fastest)) ** 2;
  const ks = [...answered.map((s) => s.impact.k_alpha_n_m), kAt(x0), kAt(x1)];
  let [y0, y1] = [Math.min(...ks), Math.max(...ks)];
  const padY = Math.max(1, (y1 - y0) * 0.1);
  [y0, y1] = [y0 - padY, y1 + padY];
  const X = (v) => left + ((v - x0) / (x1 - x0)) * (w - left - right);
  const Y = (k) => top + ((y1 - k) / (y1 - y0)) * (h - top - bottom);
  svg.setAttribute("viewBox", `0 0 ${w} ${h}`);
  svg.setAttribute(
    "aria-label",
    `Kα against club-head speed for ${answered.length} shots, from ${fixed(Math.min(...speeds), 1)} to ${fixed(Math.max(...speeds), 1)} mph`,
  );
  for (const t of ticks(x0, x1)) {
    svg.append(node("line", { x1: X(t), x2: X(t), y1: top, y2: h - bottom, class: "grid" }));
    svg.append(node("text", { x: X(t), y: h - bottom + 18, "text-anchor": "middle" }, fixed(t, 0)));
  }
  for (const t of ticks(y0, y1)) {
    svg.append(node("line", { x1: left, x2: w - right, y1: Y(t), y2: Y(t), class: "grid" }));
    svg.append(node("text", { x: left - 8, y: Y(t) + 4, "text-anchor": "end" }, fixed(t, 0)));
  }
  svg.append(node("rect", { x: left, y: top, width: w - left - right, height: h - top - bottom, class: "axes" }));
  svg.append(node("text", { x: (left + w - right) / 2, y: h - 8, "text-anchor": "middle" }, "Club-head speed (mph)"));
  svg.append(
    node("text", { x: 14, y: (top + h - bottom) / 2, "text-anchor": "middle", transform: `rotate(-90 14 ${(top + h - bottom) / 2})` }, "Kα (N m)"),
  );
  const curve = Array.from({ length: 41 }, (_, i) => x0 + ((x1 - x0) * i) / 40)
    .map((v, i) => `${i ? "L" : "M"}${X(v).toFixed(1)},${Y(kAt(v)).toFixed(1)}`)
    .join("");
  svg.append(node("path", { d: curve, class: "v-squared" }));
  for (const s of answered) {
    const dot = node("circle", { cx: X(mph(s)), cy: Y(s.impact.k_alpha_n_m), r: 5, class: "shot" });
    dot.append(node("title", {}, `Shot ${s.shot}: ${fixed(mph(s), 1)} mph, Kα ${fixed(s.impact.k_alpha_n_m, 1)} N m`));
    svg.append(dot);
  }
}
