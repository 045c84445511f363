//! Zero-lag low-pass filtering of the marker paths, and the choice of its cutoff.
//!
//! The field's convention (Winter, *Biomechanics and Motor Control of Human Movement*, §3.4):
//! a 2nd-order Butterworth low-pass run forwards and then backwards, which cancels its phase
//! lag and squares its gain. The "4th-order zero-lag Butterworth" of biomechanics papers is
//! this filter. Two passes move the −3 dB point down, so the single pass is designed at a
//! higher frequency: the classic correction divides the cutoff by
//! `C = (2^{1/2} − 1)^{1/4} = 0.802`; here it is applied to the bilinear transform's warped
//! frequency, `tan(π f_pass / f_s) = tan(π f_c / f_s) / C`, which puts the two-pass −3 dB
//! point at `f_c` exactly for any `f_c` below the Nyquist frequency.
//!
//! The two passes are MATLAB's `filtfilt` as the `butterworth` crate (0.1) implements it —
//! the same coefficients (scipy's `butter`), the same odd reflection of 6 samples at each end,
//! the same initial state matched to the first sample — hand-written here because the crate's
//! general-order loop and its allocations cost 39 % of the whole analysis of one second at
//! 1000 Hz (`benches/recorded.rs` under perf: 36 % in `Filter::forward`, 2.5 % in its
//! padding). A unit test holds the two to 1e-12 on the same data.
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

/// Samples reflected at each end before filtering: `6`, three times the order, as MATLAB's
/// `filtfilt` and the `butterworth` crate's `bidirectional` do.
const PADDING: usize = 6;

/// A 2nd-order Butterworth low-pass run forwards and backwards, whose combined −3 dB point is
/// `cutoff_hz`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ZeroLag {
    /// Numerator `b0, b1, b2`.
    b: [f64; 3],
    /// Denominator `a1, a2` (`a0 = 1`).
    a: [f64; 2],
    /// The state a constant unit input settles to (scipy's `lfilter_zi`).
    zi: [f64; 2],
}

impl ZeroLag {
    /// The filter; `None` unless `0 < cutoff_hz < rate_hz / 2`.
    pub fn new(cutoff_hz: f64, rate_hz: f64) -> Option<ZeroLag> {
        if !(cutoff_hz > 0.0 && cutoff_hz < 0.5 * rate_hz) {
            return None;
        }
        // The bilinear transform of the analog 2nd-order Butterworth, prewarped to the
        // single pass's frequency: k = tan(π f_pass / f_s) = tan(π f_c / f_s) / C.
        let k = (std::f64::consts::PI * cutoff_hz / rate_hz).tan() / two_pass_correction();
        let (k2, r2k) = (k * k, std::f64::consts::SQRT_2 * k);
        let norm = 1.0 / (1.0 + r2k + k2);
        let b0 = k2 * norm;
        let b = [b0, 2.0 * b0, b0];
        let a = [2.0 * (k2 - 1.0) * norm, (1.0 - r2k + k2) * norm];
        let s = [b[1] - b[0] * a[0], b[2] - b[0] * a[1]];
        let zi0 = (s[0] + s[1]) / (1.0 + a[0] + a[1]);
        let zi = [zi0, a[0] * zi0 + zi0 - s[0]];
        b.iter()
            .chain(&a)
            .chain(&zi)
            .all(|v| v.is_finite())
            .then_some(ZeroLag { b, a, zi })
    }

    /// One pass over the points in place (transposed direct form II, the three coordinates in
    /// lockstep so that their recursions overlap), starting from the state a constant input
    /// equal to the first point settles to.
    fn pass(&self, x: &mut [[f64; 3]]) {
        let [b0, b1, b2] = self.b;
        let [a1, a2] = self.a;
        let x0 = x.first().copied().unwrap_or([0.0; 3]);
        let mut z1 = x0.map(|v| self.zi[0] * v);
        let mut z2 = x0.map(|v| self.zi[1] * v);
        for p in x.iter_mut() {
            for c in 0..3 {
                let xi = p[c];
                let y = b0 * xi + z1[c];
                z1[c] = b1 * xi - a1 * y + z2[c];
                z2[c] = b2 * xi - a2 * y;
                p[c] = y;
            }
        }
    }

    /// The filtered path, every coordinate: forwards then backwards over the path reflected
    /// oddly by [`PADDING`] points at each end. Paths of `PADDING` points or fewer are returned
    /// as they are.
    pub fn apply_path(&self, path: &[[f64; 3]]) -> Vec<[f64; 3]> {
        let n = path.len();
        if n <= PADDING {
            return path.to_vec();
        }
        let reflect = |about: &[f64; 3], p: &[f64; 3]| [0, 1, 2].map(|c| 2.0 * about[c] - p[c]);
        let (first, last) = (path[0], path[n - 1]);
        let mut buf = Vec::with_capacity(n + 2 * PADDING);
        buf.extend((0..PADDING).map(|i| reflect(&first, &path[PADDING - i])));
        buf.extend_from_slice(path);
        buf.extend((0..PADDING).map(|i| reflect(&last, &path[n - 2 - i])));
        self.pass(&mut buf);
        buf.reverse();
        self.pass(&mut buf);
        buf.reverse();
        buf.truncate(n + PADDING);
        buf.drain(..PADDING);
        buf
    }

