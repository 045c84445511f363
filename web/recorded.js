// "A recorded swing": a C3D or CSV file from disk, its markers picked from its own labels
// (read by the service, POST /inspect, with each label's description and valid frames and the
// reader's warnings), sent as multipart/form-data to POST /inverse; the values at impact with their standard
// errors, which are model-free and which model-based, the swing read off the recording with
// the model beside it, and the torques figure (Fig. 14). Its URL parameters are the options
// only (rec_…): a file cannot live in a URL.

import { ApiError, postJson } from "./api.js";
import { ask, clearErrors, readInputs, showFieldError, statusLine } from "./form.js";
import { clearFigure, showFigure } from "./figures.js";
import { G_M_S2, M_PER_IN, M_S_PER_MPH, fixed, rounded, withError } from "./format.js";

// The service's upload limit (`UPLOAD_LIMIT_BYTES`; tests/page.rs holds the two equal).
const UPLOAD_LIMIT_BYTES = 32 * 1024 * 1024;

const PARAM = {
  filter: "rec_filter",
  cutoff: "rec_cutoff_hz",
  estimator: "rec_estimator",
  impact: "rec_impact_t_s",
  units: "rec_units",
  rate: "rec_frame_rate_hz",
};
// The roles of the markers, their URL parameter (repeated, one per label), and the labels
// chosen by default when a file has them (the usual names of a golf marker set).
const ROLES = [
  { role: "hands", param: "rec_hands", usual: [/^L_?GRIP$/i, /^R_?GRIP$/i], required: true },
  { role: "head", param: "rec_head", usual: [/^(CLUB_?)?HEAD$/i], required: true },
  { role: "hub", param: "rec_hub", usual: [/^STRN$/i], required: false },
];

const DETECTED = {
  contact: "the ball's touch, read off the head slowing after the last frame before it",
  peak_speed: "the frame of the head's peak speed (the recording shows no contact)",
  given: "the frame nearest the time given",
};
const CUTOFF = {
  given: "as given",
  residual_analysis: "chosen by residual analysis against the noise measured near impact",
  highest_cutoff: "no measurable noise, so the highest cutoff, a quarter of the frame rate",
  lowest_cutoff: "the paths mostly noise, so the lowest cutoff",
};
const ESTIMATORS = {
  local_polynomial: "a polynomial in time fitted to the frames around impact",
  pendulum_fit: "the model's constant-couple double pendulum fitted to the grip and head near impact",
};
// The answer's blocks, in words, for a `provenance` that lists them by kind.
const BLOCKS = {
  frames: "the frames",
  plane: "the swing plane",
  club: "the club's length",
  identified: "the swing read off the recording",
  hub_motion: "the sternum's motion",
  pendulum: "the fitted pendulum",
  model: "the model's values",
  agreement: "their agreement with the recording",
};
const BASIS = {
  model_free: "model-free, from the recorded positions and rigid-body mechanics alone",
  model_based: "model-based, from the model's equations of motion fitted to the frames as well as the positions",
};

/** Kα in words, only as far as its standard error lets the recording tell its sign. */
function coupleInWords(kAlpha, se) {
  if (kAlpha + 2 * se < 0) {
    return "Negative: the hands hold the club back while it whips through, as the paper's model says they must.";
  }
  if (kAlpha - 2 * se > 0) return "Positive: the hands twist the club forwards, adding to its release.";
  return "Not told from zero: within two standard errors the recording cannot say whether the hands hold the club back or twist it forwards.";
}

/** How far `model` lies from `recorded`, in the recording's standard errors (null without one). */
function standardErrors(model, recorded, se) {
  if (model === undefined || recorded === undefined || !(se > 0)) return null;
  return Math.abs(model - recorded) / se;
}

/** Within 2 standard errors, within 4, or beyond. */
function tier(within) {
  return within <= 2 ? "close" : within <= 4 ? "near" : "far";
}

const AGREEMENT = {
  close: { cell: "within 2 SE", verdict: "every value lies within two of the recording's standard errors" },
  near: { cell: "2–4 SE", verdict: "a value lies two to four of the recording's standard errors away" },
  far: { cell: "beyond 4 SE", verdict: "a value lies more than four of the recording's standard errors away: the model does not describe this swing within its errors" },
};

