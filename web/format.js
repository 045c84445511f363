// Numbers as the page writes them: a fixed number of decimals, thousands grouped, and a true
// minus sign; a measured value with its standard error.

export const M_S_PER_MPH = 0.44704; // exact
export const M_PER_IN = 0.0254; // exact
export const G_M_S2 = 9.80665; // standard gravity: the newtons of a kilogram's weight, exact

const formats = new Map();

/** `value` with `decimals` decimals, e.g. `fixed(-43.394, 1)` is "−43.4". */
export function fixed(value, decimals) {
  if (!Number.isFinite(value)) return String(value);
  let format = formats.get(decimals);
  if (!format) {
    format = new Intl.NumberFormat("en", {
      minimumFractionDigits: decimals,
      maximumFractionDigits: decimals,
    });
    formats.set(decimals, format);
  }
  const text = format.format(value);
  // −0.0 and a negative value that rounds to zero read as 0.
  if (/^-0(\.0*)?$/.test(text)) return text.slice(1);
  return text.replace("-", "\u2212");
}

/** `value` rounded to `decimals` decimals, as a plain number for an input field. */
export function rounded(value, decimals) {
  const scale = 10 ** decimals;
  return String(Math.round(value * scale) / scale);
}

/**
 * `value ± error` with the error to 2 significant digits and the value to the same decimal
 * place, e.g. `withError(52.93759, 0.03433)` is "52.938 ± 0.034"; `value` to 1 decimal when
 * the error is not a positive number.
 */
export function withError(value, error) {
  if (!(error > 0) || !Number.isFinite(error)) return fixed(value, 1);
  const decimals = Math.min(6, Math.max(0, 1 - Math.floor(Math.log10(error))));
  return `${fixed(value, decimals)} ± ${fixed(error, decimals)}`;
}
