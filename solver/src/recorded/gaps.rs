//! Missing points: the frames every marker shares, and the short gaps inside them filled.
//!
//! A marker's path is used from its first to its last point; the recording's usable frames
//! are where all the markers' paths overlap (frames outside it are dropped and reported).
//! Inside, each run of missing points no longer than [`super::InverseOptions::max_gap_s`]
//! is filled by a least-squares polynomial in time of degree [`FILL_DEGREE`] through the
//! [`NEIGHBOURS`] nearest recorded points on each side; a longer run is a
//! [`RecordingError::GapTooLong`] naming the marker and the frames. A missing point is never
//! taken as 0, and filled points are never used to fill others.

use super::error::RecordingError;
use super::poly::PolyDesign;
use crate::error::Parameter;

/// Recorded points used on each side of a gap: `8`.
pub const NEIGHBOURS: usize = 8;
/// Degree of the fill: `5`.
pub const FILL_DEGREE: usize = 5;

/// One filled run of missing points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilledGap {
    /// The marker, e.g. [`Parameter::HeadPosition`].
    pub marker: Parameter,
    /// First filled frame (0-based, in the recording's numbering).
    pub first_frame: usize,
    /// Last filled frame.
    pub last_frame: usize,
}

/// What was done about missing points.
#[derive(Debug, Clone, PartialEq)]
pub struct GapReport {
    /// The filled runs, marker by marker in frame order.
    pub filled: Vec<FilledGap>,
    /// The longest run filled, frames (0 when none was).
    pub longest_filled_frames: usize,
    /// The longest run that would be filled at this frame rate, frames.
    pub max_gap_frames: usize,
    /// Frames dropped at the start because a marker had not yet been seen.
    pub dropped_at_start: usize,
    /// Frames dropped at the end because a marker was no longer seen.
    pub dropped_at_end: usize,
    /// How the gaps were filled, for the report.
    pub method: &'static str,
}

/// How the gaps are filled, in words.
pub const METHOD: &str = "least-squares quintic in time through the 8 nearest recorded points \
                          on each side of the gap";

/// The frames `first..=last` that every marker spans.
pub(crate) fn common_span(
    tracks: &[(Parameter, &[Option<[f64; 3]>])],
) -> Result<(usize, usize), RecordingError> {
    let mut first = 0;
    let mut last = usize::MAX;
    for &(parameter, points) in tracks {
        let (Some(a), Some(b)) = (
            points.iter().position(Option::is_some),
            points.iter().rposition(Option::is_some),
        ) else {
            return Err(RecordingError::MarkerMissing {
                parameter,
                reason: "the marker is in no frame".into(),
            });
        };
        first = first.max(a);
        last = last.min(b);
    }
    if first > last {
        return Err(RecordingError::MarkerMissing {
            parameter: tracks[0].0,
            reason: "the markers are never all seen in one stretch of frames: no frame lies \
                     between every marker's first and last point"
                .into(),
        });
    }
    Ok((first, last))
}

