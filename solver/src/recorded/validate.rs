//! Checking a recording and its options before any work: lengths, dimensions, finite values,
//! the clock, the limits. Everything later may assume what this module checked.

use super::error::RecordingError;
use super::input::{FilterChoice, HubTrack, InverseOptions, Point, Recording, Timebase};
use crate::error::Parameter;

/// Largest coordinate accepted, m: far beyond any capture volume, small enough that squares
/// and sums of positions cannot overflow.
pub const MAX_COORDINATE_M: f64 = 1e6;
/// Shortest frame interval accepted, s (1 MHz).
pub const MIN_FRAME_INTERVAL_S: f64 = 1e-6;
/// Longest frame interval accepted, s (10 Hz): slower than this, the club turns a large part
/// of a turn between frames at impact and nothing near impact can be read.
pub const MAX_FRAME_INTERVAL_S: f64 = 0.1;
/// Fewest frames a recording may have: the filter's padding needs 7, the estimator's window
/// its own number (checked where it is built).
pub const MIN_FRAMES: usize = 8;
/// How far each frame interval may be from the median interval, as a fraction: `0.01` (1 %).
pub const SAMPLING_TOLERANCE: f64 = 0.01;

/// The hub's path in lab coordinates (z = 0 for planar input).
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Hub {
    Fixed([f64; 3]),
    PerFrame(Vec<Option<[f64; 3]>>),
}

/// A recording that passed every check, its points as lab triples (z = 0 when planar).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Checked {
    pub t_s: Vec<f64>,
    /// The mean frame interval, s.
    pub dt_s: f64,
    /// 2 (planar) or 3 (lab).
    pub dims: usize,
    pub hands: Vec<Option<[f64; 3]>>,
    pub head: Vec<Option<[f64; 3]>>,
    pub hub: Option<Hub>,
    pub gravity_m_s2: Option<[f64; 3]>,
}

/// Checks the recording and the options.
///
/// Sizes are checked before anything is allocated, so a recording over
/// [`InverseOptions::max_frames`] costs nothing.
pub(crate) fn check(rec: &Recording<'_>, opts: &InverseOptions) -> Result<Checked, RecordingError> {
    let (reference, frames) = match rec.time {
        Timebase::Times(t) => (Parameter::Times, t.len()),
        Timebase::FrameRateHz(_) => (Parameter::HandsPosition, rec.hands_m.len()),
    };
    let mut lengths = vec![
        (Parameter::HandsPosition, rec.hands_m.len()),
        (Parameter::HeadPosition, rec.head_m.len()),
    ];
    if let Some(HubTrack::PerFrame(h)) = rec.hub_m {
        lengths.push((Parameter::HubPosition, h.len()));
    }
    if frames > opts.max_frames {
        return Err(RecordingError::LimitExceeded {
            what: "frames",
            limit: opts.max_frames,
            requested: frames,
        });
    }
    for (parameter, found) in lengths {
        if found != frames {
            return Err(RecordingError::LengthMismatch {
                parameter,
                found,
                reference,
                expected: frames,
            });
        }
    }
    if frames < MIN_FRAMES {
        return Err(RecordingError::TooFewFrames {
            parameter: Parameter::Recording,
            frames,
            needed: MIN_FRAMES,
            reason: "the zero-lag filter and the differences need this many".into(),
        });
    }
    check_options(opts)?;
    let (t_s, dt_s) = clock(&rec.time, frames)?;

    let dims = rec
        .hands_m
        .iter()
        .chain(rec.head_m)
        .flatten()
        .map(Point::dimensions)
        .next()
        .ok_or_else(|| RecordingError::MarkerMissing {
            parameter: Parameter::HandsPosition,
            reason: "no frame has a grip or a head point".into(),
        })?;
    let hands = points(Parameter::HandsPosition, rec.hands_m, dims)?;
    let head = points(Parameter::HeadPosition, rec.head_m, dims)?;
    let hub = match rec.hub_m {
        None => None,
        Some(HubTrack::Fixed(p)) => Some(Hub::Fixed(point(Parameter::HubPosition, 0, &p, dims)?)),
        Some(HubTrack::PerFrame(h)) => {
            Some(Hub::PerFrame(points(Parameter::HubPosition, h, dims)?))
        }
    };
    let gravity_m_s2 = opts
        .gravity_m_s2
        .map(|g| point(Parameter::Gravity, 0, &g, dims))
        .transpose()?;

    if let Some(t) = opts.impact_t_s {
        let (first, last) = (t_s[0], t_s[frames - 1]);
        if !t.is_finite() || t < first - 0.5 * dt_s || t > last + 0.5 * dt_s {
            return Err(RecordingError::InvalidOption {
                parameter: Parameter::ImpactTime,
                value: t,
                reason: format!(
                    "must be a time within the recording, {first} s to {last} s (to half a frame)"
                ),
            });
        }
    }
    if let FilterChoice::CutoffHz(f) = opts.filter {
        let nyquist_hz = 0.5 / dt_s;
        if !(f.is_finite() && f > 0.0 && f < nyquist_hz) {
            return Err(RecordingError::InvalidOption {
                parameter: Parameter::FilterCutoff,
                value: f,
                reason: format!(
                    "must be greater than 0 and below the Nyquist frequency of the recording, \
                     {nyquist_hz} Hz"
                ),
            });
        }
    }
    Ok(Checked {
        t_s,
        dt_s,
        dims,
        hands,
        head,
        hub,
        gravity_m_s2,
    })
}

