//! C3D files (the motion-capture standard, <https://www.c3d.org>) into a [`Recording`].
//!
//! The request names the labels of each role (`{"hands": ["LGRIP", "RGRIP"], "head":
//! ["HEAD"], "hub": ["STRN"]}`); each point of a role is the mean of its labels' points in that
//! frame. A frame where any of a role's labels is missing has that role's point missing: the
//! mean of the labels present would be a different point (the one grip marker left of a pair
//! is a grip's width away from the grip's middle), so it is never taken. Labels are compared
//! after trailing padding (spaces, NULs) is removed, exactly first and then, if that finds
//! nothing, without regard to ASCII case.
//!
//! Units come from `POINT:UNITS` (`mm`, `cm`, `m`, `in`, `ft`; a file without one needs the
//! request's `units`), the rate from `POINT:RATE` (the header's copy when the parameter is
//! absent), and frame `i` is at `t = i / rate` from the file's first frame. A point whose
//! fourth word is negative is missing, as the specification says: the word is an `int16` in
//! integer files and a float in floating-point files (the sign of `POINT:SCALE` says which),
//! its low byte the residual and its high byte the camera mask.
//!
//! ## How `c3dio` is used, and around what
//!
//! The `c3dio` crate (0.8) decodes the points: the header, the three processor formats
//! (Intel, DEC, MIPS: the byte at offset 3 of the parameter section, 84/85/86), integer points
//! scaled by `POINT:SCALE` and floating-point ones, and the frame count. It is handed a copy
//! of the file reduced to what it reads correctly, and the few things it gets wrong are read
//! here, from the bytes, at the places the header and the parameter section give:
//!
//! * **residuals** — it casts the residual's low byte to `i8`, so in floating-point files a
//!   valid point with a residual above 127 × scale reads as invalid (and in integer files a
//!   negative word whose low byte is below 128 reads as valid). The fourth word's sign is read
//!   here instead.
//! * **events** — it takes event times from the header, not `EVENT:TIMES` (a 2 × n array of
//!   minutes and seconds), keeps `len % 2` of them, and indexes past the header when
//!   `EVENT:USED` exceeds 18. The `EVENT` group is read here (`time = 60·minutes + seconds`),
//!   or the header's events when the file has no `EVENT:TIMES`.
//! * **files it refuses** — a floating-point `ANALOG:OFFSET` (the specification says integer;
//!   real systems write floats), any other inconsistency of the analog part, a file without
//!   `POINT:UNITS`, a `POINT:RATE` not bit-equal to the header's rate. The recording needs no
//!   analog data, so the copy has none; `POINT:USED` is hidden from it, so that it reads no
//!   labels, units, rate or scale, which are read here (with `POINT:LABELS2`, `LABELS3`, …,
//!   which it ignores, for files of more than 255 points).
//! * **files that stop it** — it indexes past the end of a malformed parameter section and
//!   overflows 16-bit arithmetic on some headers. The parameter section is walked here first,
//!   with every read bounds-checked the way `c3dio` will make it, and the copy's header is
//!   made consistent; a panic inside the crate is still caught and reported as a malformed
//!   file, as a last guard.
//!
//! The copy holds only the chosen points' columns: for a file of many markers it is a small
//! fraction of the file, which keeps the work and the memory proportional to what is asked.
//!
//! ```
//! use nearimpact::recording::c3d::{read_c3d, C3dOptions, Markers};
//! let bytes = std::fs::read("examples/recordings/swing.c3d")?;
//! let markers = Markers {
//!     hands: vec!["LGRIP".into(), "RGRIP".into()],
//!     head: vec!["HEAD".into()],
//!     hub: Some(vec!["STRN".into()]),
//! };
//! let rec = read_c3d(&bytes, &C3dOptions::new(markers))?;
//! assert_eq!(rec.frame_rate_hz, Some(1000.0));
//! assert_eq!(rec.t_s[1], 0.001);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::ops::Range;
use std::panic::{catch_unwind, AssertUnwindSafe};

use super::{
    Dimensions, Event, Hub, LengthUnit, Point, Recording, RecordingError, UnitsSource,
    DEFAULT_MAX_FRAMES, MAX_LISTED_LABELS,
};

/// The labels of each role.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Markers {
    /// The grip's labels (e.g. `["LGRIP", "RGRIP"]`: the grip is their mean).
    pub hands: Vec<String>,
    /// The club head's labels.
    pub head: Vec<String>,
    /// The hub's labels (e.g. `["STRN"]`), if the recording is to have a hub.
    pub hub: Option<Vec<String>>,
}

/// How to read a C3D file.
#[derive(Debug, Clone, PartialEq)]
pub struct C3dOptions {
    /// The labels of each role.
    pub markers: Markers,
    /// The unit of the file's coordinates, for a file without `POINT:UNITS` (default: `None`,
    /// the file's own). Given for a file that has one, it must agree with it.
    pub units: Option<LengthUnit>,
    /// Most frames accepted (default: [`DEFAULT_MAX_FRAMES`]).
    pub max_frames: usize,
}

impl C3dOptions {
    /// `markers` with the defaults: the file's units, [`DEFAULT_MAX_FRAMES`].
    pub fn new(markers: Markers) -> Self {
        C3dOptions {
            markers,
            units: None,
            max_frames: DEFAULT_MAX_FRAMES,
        }
    }
}

