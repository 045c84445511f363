//! The `frames` array of `POST /inverse`'s JSON, written directly: the same bytes as
//! `serde_json::to_vec(&frames)`, without serde's per-key work.
//!
//! Why by hand (style.md: only past 15 % of something users notice): for the benchmark's
//! second of recording at 1000 Hz (1001 frames of 24 fields, 744 KB of JSON), serde_json
//! spent 10.1 million of the request's 18.8 million instructions writing the answer
//! (callgrind, `bench/inverse.sh`'s body), 5.4 million of them escaping the 24,024 keys
//! (`format_escaped_str`, which scans every byte of every key) and dispatching the map
//! entries (`serialize_entry`). Here each record's keys are one constant string each and the
//! numbers go through the formatters serde_json itself uses (`zmij` for `f64`, `itoa` for
//! integers), so the output is byte for byte serde's (a test holds them equal, over the
//! example recording and over arbitrary numbers). The rest of the answer stays serde's.

use nearimpact_solver::recorded::Frame;
use rayon::prelude::*;

/// Room for one frame's record: its keys, commas and braces take 355 bytes, each of its 23
/// numbers at most 24 (`-2.2250738585072014e-308`) and the frame's index 20, and
/// [`Record::text`] touches up to 32 bytes from where it writes: 959 bytes at most.
const RECORD_ROOM: usize = 2048;

/// One frame's record, written on the stack and appended to the output at once.
///
/// Why not straight into the `Vec`: each number then goes in with a `memcpy` of its own
/// length, a call per number; here a number of up to 24 bytes goes in with two fixed-size
/// copies that overlap, which the compiler writes inline. Writing the benchmark's 1001
/// frames took 410 µs against 548 µs (−25 %; formatting the numbers alone, 334 µs).
struct Record {
    bytes: [u8; RECORD_ROOM],
    len: usize,
}

impl Record {
    /// A constant part: a key, with its comma and colon.
    #[inline(always)]
    fn key<const N: usize>(&mut self, key: &[u8; N]) {
        self.bytes[self.len..self.len + N].copy_from_slice(key);
        self.len += N;
    }

    /// Text of at most 32 bytes (a formatted number).
    #[inline(always)]
    fn text(&mut self, s: &[u8]) {
        let n = s.len();
        let to = &mut self.bytes[self.len..self.len + 32];
        if n >= 16 {
            to[..16].copy_from_slice(&s[..16]);
            to[n - 16..n].copy_from_slice(&s[n - 16..]);
        } else if n >= 8 {
            to[..8].copy_from_slice(&s[..8]);
            to[n - 8..n].copy_from_slice(&s[n - 8..]);
        } else if n >= 4 {
            to[..4].copy_from_slice(&s[..4]);
            to[n - 4..n].copy_from_slice(&s[n - 4..]);
        } else {
            to[..n].copy_from_slice(s);
        }
        self.len += n;
    }

    /// `v` as serde_json writes an `f64`: the shortest round-trip form, `null` if not finite.
    #[inline(always)]
    fn number(&mut self, v: f64) {
        if v.is_finite() {
            self.text(zmij::Buffer::new().format_finite(v).as_bytes());
        } else {
            self.key(b"null");
        }
    }

    /// `,"key":v`.
    #[inline(always)]
    fn field<const N: usize>(&mut self, key: &[u8; N], v: f64) {
        self.key(key);
        self.number(v);
    }

    /// `,"key":v` where there is a `v`, nothing where not (serde's `skip_serializing_if`).
    #[inline(always)]
    fn present<const N: usize>(&mut self, key: &[u8; N], v: Option<f64>) {
        if let Some(v) = v {
            self.field(key, v);
        }
    }
}

/// Bytes a frame's record takes, about: for the output's capacity.
pub(crate) const BYTES_PER_FRAME: usize = 760;

/// Frames in a piece of the array written on one thread: about 100 kB.
const FRAMES_PER_PIECE: usize = 128;

/// The JSON array of `frames`, in pieces to be sent one after the other: `opening` and the
/// first [`FRAMES_PER_PIECE`] records, then the next ones, each written on rayon's pool
/// (writing is most of the answer's time), the last closing the array. The pieces are sent as
/// they are, not joined: `memmove` was 6 % of all samples (`perf record -a` during
/// `bench/inverse.sh`), about a third of it joining the 650 kB written on the other core.
pub(crate) fn frame_pieces(opening: &[u8], frames: &[Frame]) -> Vec<Vec<u8>> {
    let first = &frames[..frames.len().min(FRAMES_PER_PIECE)];
    let (head, mut pieces) = rayon::join(
        || {
            let mut head = Vec::with_capacity(opening.len() + 2 + first.len() * BYTES_PER_FRAME);
            head.extend_from_slice(opening);
            head.push(b'[');
            write_records(&mut head, first);
            head
        },
        || {
            frames[first.len()..]
                .par_chunks(FRAMES_PER_PIECE)
                .map(|piece| {
                    // Room for the comma and the closing bracket.
                    let mut bytes = Vec::with_capacity(2 + piece.len() * BYTES_PER_FRAME);
                    bytes.push(b',');
                    write_records(&mut bytes, piece);
                    bytes
                })
                .collect::<Vec<_>>()
        },
    );
    pieces.insert(0, head);
    if let Some(last) = pieces.last_mut() {
        last.push(b']');
    }
    pieces
}

