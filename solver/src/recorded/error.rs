//! What can be wrong with a recording.

use thiserror::Error;

use crate::error::SolverError;

/// A recording, or an option, that cannot be analysed.
///
/// Each variant names the field in the API's naming (`motion.t_s`, `motion.head_m`,
/// `impact_t_s`, …: [`RecordingError::field`]) and says what is wrong with it, with the frames
/// concerned (0-based, in the recording's own numbering).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RecordingError {
    /// Fewer frames than the method needs.
    #[error("{field}: {frames} frame(s) where at least {needed} are needed: {reason}")]
    TooFewFrames {
        /// What was short, e.g. `motion` or `estimator.span_s`.
        field: &'static str,
        /// How many frames there were.
        frames: usize,
        /// How many are needed.
        needed: usize,
        /// What they are needed for.
        reason: String,
    },
    /// Two arrays of the recording have different lengths.
    #[error("{field} has {found} entries but {reference} has {expected}: every marker needs one entry (or null) per frame")]
    LengthMismatch {
        /// The array that differs.
        field: &'static str,
        /// Its length.
        found: usize,
        /// The array it was compared with.
        reference: &'static str,
        /// That array's length.
        expected: usize,
    },
    /// Points with 2 and with 3 coordinates in one recording (or gravity with the wrong count).
    #[error("{field}[{frame}] has {found} coordinates where the recording's points have {expected}: a recording is either in the swing plane (2) or in the lab (3)")]
    MixedDimensions {
        /// The array holding the odd point.
        field: &'static str,
        /// Its frame (0 for a single point such as a fixed hub or gravity).
        frame: usize,
        /// Its number of coordinates.
        found: usize,
        /// The recording's.
        expected: usize,
    },
    /// A time or a coordinate that is NaN, infinite, or too large to be a position.
    #[error("{field}[{frame}] = {value}: {reason}")]
    InvalidValue {
        /// The array.
        field: &'static str,
        /// The frame (0 for a single point).
        frame: usize,
        /// The offending number.
        value: f64,
        /// Why it was refused.
        reason: String,
    },
    /// A frame's time is not after the previous frame's.
    #[error("motion.t_s[{frame}] = {t_s} s is not after motion.t_s[{}] = {previous_t_s} s: time must strictly increase", frame - 1)]
    TimeNotIncreasing {
        /// The frame.
        frame: usize,
        /// Its time, s.
        t_s: f64,
        /// The previous frame's time, s.
        previous_t_s: f64,
    },
    /// The frames are not evenly spaced in time.
    #[error("motion.t_s: frames {} and {frame} are {interval_s} s apart where the recording's frames are {expected_s} s apart (the median interval; more than {percent} % off): the filter and the differences need evenly sampled frames; mark a missing frame with null points rather than leaving it out", frame - 1, percent = super::SAMPLING_TOLERANCE * 100.0)]
    UnevenSampling {
        /// The frame ending the odd interval.
        frame: usize,
        /// The interval before it, s.
        interval_s: f64,
        /// The recording's median interval, s.
        expected_s: f64,
    },
    /// A marker that is in no frame, or in no frame together with the others.
    #[error("{field}: {reason}")]
    MarkerMissing {
        /// The marker's array.
        field: &'static str,
        /// What is missing.
        reason: String,
    },
    /// A gap in a marker's path too long to fill.
    #[error("{field} is missing from frames {first_frame} to {last_frame} ({} frames): gaps of more than {max_gap_frames} frames ({max_gap_s} s) are not filled", last_frame - first_frame + 1)]
    GapTooLong {
        /// The marker's array.
        field: &'static str,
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
    #[error("club: the grip-to-head distance runs from {shortest_m:.4} m (frame {shortest_frame}) to {longest_m:.4} m (frame {longest_frame}), a range of {range_m:.4} m, more than the {tolerance_m} m a rigid club allows (club.tolerance_m): a marker slipped or is mislabelled, or the markers are not the club's ideal points (club.rigid takes the club as rigid, its length their median distance)")]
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
    #[error("{what} = {requested} exceeds the limit of {limit}")]
    LimitExceeded {
        /// What was counted.
        what: &'static str,
        /// The limit.
        limit: usize,
        /// What the recording has.
        requested: usize,
    },
    /// An option out of its range.
    #[error("{field} = {value}: {reason}")]
    InvalidOption {
        /// The option, e.g. `filter.cutoff_hz`.
        field: &'static str,
        /// The value given.
        value: f64,
        /// Why it was refused.
        reason: String,
    },
    /// Valid numbers that describe no swing the analysis can read, e.g. a head that does not
    /// move at impact (no direction for the `y` axis) or points all on one line (no plane).
    #[error("{field}: {reason}")]
    Degenerate {
        /// The input it concerns.
        field: &'static str,
        /// What is degenerate.
        reason: String,
    },
    /// An error of the model's own (e.g. from an estimator built on it).
    #[error(transparent)]
    Solver(#[from] SolverError),
}

impl RecordingError {
    /// The input this error is about, in the API's naming.
    ///
    /// # Example
    /// ```
    /// use nearimpact_solver::recorded::RecordingError;
    /// let e = RecordingError::GapTooLong {
    ///     field: "motion.head_m", first_frame: 10, last_frame: 40, max_gap_frames: 10, max_gap_s: 0.01,
    /// };
    /// assert_eq!(e.field(), "motion.head_m");
    /// assert!(e.to_string().contains("frames 10 to 40 (31 frames)"));
    /// ```
    pub fn field(&self) -> &'static str {
        match self {
            RecordingError::TooFewFrames { field, .. }
            | RecordingError::LengthMismatch { field, .. }
            | RecordingError::MixedDimensions { field, .. }
            | RecordingError::InvalidValue { field, .. }
            | RecordingError::MarkerMissing { field, .. }
            | RecordingError::GapTooLong { field, .. }
            | RecordingError::InvalidOption { field, .. }
            | RecordingError::Degenerate { field, .. } => field,
            RecordingError::TimeNotIncreasing { .. } | RecordingError::UnevenSampling { .. } => {
                "motion.t_s"
            }
            RecordingError::NotRigid { .. } => "club",
            RecordingError::LimitExceeded { .. } => "motion",
            RecordingError::Solver(e) => e.field(),
        }
    }
}