/// Reads the recording that `options.markers` picks out of a C3D file.
///
/// # Errors
/// Those of [`C3dFile::open`], [`C3dFile::unit`] and [`C3dFile::recording`].
///
/// # Example
/// See the [module documentation](self).
pub fn read_c3d(bytes: &[u8], options: &C3dOptions) -> Result<Recording, RecordingError> {
    C3dFile::open(bytes, options.max_frames)?.recording(&options.markers, options.units)
}

/// The byte order and float format of a file: the parameter section's fourth byte.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Processor {
    /// 84: little-endian, IEEE floats (PCs).
    Intel,
    /// 85: little-endian integers, VAX (DEC) F-floats.
    Dec,
    /// 86: big-endian, IEEE floats (SGI/MIPS).
    Mips,
}

impl Processor {
    fn from_byte(byte: u8) -> Option<Processor> {
        match byte {
            84 => Some(Processor::Intel),
            85 => Some(Processor::Dec),
            86 => Some(Processor::Mips),
            _ => None,
        }
    }

    fn u16(self, b: [u8; 2]) -> u16 {
        match self {
            Processor::Mips => u16::from_be_bytes(b),
            Processor::Intel | Processor::Dec => u16::from_le_bytes(b),
        }
    }

    fn i16(self, b: [u8; 2]) -> i16 {
        self.u16(b) as i16
    }

    fn f32(self, b: [u8; 4]) -> f32 {
        match self {
            Processor::Intel => f32::from_le_bytes(b),
            Processor::Mips => f32::from_be_bytes(b),
            Processor::Dec => dec_f32(b),
        }
    }

    fn u16_bytes(self, value: u16) -> [u8; 2] {
        match self {
            Processor::Mips => value.to_be_bytes(),
            Processor::Intel | Processor::Dec => value.to_le_bytes(),
        }
    }
}

/// A VAX F-float: the two 16-bit words in the other order from IEEE's little-endian layout,
/// value `(−1)^s · 0.1f · 2^(e − 128)`, that is `(1 + f) · 2^(e − 129)`; exponent 0 is zero.
fn dec_f32(b: [u8; 4]) -> f32 {
    let bits = u32::from_le_bytes([b[2], b[3], b[0], b[1]]);
    let exponent = ((bits >> 23) & 0xff) as i32;
    if exponent == 0 {
        return 0.0;
    }
    let fraction = f64::from(bits & 0x7f_ffff) / f64::from(1u32 << 23);
    let magnitude = (1.0 + fraction) * 2f64.powi(exponent - 129);
    let signed = if bits >> 31 == 1 {
        -magnitude
    } else {
        magnitude
    };
    signed as f32
}

/// How the file stores its points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Storage {
    /// 16-bit integers times `scale` (a positive `POINT:SCALE`), in the file's units.
    Integer {
        /// `POINT:SCALE`.
        scale: f64,
    },
    /// 32-bit floats (a negative `POINT:SCALE`, whose magnitude scales the residuals only).
    Float {
        /// `|POINT:SCALE|`.
        scale: f64,
    },
}

/// What a C3D file holds, read from its header and parameter section.
#[derive(Debug, Clone, PartialEq)]
pub struct C3dInfo {
    /// The processor format.
    pub processor: Processor,
    /// Integer or floating-point points.
    pub storage: Storage,
    /// Points stored in each frame (the header's count).
    pub points_per_frame: usize,
    /// Frames in the file (`POINT:FRAMES`, or `POINT:LONG_FRAMES` when larger).
    pub frames: usize,
    /// Frames per second (`POINT:RATE`, or the header's rate without it).
    pub rate_hz: f64,
    /// `POINT:UNITS` as written, padding removed; `None` when the file has none.
    pub units: Option<String>,
    /// Every label of `POINT:LABELS`, `LABELS2`, …, padding removed; the first
    /// `points_per_frame` of them name the stored points.
    pub labels: Vec<String>,
    /// The events, on the recording's clock.
    pub events: Vec<Event>,
    /// The file's first frame number in its trial (1 for an uncut trial).
    pub first_frame: u32,
    /// Analog samples stored with each frame (all channels), which the recording skips.
    pub analog_samples_per_frame: usize,
}

/// One parameter record of the parameter section.
#[derive(Debug, Clone)]
struct Param {
    /// Its group's name, upper case (the group id as digits when the group has no record).
    group: String,
    /// Its name, upper case.
    name: String,
    /// The record's first byte, from the file's start.
    at: usize,
    /// Its group's id.
    id: i8,
    /// Its data type: −1 char, 1 byte, 2 int16, 4 float.
    kind: i8,
    /// Its dimensions as written.
    dims: Vec<u8>,
    /// Its data, from the file's start (the product of the dimensions, 0 if one is 0).
    data: Range<usize>,
}

/// One group record of the parameter section.
#[derive(Debug, Clone)]
struct Group {
    /// Its name's bytes, from the file's start.
    name: Range<usize>,
    /// Its id (positive).
    id: i8,
}

/// The groups whose parameters `c3dio` is not shown: it would refuse or misread them, and the
/// recording needs nothing it would make of them.
const HIDDEN_GROUPS: [&str; 7] = [
    "ANALOG",
    "EVENT",
    "EVENT_CONTEXT",
    "FORCE_PLATFORM",
    "MANUFACTURER",
    "SEG",
    "TRIAL",
];

/// Most bytes of one frame's points that `c3dio` indexes without overflowing its 16-bit
/// arithmetic: 65,535 (4,095 floating-point points).
const MAX_COPY_POINT_BYTES: usize = u16::MAX as usize;

