//! What a caller hands to [`super::analyze`] besides the recording (the readers' own
//! [`Recording`](nearimpact_recording::Recording)): the options.

use nearimpact_recording::Dimensions;

use crate::model::Model;

use super::estimate::LocalPolynomial;
use super::pendulum::PendulumEstimator;

/// A vector in the recording's coordinates (gravity): as many components as the recording's
/// points, `[x, y]` in the swing plane or `[x, y, z]` in the lab.
///
/// Its count must be the recording's ([`super::RecordingError::MixedDimensions`] otherwise).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vector {
    /// The components; `z` is `0` for a planar vector.
    pub xyz: [f64; 3],
    /// Whether it has 2 components or 3.
    pub dimensions: Dimensions,
}

impl Vector {
    /// A vector in the swing plane.
    pub fn plane([x, y]: [f64; 2]) -> Vector {
        Vector {
            xyz: [x, y, 0.0],
            dimensions: Dimensions::Two,
        }
    }

    /// A vector in the lab.
    pub fn lab(xyz: [f64; 3]) -> Vector {
        Vector {
            xyz,
            dimensions: Dimensions::Three,
        }
    }
}

/// The low-pass filter applied to the marker paths for the per-frame inverse dynamics.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum FilterChoice {
    /// A zero-lag Butterworth low-pass whose cutoff is chosen from the data (default; see
    /// [`super::smooth`]).
    #[default]
    Auto,
    /// No filtering: differences of the raw positions.
    None,
    /// A zero-lag Butterworth low-pass with this cutoff of the whole (two-pass) filter, Hz,
    /// below the Nyquist frequency.
    CutoffHz(f64),
}

/// Which estimator gives the values at impact in [`super::analyze`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EstimatorChoice {
    /// The pendulum fit ([`PendulumEstimator`]) when the recording has a hub, falling back to
    /// the local polynomial (and saying why) where the fit cannot be used; the local
    /// polynomial without a hub (default).
    #[default]
    Auto,
    /// The model-free [`LocalPolynomial`], with a hub or without.
    LocalPolynomial,
    /// The model-based [`PendulumEstimator`]; its failure is the analysis's error (no
    /// fallback), and a recording without a hub is refused.
    PendulumFit,
}

impl EstimatorChoice {
    /// The API's name: `auto`, `local_polynomial`, `pendulum_fit`.
    pub fn as_str(&self) -> &'static str {
        match self {
            EstimatorChoice::Auto => "auto",
            EstimatorChoice::LocalPolynomial => "local_polynomial",
            EstimatorChoice::PendulumFit => "pendulum_fit",
        }
    }
}

/// How the recording is analysed.
///
/// # Example
/// ```
/// use nearimpact_solver::recorded::{FilterChoice, InverseOptions};
/// let opts = InverseOptions { filter: FilterChoice::CutoffHz(40.0), ..InverseOptions::default() };
/// assert_eq!(opts.max_frames, 200_000);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InverseOptions {
    /// The club's inertia (`club_mass_kg`, `club_cm_distance_m`, `club_inertia_cm_kg_m2`) and,
    /// for the model comparison, the arm's (`arm_inertia_kg_m2`, `squaring_inertia_kg_m2`).
    /// The lengths `club_length_m` and `arm_length_m` are measured from the recording and
    /// these two are ignored (default: [`Model::paper`]).
    pub model: Model,
    /// The low-pass filter of the per-frame values (default: [`FilterChoice::Auto`]).
    pub filter: FilterChoice,
    /// The time of impact, s, on the recording's clock; `None` detects it (default: `None`).
    pub impact_t_s: Option<f64>,
    /// Gravity in the recording's coordinates, m/s², as many components as the points; `None`
    /// leaves it out, as the paper's model does (default: `None`).
    pub gravity_m_s2: Option<Vector>,
    /// Most frames a recording may have (default: [`DEFAULT_MAX_FRAMES`]).
    pub max_frames: usize,
    /// Longest gap in a marker's path that is filled, s; a longer one is an error (default:
    /// [`DEFAULT_MAX_GAP_S`]).
    pub max_gap_s: f64,
    /// Largest spread (max − min) of the grip-to-head distance a rigid club may show over the
    /// frames used, m (default: [`DEFAULT_MAX_LENGTH_RANGE_M`]).
    pub max_length_range_m: f64,
    /// Take the club as rigid whatever the spread: its direction from the markers, its length
    /// their median distance over the frames used, the spread a warning instead of a refusal
    /// (default: `false`).
    pub rigid_club: bool,
    /// The swing plane is fitted to the frames within this time of impact, s (default:
    /// [`DEFAULT_PLANE_WINDOW_S`]).
    pub plane_window_s: f64,
    /// The model-free estimator of the values at impact, and its settings wherever it is
    /// used: without a hub, when chosen, as the fallback of the pendulum fit, and (always) to
    /// set the `y` axis (default: [`LocalPolynomial::default`]).
    pub estimator: LocalPolynomial,
    /// Which estimator gives the values at impact (default: [`EstimatorChoice::Auto`], the
    /// pendulum fit with a hub, the local polynomial without).
    pub impact_estimator: EstimatorChoice,
    /// The settings of the model-based estimator (default: [`PendulumEstimator::default`]).
    pub pendulum: PendulumEstimator,
}

/// Default [`InverseOptions::max_frames`]: `200_000`, the readers' own default cap.
pub const DEFAULT_MAX_FRAMES: usize = nearimpact_recording::DEFAULT_MAX_FRAMES;
/// Default [`InverseOptions::max_gap_s`]: `0.010` s. The fill ([`super::gaps`]) of a 10 ms gap
/// in the head's path at impact speed (45 m/s) is off by 2 µm at 1000 Hz and 14 µm at
/// 500 Hz on the model's motion: below the noise of motion capture.
pub const DEFAULT_MAX_GAP_S: f64 = 0.010;
/// Default [`InverseOptions::max_length_range_m`]: `0.02` m. A shaft bent by 5 cm at the head
/// shortens the grip-to-head distance by about 1 mm and marker noise of 0.5 mm spreads it by
/// about 6 mm over 200,000 frames; a slipped or swapped marker moves it by centimetres.
pub const DEFAULT_MAX_LENGTH_RANGE_M: f64 = 0.02;
/// Default [`InverseOptions::plane_window_s`]: `0.04` s either side of impact (only frames
/// up to a contact).
pub const DEFAULT_PLANE_WINDOW_S: f64 = 0.04;

impl Default for InverseOptions {
    fn default() -> Self {
        InverseOptions {
            model: Model::paper(),
            filter: FilterChoice::Auto,
            impact_t_s: None,
            gravity_m_s2: None,
            max_frames: DEFAULT_MAX_FRAMES,
            max_gap_s: DEFAULT_MAX_GAP_S,
            max_length_range_m: DEFAULT_MAX_LENGTH_RANGE_M,
            rigid_club: false,
            plane_window_s: DEFAULT_PLANE_WINDOW_S,
            estimator: LocalPolynomial::default(),
            impact_estimator: EstimatorChoice::Auto,
            pendulum: PendulumEstimator::default(),
        }
    }
}