export function createRecordedSection({ submit, takeIntoSwing, takeIntoFit, takeIntoShots }) {
  const form = document.getElementById("rec-form");
  const status = statusLine(document.getElementById("rec-status"));
  const results = document.getElementById("rec-results");
  const figure = document.getElementById("figure-recorded-torques");
  const input = (id) => document.getElementById(id);
  const file = input("rec-file");
  const filter = input("rec-filter");
  const cutoff = input("rec-cutoff");
  const estimator = input("rec-estimator");
  const selects = (role) => [input(`rec-${role}`), input(`rec-${role}-2`)];
  // What the chosen file is, read when it is chosen: {kind, labels, units, hasTime} or {error}.
  let inspected = Promise.resolve(null);
  // The markers the URL asks for, chosen once a file that has them is read.
  let wanted = {};
  // The last answer, for the buttons that take it elsewhere.
  let last = null;

  const section = {
    owns: (name) => name.startsWith("rec_"),

    key(params) {
      const own = [...params].filter(([name]) => name.startsWith("rec_"));
      return own.length ? own.map(([n, v]) => `${n}=${v}`).join("&") : null;
    },

    fill(params) {
      filter.value = ["none", "cutoff"].includes(params.get(PARAM.filter)) ? params.get(PARAM.filter) : "auto";
      cutoff.value = params.get(PARAM.cutoff) ?? "";
      cutoff.disabled = filter.value !== "cutoff";
      estimator.value = Object.hasOwn(ESTIMATORS, params.get(PARAM.estimator)) ? params.get(PARAM.estimator) : "auto";
      input("rec-impact").value = params.get(PARAM.impact) ?? "";
      input("rec-units").value = params.get(PARAM.units) ?? "";
      input("rec-rate").value = params.get(PARAM.rate) ?? "";
      wanted = Object.fromEntries(ROLES.map(({ role, param }) => [role, params.getAll(param)]));
      inspected.then((info) => info?.labels && chooseMarkers(info.labels));
      clearErrors(form);
    },

    /** The options as URL parameters (the smoothing always, so that an analysis is a state). */
    read() {
      const values = readNumbers();
      if (!values) return null;
      const params = new URLSearchParams({ [PARAM.filter]: filter.value });
      const [cut, impact, rate] = values;
      if (filter.value === "cutoff") params.set(PARAM.cutoff, String(cut));
      if (estimator.value !== "auto") params.set(PARAM.estimator, estimator.value);
      if (impact !== null) params.set(PARAM.impact, String(impact));
      if (input("rec-units").value) params.set(PARAM.units, input("rec-units").value);
      if (rate !== null) params.set(PARAM.rate, String(rate));
      for (const { role, param, required } of ROLES) {
        for (const label of chosen(role)) params.append(param, label);
        // An optional role left empty among a file's markers is said so, so that the link does
        // not bring back its usual marker.
        if (!required && chosen(role).length === 0 && !input("rec-markers").hidden) params.append(param, "");
      }
      return params;
    },

    async run(signal, { reveal = false } = {}) {
      const info = await inspected;
      if (!info) {
        hideResults();
        status.say("Choose a recording to analyse it with these options.");
        return;
      }
      if (info.error) showFieldError(file, info.error);
      const body = info.error ? null : request(info);
      if (!body) {
        hideResults();
        status.say("Correct the marked field, then analyse again.", true);
        return;
      }
      const answer = await ask("/inverse", body, {
        signal,
        form,
        status,
        results,
        working: `Analysing ${file.files[0].name}…`,
        what: "analyse this recording",
        inputFor,
        hide: hideResults,
        explain,
      });
      if (!answer) return;
      last = answer;
      show(answer);
      results.hidden = false;
      const { k_alpha_n_m: k, uncertainty } = answer.impact;
      status.say(`Analysed: the couple at the hands at impact is ${withError(k, uncertainty.k_alpha_n_m)} N m.`, false, true);
      if (reveal) input("rec-results-title").focus();
      showFigure(figure, "/inverse?figure=torques", body, torquesAlt(answer.impact), { signal });
    },

    clear() {
      hideResults();
      status.say("");
    },
  };

  /** The cutoff, impact time and frame rate typed (`null` where empty), or null after marking what is wrong. */
  function readNumbers() {
    const values = readInputs(form, [cutoff, input("rec-impact"), input("rec-rate")]);
    if (values && filter.value === "cutoff" && values[0] === null) {
      showFieldError(cutoff, "Give the cutoff in Hz, or let the data choose it.");
      cutoff.focus();
      return null;
    }
    return values;
  }

  /** The multipart body for the file and the form, or null after marking what is wrong. */
  function request(info) {
    const values = readNumbers();
    if (!values) return null;
    const chosenFile = file.files[0];
    if (chosenFile.size > UPLOAD_LIMIT_BYTES) {
      showFieldError(file, tooLarge(chosenFile.size));
      file.focus();
      return null;
    }
    const [cut, impact, rate] = values;
    const options = { filter: filter.value === "cutoff" ? { cutoff_hz: cut } : filter.value };
    if (impact !== null) options.impact_t_s = impact;
    if (estimator.value !== "auto") options.impact_estimator = estimator.value;
    if (info.kind === "c3d") {
      const missing = ROLES.find(({ role, required }) => required && chosen(role).length === 0);
      if (missing) {
        showFieldError(input(`rec-${missing.role}`), "Choose its marker from the file's labels.");
        input(`rec-${missing.role}`).focus();
        return null;
      }
      options.markers = {};
      for (const { role } of ROLES) {
        if (chosen(role).length) options.markers[role] = chosen(role);
      }
      if (input("rec-units").value) options.units = input("rec-units").value;
    } else if (rate !== null) {
      options.frame_rate_hz = rate;
    }
    const body = new FormData();
    body.append("file", chosenFile);
    body.append("request", JSON.stringify(options));
    return body;
  }

  /** The labels chosen for `role`, each once. */
  function chosen(role) {
    return [...new Set(selects(role).map((s) => s.value).filter(Boolean))];
  }

  /**
   * What `chosenFile` is: for a C3D file (the key 0x50 in its second byte), what the service
   * reads in it (POST /inspect: labels, descriptions, valid frames, units, warnings); for a
   * CSV table, whether its header row has a `t_s` column.
   */
  async function inspect(chosenFile) {
    if (!chosenFile) return null;
    const head = new Uint8Array(await chosenFile.slice(0, 2).arrayBuffer());
    if (head[1] !== 0x50) {
      const firstLine = (await chosenFile.slice(0, 4096).text()).split(/\r?\n/, 1)[0];
      const columns = firstLine.split(",").map((c) => c.trim().replace(/^"|"$/g, ""));
      return { kind: "csv", hasTime: columns.includes("t_s") };
    }
    if (chosenFile.size > UPLOAD_LIMIT_BYTES) return { kind: "c3d", error: tooLarge(chosenFile.size) };
    const body = new FormData();
    body.append("file", chosenFile);
    try {
      return { kind: "c3d", ...(await postJson("/inspect", body)) };
    } catch (err) {
      const why = err.errors?.[0]?.message ?? err.message;
      return { kind: "c3d", error: `This C3D file could not be read: ${why}` };
    }
  }

  /** Shows the fields the file needs: markers and units for C3D, the rate for a CSV table without time. */
  function showFile(info) {
    clearErrors(form);
    hideResults();
    status.say("");
    const c3d = info?.kind === "c3d" && !info.error;
    input("rec-markers").hidden = !c3d;
    input("rec-units-field").hidden = !c3d;
    input("rec-rate-field").hidden = info?.kind !== "csv" || info.hasTime;
    const notes = input("rec-file-warnings");
    notes.replaceChildren(...(c3d ? info.warnings : []).map((w) => element("li", w.message)));
    notes.hidden = notes.childElementCount === 0;
    if (info?.error) showFieldError(file, info.error);
    if (!c3d) return;
    // Each label once (a file may repeat one; the service takes its first point), with its
    // description and the frames in which its point is valid.
    const seen = new Set();
    const labels = [];
    info.labels.forEach((label, i) => {
      if (seen.has(label)) return;
      seen.add(label);
      const description = info.descriptions[i] && info.descriptions[i] !== label ? ` — ${info.descriptions[i]}` : "";
      labels.push({ label, text: `${label}${description} (${info.valid_frames[i]} of ${info.frames} frames)` });
    });
    const options = () => labels.map(({ label, text }) => option(label, text));
    for (const { role, required } of ROLES) {
      const [first, second] = selects(role);
      first.replaceChildren(option("", required ? "choose a marker" : "none"), ...options());
      second.replaceChildren(option("", "none"), ...options());
    }
    info.labels = labels.map(({ label }) => label);
    chooseMarkers(info.labels);
    input("rec-units-help").textContent = info.units
      ? `The file says “${info.units}”; a unit chosen here must agree with it.`
      : "The file does not say its unit (it has no POINT:UNITS): choose it here.";
  }

  /**
   * Selects the URL's markers where the file has them, else the usual names; a role the URL
   * names empty (`rec_hub=`: a recording analysed without its sternum) stays empty.
   */
  function chooseMarkers(labels) {
    for (const { role, usual } of ROLES) {
      const named = wanted[role] ?? [];
      const asked = named.filter((l) => labels.includes(l));
      const picks = asked.length
        ? asked
        : named.includes("")
          ? []
          : usual.map((pattern) => labels.find((l) => pattern.test(l))).filter(Boolean);
      selects(role).forEach((select, i) => {
        select.value = picks[i] ?? "";
      });
    }
  }

  function inputFor(field) {
    const name = String(field);
    if (name === "file" || name.startsWith("motion")) return file;
    if (name === "markers") return input("rec-hands");
    const role = ROLES.find((r) => name.startsWith(`markers.${r.role}`));
    if (role) return input(`rec-${role.role}`);
    if (name === "units") return input("rec-units");
    if (name === "frame_rate_hz") return input("rec-rate");
    if (name === "impact_t_s") return input("rec-impact");
    if (name === "impact_estimator") return estimator;
    if (name.startsWith("filter")) return filter.value === "cutoff" ? cutoff : filter;
    return null;
  }

  /** A 413 said plainly, beside the file. */
  function explain(err) {
    if (err.status !== 413) return err;
    return new ApiError(err.message, {
      status: 413,
      errors: [{ field: "file", message: tooLarge(file.files[0]?.size ?? 0) }],
    });
  }

  function tooLarge(size) {
    return (
      `This file is ${fixed(size / 1048576, 1)} MiB, and the service takes at most 32 MiB at once: ` +
      "cut the recording to the second or so around impact, or leave out markers it does not need, and send it again."
    );
  }

  function hideResults() {
    results.hidden = true;
    last = null;
    clearFigure(figure);
  }

  /** The answer: numbers at impact, what is model-free, the identified swing beside the model, the recording's quality. */
  function show(r) {
    const { impact: m, source, identified: id, model } = r;
    const u = m.uncertainty;
    input("rec-line").textContent =
      `Impact at t = ${fixed(m.t_s, 4)} s, ${DETECTED[m.detected_by] ?? m.detected_by} · ` +
      `${fixed(m.club_speed_m_s / M_S_PER_MPH, 1)} mph (${withError(m.club_speed_m_s, u.club_speed_m_s)} m/s)`;
    const numbers = [
      ["k-alpha", "Couple at the hands, Kα", m.k_alpha_n_m, u.k_alpha_n_m, "N m", coupleInWords(m.k_alpha_n_m, u.k_alpha_n_m)],
      ["force", "Force of the hands on the club", m.force_n, u.force_n, "N",
        `As hard a pull as the weight of ${fixed(m.force_n / G_M_S2, 0)} kg.`],
      ["moment", "Moment of that force, Mα", m.moment_of_force_n_m, u.moment_of_force_n_m, "N m",
        `The pull turns the club about its balance point ${m.moment_of_force_n_m >= 0 ? "forwards, releasing it" : "backwards"}.`],
      ["club-torque", "Club torque, Tα = Mα + Kα", m.club_torque_n_m, u.club_torque_n_m, "N m",
        `What is left to ${m.club_torque_n_m >= 0 ? "speed up" : "slow down"} the club's turn.`],
    ];
    input("rec-numbers").replaceChildren(
      ...numbers.map(([key, term, value, error, unit, say]) => {
        const v = span("value", `${withError(value, error)} ${unit}`);
        v.id = `rec-value-${key}`;
        v.dataset.value = String(value);
        return item(term, v, span("say", say));
      }),
    );

    input("rec-basis").replaceChildren(...basisOf(r).map((text) => element("li", text)));

    input("rec-to-swing").hidden = !(id && id.xi !== undefined && id.y_frac !== undefined);
    input("rec-to-shots").hidden = input("rec-to-swing").hidden;
    input("rec-take-help").textContent = id
      ? "One swing takes the speed, δ, ξ and the ball's place, with the paper's arms and club rather than the recording's lengths."
      : "The model's swing could not be read off this recording (no hub: neither a sternum marker nor an arc of the hands to estimate one from); the values at impact are still given.";

    input("rec-identified-block").hidden = !id;
    if (id) showModel(r, r.provenance?.hub === "hands" ? "hub (estimated from the hands)" : "sternum");
    input("rec-quality").textContent = quality(r, source);
  }

  /** Which values are model-free and which model-based, from the answer's `provenance` where it has one. */
  function basisOf({ impact: m, identified: id, model, provenance: p }) {
    const estimator = ESTIMATORS[m.estimator] ?? `the estimator “${m.estimator}”`;
    const basis = (b) => BASIS[b] ?? `“${b}”`;
    const lines = [`The values at impact are ${basis(p?.impact ?? m.basis)} (${estimator}).`];
    if (p?.fallback) lines.push(`The ${p.fallback.estimator.replace("_", " ")} could not be used: ${p.fallback.reason}.`);
    const words = (names) => names.filter((n) => n in BLOCKS && n !== "identified").map((n) => BLOCKS[n]).join(", ");
    if (id) lines.push(`The swing read off the recording (δ, ξ, the ball's place, lengths, speed) is ${basis(p?.identified ?? "model_free")}.`);
    const hub = hubInWords(p);
    if (hub) lines.push(hub);
    lines.push(`Model-free: ${p ? words(p.model_free) : "the frames, the swing plane, the club's length"}.`);
    if (model || p?.model_based?.length) {
      lines.push(`Model-based: ${p ? words(p.model_based) : "the model's values and their agreement with the recording"}.`);
    }
    return lines;
  }

  /**
   * Where the hub came from: estimated from the hands (no sternum marker), or the marker's
   * distance from the hub the hands circle, a check of the model's fixed hub on this swing.
   */
  function hubInWords(p) {
    const h = p?.hands_hub;
    if (!h) return null;
    const frames = `frames ${h.first_frame}–${h.last_frame}`;
    const se = Math.hypot(...h.centre_se_m);
    if (p.hub === "hands") {
      return `No sternum marker: the hub was estimated from the hands, the centre of the arc they trace in ${frames} ` +
        `(to ±${length(se)}), refined by the pendulum fit, which lets it drift, and its uncertainty is carried into ` +
        `the values at impact.`;
    }
    if (h.marker_distance_m !== undefined && h.marker_distance_m !== null) {
      return `The sternum marker is ${length(h.marker_distance_m)} from the hub the hands circle in ${frames} ` +
        `(the model takes the hub as fixed; that hub is known to ±${length(se)}).`;
    }
    return null;
  }

  function showModel({ impact: m, identified: id, model, agreement, model_error: modelError }, hub) {
    const place = id.y_frac === undefined ? "" : `${fixed(id.y_frac, 3)} of the way along a line ${fixed(id.y_max_m / M_PER_IN, 2)} in long`;
    input("rec-identified").textContent =
      `δ = ${fixed(id.delta_m * 100, 2)} cm (${fixed(id.delta_m / M_PER_IN, 2)} in) · ` +
      `ξ = ${id.xi === undefined ? "none (a straight path)" : fixed(id.xi, 3)} · ` +
      `ball at y = ${fixed(id.y_m / M_PER_IN, 2)} in${place ? `, ${place}` : ""} · ` +
      `arms ${fixed(id.arm_length_m * 100, 1)} cm, club ${fixed(id.club_length_m * 100, 1)} cm, ` +
      `${hub} to the ball's line ${fixed(id.hub_to_line_m * 100, 1)} cm`;
    const rows = [
      ["Force", "force_n", "N", 1, "force_error"],
      ["Moment Mα", "moment_of_force_n_m", "N m", 2, "moment_of_force_error"],
      ["Couple Kα", "k_alpha_n_m", "N m", 2, "couple_error"],
      ["Club torque Tα", "club_torque_n_m", "N m", 2, null],
    ];
    input("rec-compare").tBodies[0].replaceChildren(
      ...rows.map(([term, key, unit, decimals, error]) => {
        const tr = element("tr");
        const th = element("th", `${term}, ${unit}`);
        th.scope = "row";
        const difference = agreement && error ? `${fixed(100 * agreement[error], 2)} %` : "";
        const within = model ? standardErrors(model[key], m[key], m.uncertainty[key]) : null;
        const agrees = element("td", within === null ? "—" : AGREEMENT[tier(within)].cell);
        if (within !== null) tr.className = `agree-${tier(within)}`;
        tr.append(
          th,
          element("td", fixed(m[key], decimals)),
          element("td", model ? fixed(model[key], decimals) : "—"),
          element("td", difference),
          agrees,
        );
        return tr;
      }),
    );
    // The verdict's colour follows the worst of the three values the paper's E compares,
    // counted in the recording's standard errors: not green where they disagree.
    const worst = model
      ? Math.max(...["force_n", "moment_of_force_n_m", "k_alpha_n_m"].map((k) => standardErrors(model[k], m[k], m.uncertainty[k]) ?? 0))
      : Infinity;
    const verdict = input("rec-agreement");
    verdict.classList.toggle("no", tier(worst) === "far");
    verdict.classList.toggle("near", tier(worst) === "near");
    verdict.textContent = model
      ? `The model comes within E = ${fixed(100 * agreement.error, 2)} % of the recording (the root mean square ` +
        `of the three differences, the paper's E); ${AGREEMENT[tier(worst)].verdict}.` +
        `${model.realizable ? "" : " Its swing is not one a golfer can make."}`
      : `The model cannot make this swing: ${modelError?.message ?? "it gave no reason"}.`;
  }

  function quality({ plane, club, filter: f, gaps }, source) {
    const parts = [
      `${source.format.toUpperCase()} ${source.format === "json" ? "body" : "file"}: ${source.frames} frames at ` +
        `${fixed(source.frame_rate_hz, 0)} Hz, ${source.dimensions}-D, in ${source.units}.`,
    ];
    if (plane) parts.push(`The points lie within ${length(plane.rms_out_of_plane_m)} (rms) of the swing plane fitted near impact.`);
    parts.push(
      f.cutoff_hz === undefined || f.cutoff_hz === null
        ? "No smoothing."
        : `Smoothing at ${fixed(f.cutoff_hz, 0)} Hz, ${CUTOFF[f.chosen_by] ?? f.chosen_by}.`,
    );
    parts.push(
      `The club is ${fixed(club.measured_length_m * 100, 1)} cm from grip to head, ` +
        `varying by ${length(club.length_range_m)} (a rigid club's by almost nothing).`,
    );
    parts.push(
      gaps.filled.length
        ? `${gaps.filled.length} gap${gaps.filled.length > 1 ? "s" : ""} filled, the longest ${gaps.longest_filled_frames} frames.`
        : "No gap filled.",
    );
    return parts.join(" ");
  }

  function torquesAlt(m) {
    return (
      `Mα, Kα and Tα against time around impact, from the recording; at impact Mα = ` +
      `${withError(m.moment_of_force_n_m, m.uncertainty.moment_of_force_n_m)} N m, ` +
      `Kα = ${withError(m.k_alpha_n_m, m.uncertainty.k_alpha_n_m)} N m and ` +
      `Tα = ${withError(m.club_torque_n_m, m.uncertainty.club_torque_n_m)} N m.`
    );
  }

  file.addEventListener("change", () => {
    inspected = inspect(file.files[0]);
    inspected.then(showFile);
  });
  filter.addEventListener("change", () => {
    cutoff.disabled = filter.value !== "cutoff";
  });
  input("rec-to-fit").addEventListener("click", () => last && takeIntoFit(last.impact));
  input("rec-to-swing").addEventListener("click", () => {
    const id = last?.identified;
    if (!id) return;
    const speed = rounded(id.club_speed_m_s / M_S_PER_MPH, 2);
    takeIntoSwing({ speedUnit: "mph", speed, delta_m: id.delta_m, xi: id.xi, y_frac: id.y_frac });
  });
  input("rec-to-shots").addEventListener("click", () => {
    const id = last?.identified;
    if (id) takeIntoShots({ delta_m: id.delta_m, xi: id.xi, y_frac: id.y_frac });
  });
  form.addEventListener("submit", async (event) => {
    event.preventDefault();
    const info = await inspected;
    if (!info) {
      clearErrors(form);
      showFieldError(file, "Choose a C3D or CSV file first.");
      file.focus();
      return;
    }
    const params = info.error ? null : section.read();
    if (params && request(info)) submit(section, params, { reveal: true });
    else status.say("Correct the marked field, then analyse again.", true);
  });

  return section;
}

/** A small length: in mm, or in µm below 0.1 mm. */
function length(m) {
  return m < 1e-4 ? `${fixed(m * 1e6, 2)} µm` : `${fixed(m * 1000, 1)} mm`;
}

function option(value, text) {
  const el = document.createElement("option");
  el.value = value;
  el.textContent = text;
  return el;
}

function element(tag, text = "") {
  const el = document.createElement(tag);
  el.textContent = text;
  return el;
}

function span(className, text) {
  const el = element("span", text);
  el.className = className;
  return el;
}

function item(term, ...values) {
  const div = element("div");
  const dd = element("dd");
  dd.append(...values);
  div.append(element("dt", term), dd);
  return div;
}