/// A C3D file whose header and parameter section have been read and checked.
///
/// # Example
/// ```
/// use nearimpact::recording::c3d::C3dFile;
/// use nearimpact::recording::LengthUnit;
/// let bytes = std::fs::read("examples/recordings/swing.c3d")?;
/// let file = C3dFile::open(&bytes, 200_000)?;
/// assert_eq!(file.info().labels, ["LGRIP", "RGRIP", "HEAD", "STRN"]);
/// let head = file.column("HEAD").unwrap();
/// let points = file.points_m(&[head], LengthUnit::Millimetre)?;
/// assert_eq!(points[0].len(), file.info().frames);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct C3dFile<'a> {
    bytes: &'a [u8],
    info: C3dInfo,
    params: Vec<Param>,
    groups: Vec<Group>,
    /// The parameter section, from the file's start.
    param_section: Range<usize>,
    /// Bytes per point: 8 (integer) or 16 (float).
    point_bytes: usize,
    /// Bytes per frame, points and analog samples.
    stride: usize,
    /// `|POINT:SCALE| / |header scale|` for integer files whose two disagree (else 1): `c3dio`
    /// scales by the header's.
    rescale: f64,
    /// A positive group id that no group or parameter uses: the parameters `c3dio` is not to
    /// see are moved to it in the copy, where they belong to no group it looks at.
    hiding_id: i8,
}

impl<'a> C3dFile<'a> {
    /// Reads and checks the header and the parameter section of `bytes`.
    ///
    /// # Errors
    /// * [`RecordingError::Truncated`] when the file ends before its header (512 bytes), its
    ///   parameter section or its last frame.
    /// * [`RecordingError::NotC3d`] when the header's second byte is not the C3D key 80, or
    ///   the processor byte is not 84, 85 or 86.
    /// * [`RecordingError::Malformed`] for a broken parameter section (a record running past
    ///   it, an unknown data type), inconsistent header fields, a scale whose sign disagrees
    ///   with the header's, or no `POINT:FRAMES`.
    /// * [`RecordingError::NoPoints`], [`RecordingError::NoFrames`].
    /// * [`RecordingError::BadRate`] for a rate that is not a positive number.
    /// * [`RecordingError::TooManyFrames`] for more than `max_frames` frames.
    pub fn open(bytes: &'a [u8], max_frames: usize) -> Result<Self, RecordingError> {
        let len = bytes.len();
        if len < 512 {
            return Err(truncated("the header", 512, len));
        }
        if bytes[1] != 0x50 {
            return Err(RecordingError::NotC3d(format!(
                "its second byte is {}, where every C3D file has 80 (0x50)",
                bytes[1]
            )));
        }
        let param_block = usize::from(bytes[0]);
        if param_block < 2 {
            return Err(malformed(format!(
                "the header puts the parameter section at block {param_block}, but block 1 is \
                 the header itself"
            )));
        }
        let param_start = 512 * (param_block - 1);
        if len < param_start + 4 {
            return Err(truncated("the parameter section", param_start + 4, len));
        }
        let processor_byte = bytes[param_start + 3];
        let processor = Processor::from_byte(processor_byte).ok_or_else(|| {
            RecordingError::NotC3d(format!(
                "its processor byte (offset 3 of the parameter section) is {processor_byte}, \
                 where C3D has 84 (Intel), 85 (DEC) or 86 (MIPS)"
            ))
        })?;
        let word = |n: usize| processor.u16([bytes[2 * n - 2], bytes[2 * n - 1]]);
        let float = |n: usize| {
            let at = 2 * n - 2;
            processor.f32([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]])
        };
        let points = usize::from(word(2));
        let analog = usize::from(word(3));
        let header_first = word(4);
        let header_scale = float(7);
        let data_block = usize::from(word(9));
        let header_rate = float(11);
        if data_block <= param_block {
            return Err(malformed(format!(
                "the header puts the data at block {data_block}, not after the parameter \
                 section (block {param_block})"
            )));
        }
        let data_start = 512 * (data_block - 1);
        if len < data_start {
            return Err(truncated("the parameter section", data_start, len));
        }
        if !header_scale.is_finite() {
            return Err(malformed(format!(
                "the header's scale is {header_scale}, not a finite number"
            )));
        }
        let (groups, params) = walk_parameters(bytes, processor, param_start..data_start)?;
        let hiding_id = hiding_id(bytes, &groups)?;

        let mut file = C3dFile {
            bytes,
            info: C3dInfo {
                processor,
                storage: Storage::Float { scale: 0.0 },
                points_per_frame: points,
                frames: 0,
                rate_hz: 0.0,
                units: None,
                labels: Vec::new(),
                events: Vec::new(),
                first_frame: u32::from(header_first),
                analog_samples_per_frame: analog,
            },
            params,
            groups,
            param_section: param_start..data_start,
            point_bytes: 0,
            stride: 0,
            rescale: 1.0,
            hiding_id,
        };
        if points == 0 {
            return Err(RecordingError::NoPoints);
        }

