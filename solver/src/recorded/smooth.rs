//! Zero-lag low-pass filtering of the marker paths, and the choice of its cutoff.
//!
//! The field's convention (Winter, *Biomechanics and Motor Control of Human Movement*, §3.4):
//! a 2nd-order Butterworth low-pass run forwards and then backwards, which cancels its phase
//! lag and squares its gain. The "4th-order zero-lag Butterworth" of biomechanics papers is
//! this filter. Two passes move the −3 dB point down, so the single pass is designed at a
//! higher frequency: the classic correction divides the cutoff by
//! `C = (2^{1/2} − 1)^{1/4} = 0.802`; here it is applied to the bilinear transform's warped
//! frequency, `tan(π f_pass / f_s) = tan(π f_c / f_s) / C`, which puts the two-pass −3 dB
//! point at `f_c` exactly for any `f_c` below the Nyquist frequency. The filtering itself is
//! the `butterworth` crate's `bidirectional` (MATLAB's `filtfilt`: odd reflection at the
//! ends, initial state matched to the first sample).
//!
//! **Automatic cutoff** ([`super::FilterChoice::Auto`]): Winter's residual analysis. The RMS
//! residual between the raw and the filtered paths falls as the cutoff rises; Winter picks
//! the cutoff at which it comes down to the RMS of the noise, read off as the intercept of the
//! residual's straight high-frequency part. Here the noise is measured directly instead, from
//! the fourth differences of the raw paths (for white noise of RMS `σ`,
//! `E[(Δ⁴x)²] = 70 σ²`, while a smooth path contributes only `h⁴ x''''`), which needs no line
//! fit and no choice of the straight part; the crossing is found by bisection in
//! `log f_c` between [`AUTO_LOWEST_FRACTION`] and [`AUTO_HIGHEST_FRACTION`] of the frame rate,
//! over the grip and head paths within [`AUTO_WINDOW_S`] of impact, where the motion is
//! fastest. Data with no measurable noise (the model's own motion) keep the highest cutoff.

use butterworth::{Cutoff, Filter};

/// The cutoff is chosen from the frames within this time of impact, s: `0.1`.
pub const AUTO_WINDOW_S: f64 = 0.1;
/// Lowest automatic cutoff, as a fraction of the frame rate: `1/200` (5 Hz at 1000 Hz).
pub const AUTO_LOWEST_FRACTION: f64 = 1.0 / 200.0;
/// Highest automatic cutoff, as a fraction of the frame rate: `1/4` (250 Hz at 1000 Hz).
pub const AUTO_HIGHEST_FRACTION: f64 = 0.25;
/// Bisection steps of the automatic cutoff: `10`, to a factor `50^{1/1024}` (0.4 %).
const AUTO_STEPS: usize = 10;

/// How the cutoff was arrived at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CutoffSource {
    /// The caller's [`super::FilterChoice::CutoffHz`].
    Given,
    /// Residual analysis: the cutoff where the residual equals the noise.
    ResidualAnalysis,
    /// Residual analysis found the residual above the noise at every cutoff tried (noise-free
    /// or nearly so): the highest, [`AUTO_HIGHEST_FRACTION`] of the frame rate.
    HighestCutoff,
    /// Residual analysis found the residual below the noise at every cutoff tried (the path
    /// is mostly noise): the lowest, [`AUTO_LOWEST_FRACTION`] of the frame rate.
    LowestCutoff,
    /// [`super::FilterChoice::None`]: no filter.
    Unfiltered,
}

impl CutoffSource {
    /// The API's name: `given`, `residual_analysis`, `highest_cutoff`, `lowest_cutoff`, `none`.
    pub fn as_str(&self) -> &'static str {
        match self {
            CutoffSource::Given => "given",
            CutoffSource::ResidualAnalysis => "residual_analysis",
            CutoffSource::HighestCutoff => "highest_cutoff",
            CutoffSource::LowestCutoff => "lowest_cutoff",
            CutoffSource::Unfiltered => "none",
        }
    }
}

/// The filter that was applied.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilterReport {
    /// The −3 dB frequency of the two-pass filter, Hz; `None` when unfiltered.
    pub cutoff_hz: Option<f64>,
    /// How it was chosen.
    pub chosen_by: CutoffSource,
    /// The RMS marker noise per coordinate measured from the fourth differences near impact,
    /// m (the level the automatic cutoff aims the residual at).
    pub noise_rms_m: f64,
}

/// `C = (2^{1/2} − 1)^{1/4} ≈ 0.802`, the two-pass correction.
fn two_pass_correction() -> f64 {
    (std::f64::consts::SQRT_2 - 1.0).powf(0.25)
}

/// A 2nd-order Butterworth low-pass run forwards and backwards, whose combined −3 dB point is
/// `cutoff_hz`.
#[derive(Debug, Clone)]
pub(crate) struct ZeroLag {
    filter: Filter,
}

impl ZeroLag {
    /// The filter; `None` unless `0 < cutoff_hz < rate_hz / 2`.
    pub fn new(cutoff_hz: f64, rate_hz: f64) -> Option<ZeroLag> {
        if !(cutoff_hz > 0.0 && cutoff_hz < 0.5 * rate_hz) {
            return None;
        }
        let pi = std::f64::consts::PI;
        let warped = (pi * cutoff_hz / rate_hz).tan() / two_pass_correction();
        let pass_hz = rate_hz / pi * warped.atan();
        Filter::new(2, rate_hz, Cutoff::LowPass(pass_hz))
            .ok()
            .map(|filter| ZeroLag { filter })
    }

