// "One swing": a swing at impact in golfers' units, its key numbers in words, and the
// paper's pictures of it, all from the API (POST /couples, /couples/sweep, /simulate).

import { ask, clearErrors, readInputs, readNumber, statusLine } from "./form.js";
import { clearFigure, showFigure } from "./figures.js";
import { G_M_S2, M_PER_IN, M_S_PER_MPH, fixed, rounded } from "./format.js";

// The paper's case (model.md §5), which an empty field takes: the speed is the one input
// the API requires, so the page sends 100 mph itself; the others it leaves to the API.
const PAPER_SPEED_MPH = 100;
// The paper's ξ of Figs. 7–8, the curves drawn around this swing's own ξ.
const PAPER_XI = [0.6, 0.8, 1.0, 1.2, 1.4];

// Each input of the form: its URL parameter per unit (the first unit is the default), the
// API field each unit is sent as, and the placeholder (the paper's value) in that unit.
const GROUPS = [
  {
    id: "swing-speed",
    units: {
      mph: { param: "club_speed_mph", placeholder: "100" },
      m_s: { param: "club_speed_m_s", placeholder: "44.704" },
    },
  },
  {
    id: "swing-delta",
    units: {
      cm: { param: "delta_cm", placeholder: "7.84" },
      in: { param: "delta_in", placeholder: "3.09" },
    },
  },
  { id: "swing-xi", units: { one: { param: "xi", placeholder: "1" } } },
  {
    id: "swing-y",
    units: {
      frac: { param: "y_frac", placeholder: "0.5" },
      in: { param: "y_in", placeholder: "6.64" },
    },
  },
];
const PARAMS = GROUPS.flatMap((g) => Object.values(g.units).map((u) => u.param));

// Unit conversions of a typed value when its unit is changed.
const CONVERT = {
  "swing-speed": { "mph>m_s": (v) => rounded(v * M_S_PER_MPH, 3), "m_s>mph": (v) => rounded(v / M_S_PER_MPH, 2) },
  "swing-delta": { "cm>in": (v) => rounded(v / 2.54, 3), "in>cm": (v) => rounded(v * 2.54, 3) },
};