        // Integer or float: the header's scale decides the layout (as for `c3dio`);
        // `POINT:SCALE`, the specification's authority, must agree in sign.
        let float_points = header_scale <= 0.0;
        let param_scale = file.float_value("POINT", "SCALE");
        if let Some(scale) = param_scale {
            if scale != 0.0 && header_scale != 0.0 && (scale < 0.0) != float_points {
                return Err(malformed(format!(
                    "the header's scale ({header_scale}) and POINT:SCALE ({scale}) disagree on \
                     whether the points are integers or floats"
                )));
            }
        }
        let scale = f64::from(param_scale.unwrap_or(header_scale)).abs();
        if float_points {
            file.info.storage = Storage::Float { scale };
            file.point_bytes = 16;
        } else {
            if !(scale.is_finite() && scale > 0.0) {
                return Err(malformed(format!(
                    "POINT:SCALE is {scale}: integer points need a positive finite scale"
                )));
            }
            file.info.storage = Storage::Integer { scale };
            file.point_bytes = 8;
            file.rescale = scale / f64::from(header_scale).abs();
        }
        let sample_bytes = if float_points { 4 } else { 2 };
        file.stride = points * file.point_bytes + analog * sample_bytes;

        let (rate, rate_source) = match file.float_value("POINT", "RATE") {
            Some(rate) => (rate, "POINT:RATE"),
            None => (header_rate, "the header's frame rate"),
        };
        let rate = f64::from(rate);
        if !(rate.is_finite() && rate > 0.0) {
            return Err(RecordingError::BadRate {
                field: "file",
                source_name: rate_source,
                rate,
            });
        }
        file.info.rate_hz = rate;

        file.info.frames = file.frame_count()?;
        let available = (len - data_start) / file.stride;
        if file.info.frames > available {
            let needed = file.info.frames.saturating_mul(file.stride);
            return Err(truncated(
                &format!(
                    "frame {} of the {} it declares",
                    available + 1,
                    file.info.frames
                ),
                data_start.saturating_add(needed),
                len,
            ));
        }
        if file.info.frames > max_frames {
            return Err(RecordingError::TooManyFrames {
                frames: file.info.frames,
                max: max_frames,
            });
        }

