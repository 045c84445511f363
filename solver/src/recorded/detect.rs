//! Finding the impact frame: ball contact, or else the head's peak speed.
//!
//! **Contact.** The ball takes about a third of the head's speed in half a millisecond, so
//! contact shows as a step down in the head's speed between frames, `|H_{k+1} − H_k| / Δt`,
//! that lasts. A step is a contact when
//! * the mean speed over the [`CONTACT_WINDOW_S`] after it is at least [`CONTACT_DROP`] below
//!   the mean over the same time before it;
//! * it is a step and not a slope: over the window before that, the speed fell by less than
//!   a third as much (a swing slowing down steadily is no contact);
//! * the speed before it is at least half the recording's fastest (so that a club at rest,
//!   whose speed is all noise, never qualifies).
//!
//! * the fall is also at least [`CONTACT_NOISE_Z`] times the noise of a difference of two such
//!   means, read off the speeds themselves (marker noise of 1 mm at 2000 Hz puts a few m/s
//!   of noise on each interval's speed, enough to fake a 10 % step now and then).
//!
//! The speeds are first passed through a running median of five intervals, which keeps a
//! step where it is but removes what one or two bad frames do — a spike in the head's path,
//! a dropout filled badly, a frame whose labels were swapped — each of which shows as two
//! consecutive intervals of wild speed that a mean would turn into a step.
//!
//! Within that step the sharpest fall of the speed from one interval to the next marks the
//! touch (a single sharp fall stands out of the noise better than any threshold), and of the
//! two intervals either side of it, the one touched is the one whose speed lies between the
//! speeds before and after the touch: the ball touched during it, and its mean speed tells
//! where (`Contact::fraction`). The impact frame is the frame that starts it, the last one
//! the ball has not touched, and the values at impact are carried from it to the touch.
//! Everything after it is left out of the analysis.
//!
//! **Peak speed.** Without a contact (a recording through impact of a swing with no ball, or
//! cut before the ball), the impact frame is the one of peak head speed, from the filtered
//! path: at impact the head is at its fastest (model.md §2, `ÿ = 0` along the line).

/// The time over which speeds are averaged either side of a contact, s: `0.002`, at least two
/// frames.
pub const CONTACT_WINDOW_S: f64 = 0.002;
/// The fractional fall of the head's mean speed that marks a contact: `0.10` (a driver's head
/// loses about 30 % to the ball; a swing's own deceleration after impact costs about 1 % in
/// 2 ms).
pub const CONTACT_DROP: f64 = 0.10;
/// How many standard errors of the difference of the two mean speeds a contact's fall must
/// exceed: `6`.
pub const CONTACT_NOISE_Z: f64 = 6.0;
/// Intervals of the running median the speeds pass through before the contact test: `5`.
const MEDIAN_INTERVALS: usize = 5;

/// How the impact was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case")
)]
#[cfg_attr(feature = "utoipa", derive(utoipa::ToSchema))]
pub enum DetectedBy {
    /// Ball contact: the touch, read off the head's speed over the interval after the last
    /// frame before it drops.
    Contact,
    /// The frame of peak head speed (no contact in the recording).
    PeakSpeed,
    /// The caller's `impact_t_s`, at the nearest frame.
    Given,
}

impl DetectedBy {
    /// The API's name: `contact`, `peak_speed`, `given`.
    pub fn as_str(&self) -> &'static str {
        match self {
            DetectedBy::Contact => "contact",
            DetectedBy::PeakSpeed => "peak_speed",
            DetectedBy::Given => "given",
        }
    }
}

/// The speed over each interval between frames, m/s.
pub(crate) fn interval_speeds(t_s: &[f64], head: &[[f64; 3]]) -> Vec<f64> {
    head.windows(2)
        .zip(t_s.windows(2))
        .map(|(p, t)| distance(&p[0], &p[1]) / (t[1] - t[0]))
        .collect()
}

fn distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The averaging window of the contact test, in intervals.
fn window_intervals(dt_s: f64) -> usize {
    ((CONTACT_WINDOW_S / dt_s).ceil() as usize).max(2)
}

/// The running median of five (fewer at the ends) of `speeds`.
fn running_median(speeds: &[f64]) -> Vec<f64> {
    let half = MEDIAN_INTERVALS / 2;
    (0..speeds.len())
        .map(|i| {
            let (a, b) = (i.saturating_sub(half), (i + half + 1).min(speeds.len()));
            // On the stack: an allocation per interval cost more than the sorting.
            let mut w = [0.0; MEDIAN_INTERVALS];
            let w = &mut w[..b - a];
            w.copy_from_slice(&speeds[a..b]);
            w.sort_unstable_by(f64::total_cmp);
            w[w.len() / 2]
        })
        .collect()
}