    /// The filtered series (at least 7 samples; shorter ones are returned as they are).
    pub fn apply(&self, series: &[f64]) -> Vec<f64> {
        self.filter
            .bidirectional(&series.to_vec())
            .unwrap_or_else(|_| series.to_vec())
    }
}

/// The RMS noise per sample of the series, from their fourth differences, m.
pub(crate) fn noise_rms(series: &[&[f64]]) -> f64 {
    let (mut sum, mut count) = (0.0, 0usize);
    for s in series {
        for w in s.windows(5) {
            let d4 = w[0] - 4.0 * w[1] + 6.0 * w[2] - 4.0 * w[3] + w[4];
            sum += d4 * d4;
            count += 1;
        }
    }
    if count == 0 {
        return 0.0;
    }
    (sum / (70.0 * count as f64)).sqrt()
}

/// The RMS residual of the series filtered at `cutoff_hz`.
fn residual_rms(series: &[&[f64]], cutoff_hz: f64, rate_hz: f64) -> f64 {
    let Some(filter) = ZeroLag::new(cutoff_hz, rate_hz) else {
        return 0.0;
    };
    let (mut sum, mut count) = (0.0, 0usize);
    for s in series {
        let smooth = filter.apply(s);
        sum += s
            .iter()
            .zip(&smooth)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>();
        count += s.len();
    }
    (sum / count.max(1) as f64).sqrt()
}

/// The automatic cutoff for the series (each at least 7 samples), Hz, how it was found, and
/// the noise it aimed at.
pub(crate) fn auto_cutoff(series: &[&[f64]], rate_hz: f64) -> (f64, CutoffSource, f64) {
    let noise = noise_rms(series);
    let (mut lo, mut hi) = (
        (AUTO_LOWEST_FRACTION * rate_hz).ln(),
        (AUTO_HIGHEST_FRACTION * rate_hz).ln(),
    );
    if residual_rms(series, hi.exp(), rate_hz) >= noise {
        return (hi.exp(), CutoffSource::HighestCutoff, noise);
    }
    if residual_rms(series, lo.exp(), rate_hz) <= noise {
        return (lo.exp(), CutoffSource::LowestCutoff, noise);
    }
    for _ in 0..AUTO_STEPS {
        let mid = 0.5 * (lo + hi);
        if residual_rms(series, mid.exp(), rate_hz) > noise {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (
        (0.5 * (lo + hi)).exp(),
        CutoffSource::ResidualAnalysis,
        noise,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The amplitude of a long sine after filtering, away from the ends.
    fn gain(freq_hz: f64, cutoff_hz: f64, rate_hz: f64) -> f64 {
        let n = 4000;
        let x: Vec<f64> = (0..n)
            .map(|i| (2.0 * std::f64::consts::PI * freq_hz * i as f64 / rate_hz).sin())
            .collect();
        let y = ZeroLag::new(cutoff_hz, rate_hz).unwrap().apply(&x);
        let mid = &y[n / 4..3 * n / 4];
        let power: f64 = mid.iter().map(|v| v * v).sum::<f64>() / mid.len() as f64;
        (2.0 * power).sqrt()
    }

    #[test]
    fn the_two_pass_filter_is_3_db_down_at_its_cutoff() {
        for (cutoff, rate) in [(20.0, 1000.0), (100.0, 1000.0), (400.0, 1000.0)] {
            let g = gain(cutoff, cutoff, rate);
            assert!((g - 0.5_f64.sqrt()).abs() < 2e-3, "gain {g} at {cutoff} Hz");
        }
        assert!((two_pass_correction() - 0.802).abs() < 5e-4);
    }

    #[test]
    fn the_filter_passes_slow_motion_and_keeps_a_straight_line_to_the_ends() {
        assert!((gain(2.0, 40.0, 1000.0) - 1.0).abs() < 1e-3);
        assert!(gain(200.0, 40.0, 1000.0) < 1e-3);
        let line: Vec<f64> = (0..50).map(|i| 0.3 + 0.01 * i as f64).collect();
        let out = ZeroLag::new(40.0, 1000.0).unwrap().apply(&line);
        for (a, b) in line.iter().zip(&out) {
            assert!((a - b).abs() < 1e-12);
        }
    }

    #[test]
    fn the_noise_of_white_noise_is_measured_by_the_fourth_differences() {
        // A deterministic ±σ sequence with no pattern of period 5 or less: E[(Δ⁴x)²] = 70 σ².
        let sigma = 2e-4;
        let mut state = 12345_u64;
        let x: Vec<f64> = (0..20_000)
            .map(|_| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                if state >> 63 == 1 {
                    sigma
                } else {
                    -sigma
                }
            })
            .collect();
        let measured = noise_rms(&[&x]);
        assert!((measured / sigma - 1.0).abs() < 0.03, "{measured}");
    }

    #[test]
    fn a_cutoff_at_or_above_nyquist_has_no_filter() {
        assert!(ZeroLag::new(500.0, 1000.0).is_none());
        assert!(ZeroLag::new(0.0, 1000.0).is_none());
        assert!(ZeroLag::new(499.0, 1000.0).is_some());
    }
}
