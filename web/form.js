// Reading numbers from a form, and errors shown next to the field they concern: each input
// `#x` has its message in `#x-error`, which the input names in `aria-describedby`; a form
// `#f` has `#f-error` for what belongs to no field.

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