/// The spread of the second differences of the interval speeds, m/s: their median absolute
/// value over 0.6745 (a normal variable's). Robust to the contact's one step and to the
/// swing's smooth change. With marker errors `ε` independent from frame to frame, an
/// interval's speed errs by `(ε₊ − ε)/Δt` along the path, its second difference by
/// `√20 σ/Δt`, and the difference of the means of `w` intervals on either side of a frame by
/// `√6 σ/(w Δt)`: `√(6/20)/w` of this.
fn second_difference_spread(speeds: &[f64]) -> f64 {
    let mut d: Vec<f64> = speeds
        .windows(3)
        .map(|w| (w[0] - 2.0 * w[1] + w[2]).abs())
        .collect();
    if d.is_empty() {
        return 0.0;
    }
    // The middle value alone: the same number as sorting them all, in linear time.
    let middle = d.len() / 2;
    *d.select_nth_unstable_by(middle, f64::total_cmp).1 / 0.6745
}

/// A ball contact seen in the head's speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Contact {
    /// The impact frame: the last one the ball has not touched.
    pub(crate) frame: usize,
    /// Where in the interval after it the ball touched, as a fraction of the interval, in
    /// `[0, 1]`.
    pub(crate) fraction: f64,
    /// One standard error of `fraction` from the speeds' noise (infinite where the speeds
    /// around the touch cannot tell it).
    pub(crate) fraction_se: f64,
}

/// The contact, if the head's speed shows one.
pub(crate) fn contact_frame(raw: &[f64], dt_s: f64) -> Option<Contact> {
    let speeds = &running_median(raw);
    let noise = second_difference_spread(raw);
    let w = window_intervals(dt_s);
    if speeds.len() < 3 * w + 1 {
        return None;
    }
    // Running sums: mean over [k, k + w) is (sum[k + w] − sum[k]) / w.
    let mut sum = Vec::with_capacity(speeds.len() + 1);
    sum.push(0.0);
    for s in speeds {
        sum.push(sum.last().copied().unwrap_or(0.0) + s);
    }
    let mean = |k: usize| (sum[k + w] - sum[k]) / w as f64;
    let fastest = (0..=speeds.len() - w).map(mean).fold(0.0, f64::max);
    if fastest <= 0.0 {
        return None;
    }
    let k = (2 * w..=speeds.len() - w).find(|&k| {
        let before = mean(k - w);
        let drop = before - mean(k);
        let trend = mean(k - 2 * w) - before;
        before >= 0.5 * fastest
            && drop > CONTACT_DROP * before
            && drop > CONTACT_NOISE_Z * noise * (6.0f64 / 20.0).sqrt() / w as f64
            && trend < drop / 3.0
    })?;
    let sharpest = (k + 1 - w..k + w)
        .max_by(|&a, &b| (speeds[a - 1] - speeds[a]).total_cmp(&(speeds[b - 1] - speeds[b])))
        .unwrap_or(k);
    Some(touched_interval(raw, sharpest, noise))
}

/// The interval the ball touched in, and where in it, from the sharpest fall of the speed,
/// from interval `s − 1` to `s`, on the speeds as measured (`raw`: the running median would
/// bend the swing's own trend next to the step).
///
/// In frame units about the start of interval `i`, the speed before the touch runs on the
/// line through the two intervals before `i` (their means sit at their middles, `−½` and
/// `−1½`), `v₋(τ) = p + q τ`, and after it on the line through the two after `i`, `v₊(τ) =
/// u + z τ`. A touch at `f` of interval `i` makes its mean `∫₀^f v₋ + ∫_f^1 v₊`, a quadratic
/// in `f`, solved for it. The sharpest fall is into the interval touched when the touch is in
/// its first half, and out of it (into the next) in the second half: so interval `s − 1` is
/// the one touched where it lies further below the speed before it (`p − v`, at its start)
/// than interval `s` lies above the speed after it (`v − (u + z)`, at its end). Its first
/// frame is then the last the ball has not touched.
fn touched_interval(raw: &[f64], s: usize, noise: f64) -> Contact {
    let last = raw.len() - 1;
    // The lines before and after interval `i` (a constant where one interval is left).
    let before = |i: usize| -> Option<(f64, f64)> {
        match i {
            0 => None,
            1 => Some((raw[0], 0.0)),
            _ => {
                let q = raw[i - 1] - raw[i - 2];
                Some((raw[i - 1] + 0.5 * q, q))
            }
        }
    };
    let after = |i: usize| -> Option<(f64, f64)> {
        if i >= last {
            None
        } else if i + 1 == last {
            Some((raw[last], 0.0))
        } else {
            let z = raw[i + 2] - raw[i + 1];
            Some((raw[i + 1] - 1.5 * z, z))
        }
    };
    let interval = match (before(s - 1), after(s)) {
        (Some((p, _)), Some((u, z))) if p - raw[s - 1] > raw[s] - (u + z) => s - 1,
        _ => s,
    };
    let (fraction, fraction_se) = match (before(interval), after(interval)) {
        (Some((p, q)), Some((u, z))) if p > u => {
            // (q − z)/2 f² + (p − u) f + (u + z/2 − v) = 0, its root near the straight line's.
            let (qa, qb, qc) = (0.5 * (q - z), p - u, u + 0.5 * z - raw[interval]);
            let linear = -qc / qb;
            let disc = qb * qb - 4.0 * qa * qc;
            let f = if qa.abs() > 1e-12 * qb.abs() && disc >= 0.0 {
                2.0 * -qc / (qb + disc.sqrt())
            } else {
                linear
            };
            let f = if f.is_finite() {
                f.clamp(0.0, 1.0)
            } else {
                0.5
            };
            // One interval's speed errs by √2 σ/Δt, `noise`/√10 (see
            // `second_difference_spread`); each line's end by √2.5 of that.
            let sd = noise / 10f64.sqrt();
            let spread = sd / qb * (1.0 + 2.5 * (f * f + (1.0 - f).powi(2))).sqrt();
            (f, spread)
        }
        _ => (0.5, f64::INFINITY),
    };
    Contact {
        frame: interval,
        fraction,
        fraction_se,
    }
}