/// The marker's points over `first..=last` with the gaps filled, and which frames were
/// filled (indices into the returned vector, offset by `first` in the recording's
/// numbering), appending the filled runs to `report`.
///
/// A gap is filled from the marker's points either side of it, searched over the whole
/// recording: [`common_span`] leaves every marker a point at or before `first` and at or
/// after `last`, though not always at `first` and `last` themselves.
pub(crate) fn fill(
    parameter: Parameter,
    points: &[Option<[f64; 3]>],
    (first, last): (usize, usize),
    t_s: &[f64],
    (max_gap_frames, max_gap_s): (usize, f64),
    report: &mut GapReport,
) -> Result<(Vec<[f64; 3]>, Vec<bool>), RecordingError> {
    let span = &points[first..=last];
    let mut out: Vec<[f64; 3]> = Vec::with_capacity(span.len());
    let mut filled = vec![false; span.len()];
    let mut i = 0;
    while i < span.len() {
        if let Some(p) = span[i] {
            out.push(p);
            i += 1;
            continue;
        }
        let start = i;
        while i < span.len() && span[i].is_none() {
            i += 1;
        }
        let end = i - 1;
        if end - start + 1 > max_gap_frames {
            return Err(RecordingError::GapTooLong {
                parameter,
                first_frame: first + start,
                last_frame: first + end,
                max_gap_frames,
                max_gap_s,
            });
        }
        // The neighbours' frames in the recording's numbering.
        let before = (0..first + start)
            .rev()
            .filter(|&j| points[j].is_some())
            .take(NEIGHBOURS);
        let after = (first + end + 1..points.len())
            .filter(|&j| points[j].is_some())
            .take(NEIGHBOURS);
        let support: Vec<usize> = before.chain(after).collect();
        let t_mid = 0.5 * (t_s[first + start] + t_s[first + end]);
        let offsets: Vec<f64> = support.iter().map(|&j| t_s[j] - t_mid).collect();
        // Measured on the head at impact speed (1000 Hz, a 10-frame gap): a cubic through 3
        // points a side is off by 0.05 mm noise-free; the quintic through 8 by 2 µm, and with
        // 0.2 mm marker noise its fill is as uncertain as a recorded point (0.3 mm RMS), where
        // a quintic through 3 a side, interpolating, amplifies the noise to 1.6 mm. Fewer
        // points (a short recording) lower the degree.
        let degree = (support.len() - 1).min(FILL_DEGREE);
        let design = (1..=degree)
            .rev()
            .find_map(|d| PolyDesign::new(&offsets, d))
            .ok_or_else(|| RecordingError::Degenerate {
                parameter,
                reason: format!(
                    "the points around frames {start} to {end} do not determine a fill"
                ),
            })?;
        let mut fits = Vec::with_capacity(3);
        for c in 0..3 {
            let y: Vec<f64> = support
                .iter()
                .map(|&j| points[j].map_or(0.0, |p| p[c]))
                .collect();
            fits.push(design.fit(&y).0);
        }
        for (k, flag) in filled.iter_mut().enumerate().take(end + 1).skip(start) {
            let offset = t_s[first + k] - t_mid;
            out.push([0, 1, 2].map(|c| design.value_at(&fits[c], offset)));
            *flag = true;
        }
        report.filled.push(FilledGap {
            marker: parameter,
            first_frame: first + start,
            last_frame: first + end,
        });
        report.longest_filled_frames = report.longest_filled_frames.max(end - start + 1);
    }
    Ok((out, filled))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report() -> GapReport {
        GapReport {
            filled: vec![],
            longest_filled_frames: 0,
            max_gap_frames: 5,
            dropped_at_start: 0,
            dropped_at_end: 0,
            method: METHOD,
        }
    }

    #[test]
    fn a_gap_in_a_polynomial_path_is_filled_exactly_and_never_with_zeros() {
        let t: Vec<f64> = (0..20).map(|i| i as f64 * 0.01).collect();
        let path = |t: f64| [1.0 + t - 2.0 * t * t, 3.0 * t.powi(3), -0.5];
        let mut points: Vec<Option<[f64; 3]>> = t.iter().map(|&t| Some(path(t))).collect();
        for p in &mut points[7..11] {
            *p = None;
        }
        let mut r = report();
        let (out, filled) = fill(
            Parameter::HeadPosition,
            &points,
            (0, 19),
            &t,
            (5, 0.05),
            &mut r,
        )
        .unwrap();
        for k in 7..11 {
            assert!(filled[k]);
            for (got, want) in out[k].iter().zip(path(t[k])) {
                assert!((got - want).abs() < 1e-12);
            }
        }
        assert_eq!(filled.iter().filter(|f| **f).count(), 4);
        assert_eq!(r.longest_filled_frames, 4);
        assert_eq!(
            r.filled,
            vec![FilledGap {
                marker: Parameter::HeadPosition,
                first_frame: 7,
                last_frame: 10
            }]
        );
    }

    #[test]
    fn a_gap_at_either_end_of_the_span_is_filled_from_the_markers_points_beyond_it() {
        // The span is another marker's (frames 5 to 14); this one is missing at frames 3 to 6
        // and 13 to 15, so its points at the span's ends lie outside the span.
        let t: Vec<f64> = (0..20).map(|i| i as f64 * 0.01).collect();
        let path = |t: f64| [1.0 + t - 2.0 * t * t, 3.0 * t.powi(3), -0.5];
        let mut points: Vec<Option<[f64; 3]>> = t.iter().map(|&t| Some(path(t))).collect();
        for k in (3..7).chain(13..16) {
            points[k] = None;
        }
        let mut r = report();
        let (out, filled) = fill(
            Parameter::HandsPosition,
            &points,
            (5, 14),
            &t,
            (5, 0.05),
            &mut r,
        )
        .unwrap();
        assert_eq!(out.len(), 10);
        for (k, p) in out.iter().enumerate() {
            assert_eq!(
                filled[k],
                [5, 6, 13, 14].contains(&(k + 5)),
                "frame {}",
                k + 5
            );
            for (got, want) in p.iter().zip(path(t[k + 5])) {
                assert!((got - want).abs() < 1e-12, "frame {}: {got} {want}", k + 5);
            }
        }
        assert_eq!(
            r.filled,
            vec![
                FilledGap {
                    marker: Parameter::HandsPosition,
                    first_frame: 5,
                    last_frame: 6
                },
                FilledGap {
                    marker: Parameter::HandsPosition,
                    first_frame: 13,
                    last_frame: 14
                }
            ]
        );
    }

    #[test]
    fn a_gap_longer_than_the_limit_names_the_marker_and_frames() {
        let t: Vec<f64> = (0..20).map(|i| i as f64).collect();
        let mut points: Vec<Option<[f64; 3]>> = vec![Some([1.0, 2.0, 3.0]); 20];
        for p in &mut points[4..10] {
            *p = None;
        }
        let err = fill(
            Parameter::HandsPosition,
            &points,
            (0, 19),
            &t,
            (5, 5.0),
            &mut report(),
        )
        .unwrap_err();
        assert_eq!(
            err,
            RecordingError::GapTooLong {
                parameter: Parameter::HandsPosition,
                first_frame: 4,
                last_frame: 9,
                max_gap_frames: 5,
                max_gap_s: 5.0
            }
        );
    }

    #[test]
    fn the_common_span_is_where_every_marker_is_seen() {
        let a = [None, Some([0.0; 3]), Some([0.0; 3]), Some([0.0; 3]), None];
        let b = [
            Some([0.0; 3]),
            Some([0.0; 3]),
            None,
            Some([0.0; 3]),
            Some([0.0; 3]),
        ];
        assert_eq!(
            common_span(&[
                (Parameter::HandsPosition, &a),
                (Parameter::HeadPosition, &b)
            ])
            .unwrap(),
            (1, 3)
        );
        let never = [None; 5];
        assert_eq!(
            common_span(&[
                (Parameter::HandsPosition, &a),
                (Parameter::HubPosition, &never)
            ])
            .unwrap_err()
            .parameter(),
            Parameter::HubPosition
        );
    }
}