export function createSwingSection({ submit }) {
  const form = document.getElementById("swing-form");
  const status = statusLine(document.getElementById("swing-status"));
  const results = document.getElementById("swing-results");
  const pictures = document.getElementById("swing-pictures");
  const input = (id) => document.getElementById(id);
  const unitSelect = (group) => document.getElementById(`${group.id}-unit`);
  const unitOf = (group) => unitSelect(group)?.value ?? Object.keys(group.units)[0];
  // The last impact state shown, for converting y between inches and y/y_max.
  let last = null;

  const section = {
    owns: (name) => PARAMS.includes(name),

    key(params) {
      return PARAMS.filter((p) => params.has(p))
        .map((p) => `${p}=${params.get(p)}`)
        .join("&");
    },

    fill(params) {
      for (const group of GROUPS) {
        const units = Object.entries(group.units);
        const [unit, { param }] = units.find(([, u]) => params.has(u.param)) ?? units[0];
        if (unitSelect(group)) setUnit(group, unit);
        input(group.id).value = params.get(param) ?? "";
      }
      placeholders();
      clearErrors(form);
    },

    read() {
      const values = readGroups();
      if (!values) return null;
      const params = new URLSearchParams();
      for (const { group, unit, value } of values) {
        if (value !== null) {
          params.set(group.units[unit].param, String(value));
        } else if (unit !== Object.keys(group.units)[0]) {
          // An empty field in a chosen unit keeps the unit in the URL.
          params.set(group.units[unit].param, "");
        }
      }
      return params;
    },

    async run(signal, { reveal = false } = {}) {
      const swing = requestSwing();
      if (!swing) {
        hideResults();
        status.say("Correct the marked field, then compute again.", true);
        return;
      }
      const state = await ask("/couples", { swing }, {
        signal,
        form,
        status,
        results,
        working: "Computing…",
        what: "compute this swing",
        inputFor,
        hintFor,
        hide: hideResults,
      });
      if (!state) return;
      last = state;
      showNumbers(state);
      results.hidden = false;
      pictures.hidden = false;
      status.say(`Computed: the couple at the hands is ${fixed(state.k_alpha_n_m, 1)} N m.`, false, true);
      if (reveal) {
        const title = document.getElementById("swing-results-title");
        title.focus();
        title.scrollIntoView({ block: "start" });
      }
      showPictures(swing, state, signal);
    },

    clear() {
      hideResults();
      status.say("");
    },

    /** Takes a fitted cell into the form (speed in its unit, δ in m, ξ, y/y_max) and computes it. */
    take({ speedUnit, speed, delta_m, xi, y_frac }) {
      const [speedGroup, deltaGroup, xiGroup, yGroup] = GROUPS;
      setUnit(speedGroup, speedUnit);
      input(speedGroup.id).value = speed;
      const deltaUnit = unitOf(deltaGroup);
      input(deltaGroup.id).value = deltaUnit === "in" ? rounded(delta_m / M_PER_IN, 4) : rounded(delta_m * 100, 4);
      input(xiGroup.id).value = rounded(xi, 3);
      setUnit(yGroup, "frac");
      input(yGroup.id).value = rounded(y_frac, 3);
      placeholders();
      const params = section.read();
      if (params) submit(section, params, { reveal: true });
    },
  };

  /** Each group's unit and value (`null` when empty), or null after marking what is not a number. */
  function readGroups() {
    const values = readInputs(form, GROUPS.map((group) => input(group.id)));
    return values && GROUPS.map((group, i) => ({ group, unit: unitOf(group), value: values[i] }));
  }

  /** The `swing` of the API request, or null after marking a field that is not a number. */
  function requestSwing() {
    const values = readGroups();
    if (!values) return null;
    const [speed, delta, xi, y] = values;
    const mph = speed.unit === "mph";
    const swing = {
      [mph ? "club_speed_mph" : "club_speed_m_s"]:
        speed.value ?? (mph ? PAPER_SPEED_MPH : PAPER_SPEED_MPH * M_S_PER_MPH),
    };
    if (delta.value !== null) {
      if (delta.unit === "in") swing.delta_in = delta.value;
      else swing.delta_m = delta.value / 100;
    }
    if (xi.value !== null) swing.xi = xi.value;
    if (y.value !== null) swing[y.unit === "in" ? "y_in" : "y_frac"] = y.value;
    return swing;
  }

  /** The input an API field names: `swing.xi`, `mark.y_frac`, … */
  function inputFor(field) {
    const name = String(field).replace(/^(swing|mark)\./, "");
    if (name.startsWith("club_speed")) return input("swing-speed");
    if (name.startsWith("delta")) return input("swing-delta");
    if (name === "xi") return input("swing-xi");
    if (/^y_(m|in|frac)$/.test(name)) return input("swing-y");
    return null;
  }

  /** What the API's message about `field` needs to be read in the form's units. */
  function hintFor(field) {
    if (field.endsWith("delta_m") && unitOf(GROUPS[1]) === "cm") {
      return " (δ is sent to the service in metres: the value in cm over 100.)";
    }
    return "";
  }

  /** Sets a unit without converting the value (the change handler converts what a person changes). */
  function setUnit(group, unit) {
    const select = unitSelect(group);
    select.value = unit;
    select.dataset.previous = unit;
  }

  function placeholders() {
    for (const group of GROUPS) {
      input(group.id).placeholder = group.units[unitOf(group)].placeholder;
    }
  }

  function hideResults() {
    results.hidden = true;
    pictures.hidden = true;
    for (const id of ["figure-couples", "figure-path", "figure-torques"]) {
      clearFigure(document.getElementById(id));
    }
  }

  /** The key numbers, each with its unit and one plain sentence. */
  function showNumbers(s) {
    document.getElementById("swing-line").textContent =
      `${fixed(s.club_speed_m_s / M_S_PER_MPH, 1)} mph (${fixed(s.club_speed_m_s, 2)} m/s) · ` +
      `δ = ${fixed(s.delta_m * 100, 2)} cm (${fixed(s.delta_m / M_PER_IN, 2)} in) · ξ = ${fixed(s.xi, 3)} · ` +
      `ball at y = ${fixed(s.y_m / M_PER_IN, 2)} in, ${fixed(s.y_frac, 3)} of the way along a line ` +
      `${fixed(s.y_max_m / M_PER_IN, 2)} in (${fixed(s.y_max_m * 100, 1)} cm) long`;

    const verdict = document.getElementById("swing-verdict");
    const arms = `θ̈ = ${fixed(s.theta_ddot_rad_s2, 0)} rad/s²`;
    const club = `φ̈ = ${fixed(s.phi_ddot_rad_s2, 0)} rad/s²`;
    verdict.classList.toggle("no", !s.realizable);
    const why = [];
    if (s.theta_ddot_rad_s2 > 0) why.push(`the arms would still be speeding up at impact (${arms})`);
    if (s.phi_ddot_rad_s2 < 0) why.push(`the club's turn would be slowing down (${club})`);
    verdict.replaceChildren(
      strong(s.realizable ? "A swing a golfer can make." : "Not a swing a golfer can make:"),
      " ",
      s.realizable
        ? `At impact the arms are slowing down (${arms}) while the club still speeds up its turn (${club}), as in a real swing.`
        : `${why.join(", and ")}. In a real swing the arms slow down and the club speeds up through impact.`,
    );

    const mAlpha = s.moment_of_force_n_m;
    const kAlpha = s.k_alpha_n_m;
    const pull = Math.hypot(s.force_x_n, s.force_y_n);
    const toHub = Math.hypot(s.hands_x_m, s.hands_y_m);
    const cos = -(s.force_x_n * s.hands_x_m + s.force_y_n * s.hands_y_m) / (pull * toHub);
    const offHub = (Math.acos(Math.max(-1, Math.min(1, cos))) * 180) / Math.PI;
    const numbers = [
      {
        id: "k-alpha",
        term: "Couple at the hands, Kα",
        value: kAlpha,
        decimals: 1,
        unit: "N m",
        say: kAlpha < 0
          ? "Negative: the hands hold the club back, twisting against its release while it whips through."
          : "Positive: the hands twist the club forwards, adding to its release.",
      },
      {
        id: "k-theta",
        term: "Couple at the chest, Kθ",
        value: s.k_theta_n_m,
        decimals: 1,
        unit: "N m",
        say: s.k_theta_n_m < 0
          ? "Negative: the body brakes the arms' swing about the chest."
          : "Positive: the body still drives the arms round the chest.",
      },
      {
        id: "force",
        term: "Force of the hands on the club",
        value: s.force_n,
        decimals: 0,
        unit: "N",
        say: `The hands pull the club as hard as the weight of ${fixed(s.force_n / G_M_S2, 0)} kg, ` +
          `${fixed(offHub, 0)}° off the line from the hands to the chest.`,
      },
      {
        id: "moment",
        term: "Moment of that force, Mα",
        value: mAlpha,
        decimals: 1,
        unit: "N m",
        say: mAlpha >= 0
          ? "The pull acts at the end of the club, so it turns the club about its balance point: forwards, releasing it."
          : "The pull acts at the end of the club, so it turns the club about its balance point: backwards, against its release.",
      },
      {
        id: "club-torque",
        term: "Club torque, Tα = Mα + Kα",
        value: s.club_torque_n_m,
        decimals: 1,
        unit: "N m",
        say: `What is left to ${s.club_torque_n_m >= 0 ? "speed up" : "slow down"} the club's turn: ` +
          `${fixed(mAlpha, 1)} ${kAlpha < 0 ? "−" : "+"} ${fixed(Math.abs(kAlpha), 1)} = ${fixed(s.club_torque_n_m, 1)} N m.`,
      },
    ];
    document.getElementById("swing-numbers").replaceChildren(
      ...numbers.map((n) => {
        const item = document.createElement("div");
        const dt = document.createElement("dt");
        dt.textContent = n.term;
        const dd = document.createElement("dd");
        const value = document.createElement("span");
        value.className = "value";
        value.id = `value-${n.id}`;
        value.dataset.value = String(n.value);
        value.textContent = `${fixed(n.value, n.decimals)} ${n.unit}`;
        const say = document.createElement("span");
        say.className = "say";
        say.textContent = n.say;
        dd.append(value, say);
        item.append(dt, dd);
        return item;
      }),
    );
  }

  /** The paper's pictures of this swing, each from the service's SVG. */
  function showPictures(swing, s, signal) {
    const curves = [...new Set([...PAPER_XI, s.xi])].sort((a, b) => a - b);
    const { club_speed_mph, club_speed_m_s, delta_m, delta_in } = swing;
    const sweep = {
      swing: { club_speed_mph, club_speed_m_s, delta_m, delta_in },
      xi: curves,
      y_frac: { min: 0, max: 1, steps: 51 },
      mark: { xi: s.xi, y_frac: s.y_frac },
    };
    const at = `Kα = ${fixed(s.k_alpha_n_m, 1)} N m and Kθ = ${fixed(s.k_theta_n_m, 1)} N m`;
    showFigure(
      document.getElementById("figure-couples"),
      "/couples/sweep?figure=couples",
      sweep,
      `Two panels against y/y_max from 0 to 1, for ξ = ${curves.map((x) => fixed(x, 2)).join(", ")}: ` +
        `Kα, the couple at the hands, on top and Kθ, the couple at the chest, below; dashed where no golfer could ` +
        `swing so. This swing is the black dot at y/y_max = ${fixed(s.y_frac, 2)}, with ${at}.`,
      { signal },
    );
    showFigure(
      document.getElementById("figure-path"),
      "/simulate?figure=path",
      { swing },
      `The arms and club drawn every 2 ms from 10 ms before to 10 ms after impact, the head moving ` +
        `down the target line, with arrows at the hands for their pull on the club: ${fixed(s.force_n, 0)} N at impact.`,
      { signal },
    );
    showFigure(
      document.getElementById("figure-torques"),
      "/simulate?figure=torques",
      { swing },
      `Mα, Kα and Tα against time from 10 ms before to 10 ms after impact; at impact ` +
        `Mα = ${fixed(s.moment_of_force_n_m, 1)} N m, Kα = ${fixed(s.k_alpha_n_m, 1)} N m and ` +
        `Tα = ${fixed(s.club_torque_n_m, 1)} N m.`,
      { signal },
    );
  }

  // Converts a typed value when its unit changes, so that the number keeps its meaning.
  for (const group of GROUPS) {
    const select = unitSelect(group);
    if (!select) continue;
    select.dataset.previous = select.value;
    select.addEventListener("change", () => {
      const el = input(group.id);
      const read = readNumber(el);
      const before = select.dataset.previous;
      const now = select.value;
      if (read.value !== null && read.value !== undefined) {
        const convert = CONVERT[group.id]?.[`${before}>${now}`];
        if (convert) {
          el.value = convert(read.value);
        } else if (group.id === "swing-y") {
          el.value = convertY(read.value, before, now);
        }
      }
      select.dataset.previous = now;
      placeholders();
    });
  }

  /** y between inches and y/y_max, with the line's length from the last answer for this δ. */
  function convertY(v, from, to) {
    const delta = readNumber(input("swing-delta"));
    const deltaM = delta.value === null ? 0.0784 : unitOf(GROUPS[1]) === "in" ? delta.value * M_PER_IN : delta.value / 100;
    if (!last || Math.abs(last.delta_m - deltaM) > 1e-12) {
      status.say("The ball's place was cleared: compute the swing once to convert it between units.");
      return "";
    }
    const yMaxIn = last.y_max_m / M_PER_IN;
    return from === "frac" && to === "in" ? rounded(v * yMaxIn, 3) : rounded(v / yMaxIn, 4);
  }

  form.addEventListener("submit", (event) => {
    event.preventDefault();
    const params = section.read();
    if (params) submit(section, params);
    else status.say("Correct the marked field, then compute again.", true);
  });

  return section;
}

function strong(text) {
  const el = document.createElement("strong");
  el.textContent = text;
  return el;
}