/// The frame (of those given) where the speed peaks.
pub(crate) fn peak_frame(speeds: &[f64]) -> usize {
    speeds
        .iter()
        .enumerate()
        .fold((0, f64::NEG_INFINITY), |(bi, bv), (i, &v)| {
            if v > bv {
                (i, v)
            } else {
                (bi, bv)
            }
        })
        .0
}

/// The frame nearest `t` (the times are increasing).
pub(crate) fn nearest_frame(t_s: &[f64], t: f64) -> usize {
    let i = t_s.partition_point(|&ti| ti < t);
    if i == 0 {
        0
    } else if i == t_s.len() || t - t_s[i - 1] <= t_s[i] - t {
        i - 1
    } else {
        i
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lasting_drop_is_a_contact_at_the_frame_before_it() {
        // 40 m/s for 30 intervals, then 28 m/s: the slow interval is 30, starting at frame 30.
        let speeds: Vec<f64> = (0..60).map(|k| if k < 30 { 40.0 } else { 28.0 }).collect();
        let frame = |s: &[f64], dt: f64| contact_frame(s, dt).map(|c| c.frame);
        assert_eq!(frame(&speeds, 0.001), Some(30));
        assert_eq!(frame(&speeds, 0.0002), Some(30));
    }

    #[test]
    fn the_touch_is_placed_in_the_interval_it_falls_in_either_half() {
        // 40 m/s, then 28 m/s; the ball touches at a fraction f of interval 30, whose mean
        // speed is f 40 + (1 − f) 28: frame 30 is the last untouched whichever half f is in.
        for f in [0.05, 0.3, 0.5, 0.7, 0.95] {
            let speeds: Vec<f64> = (0..60)
                .map(|k| match k {
                    ..30 => 40.0,
                    30 => f * 40.0 + (1.0 - f) * 28.0,
                    _ => 28.0,
                })
                .collect();
            let c = contact_frame(&speeds, 0.001).unwrap();
            assert_eq!(c.frame, 30, "f = {f}");
            assert!((c.fraction - f).abs() < 1e-12, "f = {f}: {c:?}");
        }
    }

    #[test]
    fn a_slow_decline_or_a_club_at_rest_is_no_contact() {
        let decline: Vec<f64> = (0..200).map(|k| 45.0 - 0.05 * k as f64).collect();
        assert_eq!(contact_frame(&decline, 0.001), None);
        // At rest then swinging: jumps between tiny speeds are not contacts.
        let mut speeds = vec![0.01, 0.002, 0.03, 0.0, 0.02, 0.001, 0.01, 0.0];
        speeds.extend((0..40).map(|k| k as f64));
        assert_eq!(contact_frame(&speeds, 0.001), None);
    }

    #[test]
    fn spikes_swaps_and_noise_are_no_contact_and_do_not_hide_one() {
        // A swing speeding up from 40 m/s with 1 mm of marker noise along the path at 2000 Hz
        // (uniform, from a linear congruential sequence), a frame thrown 2 cm off (two
        // intervals 40 m/s too fast and too slow), and two frames with grip and head swapped
        // (a metre each way).
        let mut state: u64 = 7;
        let error: Vec<f64> = (0..401)
            .map(|_| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                1.7e-3 * ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 2.0
            })
            .collect();
        let mut speeds: Vec<f64> = (0..400)
            .map(|k| 40.0 + 0.01 * k as f64 + (error[k + 1] - error[k]) / 0.0005)
            .collect();
        speeds[100] += 40.0;
        speeds[101] -= 39.0;
        for k in [250, 252] {
            speeds[k] += 2000.0;
        }
        speeds[251] += 5.0;
        assert_eq!(contact_frame(&speeds, 0.0005), None);
        // The same with a contact at interval 300: found where it is.
        for s in &mut speeds[300..] {
            *s *= 0.7;
        }
        assert_eq!(contact_frame(&speeds, 0.0005).map(|c| c.frame), Some(300));
    }

    #[test]
    fn the_nearest_frame_rounds_to_the_closer_time() {
        let t = [0.0, 0.001, 0.002, 0.003];
        assert_eq!(nearest_frame(&t, 0.0014), 1);
        assert_eq!(nearest_frame(&t, 0.0016), 2);
        assert_eq!(nearest_frame(&t, -1.0), 0);
        assert_eq!(nearest_frame(&t, 1.0), 3);
        assert_eq!(peak_frame(&[1.0, 3.0, 2.0]), 1);
    }
}
