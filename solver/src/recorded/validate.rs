//! Checking a recording and its options before any work: lengths, dimensions, finite values,
//! the clock, the limits. Everything later may assume what this module checked; it reads the
//! recording's own arrays, copying none.

use std::borrow::Cow;

use nearimpact_recording::{Dimensions, Hub, Point, Recording};

use super::error::RecordingError;
use super::input::{FilterChoice, InverseOptions};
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

/// A recording that passed every check: its own arrays, borrowed (a planar recording's `z` is
/// 0), the grip's and the head's copied only where a step changes them.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Checked<'a> {
    pub t_s: &'a [f64],
    /// The mean frame interval, s.
    pub dt_s: f64,
    /// 2 (planar) or 3 (lab).
    pub dims: usize,
    pub hands: Cow<'a, [Option<Point>]>,
    pub head: Cow<'a, [Option<Point>]>,
    pub hub: Option<&'a Hub>,
    pub gravity_m_s2: Option<[f64; 3]>,
}

/// A point given with another number of coordinates than the recording's (the count its
/// first grip or head point gave): what the reader of a form in which every point has its
/// own count (as in JSON arrays) can meet, and a [`Recording`] cannot hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OddPoint {
    /// Its marker: [`Parameter::HandsPosition`], [`Parameter::HeadPosition`] or
    /// [`Parameter::HubPosition`].
    pub parameter: Parameter,
    /// Its frame (0 for a fixed hub).
    pub frame: usize,
    /// Its number of coordinates.
    pub dimensions: usize,
}

impl OddPoint {
    fn error(&self, expected: usize) -> RecordingError {
        RecordingError::MixedDimensions {
            parameter: self.parameter,
            frame: self.frame,
            found: self.dimensions,
            expected,
        }
    }
}

/// Checks the recording and the options.
///
/// Sizes are checked before anything is allocated, so a recording over
/// [`InverseOptions::max_frames`] costs nothing.
pub(crate) fn check<'a>(
    rec: &'a Recording,
    opts: &InverseOptions,
) -> Result<Checked<'a>, RecordingError> {
    check_holding(rec, opts, None)
}

/// The error [`super::analyze`] refuses a recording with when `odd` is among its points (where
/// the recording holds it, its value is not read): the first problem the checks find before
/// `odd` in their order (the lengths, the frames, the options, the clock, then the points
/// frame by frame, the grip's, the head's, the hub's), otherwise `odd`'s
/// [`RecordingError::MixedDimensions`].
pub fn refuse_odd_point(rec: &Recording, opts: &InverseOptions, odd: OddPoint) -> RecordingError {
    match check_holding(rec, opts, Some(odd)) {
        Err(e) => e,
        Ok(c) => odd.error(c.dims),
    }
}

