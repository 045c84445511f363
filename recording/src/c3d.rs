//! C3D files: the header, the parameter section and the points, read where they say they are.
//!
//! A file is opened with [`C3dFile::open`], which reads the header (512 bytes), walks the
//! parameter section (records chained by their offsets), settles the layout of the data
//! (points per frame, integer or float storage, the analog samples between frames) and the
//! number of frames the file holds, and checks every point's validity once. The points are
//! then decoded on demand ([`C3dFile::point`]), so that inspecting a file of many markers
//! allocates nothing per point.
//!
//! Where the file departs from the specification in a way the peer readers (ezc3d, c3d)
//! tolerate, it is read as they read it and the departure is a [`Warning`]: a header and
//! `POINT:FRAMES` that disagree (the count the bytes hold is read), a missing `POINT:FRAMES`,
//! `POINT:RATE`, `POINT:SCALE`, `POINT:DATA_START` (the header's), `POINT:USED` other than the
//! header's count (the header's lays the data out), a parameter section running past the
//! blocks it declares (read up to the data), duplicate labels, points without labels, every
//! point flagged invalid while coordinates are stored. What no peer reads is a
//! [`RecordingError`] naming the [`Part`].
//!
//! A point is invalid when its fourth word is negative ([`Residuals::Spec`]): an `int16` in
//! integer files, a float in floating-point files; [`Residuals::Ignore`] takes every point
//! with finite coordinates. Coordinates are in the file's unit, integer ones times
//! `|POINT:SCALE|`. Frame `i` (0-based) is at `t = i / rate` from the file's first frame.
//!
//! ```
//! use nearimpact_recording::c3d::{read_c3d, C3dOptions, Markers};
//! let bytes = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/recordings/swing.c3d"))?;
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

use crate::{
    Dimensions, Event, Hub, LengthUnit, Part, Point, Recording, RecordingError, Residuals,
    UnitsSource, Warning, DEFAULT_MAX_FRAMES,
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
    /// Which points are valid (default: [`Residuals::Spec`]).
    pub residuals: Residuals,
}

impl C3dOptions {
    /// `markers` with the defaults: the file's units, [`DEFAULT_MAX_FRAMES`], the
    /// specification's residuals.
    pub fn new(markers: Markers) -> Self {
        C3dOptions {
            markers,
            units: None,
            max_frames: DEFAULT_MAX_FRAMES,
            residuals: Residuals::Spec,
        }
    }
}

/// Reads the recording that `options.markers` picks out of a C3D file.
///
/// # Errors
/// Those of [`C3dFile::open`] and [`C3dFile::recording`].
///
/// # Example
/// See the [module documentation](self).
pub fn read_c3d(bytes: &[u8], options: &C3dOptions) -> Result<Recording, RecordingError> {
    C3dFile::open(bytes, options.max_frames)?.recording(
        &options.markers,
        options.units,
        options.residuals,
    )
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

    /// `intel`, `dec` or `mips`.
    pub fn name(self) -> &'static str {
        match self {
            Processor::Intel => "intel",
            Processor::Dec => "dec",
            Processor::Mips => "mips",
        }
    }

    fn u16(self, b: [u8; 2]) -> u16 {
        match self {
            Processor::Mips => u16::from_be_bytes(b),
            Processor::Intel | Processor::Dec => u16::from_le_bytes(b),
        }
    }

    fn i16(self, b: [u8; 2]) -> i16 {
        i16::from_ne_bytes(self.u16(b).to_ne_bytes())
    }

    fn f32(self, b: [u8; 4]) -> f32 {
        match self {
            Processor::Intel => f32::from_le_bytes(b),
            Processor::Mips => f32::from_be_bytes(b),
            Processor::Dec => dec_f32(b),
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

impl Storage {
    /// `integer` or `float`.
    pub fn name(self) -> &'static str {
        match self {
            Storage::Integer { .. } => "integer",
            Storage::Float { .. } => "float",
        }
    }

    /// The magnitude of `POINT:SCALE`.
    pub fn scale(self) -> f64 {
        match self {
            Storage::Integer { scale } | Storage::Float { scale } => scale,
        }
    }
}

/// The analog data stored between the points' frames.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Analog {
    /// Channels (`ANALOG:USED`, or the header's samples per frame over those per channel).
    pub channels: usize,
    /// Samples per second of each channel (`ANALOG:RATE`, or the point rate times the
    /// header's samples per channel per frame).
    pub rate_hz: f64,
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
    /// Frames read: the count the file holds of those its header and parameters state.
    pub frames: usize,
    /// Frames per second (`POINT:RATE`, or the header's rate without it).
    pub rate_hz: f64,
    /// `POINT:UNITS` as written, padding removed; `None` when the file has none.
    pub units: Option<String>,
    /// Every label of `POINT:LABELS`, `LABELS2`, …, padding removed; the first
    /// `points_per_frame` of them name the stored points.
    pub labels: Vec<String>,
    /// Every description of `POINT:DESCRIPTIONS`, `DESCRIPTIONS2`, …, padding removed.
    pub descriptions: Vec<String>,
    /// The events, on the recording's clock.
    pub events: Vec<Event>,
    /// The file's first frame number in its trial (1 for an uncut trial).
    pub first_frame: u32,
    /// Analog samples stored with each frame (all channels), which the points skip.
    pub analog_samples_per_frame: usize,
    /// The analog data, `None` without.
    pub analog: Option<Analog>,
}