/// The options that do not depend on the recording.
fn check_options(opts: &InverseOptions) -> Result<(), RecordingError> {
    let invalid = |parameter: Parameter, value: f64, reason: &str| {
        Err(RecordingError::InvalidOption {
            parameter,
            value,
            reason: reason.into(),
        })
    };
    if !(opts.max_gap_s.is_finite() && opts.max_gap_s >= 0.0) {
        return invalid(
            Parameter::MaxGap,
            opts.max_gap_s,
            "must be a number, 0 or more",
        );
    }
    if !(opts.max_length_range_m.is_finite() && opts.max_length_range_m > 0.0) {
        return invalid(
            Parameter::MaxLengthRange,
            opts.max_length_range_m,
            "must be a number greater than 0",
        );
    }
    if !(opts.plane_window_s.is_finite() && opts.plane_window_s > 0.0) {
        return invalid(
            Parameter::PlaneWindow,
            opts.plane_window_s,
            "must be a number greater than 0",
        );
    }
    opts.estimator.check()?;
    opts.pendulum.check()
}

/// The frame times and the mean interval.
fn clock(time: &Timebase<'_>, frames: usize) -> Result<(Vec<f64>, f64), RecordingError> {
    let interval_range = format!(
        "the frames must be between {MIN_FRAME_INTERVAL_S} s and {MAX_FRAME_INTERVAL_S} s apart \
         ({} Hz to {} Hz)",
        1.0 / MAX_FRAME_INTERVAL_S,
        1.0 / MIN_FRAME_INTERVAL_S
    );
    match *time {
        Timebase::FrameRateHz(rate) => {
            let dt = 1.0 / rate;
            if !(rate.is_finite() && (MIN_FRAME_INTERVAL_S..=MAX_FRAME_INTERVAL_S).contains(&dt)) {
                return Err(RecordingError::InvalidOption {
                    parameter: Parameter::FrameRate,
                    value: rate,
                    reason: interval_range,
                });
            }
            Ok(((0..frames).map(|i| i as f64 / rate).collect(), dt))
        }
        Timebase::Times(t) => {
            for (i, &ti) in t.iter().enumerate() {
                if !ti.is_finite() || ti.abs() > 1e9 {
                    return Err(RecordingError::InvalidValue {
                        parameter: Parameter::Times,
                        frame: i,
                        value: ti,
                        reason: "must be a finite time within 1e9 s of 0".into(),
                    });
                }
                if i > 0 && ti <= t[i - 1] {
                    return Err(RecordingError::TimeNotIncreasing {
                        frame: i,
                        t_s: ti,
                        previous_t_s: t[i - 1],
                    });
                }
            }
            let dt = (t[frames - 1] - t[0]) / (frames - 1) as f64;
            if !(MIN_FRAME_INTERVAL_S..=MAX_FRAME_INTERVAL_S).contains(&dt) {
                return Err(RecordingError::InvalidValue {
                    parameter: Parameter::Times,
                    frame: frames - 1,
                    value: t[frames - 1],
                    reason: format!("the mean frame interval is {dt} s; {interval_range}"),
                });
            }
            // Each interval against the median one, so that the report points at the odd
            // interval rather than at the first of many the odd one has shifted the mean from.
            let mut intervals: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
            let mid = intervals.len() / 2;
            let median = *intervals.select_nth_unstable_by(mid, f64::total_cmp).1;
            if let Some(i) = (1..frames)
                .find(|&i| ((t[i] - t[i - 1]) - median).abs() > SAMPLING_TOLERANCE * median)
            {
                return Err(RecordingError::UnevenSampling {
                    frame: i,
                    interval_s: t[i] - t[i - 1],
                    expected_s: median,
                });
            }
            Ok((t.to_vec(), dt))
        }
    }
}

/// One marker's points as lab triples.
fn points(
    parameter: Parameter,
    given: &[Option<Point>],
    dims: usize,
) -> Result<Vec<Option<[f64; 3]>>, RecordingError> {
    let mut out = Vec::with_capacity(given.len());
    for (i, p) in given.iter().enumerate() {
        out.push(match p {
            Some(p) => Some(point(parameter, i, p, dims)?),
            None => None,
        });
    }
    Ok(out)
}

/// One point as a lab triple, checked.
fn point(
    parameter: Parameter,
    frame: usize,
    p: &Point,
    dims: usize,
) -> Result<[f64; 3], RecordingError> {
    if p.dimensions() != dims {
        return Err(RecordingError::MixedDimensions {
            parameter,
            frame,
            found: p.dimensions(),
            expected: dims,
        });
    }
    let xyz = p.lab();
    // One test for the common case; the offending coordinate is looked for only on failure.
    if !xyz.iter().all(|c| c.abs() <= MAX_COORDINATE_M) {
        let bad = xyz
            .iter()
            .copied()
            .find(|c| c.is_nan() || c.abs() > MAX_COORDINATE_M)
            .unwrap_or(f64::NAN);
        return Err(RecordingError::InvalidValue {
            parameter,
            frame,
            value: bad,
            reason: format!("coordinates must be finite and within {MAX_COORDINATE_M} m of 0"),
        });
    }
    Ok(xyz)
}
