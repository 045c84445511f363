// "Fit a measurement": a measured force, moment and couple at a speed, the model's best swing
// for each δ (POST /fit) as a table, the error map (Fig. 15), and one click to take a row
// into "One swing". A recorded swing's values at impact can be taken into it.

import { ask, clearErrors, readInputs, statusLine } from "./form.js";
import { clearFigure, showFigure } from "./figures.js";
import { M_PER_IN, M_S_PER_MPH, fixed, rounded } from "./format.js";

// MacKenzie's golfer (model.md §6), which an empty field takes.
const MACKENZIE = { force_n: 456, moment_of_force_n_m: 55.8, k_alpha_n_m: -59.1, club_speed_mph: 116.5 };

const FIELDS = [
  { id: "fit-force", param: "fit_force_n", api: "force_n" },
  { id: "fit-moment", param: "fit_moment_of_force_n_m", api: "moment_of_force_n_m" },
  { id: "fit-couple", param: "fit_k_alpha_n_m", api: "k_alpha_n_m" },
];
const SPEED = { id: "fit-speed", units: { mph: "fit_club_speed_mph", m_s: "fit_club_speed_m_s" } };
const REALIZABLE = "fit_realizable_only";
const PARAMS = [...FIELDS.map((f) => f.param), ...Object.values(SPEED.units), REALIZABLE];