/// One parameter record of the parameter section.
#[derive(Debug, Clone)]
struct Param {
    /// Its group's name, upper case (the group id as digits when the group has no record).
    group: String,
    /// Its name, upper case.
    name: String,
    /// Its data type: −1 char, 1 byte, 2 int16, 4 float.
    kind: i8,
    /// Its dimensions as written.
    dims: Vec<usize>,
    /// Its data, from the file's start.
    data: Range<usize>,
}

/// A C3D file whose header and parameter section have been read and checked.
///
/// # Example
/// ```
/// use nearimpact_recording::c3d::C3dFile;
/// use nearimpact_recording::{LengthUnit, Residuals};
/// let bytes = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/recordings/swing.c3d"))?;
/// let file = C3dFile::open(&bytes, 200_000)?;
/// assert_eq!(file.info().labels, ["LGRIP", "RGRIP", "HEAD", "STRN"]);
/// let head = file.column("HEAD").unwrap();
/// assert!(file.point(head, 0, Residuals::Spec).is_some());
/// assert_eq!(file.valid_frames(Residuals::Spec)[head], file.info().frames);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct C3dFile<'a> {
    bytes: &'a [u8],
    info: C3dInfo,
    params: Vec<Param>,
    /// The first frame's byte.
    data_start: usize,
    /// Bytes per point: 8 (integer) or 16 (float).
    point_bytes: usize,
    /// Bytes per frame, points and analog samples.
    stride: usize,
    /// Per stored point, the frames in which it is valid by its residual.
    valid_spec: Vec<usize>,
    /// Per stored point, the frames in which its coordinates are finite.
    valid_any: Vec<usize>,
    warnings: Vec<Warning>,
}

/// Bounds-checked reads of a file's bytes in its processor's formats.
#[derive(Clone, Copy)]
struct Bytes<'a> {
    bytes: &'a [u8],
    p: Processor,
}

impl Bytes<'_> {
    fn byte(&self, at: usize) -> Option<u8> {
        self.bytes.get(at).copied()
    }

    fn array<const N: usize>(&self, at: usize) -> Option<[u8; N]> {
        let end = at.checked_add(N)?;
        self.bytes.get(at..end)?.try_into().ok()
    }

    fn u16(&self, at: usize) -> Option<u16> {
        self.array(at).map(|b| self.p.u16(b))
    }

    fn i16(&self, at: usize) -> Option<i16> {
        self.array(at).map(|b| self.p.i16(b))
    }

    fn f32(&self, at: usize) -> Option<f32> {
        self.array(at).map(|b| self.p.f32(b))
    }
}