/// [`check`], with `odd` refused where the points are checked.
fn check_holding<'a>(
    rec: &'a Recording,
    opts: &InverseOptions,
    odd: Option<OddPoint>,
) -> Result<Checked<'a>, RecordingError> {
    // With a declared rate, the frames are counted by the grip's points, as the times are
    // derived from the rate (`i / rate`).
    let (reference, frames) = match rec.frame_rate_hz {
        None => (Parameter::Times, rec.t_s.len()),
        Some(_) => (Parameter::HandsPosition, rec.hands_m.len()),
    };
    let mut lengths = vec![
        (Parameter::HandsPosition, rec.hands_m.len()),
        (Parameter::HeadPosition, rec.head_m.len()),
    ];
    if let Some(Hub::PerFrame(h)) = &rec.hub_m {
        lengths.push((Parameter::HubPosition, h.len()));
    }
    if rec.frame_rate_hz.is_some() {
        lengths.push((Parameter::Times, rec.t_s.len()));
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
    let t_s = &rec.t_s[..];
    let dt_s = clock(t_s, rec.frame_rate_hz)?;

    if !rec.hands_m.iter().chain(&rec.head_m).any(Option::is_some) {
        return Err(RecordingError::MarkerMissing {
            parameter: Parameter::HandsPosition,
            reason: "no frame has a grip or a head point".into(),
        });
    }
    let dims = rec.dimensions;
    points(Parameter::HandsPosition, &rec.hands_m, dims, odd)?;
    points(Parameter::HeadPosition, &rec.head_m, dims, odd)?;
    match &rec.hub_m {
        None => {}
        Some(Hub::Fixed(p)) => points(Parameter::HubPosition, &[Some(*p)], dims, odd)?,
        Some(Hub::PerFrame(h)) => points(Parameter::HubPosition, h, dims, odd)?,
    }
    let gravity_m_s2 = match opts.gravity_m_s2 {
        None => None,
        Some(g) if g.dimensions != dims => {
            return Err(RecordingError::MixedDimensions {
                parameter: Parameter::Gravity,
                frame: 0,
                found: g.dimensions.count(),
                expected: dims.count(),
            })
        }
        Some(g) => Some(coordinates(Parameter::Gravity, 0, g.xyz)?),
    };
    let dims = dims.count();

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
        hands: Cow::Borrowed(&rec.hands_m),
        head: Cow::Borrowed(&rec.head_m),
        hub: rec.hub_m.as_ref(),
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

/// The mean frame interval: `1 / rate` for a declared rate, otherwise from the times, which
/// must increase evenly.
fn clock(t: &[f64], rate: Option<f64>) -> Result<f64, RecordingError> {
    let interval_range = format!(
        "the frames must be between {MIN_FRAME_INTERVAL_S} s and {MAX_FRAME_INTERVAL_S} s apart \
         ({} Hz to {} Hz)",
        1.0 / MAX_FRAME_INTERVAL_S,
        1.0 / MIN_FRAME_INTERVAL_S
    );
    if let Some(rate) = rate {
        let dt = 1.0 / rate;
        if !(rate.is_finite() && (MIN_FRAME_INTERVAL_S..=MAX_FRAME_INTERVAL_S).contains(&dt)) {
            return Err(RecordingError::InvalidOption {
                parameter: Parameter::FrameRate,
                value: rate,
                reason: interval_range,
            });
        }
        return Ok(dt);
    }
    let frames = t.len();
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
    // Each interval against the median one, so that the report points at the odd interval
    // rather than at the first of many the odd one has shifted the mean from.
    let mut intervals: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let mid = intervals.len() / 2;
    let median = *intervals.select_nth_unstable_by(mid, f64::total_cmp).1;
    if let Some(i) =
        (1..frames).find(|&i| ((t[i] - t[i - 1]) - median).abs() > SAMPLING_TOLERANCE * median)
    {
        return Err(RecordingError::UnevenSampling {
            frame: i,
            interval_s: t[i] - t[i - 1],
            expected_s: median,
        });
    }
    Ok(dt)
}

/// Checks one marker's points, frame by frame, up to `odd` where it is one of them.
fn points(
    parameter: Parameter,
    given: &[Option<Point>],
    dims: Dimensions,
    odd: Option<OddPoint>,
) -> Result<(), RecordingError> {
    let odd = odd.filter(|o| o.parameter == parameter && o.frame < given.len());
    let end = odd.map_or(given.len(), |o| o.frame);
    for (i, p) in given[..end].iter().enumerate() {
        if let Some(p) = p {
            point(parameter, i, p, dims)?;
        }
    }
    match odd {
        Some(o) => Err(o.error(dims.count())),
        None => Ok(()),
    }
}

/// One point, checked: a planar recording's points have `z = 0` (one that does not has a
/// third coordinate).
fn point(
    parameter: Parameter,
    frame: usize,
    p: &Point,
    dims: Dimensions,
) -> Result<(), RecordingError> {
    if dims == Dimensions::Two && p[2] != 0.0 {
        return Err(RecordingError::MixedDimensions {
            parameter,
            frame,
            found: 3,
            expected: 2,
        });
    }
    coordinates(parameter, frame, *p).map(|_| ())
}

/// Coordinates within [`MAX_COORDINATE_M`] of 0.
fn coordinates(
    parameter: Parameter,
    frame: usize,
    xyz: [f64; 3],
) -> Result<[f64; 3], RecordingError> {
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
