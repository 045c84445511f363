//! What can be wrong with a recording.

use std::fmt;

use crate::error::{own_names, Names, Parameter, SolverError};

/// A recording, or an option, that cannot be analysed.
///
/// Each variant names the input as a [`Parameter`] ([`RecordingError::parameter`]) and says
/// what is wrong with it, with the frames concerned (0-based, in the recording's own
/// numbering). [`RecordingError::message`] words it with the caller's names for the inputs;
/// `Display` with the solver's.
#[derive(Debug, Clone, PartialEq)]
pub enum RecordingError {
    /// Fewer frames than the method needs.
    TooFewFrames {
        /// What was short, e.g. the recording or the estimator's span.
        parameter: Parameter,
        /// How many frames there were.
        frames: usize,
        /// How many are needed.
        needed: usize,
        /// What they are needed for.
        reason: String,
    },
    /// Two arrays of the recording have different lengths.
    LengthMismatch {
        /// The array that differs.
        parameter: Parameter,
        /// Its length.
        found: usize,
        /// The array it was compared with.
        reference: Parameter,
        /// That array's length.
        expected: usize,
    },
    /// Points with 2 and with 3 coordinates in one recording (or gravity with the wrong count).
    MixedDimensions {
        /// The array holding the odd point.
        parameter: Parameter,
        /// Its frame (0 for a single point such as a fixed hub or gravity).
        frame: usize,
        /// Its number of coordinates.
        found: usize,
        /// The recording's.
        expected: usize,
    },
    /// A time or a coordinate that is NaN, infinite, or too large to be a position.
    InvalidValue {
        /// The array.
        parameter: Parameter,
        /// The frame (0 for a single point).
        frame: usize,
        /// The offending number.
        value: f64,
        /// Why it was refused.
        reason: String,
    },
    /// A frame's time is not after the previous frame's.
    TimeNotIncreasing {
        /// The frame.
        frame: usize,
        /// Its time, s.
        t_s: f64,
        /// The previous frame's time, s.
        previous_t_s: f64,
    },
    /// The frames are not evenly spaced in time.
    UnevenSampling {
        /// The frame ending the odd interval.
        frame: usize,
        /// The interval before it, s.
        interval_s: f64,
        /// The recording's median interval, s.
        expected_s: f64,
    },
    /// A marker that is in no frame, or in no frame together with the others.
    MarkerMissing {
        /// The marker.
        parameter: Parameter,
        /// What is missing.
        reason: String,
    },
    /// A gap in a marker's path too long to fill.
    GapTooLong {
        /// The marker.
        parameter: Parameter,
        /// First missing frame.
        first_frame: usize,
        /// Last missing frame.
        last_frame: usize,
        /// The longest gap filled at this frame rate, frames.
        max_gap_frames: usize,
        /// The option it comes from, s.
        max_gap_s: f64,
    },
    /// The grip-to-head distance varies more than a rigid club's can.
    NotRigid {
        /// `max − min` of the distance, m.
        range_m: f64,
        /// The tolerance, m.
        tolerance_m: f64,
        /// The shortest distance, m.
        shortest_m: f64,
        /// Its frame.
        shortest_frame: usize,
        /// The longest distance, m.
        longest_m: f64,
        /// Its frame.
        longest_frame: usize,
    },
    /// A recording larger than the stated limit.
    LimitExceeded {
        /// What was counted.
        what: &'static str,
        /// The limit.
        limit: usize,
        /// What the recording has.
        requested: usize,
    },
    /// An option out of its range.
    InvalidOption {
        /// The option, e.g. [`Parameter::FilterCutoff`].
        parameter: Parameter,
        /// The value given.
        value: f64,
        /// Why it was refused: the rule it breaks, with its limit.
        reason: String,
    },
    /// Valid numbers that describe no swing the analysis can read, e.g. a head that does not
    /// move at impact (no direction for the `y` axis) or points all on one line (no plane).
    Degenerate {
        /// The input it concerns.
        parameter: Parameter,
        /// What is degenerate.
        reason: String,
    },
    /// An error of the model's own (e.g. from an estimator built on it).
    Solver(SolverError),
}

impl From<SolverError> for RecordingError {
    fn from(err: SolverError) -> Self {
        RecordingError::Solver(err)
    }
}