        file.info.units = file
            .strings("POINT", "UNITS")
            .and_then(|units| units.into_iter().next())
            .filter(|units| !units.is_empty());
        file.info.labels = file.labels();
        if let Some(first) = file.int_pair("TRIAL", "ACTUAL_START_FIELD") {
            file.info.first_frame = first;
        }
        file.info.events = file.events(header_events(bytes, processor));
        Ok(file)
    }

    /// What the file holds.
    pub fn info(&self) -> &C3dInfo {
        &self.info
    }

    /// The column (0-based, among the stored points) that `label` names: the first label
    /// equal to it once trailing padding is removed from both, or failing that the one equal
    /// to it without regard to ASCII case. `None` if no label matches; a label beyond the
    /// stored points gives its position all the same (which [`C3dFile::points_m`] refuses).
    pub fn column(&self, label: &str) -> Option<usize> {
        let wanted = trim_padding(label);
        let labels = &self.info.labels;
        labels.iter().position(|l| l == wanted).or_else(|| {
            let mut matches = labels
                .iter()
                .enumerate()
                .filter(|(_, l)| l.eq_ignore_ascii_case(wanted));
            match (matches.next(), matches.next()) {
                (Some((i, _)), None) => Some(i),
                _ => None,
            }
        })
    }

    /// The unit of the file's coordinates: its `POINT:UNITS`, or `given` for a file without
    /// one (or with one that is not a unit of length).
    ///
    /// # Errors
    /// * [`RecordingError::MissingUnits`] when the file has no `POINT:UNITS` and `given` is
    ///   `None`.
    /// * [`RecordingError::UnknownUnits`] when `POINT:UNITS` is not a unit of length and
    ///   `given` is `None`.
    /// * [`RecordingError::ConflictingUnits`] when `given` differs from `POINT:UNITS`.
    pub fn unit(
        &self,
        given: Option<LengthUnit>,
    ) -> Result<(LengthUnit, UnitsSource), RecordingError> {
        let written = match &self.info.units {
            None => {
                return given
                    .map(|g| (g, UnitsSource::Given(g)))
                    .ok_or(RecordingError::MissingUnits)
            }
            Some(written) => written,
        };
        match (LengthUnit::parse(written), given) {
            (Some(file), None) => Ok((file, UnitsSource::PointUnits(file))),
            (Some(file), Some(g)) if g == file => Ok((file, UnitsSource::PointUnits(file))),
            (Some(file), Some(g)) => Err(RecordingError::ConflictingUnits {
                given: g.symbol(),
                file: file.symbol(),
            }),
            (None, Some(g)) => Ok((g, UnitsSource::Given(g))),
            (None, None) => Err(RecordingError::UnknownUnits {
                source_name: "POINT:UNITS",
                written: written.clone(),
                hint: ": give `units` to say what the file's numbers are",
            }),
        }
    }

    /// The points of `columns` (0-based, among the stored points), in metres from `unit`:
    /// one vector per column, one entry per frame, `None` where the point is invalid (its
    /// fourth word negative).
    ///
    /// # Errors
    /// * [`RecordingError::Malformed`] when a column is not a stored point, when `c3dio`
    ///   refuses the points or stops on them, or reads another number of frames than the file
    ///   declares.
    /// * [`RecordingError::NonFiniteCoordinate`] for a valid point that is not a finite number.
    pub fn points_m(
        &self,
        columns: &[usize],
        unit: LengthUnit,
    ) -> Result<Vec<Vec<Option<Point>>>, RecordingError> {
        let mut unique: Vec<usize> = columns.to_vec();
        unique.sort_unstable();
        unique.dedup();
        if let Some(&bad) = unique.iter().find(|&&c| c >= self.info.points_per_frame) {
            return Err(malformed(format!(
                "point {bad} (0-based) was asked for, but the file stores {} points per frame",
                self.info.points_per_frame
            )));
        }
        if unique.is_empty() {
            return Ok(Vec::new());
        }
        if unique.len() * self.point_bytes > MAX_COPY_POINT_BYTES {
            return Err(malformed(format!(
                "{} points were asked for at once; at most {} can be",
                unique.len(),
                MAX_COPY_POINT_BYTES / self.point_bytes
            )));
        }
        let copy = self.copy_for_c3dio(&unique);
        let parsed = catch_unwind(AssertUnwindSafe(|| {
            c3dio::C3d::from_bytes(&copy).map_err(|e| format!("{e:?}"))
        }))
        .map_err(|_| malformed("its structure stopped the C3D reader".to_string()))?
        .map_err(|e| malformed(format!("the C3D reader refused it ({e})")))?;
        let grid = &parsed.points.points;
        if grid.rows() != self.info.frames || grid.cols() != unique.len() {
            return Err(malformed(format!(
                "it declares {} frames of {} points; the C3D reader found {} of {}",
                self.info.frames,
                unique.len(),
                grid.rows(),
                grid.cols()
            )));
        }
        let metres = unit.metres()
            * match self.info.storage {
                Storage::Integer { .. } => self.rescale,
                Storage::Float { .. } => 1.0,
            };
        let data = copy_data_start(self.param_section.len());
        let stride = unique.len() * self.point_bytes;
        let mut by_unique = Vec::with_capacity(unique.len());
        for (j, &column) in unique.iter().enumerate() {
            let mut points = Vec::with_capacity(self.info.frames);
            for frame in 0..self.info.frames {
                let at = data + frame * stride + j * self.point_bytes;
                if !self.fourth_word_valid(&copy[at..at + self.point_bytes]) {
                    points.push(None);
                    continue;
                }
                let p = grid.get(frame, j).map(|m| m.point).unwrap_or([f32::NAN; 3]);
                let p = p.map(|c| f64::from(c) * metres);
                if !p.iter().all(|c| c.is_finite()) {
                    return Err(RecordingError::NonFiniteCoordinate {
                        frame,
                        label: self.label_of(column),
                    });
                }
                points.push(Some(p));
            }
            by_unique.push(points);
        }
        Ok(columns
            .iter()
            .map(|c| {
                let j = unique.binary_search(c).unwrap_or(0);
                by_unique[j].clone()
            })
            .collect())
    }

    /// The recording `markers` picks out, in metres.
    ///
    /// # Errors
    /// * [`RecordingError::NoLabels`] for a role given no label; [`RecordingError::UnknownLabel`]
    ///   for a label not in the file (listing the file's labels);
    ///   [`RecordingError::LabelWithoutPoint`] for a label beyond the stored points.
    /// * Those of [`C3dFile::unit`] and [`C3dFile::points_m`].
    pub fn recording(
        &self,
        markers: &Markers,
        units: Option<LengthUnit>,
    ) -> Result<Recording, RecordingError> {
        let hands = self.role_columns("markers.hands", &markers.hands)?;
        let head = self.role_columns("markers.head", &markers.head)?;
        let hub = match &markers.hub {
            Some(labels) => Some(self.role_columns("markers.hub", labels)?),
            None => None,
        };
        let (unit, units_source) = self.unit(units)?;
        let mut columns: Vec<usize> = hands.iter().chain(&head).copied().collect();
        columns.extend(hub.iter().flatten());
        let points = self.points_m(&columns, unit)?;
        let (hands_points, rest) = points.split_at(hands.len());
        let (head_points, hub_points) = rest.split_at(head.len());
        let rate = self.info.rate_hz;
        Ok(Recording {
            t_s: (0..self.info.frames).map(|i| i as f64 / rate).collect(),
            frame_rate_hz: Some(rate),
            dimensions: Dimensions::Three,
            hands_m: mean_of(hands_points, self.info.frames),
            head_m: mean_of(head_points, self.info.frames),
            hub_m: hub.map(|_| Hub::PerFrame(mean_of(hub_points, self.info.frames))),
            labels: self.info.labels.clone(),
            events: self.info.events.clone(),
            units_source,
        })
    }

    /// The columns of one role's labels.
    fn role_columns(&self, field: &str, labels: &[String]) -> Result<Vec<usize>, RecordingError> {
        if labels.is_empty() {
            return Err(RecordingError::NoLabels {
                field: field.to_string(),
            });
        }
        labels
            .iter()
            .enumerate()
            .map(|(i, label)| {
                let field = format!("{field}[{i}]");
                let column = self
                    .column(label)
                    .ok_or_else(|| RecordingError::UnknownLabel {
                        field: field.clone(),
                        label: label.clone(),
                        available: list_labels(&self.info.labels),
                    })?;
                if column >= self.info.points_per_frame {
                    return Err(RecordingError::LabelWithoutPoint {
                        field,
                        label: label.clone(),
                        number: column + 1,
                        points: self.info.points_per_frame,
                    });
                }
                Ok(column)
            })
            .collect()
    }

    fn label_of(&self, column: usize) -> String {
        self.info
            .labels
            .get(column)
            .cloned()
            .unwrap_or_else(|| format!("point {column} (0-based)"))
    }

    /// Whether a stored point is valid: its fourth word (an `int16`, or a float in
    /// floating-point files) is not negative.
    fn fourth_word_valid(&self, point: &[u8]) -> bool {
        let p = self.info.processor;
        match self.info.storage {
            Storage::Integer { .. } => p.i16([point[6], point[7]]) >= 0,
            Storage::Float { .. } => p.f32([point[12], point[13], point[14], point[15]]) >= 0.0,
        }
    }

    /// The copy of the file `c3dio` is handed: the header made consistent, the parameter
    /// section moved to block 2 with the parameters it would refuse or misread hidden, and
    /// the data reduced to `columns`' points, without analog samples.
    fn copy_for_c3dio(&self, columns: &[usize]) -> Vec<u8> {
        let p = self.info.processor;
        let section = &self.bytes[self.param_section.clone()];
        let data_start = copy_data_start(section.len());
        let data_len = self.info.frames * columns.len() * self.point_bytes;
        // At least one data block: `c3dio` wants the block the header points at to exist.
        let blocks = data_len.div_ceil(512).max(1);
        let mut out = Vec::with_capacity(data_start + 512 * blocks);
        out.extend_from_slice(&self.bytes[..512]);
        let put = |out: &mut Vec<u8>, n: usize, value: u16| {
            out[2 * n - 2..2 * n].copy_from_slice(&p.u16_bytes(value));
        };
        out[0] = 2;
        // At most 4,095 points (`MAX_COPY_POINT_BYTES`).
        put(&mut out, 2, columns.len() as u16);
        put(&mut out, 3, 0); // no analog samples
        put(&mut out, 4, 1); // first and last frame 1: the count is POINT:FRAMES's, as
        put(&mut out, 5, 1); // `c3dio` takes it, and no 16-bit overflow
                             // No larger than the file's own data block, so a 16-bit number too.
        put(&mut out, 9, (data_start / 512 + 1) as u16);
        put(&mut out, 10, 0);
        put(&mut out, 150, 0); // no header events
        out.extend_from_slice(section);
        let shift = self.param_section.start - 512;
        // Also those of no group record, which `c3dio` could file under a group it adds.
        let hide = |param: &Param| {
            HIDDEN_GROUPS.contains(&param.group.as_str())
                || (param.group == "POINT" && param.name == "USED")
                || !self.groups.iter().any(|g| g.id == param.id)
        };
        for param in self.params.iter().filter(|q| hide(q)) {
            out[param.at - shift + 1] = self.hiding_id as u8;
        }
        for group in &self.groups {
            let name = &mut out[group.name.start - shift..group.name.end - shift];
            name.make_ascii_uppercase();
        }
        let rows = self.param_section.end;
        for frame in 0..self.info.frames {
            let row = rows + frame * self.stride;
            for &c in columns {
                let at = row + c * self.point_bytes;
                out.extend_from_slice(&self.bytes[at..at + self.point_bytes]);
            }
        }
        out.resize(data_start + 512 * blocks, 0);
        out
    }

    fn param(&self, group: &str, name: &str) -> Option<&Param> {
        self.params
            .iter()
            .rev()
            .find(|q| q.group == group && q.name == name)
    }

    /// A parameter's first value as a float (floats, integers and bytes all convert).
    fn float_value(&self, group: &str, name: &str) -> Option<f32> {
        let param = self.param(group, name)?;
        self.numbers(param).into_iter().next()
    }

    /// A parameter's values as floats; empty for characters.
    fn numbers(&self, param: &Param) -> Vec<f32> {
        let p = self.info.processor;
        let data = &self.bytes[param.data.clone()];
        match param.kind {
            4 => data
                .chunks_exact(4)
                .map(|c| p.f32([c[0], c[1], c[2], c[3]]))
                .collect(),
            2 => data
                .chunks_exact(2)
                .map(|c| f32::from(p.i16([c[0], c[1]])))
                .collect(),
            1 => data.iter().map(|&b| f32::from(b)).collect(),
            _ => Vec::new(),
        }
    }

    /// A count parameter as `c3dio` reads it: an `int16` taken as unsigned, or a float.
    fn count(&self, group: &str, name: &str) -> Option<usize> {
        let param = self.param(group, name)?;
        let p = self.info.processor;
        let data = &self.bytes[param.data.clone()];
        Some(match param.kind {
            2 if data.len() >= 2 => usize::from(p.u16([data[0], data[1]])),
            // Saturating: a huge or negative count is caught by the truncation check.
            4 => self.numbers(param).first().map_or(0, |&v| v as usize),
            _ => 0,
        })
    }

    /// A two-word count (`TRIAL:ACTUAL_START_FIELD`): low word, then high word.
    fn int_pair(&self, group: &str, name: &str) -> Option<u32> {
        let param = self.param(group, name)?;
        if param.kind != 2 || param.data.len() != 4 {
            return None;
        }
        let p = self.info.processor;
        let d = &self.bytes[param.data.clone()];
        let low = u32::from(p.u16([d[0], d[1]]));
        let high = u32::from(p.u16([d[2], d[3]]));
        Some(low + (high << 16))
    }

    /// The frame count, as `c3dio` will take it from the copy (whose header says 1 frame):
    /// `POINT:FRAMES`, or `POINT:LONG_FRAMES` when larger.
    fn frame_count(&self) -> Result<usize, RecordingError> {
        let Some(frames) = self.count("POINT", "FRAMES") else {
            return Err(malformed(
                "it has no POINT:FRAMES, the count of its frames, which C3D requires".to_string(),
            ));
        };
        let long = self.count("POINT", "LONG_FRAMES").unwrap_or(0);
        match frames.max(long) {
            0 => Err(RecordingError::NoFrames),
            n => Ok(n),
        }
    }

    /// A character parameter as strings: one per column of a `len × n` array (one for a
    /// 1-D array), padding removed. `None` for a parameter that is absent or not characters.
    fn strings(&self, group: &str, name: &str) -> Option<Vec<String>> {
        let param = self.param(group, name)?;
        if param.kind != -1 {
            return None;
        }
        let data = &self.bytes[param.data.clone()];
        let width = param.dims.first().map_or(data.len(), |&w| usize::from(w));
        if width == 0 {
            return Some(Vec::new());
        }
        Some(
            data.chunks(width)
                .map(|chunk| trim_padding(&latin1(chunk)).to_string())
                .collect(),
        )
    }

    /// `POINT:LABELS`, then `LABELS2`, `LABELS3`, … while they exist.
    fn labels(&self) -> Vec<String> {
        let mut labels = self.strings("POINT", "LABELS").unwrap_or_default();
        for n in 2.. {
            match self.strings("POINT", &format!("LABELS{n}")) {
                Some(more) => labels.extend(more),
                None => break,
            }
        }
        labels
    }

    /// The `EVENT` group's events (`EVENT:TIMES`, a 2 × n float array of minutes and seconds,
    /// with `LABELS` and `CONTEXTS`), or the header's when the group has no usable times;
    /// each on the recording's clock. `EVENT:TIMES` count from the trial's frame 1, which a
    /// cut file need not hold (its first frame is `TRIAL:ACTUAL_START_FIELD`, or the header's
    /// word 4); the header's times count from the file's first frame.
    fn events(&self, header: Vec<(String, f64)>) -> Vec<Event> {
        let event = |label: String, context: String, time_s: f64| Event {
            label,
            context,
            time_s,
        };
        let times = self
            .param("EVENT", "TIMES")
            .filter(|t| t.kind == 4 && t.dims.len() == 2 && t.dims[0] == 2)
            .map(|t| self.numbers(t));
        let Some(times) = times else {
            return header
                .into_iter()
                .map(|(label, t)| event(label, String::new(), t))
                .collect();
        };
        let offset_s = f64::from(self.info.first_frame.saturating_sub(1)) / self.info.rate_hz;
        let used = self
            .count("EVENT", "USED")
            .unwrap_or(usize::MAX)
            .min(times.len() / 2);
        let labels = self.strings("EVENT", "LABELS").unwrap_or_default();
        let contexts = self.strings("EVENT", "CONTEXTS").unwrap_or_default();
        (0..used)
            .map(|i| {
                let t = 60.0 * f64::from(times[2 * i]) + f64::from(times[2 * i + 1]) - offset_s;
                event(
                    labels.get(i).cloned().unwrap_or_default(),
                    contexts.get(i).cloned().unwrap_or_default(),
                    t,
                )
            })
            .collect()
    }
}

