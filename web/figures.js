// The paper's figures, drawn by the service as SVG and shown from blob: URLs (the page's
// Content-Security-Policy allows images from the page's origin and from blobs it made).

import { isAbort, postFigure } from "./api.js";

// The object URL each figure element shows, released when the figure is replaced.
const shown = new WeakMap();

// A frame wider than the screen (a phone) scrolls sideways: it is then a focusable region,
// so that the keyboard can scroll it too.
const scrollable = new ResizeObserver((entries) => {
  for (const { target: frame } of entries) {
    if (frame.scrollWidth > frame.clientWidth + 1) {
      frame.tabIndex = 0;
      frame.setAttribute("role", "region");
      frame.setAttribute("aria-label", `${frame.closest("figure").dataset.title} (scrolls sideways)`);
    } else {
      frame.removeAttribute("tabindex");
      frame.removeAttribute("role");
      frame.removeAttribute("aria-label");
    }
  }
});

/**
 * Asks `path` (with its `?figure=`) for the figure of `body` and shows it in the `.frame` of
 * `figureEl`, described by `alt`, with a link to it at full size. A failure is shown in the
 * frame, in words.
 */
export async function showFigure(figureEl, path, body, alt, { signal } = {}) {
  const frame = figureEl.querySelector(".frame");
  clearFigure(figureEl);
  frame.setAttribute("aria-busy", "true");
  setStatus(frame, "Drawing…", false);
  try {
    const blob = await postFigure(path, body, {
      signal,
      onBusy: (s) => setStatus(frame, `The service is busy; asking again in ${s} s…`, false),
    });
    const url = URL.createObjectURL(blob);
    const img = new Image();
    img.alt = alt;
    img.src = url;
    await img.decode().catch(() => {
      throw new Error("the figure the service sent could not be displayed");
    });
    if (signal && signal.aborted) {
      URL.revokeObjectURL(url);
      return;
    }
    const link = document.createElement("a");
    link.href = url;
    link.target = "_blank";
    link.rel = "noopener";
    link.textContent = "Open the figure at full size";
    shown.set(figureEl, url);
    frame.replaceChildren(img);
    scrollable.observe(frame);
    const caption = figureEl.querySelector("figcaption");
    const wrapper = document.createElement("span");
    wrapper.className = "full-size";
    wrapper.append(" ", link, ".");
    caption.append(wrapper);
  } catch (err) {
    if (isAbort(err)) return;
    setStatus(frame, `This figure could not be drawn: ${err.message}`, true);
  } finally {
    frame.removeAttribute("aria-busy");
  }
}

/** Makes `frame` (of a figure drawn on the page) a focusable region while it scrolls sideways. */
export function scrollsSideways(frame) {
  scrollable.observe(frame);
}

/** Empties `figureEl`'s frame and releases its image. */
export function clearFigure(figureEl) {
  release(figureEl);
  figureEl.querySelector("figcaption .full-size")?.remove();
  figureEl.querySelector(".frame").replaceChildren();
}

function release(figureEl) {
  const url = shown.get(figureEl);
  if (url) URL.revokeObjectURL(url);
  shown.delete(figureEl);
}

function setStatus(frame, text, problem) {
  const p = document.createElement("p");
  p.className = problem ? "figure-status problem" : "figure-status";
  p.textContent = text;
  frame.replaceChildren(p);
}
