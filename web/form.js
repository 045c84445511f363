// Reading numbers from a form, and errors shown next to the field they concern: each input
// `#x` has its message in `#x-error`, which the input names in `aria-describedby`; a form
// `#f` has `#f-error` for what belongs to no field.

import { isAbort, postJson } from "./api.js";

/**
 * The number typed in `input`: `null` when it is empty, else `{value}` or `{error}` in words.
 * A decimal comma is read as a point ("7,84" is 7.84).
 */
export function readNumber(input) {
  const text = input.value.trim();
  if (text === "") return { value: null };
  const normal = /^[+-]?\d*,\d+$/.test(text) ? text.replace(",", ".") : text;
  const value = Number(normal);
  if (normal === "" || !Number.isFinite(value)) {
    return { error: `“${text}” is not a number.` };
  }
  return { value };
}

/** Hides every error of `form` and marks every input valid again. */
export function clearErrors(form) {
  for (const el of form.querySelectorAll(".error")) {
    el.textContent = "";
    el.hidden = true;
  }
  for (const input of form.querySelectorAll("[aria-invalid]")) {
    input.removeAttribute("aria-invalid");
  }
}

/** Shows `message` under `input` and marks it invalid. */
export function showFieldError(input, message) {
  const el = document.getElementById(`${input.id}-error`);
  el.textContent = el.textContent ? `${el.textContent} ${message}` : message;
  el.hidden = false;
  input.setAttribute("aria-invalid", "true");
}

/** Shows `message` for the whole form. */
export function showFormError(form, message) {
  const el = document.getElementById(`${form.id}-error`);
  el.textContent = el.textContent ? `${el.textContent} ${message}` : message;
  el.hidden = false;
}

/**
 * Shows an ApiError's field errors in `form`: each next to the input `inputFor(field)` names
 * (with `hintFor(field)` appended, if any), those of no input with the detail for the whole
 * form. Returns the first input marked, so that focus can go to it; without one, the caller
 * says `err.message`.
 */
export function showApiError(form, err, inputFor, hintFor = () => "") {
  let first = null;
  const elsewhere = [];
  for (const { field, message } of err.errors ?? []) {
    const input = inputFor(field);
    if (input) {
      showFieldError(input, `${message}${hintFor(field)}`);
      first = first || input;
    } else {
      elsewhere.push(field ? `${field}: ${message}` : message);
    }
  }
  if (elsewhere.length) showFormError(form, [err.message, ...elsewhere].join(" "));
  return first;
}

/**
 * Reads the numbers of `inputs` (elements) after clearing `form`'s errors: their values
 * (`null` for an empty field), or `null` after marking each that is not a number and moving
 * the focus to the first.
 */
export function readInputs(form, inputs) {
  clearErrors(form);
  let first = null;
  const values = inputs.map((el) => {
    const read = readNumber(el);
    if (read.error) {
      showFieldError(el, read.error);
      first = first || el;
    }
    return read.value ?? null;
  });
  if (first) first.focus();
  return first ? null : values;
}

/** A section's live region: what it is doing, what went wrong, or (quietly) what it did. */
export function statusLine(el) {
  const say = (text, problem = false, quiet = false) => {
    el.textContent = text;
    el.classList.toggle("problem", problem);
    el.classList.toggle("visually-hidden", quiet);
  };
  return {
    say,
    busy: (seconds) => say(`The service is busy; asking again in ${seconds} s…`),
    /** A failed request: its errors in `form` by field, or its message here; `what` failed. */
    failed(form, err, what, inputFor, hintFor) {
      const first = showApiError(form, err, inputFor, hintFor);
      say(first ? `The service could not ${what}: see the marked field.` : err.message, true);
      if (first) first.focus();
    },
  };
}

/**
 * A section's request to the service: `status.say(working)` while it computes, `results`
 * marked busy; on failure `hide()`, then the errors beside their fields or in the status.
 * `explain(err)`, if given, may put an error in the section's own words first. Resolves to
 * the answer, or null when there is none to show (failed, or cancelled by `signal`).
 */
export async function ask(path, body, { signal, form, status, results, working, what, inputFor, hintFor, hide, explain }) {
  status.say(working);
  results.setAttribute("aria-busy", "true");
  try {
    const answer = await postJson(path, body, { signal, onBusy: status.busy });
    return signal.aborted ? null : answer;
  } catch (err) {
    if (isAbort(err)) return null;
    hide();
    status.failed(form, explain ? explain(err) : err, what, inputFor, hintFor);
    return null;
  } finally {
    results.removeAttribute("aria-busy");
  }
}