/// Where the copy's data starts: after its header and the parameter section.
fn copy_data_start(section_len: usize) -> usize {
    512 + section_len
}

/// The header's events (words 150–151, the times from byte 304, the 4-character labels from
/// byte 396), when its event key (12345) says it has them.
fn header_events(bytes: &[u8], p: Processor) -> Vec<(String, f64)> {
    if p.u16([bytes[298], bytes[299]]) != 12345 {
        return Vec::new();
    }
    let count = usize::from(p.u16([bytes[300], bytes[301]])).min(18);
    (0..count)
        .map(|i| {
            let t = &bytes[304 + 4 * i..308 + 4 * i];
            let label = &bytes[396 + 4 * i..400 + 4 * i];
            (
                trim_padding(&latin1(label)).to_string(),
                f64::from(p.f32([t[0], t[1], t[2], t[3]])),
            )
        })
        .collect()
}

/// Walks the parameter section the way `c3dio` does (records chained by their offsets, the
/// walk ending at a group id of 0 or the section's end), checking that every byte it will
/// read is inside the section.
fn walk_parameters(
    bytes: &[u8],
    p: Processor,
    section: Range<usize>,
) -> Result<(Vec<Group>, Vec<Param>), RecordingError> {
    let end = section.end;
    let short = |what: &str, at: usize| {
        malformed(format!(
            "the parameter record at byte {at} runs past the parameter section ({what})"
        ))
    };
    let mut groups = Vec::new();
    let mut raw_params = Vec::new();
    let mut i = section.start + 4;
    while i + 1 < end {
        let id = bytes[i + 1] as i8;
        if id == 0 {
            break;
        }
        // −128 has no positive counterpart: `c3dio` would overflow taking its magnitude.
        if bytes[i] == 0x80 || bytes[i + 1] == 0x80 {
            return Err(malformed(format!(
                "the parameter record at byte {i} has a name length or group id of -128"
            )));
        }
        let name_len = usize::from((bytes[i] as i8).unsigned_abs());
        let name = i + 2..i + 2 + name_len;
        let word = name.end;
        if word + 2 > end {
            return Err(short("its name", i));
        }
        let next = word + usize::from(p.u16([bytes[word], bytes[word + 1]]));
        if id < 0 {
            let description = word + 2;
            if description >= end || description + 1 + usize::from(bytes[description]) > end {
                return Err(short("its description", i));
            }
            groups.push(Group { name, id: -id });
        } else {
            if word + 4 > end {
                return Err(short("its type", i));
            }
            let kind = bytes[word + 2] as i8;
            let size = match kind {
                -1 | 1 => 1,
                2 => 2,
                4 => 4,
                other => {
                    return Err(malformed(format!(
                        "the parameter \"{}\" has data type {other}; C3D's are -1, 1, 2 and 4",
                        latin1(&bytes[name])
                    )))
                }
            };
            let dims_len = usize::from(bytes[word + 3]);
            let dims = word + 4..word + 4 + dims_len;
            if dims.end > end {
                return Err(short("its dimensions", i));
            }
            let dims: Vec<u8> = bytes[dims].to_vec();
            // `c3dio` drops zero dimensions, so reads the product of the others; the
            // specification reads nothing when one is zero.
            let read = dims
                .iter()
                .filter(|&&d| d != 0)
                .try_fold(size, |acc: usize, &d| acc.checked_mul(usize::from(d)))
                .filter(|&n| n <= end)
                .ok_or_else(|| short("its data", i))?;
            let data_at = word + 4 + dims_len;
            let description = data_at + read;
            if description >= end || description + 1 + usize::from(bytes[description]) > end {
                return Err(short("its data and description", i));
            }
            let stored = if dims.contains(&0) { 0 } else { read };
            raw_params.push((i, id, name, kind, dims, data_at..data_at + stored));
        }
        // Always forward: the offset counts from its own word, which lies past `i`.
        i = next;
    }
    let group_name = |id: i8| {
        groups
            .iter()
            .rev()
            .find(|g: &&Group| g.id == id)
            .map_or_else(
                || id.to_string(),
                |g| latin1(&bytes[g.name.clone()]).to_ascii_uppercase(),
            )
    };
    let params = raw_params
        .into_iter()
        .map(|(at, id, name, kind, dims, data)| Param {
            group: group_name(id),
            name: latin1(&bytes[name]).to_ascii_uppercase(),
            at,
            id,
            kind,
            dims,
            data,
        })
        .collect();
    Ok((groups, params))
}