impl RecordingError {
    /// The input this error is about.
    ///
    /// # Example
    /// ```
    /// use nearimpact_solver::{error::Parameter, recorded::RecordingError};
    /// let e = RecordingError::GapTooLong {
    ///     parameter: Parameter::HeadPosition,
    ///     first_frame: 10,
    ///     last_frame: 40,
    ///     max_gap_frames: 10,
    ///     max_gap_s: 0.01,
    /// };
    /// assert_eq!(e.parameter(), Parameter::HeadPosition);
    /// assert!(e.to_string().contains("frames 10 to 40 (31 frames)"));
    /// ```
    pub fn parameter(&self) -> Parameter {
        match self {
            RecordingError::TooFewFrames { parameter, .. }
            | RecordingError::LengthMismatch { parameter, .. }
            | RecordingError::MixedDimensions { parameter, .. }
            | RecordingError::InvalidValue { parameter, .. }
            | RecordingError::MarkerMissing { parameter, .. }
            | RecordingError::GapTooLong { parameter, .. }
            | RecordingError::InvalidOption { parameter, .. }
            | RecordingError::Degenerate { parameter, .. } => *parameter,
            RecordingError::TimeNotIncreasing { .. } | RecordingError::UnevenSampling { .. } => {
                Parameter::Times
            }
            RecordingError::NotRigid { .. } => Parameter::Club,
            RecordingError::LimitExceeded { .. } => Parameter::Recording,
            RecordingError::Solver(e) => e.parameter(),
        }
    }

    /// The error in words, each input called by `name`.
    ///
    /// # Example
    /// ```
    /// use nearimpact_solver::{error::Parameter, recorded::RecordingError};
    /// let e = RecordingError::TimeNotIncreasing { frame: 3, t_s: 0.1, previous_t_s: 0.2 };
    /// assert_eq!(
    ///     e.message(&|p| format!("recording.{p}")),
    ///     "recording.t_s[3] = 0.1 s is not after recording.t_s[2] = 0.2 s: time must strictly \
    ///      increase"
    /// );
    /// ```
    pub fn message(&self, name: Names<'_>) -> String {
        match self {
            RecordingError::TooFewFrames {
                parameter,
                frames,
                needed,
                reason,
            } => format!(
                "{}: {frames} frame(s) where at least {needed} are needed: {reason}",
                name(*parameter)
            ),
            RecordingError::LengthMismatch {
                parameter,
                found,
                reference,
                expected,
            } => format!(
                "{} has {found} entries but {} has {expected}: every marker needs one entry \
                 (or null) per frame",
                name(*parameter),
                name(*reference)
            ),
            RecordingError::MixedDimensions {
                parameter,
                frame,
                found,
                expected,
            } => format!(
                "{}[{frame}] has {found} coordinates where the recording's points have \
                 {expected}: a recording is either in the swing plane (2) or in the lab (3)",
                name(*parameter)
            ),
            RecordingError::InvalidValue {
                parameter,
                frame,
                value,
                reason,
            } => format!("{}[{frame}] = {value}: {reason}", name(*parameter)),
            RecordingError::TimeNotIncreasing {
                frame,
                t_s,
                previous_t_s,
            } => {
                let t = name(Parameter::Times);
                format!(
                    "{t}[{frame}] = {t_s} s is not after {t}[{}] = {previous_t_s} s: time must \
                     strictly increase",
                    frame - 1
                )
            }
            RecordingError::UnevenSampling {
                frame,
                interval_s,
                expected_s,
            } => format!(
                "{}: frames {} and {frame} are {interval_s} s apart where the recording's frames \
                 are {expected_s} s apart (the median interval; more than {} % off): the filter \
                 and the differences need evenly sampled frames; mark a missing frame with null \
                 points rather than leaving it out",
                name(Parameter::Times),
                frame - 1,
                super::SAMPLING_TOLERANCE * 100.0
            ),
            RecordingError::MarkerMissing { parameter, reason }
            | RecordingError::Degenerate { parameter, reason } => {
                format!("{}: {reason}", name(*parameter))
            }
            RecordingError::GapTooLong {
                parameter,
                first_frame,
                last_frame,
                max_gap_frames,
                max_gap_s,
            } => format!(
                "{} is missing from frames {first_frame} to {last_frame} ({} frames): gaps of \
                 more than {max_gap_frames} frames ({max_gap_s} s) are not filled",
                name(*parameter),
                last_frame - first_frame + 1
            ),
            RecordingError::NotRigid {
                range_m,
                tolerance_m,
                shortest_m,
                shortest_frame,
                longest_m,
                longest_frame,
            } => format!(
                "{}: the grip-to-head distance runs from {shortest_m:.4} m (frame \
                 {shortest_frame}) to {longest_m:.4} m (frame {longest_frame}), a range of \
                 {range_m:.4} m, more than the {tolerance_m} m a rigid club allows ({}): a \
                 marker slipped or is mislabelled, or the markers are not the club's ideal \
                 points (the club may instead be taken as rigid, its length their median \
                 distance)",
                name(Parameter::Club),
                name(Parameter::MaxLengthRange)
            ),
            RecordingError::LimitExceeded {
                what,
                limit,
                requested,
            } => format!("{what} = {requested} exceeds the limit of {limit}"),
            RecordingError::InvalidOption {
                parameter,
                value,
                reason,
            } => format!("{} = {value}: {reason}", name(*parameter)),
            RecordingError::Solver(e) => e.message(name),
        }
    }
}

impl fmt::Display for RecordingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message(&own_names))
    }
}

impl std::error::Error for RecordingError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            RecordingError::Solver(e) => Some(e),
            _ => None,
        }
    }
}
