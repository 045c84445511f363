//! CSV tables and SVG/PNG figures of the near-impact model's results.