/// The groups `c3dio` adds when a file lacks them, numbering each past the largest id.
const REQUIRED_GROUPS: [&str; 8] = [
    "POINT",
    "ANALOG",
    "FORCE_PLATFORM",
    "EVENT",
    "EVENT_CONTEXT",
    "TRIAL",
    "MANUFACTURER",
    "SEG",
];

/// The id the copy moves hidden parameters to: the smallest positive one that no group
/// record uses and that `c3dio` will not give to a group it adds.
///
/// # Errors
/// [`RecordingError::Malformed`] when no id is free, or when the ids are so large that
/// `c3dio`'s numbering of the groups it adds (one past the largest id, and so on) would pass
/// 127.
fn hiding_id(bytes: &[u8], groups: &[Group]) -> Result<i8, RecordingError> {
    let largest = groups.iter().map(|g| g.id).max().unwrap_or(0);
    let names: Vec<String> = groups
        .iter()
        .map(|g| latin1(&bytes[g.name.clone()]).to_ascii_uppercase())
        .collect();
    let missing = REQUIRED_GROUPS
        .iter()
        .filter(|name| !names.iter().any(|n| n == *name))
        .count();
    let added = i16::from(largest)..=i16::from(largest) + missing as i16;
    if *added.end() > i16::from(i8::MAX) {
        return Err(malformed(format!(
            "its group ids run up to {largest}, leaving no room for the {missing} standard \
             groups it lacks"
        )));
    }
    (1..=i8::MAX)
        .find(|id| !groups.iter().any(|g| g.id == *id) && !added.contains(&i16::from(*id)))
        .ok_or_else(|| malformed("it uses every group id from 1 to 127".to_string()))
}