export function createFitSection({ submit, takeIntoSwing }) {
  const form = document.getElementById("fit-form");
  const status = statusLine(document.getElementById("fit-status"));
  const results = document.getElementById("fit-results");
  const speedUnit = document.getElementById("fit-speed-unit");
  const realizable = document.getElementById("fit-realizable");
  const input = (id) => document.getElementById(id);

  const section = {
    owns: (name) => PARAMS.includes(name),

    key(params) {
      const own = PARAMS.filter((p) => params.has(p));
      return own.length ? own.map((p) => `${p}=${params.get(p)}`).join("&") : null;
    },

    fill(params) {
      for (const f of FIELDS) input(f.id).value = params.get(f.param) ?? "";
      const [unit, param] =
        Object.entries(SPEED.units).find(([, p]) => params.has(p)) ?? Object.entries(SPEED.units)[0];
      speedUnit.value = unit;
      input(SPEED.id).value = params.get(param) ?? "";
      realizable.checked = params.get(REALIZABLE) === "1";
      clearErrors(form);
    },

    /** Every field is written, empty or not: a fit that was run is part of the page's state. */
    read() {
      const values = readAll();
      if (!values) return null;
      const params = new URLSearchParams();
      const names = [...FIELDS.map((f) => f.param), SPEED.units[speedUnit.value]];
      names.forEach((name, i) => params.set(name, values[i] === null ? "" : String(values[i])));
      if (realizable.checked) params.set(REALIZABLE, "1");
      return params;
    },

    async run(signal, { reveal = false } = {}) {
      const request = fitRequest();
      if (!request) {
        hideResults();
        status.say("Correct the marked field, then fit again.", true);
        return;
      }
      const fit = await ask("/fit", request, {
        signal,
        form,
        status,
        results,
        working: "Searching the model for the closest swings…",
        what: "fit this measurement",
        inputFor,
        hide: hideResults,
      });
      if (!fit) return;
      showTable(fit, request);
      results.hidden = false;
      const best = fit.best;
      status.say(
        `Fitted: the closest swing is δ = ${fixed(best.delta_m / M_PER_IN, 2)} in, ξ = ${fixed(best.xi, 3)}, ` +
          `y/y_max = ${fixed(best.y_frac, 3)}, within ${fixed(100 * best.error, 1)} %.`,
        false,
        true,
      );
      if (reveal) document.getElementById("fit-results-title").focus();
      showFigure(
        document.getElementById("figure-error-map"),
        "/fit?figure=error_map",
        request,
        `One panel per δ (${fit.per_delta.map((f) => `${fixed(f.delta_m / M_PER_IN, 2)} in`).join(", ")}), ` +
          `each a map of the error E over y/y_max and ξ, darker where the model comes closer to ` +
          `the measurement (a colour bar gives log10 E); each panel's best swing is marked.`,
        { signal },
      );
    },

    clear() {
      hideResults();
      status.say("");
    },

    /** Takes measured values at impact (force, moment, couple, speed in m/s) into the form and fits them. */
    take({ force_n, moment_of_force_n_m, k_alpha_n_m, club_speed_m_s }) {
      input("fit-force").value = rounded(force_n, 1);
      input("fit-moment").value = rounded(moment_of_force_n_m, 2);
      input("fit-couple").value = rounded(k_alpha_n_m, 2);
      const mph = speedUnit.value === "mph";
      input(SPEED.id).value = mph ? rounded(club_speed_m_s / M_S_PER_MPH, 2) : rounded(club_speed_m_s, 3);
      const params = section.read();
      if (params) submit(section, params, { reveal: true });
    },
  };

  /** The numbers of the form, the speed last (`null` where empty), or null after marking what is not a number. */
  function readAll() {
    return readInputs(form, [...FIELDS.map((f) => input(f.id)), input(SPEED.id)]);
  }

  /** The API request, or null after marking a field that is not a number. */
  function fitRequest() {
    const values = readAll();
    if (!values) return null;
    const measured = {};
    FIELDS.forEach((f, i) => {
      measured[f.api] = values[i] ?? MACKENZIE[f.api];
    });
    const speed = values[FIELDS.length];
    if (speedUnit.value === "mph") {
      measured.club_speed_mph = speed ?? MACKENZIE.club_speed_mph;
    } else {
      measured.club_speed_m_s = speed ?? MACKENZIE.club_speed_mph * M_S_PER_MPH;
    }
    return { measured, realizable_only: realizable.checked };
  }

  function inputFor(field) {
    const name = String(field).replace(/^measured\./, "");
    if (name.startsWith("club_speed")) return input(SPEED.id);
    const found = FIELDS.find((f) => f.api === name);
    return found ? input(found.id) : null;
  }

  function hideResults() {
    results.hidden = true;
    clearFigure(document.getElementById("figure-error-map"));
  }

  /** One row per δ; the best one marked; a button per row that takes it into One swing. */
  function showTable(fit, request) {
    const unit = "club_speed_mph" in request.measured ? "mph" : "m_s";
    const speed = String(request.measured[unit === "mph" ? "club_speed_mph" : "club_speed_m_s"]);
    const bestError = Math.min(...fit.per_delta.map((f) => f.error));
    const rows = fit.per_delta.map((cell) => {
      const tr = document.createElement("tr");
      const best = cell.error === bestError;
      if (best) tr.className = "best";
      const inches = fixed(cell.delta_m / M_PER_IN, 2);
      const cells = [
        `${inches} in / ${fixed(cell.delta_m * 100, 2)} cm`,
        fixed(cell.xi, 3),
        fixed(cell.y_frac, 3),
        `${fixed(100 * cell.error, 1)} %`,
        `${fixed(cell.force_n, 1)} N`,
        `${fixed(cell.moment_of_force_n_m, 1)} N m`,
        `${fixed(cell.k_alpha_n_m, 1)} N m`,
        cell.realizable ? "yes" : "no",
      ];
      for (const [i, text] of cells.entries()) {
        const td = document.createElement(i === 0 ? "th" : "td");
        if (i === 0) td.scope = "row";
        td.textContent = text;
        if (i === 0 && best) {
          const mark = document.createElement("span");
          mark.className = "best-mark";
          mark.textContent = "the best";
          td.append(mark);
        }
        tr.append(td);
      }
      const button = document.createElement("button");
      button.type = "button";
      button.className = "small";
      button.append("Try in One swing");
      const which = document.createElement("span");
      which.className = "visually-hidden";
      which.textContent = ` (δ = ${inches} in)`;
      button.append(which);
      button.addEventListener("click", () =>
        takeIntoSwing({ speedUnit: unit, speed, delta_m: cell.delta_m, xi: cell.xi, y_frac: cell.y_frac }),
      );
      const td = document.createElement("td");
      td.append(button);
      tr.append(td);
      return tr;
    });
    document.querySelector("#fit-table tbody").replaceChildren(...rows);
  }

  form.addEventListener("submit", (event) => {
    event.preventDefault();
    const params = section.read();
    if (params) submit(section, params, { reveal: false });
    else status.say("Correct the marked field, then fit again.", true);
  });

  return section;
}