/// Appends the records of `frames`, separated by commas.
fn write_records(out: &mut Vec<u8>, frames: &[Frame]) {
    let mut r = Record {
        bytes: [0; RECORD_ROOM],
        len: 0,
    };
    for (i, f) in frames.iter().enumerate() {
        r.len = 0;
        if i > 0 {
            r.key(b",");
        }
        r.field(b"{\"t_s\":", f.t_s);
        r.key(b",\"frame\":");
        r.text(itoa::Buffer::new().format(f.frame).as_bytes());
        if f.filled {
            r.key(b",\"filled\":true");
        } else {
            r.key(b",\"filled\":false");
        }
        r.field(b",\"hands_x_m\":", f.hands_x_m);
        r.field(b",\"hands_y_m\":", f.hands_y_m);
        r.field(b",\"head_x_m\":", f.head_x_m);
        r.field(b",\"head_y_m\":", f.head_y_m);
        r.field(b",\"cm_x_m\":", f.cm_x_m);
        r.field(b",\"cm_y_m\":", f.cm_y_m);
        r.field(b",\"head_speed_m_s\":", f.head_speed_m_s);
        r.field(
            b",\"radius_of_curvature_m\":",
            f.radius_of_curvature_m.unwrap_or(f64::NAN),
        );
        r.field(b",\"phi_rad\":", f.phi_rad);
        r.field(b",\"phi_dot_rad_s\":", f.phi_dot_rad_s);
        r.field(b",\"phi_ddot_rad_s2\":", f.phi_ddot_rad_s2);
        r.field(b",\"force_x_n\":", f.force_x_n);
        r.field(b",\"force_y_n\":", f.force_y_n);
        r.field(b",\"force_n\":", f.force_n);
        r.field(b",\"moment_of_force_n_m\":", f.moment_of_force_n_m);
        r.field(b",\"k_alpha_n_m\":", f.k_alpha_n_m);
        r.field(b",\"club_torque_n_m\":", f.club_torque_n_m);
        r.present(b",\"theta_rad\":", f.theta_rad);
        r.present(b",\"theta_dot_rad_s\":", f.theta_dot_rad_s);
        r.present(b",\"theta_ddot_rad_s2\":", f.theta_ddot_rad_s2);
        r.present(b",\"alpha_rad\":", f.alpha_rad);
        r.key(b"}");
        out.extend_from_slice(&r.bytes[..r.len]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::routes::inverse::response::FrameRecord;
    use proptest::prelude::*;

    fn written(frames: &[Frame]) -> String {
        String::from_utf8(frame_pieces(b"", frames).concat()).expect("ASCII")
    }

    fn record(values: &[f64; 20], hub: bool, filled: bool, frame: usize) -> Frame {
        let v = |i: usize| values[i];
        Frame {
            t_s: v(0),
            frame,
            filled,
            hands_x_m: v(1),
            hands_y_m: v(2),
            head_x_m: v(3),
            head_y_m: v(4),
            cm_x_m: v(5),
            cm_y_m: v(6),
            head_speed_m_s: v(7),
            radius_of_curvature_m: (v(8) > 0.0).then_some(v(8)),
            phi_rad: v(9),
            phi_dot_rad_s: v(10),
            phi_ddot_rad_s2: v(11),
            force_x_n: v(12),
            force_y_n: v(13),
            force_n: v(14),
            moment_of_force_n_m: v(15),
            k_alpha_n_m: v(16),
            club_torque_n_m: v(17),
            theta_rad: hub.then_some(v(18)),
            theta_dot_rad_s: hub.then_some(v(19)),
            theta_ddot_rad_s2: hub.then_some(-v(19)),
            alpha_rad: hub.then_some(v(18) - v(9)),
        }
    }

    #[test]
    fn the_longest_numbers_fit_a_record() {
        let longest = -2.2250738585072014e-308;
        assert_eq!(zmij::Buffer::new().format_finite(longest).len(), 24);
        let frames = vec![record(&[longest; 20], true, true, usize::MAX); 2];
        let records: Vec<FrameRecord> = frames.iter().map(FrameRecord::from).collect();
        assert_eq!(written(&frames), serde_json::to_string(&records).unwrap());
    }

    #[test]
    fn no_frames_is_an_empty_array() {
        assert_eq!(written(&[]), "[]");
    }

    #[test]
    fn frames_written_in_pieces_are_serdes_bytes() {
        let values: [f64; 20] = std::array::from_fn(|i| (i as f64 + 0.1).sqrt() - 2.0);
        for count in [
            1,
            FRAMES_PER_PIECE,
            FRAMES_PER_PIECE + 1,
            3 * FRAMES_PER_PIECE + 7,
        ] {
            let frames: Vec<Frame> = (0..count)
                .map(|i| record(&values.map(|v| v * i as f64), i % 2 == 0, i % 3 == 0, i))
                .collect();
            let records: Vec<FrameRecord> = frames.iter().map(FrameRecord::from).collect();
            assert_eq!(written(&frames), serde_json::to_string(&records).unwrap());
        }
    }

    proptest! {
        #[test]
        fn the_frames_are_serdes_bytes(
            values in prop::collection::vec(prop::array::uniform20(any::<f64>()), 1..4),
            hub in any::<bool>(),
            filled in any::<bool>(),
            frame in any::<usize>(),
        ) {
            let frames: Vec<Frame> =
                values.iter().map(|v| record(v, hub, filled, frame)).collect();
            let records: Vec<FrameRecord> = frames.iter().map(FrameRecord::from).collect();
            prop_assert_eq!(written(&frames), serde_json::to_string(&records).unwrap());
        }
    }
}