/// The mean of a role's points in each frame; missing where any of them is missing.
fn mean_of(columns: &[Vec<Option<Point>>], frames: usize) -> Vec<Option<Point>> {
    let n = columns.len() as f64;
    (0..frames)
        .map(|f| {
            let mut sum = [0.0; 3];
            for column in columns {
                let p = column[f]?;
                for (s, c) in sum.iter_mut().zip(p) {
                    *s += c;
                }
            }
            Some(sum.map(|s| s / n))
        })
        .collect()
}

/// The file's labels for a message: comma-separated, the first [`MAX_LISTED_LABELS`] and then
/// how many more.
pub(crate) fn list_labels(labels: &[String]) -> String {
    if labels.is_empty() {
        return "none (the file has no POINT:LABELS)".to_string();
    }
    let mut list = labels
        .iter()
        .take(MAX_LISTED_LABELS)
        .map(|l| format!("\"{l}\""))
        .collect::<Vec<_>>()
        .join(", ");
    if labels.len() > MAX_LISTED_LABELS {
        list.push_str(&format!(" and {} more", labels.len() - MAX_LISTED_LABELS));
    }
    list
}

/// Bytes as characters, one each (C3D text is ASCII; anything above is taken as Latin-1).
fn latin1(bytes: &[u8]) -> String {
    bytes.iter().map(|&b| char::from(b)).collect()
}

/// A label without its trailing padding (spaces and NULs, as C3D pads fixed-width text).
fn trim_padding(text: &str) -> &str {
    text.trim_end_matches([' ', '\0'])
}

fn malformed(reason: String) -> RecordingError {
    RecordingError::Malformed(reason)
}

fn truncated(part: &str, needed: usize, found: usize) -> RecordingError {
    RecordingError::Truncated {
        part: part.to_string(),
        needed,
        found,
    }
}