    /// One series filtered, as [`Self::apply_path`] does each coordinate.
    #[cfg(test)]
    pub fn apply(&self, series: &[f64]) -> Vec<f64> {
        let path: Vec<[f64; 3]> = series.iter().map(|&v| [v, 0.0, 0.0]).collect();
        self.apply_path(&path).iter().map(|p| p[0]).collect()
    }
}

/// The RMS noise per coordinate of the paths (their first `dims` coordinates), from their
/// fourth differences, m.
pub(crate) fn noise_rms(paths: &[&[[f64; 3]]], dims: usize) -> f64 {
    let (mut sum, mut count) = (0.0, 0usize);
    for path in paths {
        for w in path.windows(5) {
            let d4 = |c: usize| w[0][c] - 4.0 * w[1][c] + 6.0 * w[2][c] - 4.0 * w[3][c] + w[4][c];
            sum += (0..dims).map(|c| d4(c) * d4(c)).sum::<f64>();
            count += dims;
        }
    }
    if count == 0 {
        return 0.0;
    }
    (sum / (70.0 * count as f64)).sqrt()
}

/// The RMS residual per coordinate of the paths filtered at `cutoff_hz`.
fn residual_rms(paths: &[&[[f64; 3]]], dims: usize, cutoff_hz: f64, rate_hz: f64) -> f64 {
    let Some(filter) = ZeroLag::new(cutoff_hz, rate_hz) else {
        return 0.0;
    };
    let (mut sum, mut count) = (0.0, 0usize);
    for path in paths {
        let smooth = filter.apply_path(path);
        for (a, b) in path.iter().zip(&smooth) {
            for c in 0..dims {
                sum += (a[c] - b[c]) * (a[c] - b[c]);
            }
        }
        count += dims * path.len();
    }
    (sum / count.max(1) as f64).sqrt()
}

/// The automatic cutoff for the paths (each at least 7 points, `dims` coordinates used), Hz,
/// how it was found, and the noise it aimed at.
pub(crate) fn auto_cutoff(
    paths: &[&[[f64; 3]]],
    dims: usize,
    rate_hz: f64,
) -> (f64, CutoffSource, f64) {
    let noise = noise_rms(paths, dims);
    let residual = |f: f64| residual_rms(paths, dims, f, rate_hz);
    let (mut lo, mut hi) = (
        (AUTO_LOWEST_FRACTION * rate_hz).ln(),
        (AUTO_HIGHEST_FRACTION * rate_hz).ln(),
    );
    if residual(hi.exp()) >= noise {
        return (hi.exp(), CutoffSource::HighestCutoff, noise);
    }
    if residual(lo.exp()) <= noise {
        return (lo.exp(), CutoffSource::LowestCutoff, noise);
    }
    for _ in 0..AUTO_STEPS {
        let mid = 0.5 * (lo + hi);
        if residual(mid.exp()) > noise {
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
    fn the_filter_has_the_squared_butterworth_response_and_keeps_a_constant_to_the_ends() {
        // Two passes of |H|² = 1 / (1 + (tan(π f / f_s) / tan(π f_pass / f_s))⁴).
        let (cutoff, rate) = (40.0, 1000.0);
        let pi = std::f64::consts::PI;
        let k = (pi * cutoff / rate).tan() / two_pass_correction();
        for f in [2.0, 20.0, 60.0, 200.0] {
            let expected = 1.0 / (1.0 + ((pi * f / rate).tan() / k).powi(4));
            let g = gain(f, cutoff, rate);
            assert!(
                (g - expected).abs() < 2e-3 * expected.max(0.01),
                "{f} Hz: {g} vs {expected}"
            );
        }
        let still = vec![0.3; 50];
        let out = ZeroLag::new(40.0, 1000.0).unwrap().apply(&still);
        for (a, b) in still.iter().zip(&out) {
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
        let path: Vec<[f64; 3]> = x.iter().map(|&v| [v, 0.0, 0.0]).collect();
        let measured = noise_rms(&[&path], 1);
        assert!((measured / sigma - 1.0).abs() < 0.03, "{measured}");
    }

    #[test]
    fn the_biquad_is_the_butterworth_crates_filtfilt() {
        // The crate's design at the single pass's frequency, the same data, the same answer.
        let (cutoff, rate) = (37.0, 1000.0);
        let pi = std::f64::consts::PI;
        let pass_hz = rate / pi * ((pi * cutoff / rate).tan() / two_pass_correction()).atan();
        let reference =
            butterworth::Filter::new(2, rate, butterworth::Cutoff::LowPass(pass_hz)).unwrap();
        let x: Vec<f64> = (0..300)
            .map(|i| {
                let t = i as f64 / rate;
                (9.0 * t).sin() + 0.3 * (170.0 * t).cos() + 0.05 * ((i * 7919) % 13) as f64
            })
            .collect();
        let ours = ZeroLag::new(cutoff, rate).unwrap().apply(&x);
        let theirs = reference.bidirectional(&x).unwrap();
        for (a, b) in ours.iter().zip(&theirs) {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
    }

    #[test]
    fn a_cutoff_at_or_above_nyquist_has_no_filter() {
        assert!(ZeroLag::new(500.0, 1000.0).is_none());
        assert!(ZeroLag::new(0.0, 1000.0).is_none());
        assert!(ZeroLag::new(499.0, 1000.0).is_some());
    }
}