impl<'a> C3dFile<'a> {
    /// Reads and checks the header and the parameter section of `bytes`.
    ///
    /// # Errors
    /// * [`RecordingError::Truncated`] when the file ends before its header (512 bytes), its
    ///   parameter section or the frames it holds by every count it states.
    /// * [`RecordingError::NotC3d`] when the header's second byte is not the C3D key 80, or
    ///   the processor byte is not 84, 85 or 86.
    /// * [`RecordingError::Malformed`] naming the header or the parameter record at fault: a
    ///   record running past the section or pointing back, an unknown data type, a data
    ///   start inside the parameters, a scale that is not a number, integer points whose
    ///   header and `POINT:SCALE` disagree on the scale.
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
            return Err(header(format!(
                "it puts the parameter section at block {param_block}, but block 1 is the \
                 header itself"
            )));
        }
        let param_start = 512 * (param_block - 1);
        if len < param_start + 4 {
            return Err(truncated("the parameter section", param_start + 4, len));
        }
        let processor_byte = bytes[param_start + 3];
        let processor = Processor::from_byte(processor_byte).ok_or_else(|| {
            RecordingError::NotC3d(format!(
                "its processor byte (offset 3 of the parameter section, byte {}) is \
                 {processor_byte}, where C3D has 84 (Intel), 85 (DEC) or 86 (MIPS)",
                param_start + 3
            ))
        })?;
        let b = Bytes {
            bytes,
            p: processor,
        };
        // The header is 512 bytes long, checked above: its words are there.
        let word = |n: usize| b.u16(2 * n - 2).unwrap_or(0);
        let points = usize::from(word(2));
        let analog_total = usize::from(word(3));
        let header_first = word(4);
        let header_last = word(5);
        let header_scale = b.f32(12).unwrap_or(0.0);
        let header_data_block = usize::from(word(9));
        let analog_per_channel = usize::from(word(10));
        let header_rate = b.f32(20).unwrap_or(0.0);
        let mut warnings = Vec::new();

        // The parameter section: the blocks it declares, or up to the data where the header
        // puts it later (writers that add parameters without updating the count).
        let declared_end = param_start + 512 * usize::from(bytes[param_start + 2]);
        let header_data_start = 512 * header_data_block.saturating_sub(1);
        if len < declared_end.max(header_data_start) {
            return Err(truncated(
                "the parameter section",
                declared_end.max(header_data_start),
                len,
            ));
        }
        let section_end = declared_end.max(header_data_start);
        let params = walk_parameters(b, param_start, section_end)?;
        if !params.params.is_empty() && params.last_end > declared_end {
            warnings.push(Warning::new(
                "parameter_section_longer",
                format!(
                    "the parameter section declares {} blocks but its records run to byte {}: \
                     it was read up to the data's start (byte {header_data_start})",
                    bytes[param_start + 2],
                    params.last_end
                ),
            ));
        }
        if let Some((at, offset)) = params.overshoot {
            warnings.push(Warning::new(
                "parameter_offset_past_end",
                format!(
                    "the parameter record at byte {at} gives an offset to the next record \
                     ({offset} bytes) past the section's end (byte {section_end}): it is read as \
                     the last record"
                ),
            ));
        }
        let mut file = C3dFile {
            bytes,
            info: C3dInfo {
                processor,
                storage: Storage::Float { scale: 1.0 },
                points_per_frame: points,
                frames: 0,
                rate_hz: 0.0,
                units: None,
                labels: Vec::new(),
                descriptions: Vec::new(),
                events: Vec::new(),
                first_frame: u32::from(header_first),
                analog_samples_per_frame: analog_total,
                analog: None,
            },
            params: params.params,
            data_start: 0,
            point_bytes: 0,
            stride: 0,
            valid_spec: Vec::new(),
            valid_any: Vec::new(),
            warnings: Vec::new(),
        };
        if points == 0 {
            return Err(RecordingError::NoPoints);
        }
        if let Some(used) = file.count("POINT", "USED") {
            if used as usize != points {
                warnings.push(Warning::new(
                    "point_count_disagrees",
                    format!(
                        "the header counts {points} points per frame and POINT:USED {used}: \
                         the data is laid out by the header's"
                    ),
                ));
            }
        }

        // Integer or float, and the scale: POINT:SCALE, or the header's without it.
        let param_scale = file.float("POINT", "SCALE");
        let scale = match param_scale {
            Some(s) if s.is_finite() && s != 0.0 => s,
            _ => {
                if param_scale.is_none() {
                    warnings.push(Warning::new(
                        "point_scale_missing",
                        format!(
                            "the file has no POINT:SCALE: the header's scale ({header_scale}) \
                             is used"
                        ),
                    ));
                }
                header_scale
            }
        };
        if !scale.is_finite() || scale == 0.0 {
            return Err(header(format!(
                "its scale is {scale} and POINT:SCALE gives none other: the points' storage \
                 (integer for a positive scale, float for a negative one) is unknown"
            )));
        }
        let float_points = scale < 0.0;
        let magnitude = shortest(scale).abs();
        if header_scale.is_finite() && header_scale != 0.0 && (header_scale < 0.0) != float_points {
            warnings.push(Warning::new(
                "scale_disagrees",
                format!(
                    "the header's scale ({header_scale}) and POINT:SCALE ({scale}) disagree on \
                     whether the points are integers or floats: POINT:SCALE's is read"
                ),
            ));
        } else if !float_points
            && header_scale.is_finite()
            && header_scale != 0.0
            && header_scale != scale
        {
            return Err(header(format!(
                "its scale ({header_scale}) and POINT:SCALE ({scale}) disagree, and the points \
                 are integers whose coordinates are their words times the scale: which one \
                 applies the file does not say"
            )));
        }
        file.info.storage = if float_points {
            Storage::Float { scale: magnitude }
        } else {
            Storage::Integer { scale: magnitude }
        };
        file.point_bytes = if float_points { 16 } else { 8 };

        // The rate: POINT:RATE, or the header's without it.
        let (rate, rate_source) = match file.float("POINT", "RATE") {
            Some(rate) => {
                if header_rate != rate && header_rate.is_finite() && header_rate > 0.0 {
                    warnings.push(Warning::new(
                        "rate_disagrees",
                        format!(
                            "the header's rate is {header_rate} Hz and POINT:RATE {rate} Hz: \
                             POINT:RATE's is used"
                        ),
                    ));
                }
                (rate, "POINT:RATE")
            }
            None => {
                warnings.push(Warning::new(
                    "point_rate_missing",
                    format!(
                        "the file has no POINT:RATE: the header's rate ({header_rate} Hz) is used"
                    ),
                ));
                (header_rate, "the header's frame rate")
            }
        };
        let rate = shortest(rate);
        if !(rate.is_finite() && rate > 0.0) {
            return Err(RecordingError::BadRate {
                field: "file",
                source_name: rate_source,
                rate,
            });
        }
        file.info.rate_hz = rate;

        // Where the data starts: POINT:DATA_START, or the header's without it.
        let param_data_block = file.count("POINT", "DATA_START").map(|b| b as usize);
        let after_params = |block: usize| block > param_block;
        let data_block = match param_data_block {
            Some(block) if block == header_data_block && after_params(block) => block,
            Some(block) if after_params(block) && !after_params(header_data_block) => block,
            Some(block) => {
                if !after_params(header_data_block) {
                    return Err(header(format!(
                        "it puts the data at block {header_data_block} and POINT:DATA_START at \
                         block {block}, neither after the parameter section (block \
                         {param_block})"
                    )));
                }
                warnings.push(Warning::new(
                    "data_start_disagrees",
                    format!(
                        "the header puts the data at block {header_data_block} and \
                         POINT:DATA_START at block {block}: the header's is read"
                    ),
                ));
                header_data_block
            }
            None => {
                if !after_params(header_data_block) {
                    return Err(header(format!(
                        "it puts the data at block {header_data_block}, not after the \
                         parameter section (block {param_block})"
                    )));
                }
                warnings.push(Warning::new(
                    "data_start_missing",
                    format!(
                        "the file has no POINT:DATA_START: the header's data start (block \
                         {header_data_block}) is used"
                    ),
                ));
                header_data_block
            }
        };
        file.data_start = 512 * (data_block - 1);
        if len < file.data_start {
            return Err(truncated("the parameter section", file.data_start, len));
        }

        if let Some(first) = file.int_pair("TRIAL", "ACTUAL_START_FIELD") {
            file.info.first_frame = first;
        }
        let header_frames =
            (header_last >= header_first).then(|| u32::from(header_last - header_first) + 1);
        let declared = file.declared_frames(header_frames, &mut warnings)?;
        let sample_bytes = if float_points { 4 } else { 2 };
        let analog_total =
            file.analog_layout(analog_total, analog_per_channel, declared.0, sample_bytes);
        if analog_total != file.info.analog_samples_per_frame {
            warnings.push(Warning::new(
                "analog_count_disagrees",
                format!(
                    "the header counts {} analog samples per frame, but ANALOG:USED and \
                     ANALOG:RATE make {analog_total}, which the file's length bears out: \
                     {analog_total} are skipped between frames",
                    file.info.analog_samples_per_frame
                ),
            ));
            file.info.analog_samples_per_frame = analog_total;
        }
        file.stride = points * file.point_bytes + analog_total * sample_bytes;
        file.info.frames = file.frames_held(declared, header_frames, &mut warnings)?;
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
        file.info.labels = file.continued("LABELS");
        file.info.descriptions = file.continued("DESCRIPTIONS");
        file.info.events = file.events(header_events(b));
        if analog_total > 0 {
            let channels = file
                .count("ANALOG", "USED")
                .map(|c| c as usize)
                .filter(|&c| c > 0)
                .or_else(|| {
                    (analog_per_channel > 0 && analog_total % analog_per_channel == 0)
                        .then(|| analog_total / analog_per_channel)
                })
                .unwrap_or(analog_total);
            let rate_hz = file
                .float("ANALOG", "RATE")
                .map(f64::from)
                .filter(|r| r.is_finite() && *r > 0.0)
                .unwrap_or(rate * (analog_total / channels.max(1)) as f64);
            file.info.analog = Some(Analog { channels, rate_hz });
        }
        file.label_warnings(&mut warnings);
        file.check_points(&mut warnings);
        file.warnings = warnings;
        Ok(file)
    }

    /// What the file holds.
    pub fn info(&self) -> &C3dInfo {
        &self.info
    }

    /// Every departure from the specification that was tolerated, in the order met.
    pub fn warnings(&self) -> &[Warning] {
        &self.warnings
    }

    /// The label of each stored point, in order: the file's labels, and `POINT<n>` (1-based)
    /// for points beyond them.
    pub fn point_labels(&self) -> Vec<String> {
        (0..self.info.points_per_frame)
            .map(|i| {
                self.info
                    .labels
                    .get(i)
                    .cloned()
                    .unwrap_or_else(|| format!("POINT{}", i + 1))
            })
            .collect()
    }

    /// The description of each stored point, in order, `None` where the file gives none (or
    /// an empty one).
    pub fn point_descriptions(&self) -> Vec<Option<String>> {
        (0..self.info.points_per_frame)
            .map(|i| {
                self.info
                    .descriptions
                    .get(i)
                    .filter(|d| !d.is_empty())
                    .cloned()
            })
            .collect()
    }

    /// The column (0-based, among the stored points) that `label` names: the first label
    /// equal to it once trailing padding is removed from both, or failing that the one equal
    /// to it without regard to ASCII case. `None` if no label matches; a label beyond the
    /// stored points gives its position all the same (which [`C3dFile::recording`] refuses).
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

    /// The point of `column` (0-based, among the stored points) in `frame` (0-based), in the
    /// file's unit: `None` where it is invalid by `residuals` or its coordinates are not all
    /// finite, or beyond the file.
    pub fn point(&self, column: usize, frame: usize, residuals: Residuals) -> Option<Point> {
        if column >= self.info.points_per_frame || frame >= self.info.frames {
            return None;
        }
        let at = self.data_start + frame * self.stride + column * self.point_bytes;
        let chunk = self.bytes.get(at..at + self.point_bytes)?;
        let (coordinates, residual_negative) = self.decode(chunk)?;
        if residuals == Residuals::Spec && residual_negative {
            return None;
        }
        coordinates
            .iter()
            .all(|c| c.is_finite())
            .then_some(coordinates)
    }

    /// A stored point's coordinates in the file's unit, and whether its residual word is
    /// negative; `None` for a chunk shorter than a point.
    fn decode(&self, chunk: &[u8]) -> Option<(Point, bool)> {
        let p = self.info.processor;
        match self.info.storage {
            Storage::Integer { scale } => {
                let w = |i: usize| -> Option<i16> {
                    let b = chunk.get(2 * i..2 * i + 2)?;
                    Some(p.i16([b[0], b[1]]))
                };
                let x = [w(0)?, w(1)?, w(2)?].map(|c| f64::from(c) * scale);
                Some((x, w(3)? < 0))
            }
            Storage::Float { .. } => {
                let w = |i: usize| -> Option<f32> {
                    let b = chunk.get(4 * i..4 * i + 4)?;
                    Some(p.f32([b[0], b[1], b[2], b[3]]))
                };
                let x = [w(0)?, w(1)?, w(2)?].map(f64::from);
                Some((x, w(3)? < 0.0))
            }
        }
    }

    /// For each stored point, the number of frames in which it is valid by `residuals`.
    pub fn valid_frames(&self, residuals: Residuals) -> &[usize] {
        match residuals {
            Residuals::Spec => &self.valid_spec,
            Residuals::Ignore => &self.valid_any,
        }
    }

    /// The points of `columns` (0-based, among the stored points), in metres from `unit`:
    /// one vector per column, one entry per frame, `None` where the point is invalid by
    /// `residuals`.
    ///
    /// # Errors
    /// [`RecordingError::Malformed`] when a column is not a stored point.
    pub fn points_m(
        &self,
        columns: &[usize],
        unit: LengthUnit,
        residuals: Residuals,
    ) -> Result<Vec<Vec<Option<Point>>>, RecordingError> {
        let metres = unit.metres();
        columns
            .iter()
            .map(|&column| {
                if column >= self.info.points_per_frame {
                    return Err(RecordingError::Malformed {
                        part: Part::Header,
                        reason: format!(
                            "point {column} (0-based) was asked for, but it stores {} points \
                             per frame",
                            self.info.points_per_frame
                        ),
                    });
                }
                Ok((0..self.info.frames)
                    .map(|f| {
                        self.point(column, f, residuals)
                            .map(|p| p.map(|c| c * metres))
                    })
                    .collect())
            })
            .collect()
    }

    /// The recording that `markers` picks out, in metres.
    ///
    /// # Errors
    /// * [`RecordingError::NoLabels`] for a role without labels.
    /// * [`RecordingError::UnknownLabel`] for a label the file does not have, and
    ///   [`RecordingError::LabelWithoutPoint`] for one beyond the stored points.
    /// * Those of [`C3dFile::unit`].
    pub fn recording(
        &self,
        markers: &Markers,
        units: Option<LengthUnit>,
        residuals: Residuals,
    ) -> Result<Recording, RecordingError> {
        let roles: [(&str, Option<&Vec<String>>); 3] = [
            ("hands", Some(&markers.hands)),
            ("head", Some(&markers.head)),
            ("hub", markers.hub.as_ref()),
        ];
        let mut columns: [Vec<usize>; 3] = Default::default();
        for ((role, labels), out) in roles.iter().zip(columns.iter_mut()) {
            let Some(labels) = labels else { continue };
            if labels.is_empty() {
                return Err(RecordingError::NoLabels {
                    field: format!("markers.{role}"),
                });
            }
            for (i, label) in labels.iter().enumerate() {
                let field = format!("markers.{role}[{i}]");
                let column = self
                    .column(label)
                    .ok_or_else(|| RecordingError::UnknownLabel {
                        field: field.clone(),
                        label: label.clone(),
                        available: crate::list_labels(&self.info.labels),
                    })?;
                if column >= self.info.points_per_frame {
                    return Err(RecordingError::LabelWithoutPoint {
                        field,
                        label: label.clone(),
                        number: column + 1,
                        points: self.info.points_per_frame,
                    });
                }
                out.push(column);
            }
        }
        let (unit, units_source) = self.unit(units)?;
        let frames = self.info.frames;
        let role = |columns: &[usize]| -> Result<Vec<Option<Point>>, RecordingError> {
            let points = self.points_m(columns, unit, residuals)?;
            Ok(mean_of(&points, frames))
        };
        let [hands, head, hub] = columns;
        let rate = self.info.rate_hz;
        Ok(Recording {
            t_s: (0..frames).map(|i| i as f64 / rate).collect(),
            frame_rate_hz: Some(rate),
            dimensions: Dimensions::Three,
            hands_m: role(&hands)?,
            head_m: role(&head)?,
            hub_m: if markers.hub.is_some() {
                Some(Hub::PerFrame(role(&hub)?))
            } else {
                None
            },
            labels: self.info.labels.clone(),
            events: self.info.events.clone(),
            units_source,
            warnings: self.warnings.clone(),
        })
    }

    /// The analog samples stored with each frame: the header's count, unless only
    /// `ANALOG:USED` times the samples per channel per frame (from `ANALOG:RATE`, or the
    /// header's) lays out the `frames` declared to fill the file to its last block.
    fn analog_layout(
        &self,
        header_total: usize,
        per_channel: usize,
        frames: usize,
        sample_bytes: usize,
    ) -> usize {
        let points = self.info.points_per_frame * self.point_bytes;
        let fills = |total: usize| {
            total
                .checked_mul(sample_bytes)
                .and_then(|analog| analog.checked_add(points))
                .and_then(|stride| frames.checked_mul(stride))
                .and_then(|n| n.checked_add(self.data_start))
                .is_some_and(|end| end <= self.bytes.len() && self.bytes.len() - end < 512)
        };
        if fills(header_total) {
            return header_total;
        }
        let used = self.count("ANALOG", "USED").map_or(0, |u| u as usize);
        let ratio = self
            .float("ANALOG", "RATE")
            .map(|r| f64::from(r) / self.info.rate_hz)
            .filter(|r| r.is_finite() && *r >= 1.0 && (r - r.round()).abs() < 1e-6)
            .map(|r| r.round() as usize);
        [ratio, Some(per_channel)]
            .into_iter()
            .flatten()
            .map(|r| used.saturating_mul(r))
            .find(|&total| total != header_total && fills(total))
            .unwrap_or(header_total)
    }

    /// The count of frames the file states, and where: `POINT:LONG_FRAMES` or the trial's
    /// fields beyond 65,535, else `POINT:FRAMES`, else the header's.
    fn declared_frames(
        &self,
        header_frames: Option<u32>,
        warnings: &mut Vec<Warning>,
    ) -> Result<(usize, &'static str), RecordingError> {
        let frames = self.count("POINT", "FRAMES");
        let long = self.count("POINT", "LONG_FRAMES");
        let trial = match (
            self.int_pair("TRIAL", "ACTUAL_START_FIELD"),
            self.int_pair("TRIAL", "ACTUAL_END_FIELD"),
        ) {
            (Some(start), Some(end)) if end >= start => Some(end - start + 1),
            _ => None,
        };
        let stated = frames.unwrap_or(0);
        let (declared, source) = if let Some(l) = long.filter(|&l| l > stated) {
            (l, "POINT:LONG_FRAMES")
        } else if let Some(t) = trial.filter(|&t| t > u32::from(u16::MAX) && t > stated) {
            (t, "TRIAL:ACTUAL_START_FIELD and ACTUAL_END_FIELD")
        } else if let Some(f) = frames {
            (f, "POINT:FRAMES")
        } else if let Some(h) = header_frames {
            warnings.push(Warning::new(
                "point_frames_missing",
                format!("the file has no POINT:FRAMES: the header's count ({h} frames) is read"),
            ));
            (h, "the header")
        } else {
            return Err(RecordingError::NoFrames);
        };
        Ok((declared as usize, source))
    }

    /// The frames the file holds: the count it `declared`, or the header's or
    /// `POINT:FRAMES` where the data is too short for that count and long enough for the
    /// other.
    fn frames_held(
        &self,
        (declared, source): (usize, &'static str),
        header_frames: Option<u32>,
        warnings: &mut Vec<Warning>,
    ) -> Result<usize, RecordingError> {
        let frames = self.count("POINT", "FRAMES");
        let available = (self.bytes.len() - self.data_start) / self.stride;
        let header_count = header_frames.map(|h| h as usize);
        if declared > available {
            // The other count, if the data holds it.
            let other = [header_count, frames.map(|f| f as usize)]
                .into_iter()
                .flatten()
                .filter(|&n| n > 0 && n <= available && n != declared)
                .max();
            let Some(other) = other else {
                let needed = self
                    .data_start
                    .saturating_add(declared.saturating_mul(self.stride));
                return Err(truncated(
                    &format!("frame {available} (0-based) of the {declared} that {source} counts"),
                    needed,
                    self.bytes.len(),
                ));
            };
            warnings.push(Warning::new(
                "frame_count_disagrees",
                format!(
                    "{source} counts {declared} frames, but the file holds {available}; the \
                     header counts {}: {other} frames are read",
                    header_count.map_or("none".to_string(), |h| h.to_string())
                ),
            ));
            return Ok(other);
        }
        if declared == 0 {
            return Err(RecordingError::NoFrames);
        }
        if let Some(h) = header_count {
            let sixteen_bits = usize::from(u16::MAX);
            if h != declared && h > available {
                // The header counts more frames than the data holds, and the declared count
                // fits: the declared count, said.
                warnings.push(Warning::new(
                    "frame_count_disagrees",
                    format!(
                        "the header counts {h} frames, but the file holds {available}: the \
                         {declared} that {source} counts are read"
                    ),
                ));
                return Ok(declared);
            }
            if h != declared && h > 0 && h < sixteen_bits && declared <= sixteen_bits {
                // Both fit (the last block's padding holds a frame of zeros as well as data):
                // the header's, as ezc3d and c3d read it.
                warnings.push(Warning::new(
                    "frame_count_disagrees",
                    format!(
                        "the header counts {h} frames and {source} {declared}: the header's \
                         {h} are read, as ezc3d and c3d read them"
                    ),
                ));
                return Ok(h);
            }
        }
        Ok(declared)
    }

    /// Duplicate labels and points without labels.
    fn label_warnings(&self, warnings: &mut Vec<Warning>) {
        let stored = &self.info.labels[..self.info.labels.len().min(self.info.points_per_frame)];
        let mut seen: Vec<&str> = Vec::new();
        let mut repeated: Vec<&str> = Vec::new();
        for label in stored {
            if seen.contains(&label.as_str()) {
                if !repeated.contains(&label.as_str()) {
                    repeated.push(label);
                }
            } else {
                seen.push(label);
            }
        }
        if !repeated.is_empty() {
            warnings.push(Warning::new(
                "duplicate_labels",
                format!(
                    "labels given to more than one point: {}; a marker named by one of them is \
                     its first point",
                    crate::list_labels(&repeated.iter().map(|s| s.to_string()).collect::<Vec<_>>())
                ),
            ));
        }
        if stored.len() < self.info.points_per_frame {
            warnings.push(Warning::new(
                "unlabelled_points",
                format!(
                    "the file stores {} points per frame but labels {}: the others are named \
                     POINT{} to POINT{}",
                    self.info.points_per_frame,
                    stored.len(),
                    stored.len() + 1,
                    self.info.points_per_frame
                ),
            ));
        }
    }

    /// Counts each point's valid frames, and warns of a file whose every point is flagged
    /// invalid while coordinates are stored, and of valid points that are not numbers.
    fn check_points(&mut self, warnings: &mut Vec<Warning>) {
        let points = self.info.points_per_frame;
        let mut spec = vec![0; points];
        let mut any = vec![0; points];
        let mut stored = 0usize;
        let mut not_numbers = 0usize;
        let row_bytes = points * self.point_bytes;
        for frame in 0..self.info.frames {
            let row = self.data_start + frame * self.stride;
            let Some(row) = self.bytes.get(row..row + row_bytes) else {
                break;
            };
            for (column, chunk) in row.chunks_exact(self.point_bytes).enumerate() {
                let Some((xyz, negative)) = self.decode(chunk) else {
                    continue;
                };
                if !xyz.iter().all(|c| c.is_finite()) {
                    not_numbers += usize::from(!negative);
                    continue;
                }
                any[column] += 1;
                spec[column] += usize::from(!negative);
                stored += usize::from(xyz != [0.0; 3]);
            }
        }
        if spec.iter().all(|&n| n == 0) && stored > 0 {
            warnings.push(Warning::new(
                "every_point_invalid",
                format!(
                    "every point of the file is flagged invalid (a negative residual), while \
                     {stored} of them store coordinates: give `residuals: \"ignore\"` to take \
                     them"
                ),
            ));
        }
        if not_numbers > 0 {
            warnings.push(Warning::new(
                "point_not_a_number",
                format!(
                    "{not_numbers} points flagged valid have coordinates that are not finite \
                     numbers: they are read as invalid"
                ),
            ));
        }
        self.valid_spec = spec;
        self.valid_any = any;
    }

    fn param(&self, group: &str, name: &str) -> Option<&Param> {
        self.params
            .iter()
            .find(|q| q.group == group && q.name == name)
    }

    fn data(&self, param: &Param) -> &[u8] {
        self.bytes.get(param.data.clone()).unwrap_or_default()
    }

    /// A parameter's values as floats (floats, integers and bytes all convert); empty for
    /// characters.
    fn numbers(&self, param: &Param) -> Vec<f32> {
        let p = self.info.processor;
        let data = self.data(param);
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

    /// A parameter's first value as a float.
    fn float(&self, group: &str, name: &str) -> Option<f32> {
        let param = self.param(group, name)?;
        self.numbers(param).into_iter().next()
    }

    /// A count: an `int16` taken as unsigned (counts past 32,767 are common), a byte, or a
    /// whole float.
    fn count(&self, group: &str, name: &str) -> Option<u32> {
        let param = self.param(group, name)?;
        let p = self.info.processor;
        let data = self.data(param);
        match param.kind {
            2 => data.get(..2).map(|d| u32::from(p.u16([d[0], d[1]]))),
            1 => data.first().map(|&b| u32::from(b)),
            4 => data
                .get(..4)
                .map(|d| p.f32([d[0], d[1], d[2], d[3]]))
                .filter(|v| v.is_finite() && *v >= 0.0 && *v < 4.0e9)
                .map(|v| v.round() as u32),
            _ => None,
        }
    }

    /// A two-word count (`TRIAL:ACTUAL_START_FIELD`): low word, then high word.
    fn int_pair(&self, group: &str, name: &str) -> Option<u32> {
        let param = self.param(group, name)?;
        let d = self.data(param);
        if param.kind != 2 || d.len() != 4 {
            return None;
        }
        let p = self.info.processor;
        let low = u32::from(p.u16([d[0], d[1]]));
        let high = u32::from(p.u16([d[2], d[3]]));
        Some(low | (high << 16))
    }

    /// A character parameter as strings: one per column of a `len × n` array (one for a
    /// scalar or 1-D array), padding removed. `None` for a parameter that is absent or not
    /// characters.
    fn strings(&self, group: &str, name: &str) -> Option<Vec<String>> {
        let param = self.param(group, name)?;
        if param.kind != -1 {
            return None;
        }
        let data = self.data(param);
        let width = match param.dims.len() {
            0 | 1 => data.len(),
            _ => param.dims[0],
        };
        if width == 0 {
            return Some(Vec::new());
        }
        Some(
            data.chunks(width)
                .map(|chunk| trim_padding(&latin1(chunk)).to_string())
                .collect(),
        )
    }

    /// `POINT:<name>`, then `<name>2`, `<name>3`, … while they exist.
    fn continued(&self, name: &str) -> Vec<String> {
        let mut all = self.strings("POINT", name).unwrap_or_default();
        for n in 2.. {
            match self.strings("POINT", &format!("{name}{n}")) {
                Some(more) => all.extend(more),
                None => break,
            }
        }
        all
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
            .map_or(usize::MAX, |u| u as usize)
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
            .filter(|e| e.time_s.is_finite())
            .collect()
    }
}

/// The header's events (words 150–151, the times from byte 304, the 4-character labels from
/// byte 396), when its event key (12345) says it has them.
fn header_events(b: Bytes<'_>) -> Vec<(String, f64)> {
    if b.u16(298) != Some(12345) {
        return Vec::new();
    }
    let count = usize::from(b.u16(300).unwrap_or(0)).min(18);
    (0..count)
        .filter_map(|i| {
            let t = b.f32(304 + 4 * i)?;
            let label: [u8; 4] = b.array(396 + 4 * i)?;
            Some((trim_padding(&latin1(&label)).to_string(), f64::from(t)))
        })
        .filter(|(_, t)| t.is_finite())
        .collect()
}

/// The parameter section's records, and where the last one ended.
struct Walked {
    params: Vec<Param>,
    last_end: usize,
    /// The record whose offset points past the section's end, and that offset.
    overshoot: Option<(usize, i16)>,
}

/// Walks the parameter section from `start` (records chained by their offsets, the walk
/// ending at a record of name length or group id 0, at an offset of 0, or at `end`), checking
/// that every record lies inside the section.
fn walk_parameters(b: Bytes<'_>, start: usize, end: usize) -> Result<Walked, RecordingError> {
    let at_fault = |at: usize, reason: String| RecordingError::Malformed {
        part: Part::Parameter { at },
        reason,
    };
    let short = |at: usize, what: &str| {
        at_fault(
            at,
            format!("the record's {what} runs past the parameter section's end (byte {end})"),
        )
    };
    let mut groups: Vec<(i8, String)> = Vec::new();
    let mut raw: Vec<(i8, Param)> = Vec::new();
    let mut i = start + 4;
    let mut last_end = i;
    let mut overshoot = None;
    while i + 2 <= end {
        let (Some(name_byte), Some(id_byte)) = (b.byte(i), b.byte(i + 1)) else {
            break;
        };
        let id = i8::from_ne_bytes([id_byte]);
        if name_byte == 0 || id == 0 {
            break;
        }
        let name_len = usize::from(i8::from_ne_bytes([name_byte]).unsigned_abs());
        let name = i + 2..i + 2 + name_len;
        let word = name.end;
        if word + 2 > end {
            return Err(short(i, "name"));
        }
        let name_text = latin1(b.bytes.get(name).unwrap_or_default()).to_ascii_uppercase();
        let offset = b.i16(word).unwrap_or(0);
        let after = if id < 0 {
            let description = word + 2;
            let Some(d_len) = b.byte(description).filter(|_| description < end) else {
                return Err(short(i, "description"));
            };
            let after = description + 1 + usize::from(d_len);
            if after > end {
                return Err(short(i, "description"));
            }
            groups.push((id.saturating_neg(), name_text));
            after
        } else {
            let (Some(kind_byte), Some(dims_len)) = (b.byte(word + 2), b.byte(word + 3)) else {
                return Err(short(i, "type"));
            };
            if word + 4 > end {
                return Err(short(i, "type"));
            }
            let kind = i8::from_ne_bytes([kind_byte]);
            let size = match kind {
                -1 | 1 => 1usize,
                2 => 2,
                4 => 4,
                other => {
                    return Err(at_fault(
                        i,
                        format!(
                            "the parameter \"{name_text}\" has data type {other}; C3D's are \
                             -1, 1, 2 and 4"
                        ),
                    ))
                }
            };
            let dims_range = word + 4..word + 4 + usize::from(dims_len);
            if dims_range.end > end {
                return Err(short(i, "dimensions"));
            }
            let dims: Vec<usize> = b
                .bytes
                .get(dims_range.clone())
                .unwrap_or_default()
                .iter()
                .map(|&d| usize::from(d))
                .collect();
            // At most 255 dimensions of at most 255 each: checked, the product stays in
            // range only for data that can lie inside the section.
            let count = dims
                .iter()
                .try_fold(1usize, |acc, &d| acc.checked_mul(d))
                .and_then(|n| n.checked_mul(size))
                .filter(|&n| n <= end)
                .ok_or_else(|| short(i, "data"))?;
            let data = dims_range.end..dims_range.end + count;
            let description = data.end;
            let Some(d_len) = b.byte(description).filter(|_| description < end) else {
                return Err(short(i, "data and description"));
            };
            let after = description + 1 + usize::from(d_len);
            if after > end {
                return Err(short(i, "description"));
            }
            raw.push((
                id,
                Param {
                    group: String::new(),
                    name: name_text,
                    kind,
                    dims,
                    data,
                },
            ));
            after
        };
        last_end = after;
        if offset == 0 {
            break;
        }
        // A negative offset would walk back over records already read: no peer reads on.
        let Ok(forward) = usize::try_from(offset) else {
            return Err(at_fault(
                i,
                format!(
                    "the record's offset to the next is {offset}: it points back, where the \
                     records chain forward (the section ends with a zero byte)"
                ),
            ));
        };
        let next = word + forward;
        if next + 2 > end {
            // As c3d reads it: the record takes the rest of the section, and is the last.
            overshoot = Some((i, offset));
            break;
        }
        // Always forward: the offset counts from its own word, which lies past `i`.
        i = next;
    }
    let group_name = |id: i8| {
        groups
            .iter()
            .find(|(g, _)| *g == id)
            .map_or_else(|| id.to_string(), |(_, name)| name.clone())
    };
    let params = raw
        .into_iter()
        .map(|(id, param)| Param {
            group: group_name(id),
            ..param
        })
        .collect();
    Ok(Walked {
        params,
        last_end,
        overshoot,
    })
}

/// The mean of a role's points in each frame; missing where any of them is missing.
fn mean_of(columns: &[Vec<Option<Point>>], frames: usize) -> Vec<Option<Point>> {
    let n = columns.len() as f64;
    (0..frames)
        .map(|f| {
            let mut sum = [0.0; 3];
            for column in columns {
                let p = (*column.get(f)?)?;
                for (s, c) in sum.iter_mut().zip(p) {
                    *s += c;
                }
            }
            Some(sum.map(|s| s / n))
        })
        .collect()
}

/// A single-precision number as the double of its shortest decimal (`0.01`, not
/// `0.009999999776482582`): what the file's writer meant, and what a person reads.
fn shortest(value: f32) -> f64 {
    value.to_string().parse().unwrap_or(f64::from(value))
}

/// Bytes as characters, one each (C3D text is ASCII; anything above is taken as Latin-1).
fn latin1(bytes: &[u8]) -> String {
    bytes.iter().map(|&b| char::from(b)).collect()
}

/// A label without its trailing padding (spaces and NULs, as C3D pads fixed-width text).
fn trim_padding(text: &str) -> &str {
    text.trim_end_matches([' ', '\0'])
}

fn header(reason: String) -> RecordingError {
    RecordingError::Malformed {
        part: Part::Header,
        reason,
    }
}

fn truncated(part: &str, needed: usize, found: usize) -> RecordingError {
    RecordingError::Truncated {
        part: part.to_string(),
        needed,
        found,
    }
}
