//! A C3D writer laid out from the specification (<https://www.c3d.org>, "The C3D File
//! Format User Guide"), independent of the reader under test: for files the Python `c3d`
//! package cannot write (DEC and MIPS processors, more than 255 labels, header events, broken
//! files) and for the benchmark's large file.
//!
//! A file is a 512-byte header, a parameter section from block `param_block` (groups and
//! parameters chained by offsets), and the data from the block the header names: per frame,
//! each point's x, y, z and fourth word (residual and camera mask; negative = invalid), then
//! the analog samples.

#![allow(dead_code)]

/// The processor format, as the parameter section's fourth byte gives it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Proc {
    Intel = 84,
    Dec = 85,
    Mips = 86,
}

impl Proc {
    fn u16(self, v: u16) -> [u8; 2] {
        match self {
            Proc::Mips => v.to_be_bytes(),
            _ => v.to_le_bytes(),
        }
    }

    fn f32(self, v: f32) -> [u8; 4] {
        match self {
            Proc::Intel => v.to_le_bytes(),
            Proc::Mips => v.to_be_bytes(),
            Proc::Dec => dec_bytes(v),
        }
    }
}

/// A VAX F-float: the IEEE bits of `4 v` with the two 16-bit words swapped (exponent bias
/// 129 against IEEE's 127, and a mantissa read as 0.1f rather than 1.f).
pub fn dec_bytes(v: f32) -> [u8; 4] {
    if v == 0.0 {
        return [0; 4];
    }
    let a = (4.0 * v).to_le_bytes();
    [a[2], a[3], a[0], a[1]]
}

/// A parameter's value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// int16s with their dimensions (empty for a scalar).
    Int(Vec<i16>, Vec<u8>),
    /// floats with their dimensions.
    Float(Vec<f32>, Vec<u8>),
    /// Strings padded to one width: dimensions `[width, n]`.
    Strings(Vec<String>),
    /// Raw: data type, dimensions, bytes as stored.
    Raw(i8, Vec<u8>, Vec<u8>),
}

/// What to write.
#[derive(Debug, Clone)]
pub struct Spec {
    pub processor: Proc,
    /// `POINT:SCALE` and the header's: negative for floating-point points.
    pub scale: f32,
    /// `POINT:RATE`, Hz.
    pub rate: f32,
    /// The header's rate when it is to differ from `POINT:RATE`.
    pub header_rate: Option<f32>,
    pub labels: Vec<String>,
    /// Per frame, per point; `None` writes an invalid point (fourth word `invalid_word`).
    pub frames: Vec<Vec<Option<[f32; 3]>>>,
    /// The residual byte of valid points.
    pub residual: u8,
    /// The camera mask of valid points (7 bits).
    pub cameras: u8,
    /// The fourth word of invalid points (default −1).
    pub invalid_word: i16,
    /// The fourth word of valid points, when it is to be other than the residual and camera
    /// mask (a writer that flags every point invalid while storing it: −1).
    pub valid_word: Option<i16>,
    /// Analog channels, one sample each per frame (written as zeros).
    pub analog_channels: usize,
    /// `POINT:UNITS`; `None` leaves the parameter out.
    pub units: Option<String>,
    pub first_frame: u16,
    /// The parameter section's block (1-based; 2 in almost every file).
    pub param_block: u8,
    /// The header's events (label, seconds from the file's first frame), at most 18.
    pub header_events: Vec<(String, f32)>,
    /// Further parameters (group, name, value); a group not yet written is added.
    pub extra: Vec<(String, String, Value)>,
    /// Standard parameters to leave out (group, name).
    pub omit: Vec<(String, String)>,
    /// Write the last parameter's offset as 0 (the specification's end mark) rather than
    /// pointing past it.
    pub zero_last_offset: bool,
}

impl Spec {
    /// Floating-point points in mm at 100 Hz, Intel.
    pub fn new(labels: &[&str], frames: Vec<Vec<Option<[f32; 3]>>>) -> Spec {
        Spec {
            processor: Proc::Intel,
            scale: -0.1,
            rate: 100.0,
            header_rate: None,
            labels: labels.iter().map(|l| l.to_string()).collect(),
            frames,
            residual: 7,
            cameras: 0b0011,
            invalid_word: -1,
            valid_word: None,
            analog_channels: 0,
            units: Some("mm".to_string()),
            first_frame: 1,
            param_block: 2,
            header_events: Vec::new(),
            extra: Vec::new(),
            omit: Vec::new(),
            zero_last_offset: true,
        }
    }

    fn points(&self) -> usize {
        self.frames.first().map_or(self.labels.len(), Vec::len)
    }
}

/// The standard parameters of `spec`, then its extras, as (group, name, value).
fn parameters(spec: &Spec) -> Vec<(String, String, Value)> {
    let s = |g: &str, n: &str, v: Value| (g.to_string(), n.to_string(), v);
    let frames = spec.frames.len();
    let mut params = vec![
        s(
            "POINT",
            "USED",
            Value::Int(vec![spec.points() as i16], vec![]),
        ),
        s(
            "POINT",
            "FRAMES",
            Value::Int(vec![frames as u16 as i16], vec![]),
        ),
        s("POINT", "SCALE", Value::Float(vec![spec.scale], vec![])),
        s("POINT", "RATE", Value::Float(vec![spec.rate], vec![])),
        // Its value is the data's block, set once the section's length is known.
        s("POINT", "DATA_START", Value::Int(vec![0], vec![])),
    ];
    if let Some(units) = &spec.units {
        params.push(s("POINT", "UNITS", Value::Strings(vec![units.clone()])));
    }
    for (i, chunk) in spec.labels.chunks(255).enumerate() {
        let name = if i == 0 {
            "LABELS".to_string()
        } else {
            format!("LABELS{}", i + 1)
        };
        params.push(s("POINT", &name, Value::Strings(chunk.to_vec())));
    }
    let channels = spec.analog_channels;
    params.push(s(
        "ANALOG",
        "USED",
        Value::Int(vec![channels as i16], vec![]),
    ));
    if channels > 0 {
        let n = channels as u8;
        let labels = (1..=channels).map(|c| format!("CH{c}")).collect();
        params.extend([
            s("ANALOG", "LABELS", Value::Strings(labels)),
            s("ANALOG", "RATE", Value::Float(vec![spec.rate], vec![])),
            s("ANALOG", "GEN_SCALE", Value::Float(vec![1.0], vec![])),
            s(
                "ANALOG",
                "SCALE",
                Value::Float(vec![1.0; channels], vec![n]),
            ),
            s("ANALOG", "OFFSET", Value::Int(vec![0; channels], vec![n])),
            s(
                "ANALOG",
                "UNITS",
                Value::Strings(vec!["V".to_string(); channels]),
            ),
        ]);
    }
    params.retain(|(g, n, _)| !spec.omit.iter().any(|(og, on)| og == g && on == n));
    params.extend(spec.extra.iter().cloned());
    params
}

/// Type, dimensions and stored bytes of a value.
fn encode(value: &Value, p: Proc) -> (i8, Vec<u8>, Vec<u8>) {
    match value {
        Value::Int(v, dims) => (
            2,
            dims.clone(),
            v.iter().flat_map(|&x| p.u16(x as u16)).collect(),
        ),
        Value::Float(v, dims) => (4, dims.clone(), v.iter().flat_map(|&x| p.f32(x)).collect()),
        Value::Strings(v) => {
            let width = v.iter().map(String::len).max().unwrap_or(1).max(1);
            let bytes = v
                .iter()
                .flat_map(|t| format!("{t:<width$}").into_bytes())
                .collect();
            let dims = if v.len() == 1 {
                vec![width as u8]
            } else {
                vec![width as u8, v.len() as u8]
            };
            (-1, dims, bytes)
        }
        Value::Raw(kind, dims, bytes) => (*kind, dims.clone(), bytes.clone()),
    }
}

/// The file's bytes.
pub fn write(spec: &Spec) -> Vec<u8> {
    let p = spec.processor;
    let params = parameters(spec);
    let mut group_names: Vec<String> = Vec::new();
    for (g, _, _) in &params {
        if !group_names.contains(g) {
            group_names.push(g.clone());
        }
    }
    let mut section = vec![1u8, 0x50, 0, p as u8];
    for (i, name) in group_names.iter().enumerate() {
        let id = (i + 1) as i8;
        section.push(name.len() as u8);
        section.push((-id) as u8);
        section.extend(name.as_bytes());
        section.extend(p.u16(3)); // offset word, description length, no description
        section.push(0);
    }
    let mut data_start_at = None;
    for (k, (g, name, value)) in params.iter().enumerate() {
        let id = group_names.iter().position(|n| n == g).unwrap_or(0) + 1;
        let (kind, dims, data) = encode(value, p);
        section.push(name.len() as u8);
        section.push(id as u8);
        section.extend(name.as_bytes());
        let offset = 2 + 1 + 1 + dims.len() + data.len() + 1;
        let last = k + 1 == params.len();
        let offset = if last && spec.zero_last_offset {
            0
        } else {
            offset
        };
        section.extend(p.u16(offset as u16));
        section.push(kind as u8);
        section.push(dims.len() as u8);
        section.extend(&dims);
        if g == "POINT" && name == "DATA_START" {
            data_start_at = Some(section.len());
        }
        section.extend(&data);
        section.push(0);
    }
    let param_blocks = section.len().div_ceil(512).max(1);
    section[2] = param_blocks as u8;
    section.resize(512 * param_blocks, 0);
    let param_block = usize::from(spec.param_block.max(2));
    let data_block = param_block + param_blocks;
    if let Some(at) = data_start_at {
        section[at..at + 2].copy_from_slice(&p.u16(data_block as u16));
    }

    let mut header = vec![0u8; 512];
    let mut word = |n: usize, v: u16| header[2 * n - 2..2 * n].copy_from_slice(&p.u16(v));
    word(2, spec.points() as u16);
    word(3, spec.analog_channels as u16);
    word(4, spec.first_frame);
    word(
        5,
        spec.first_frame + spec.frames.len().saturating_sub(1) as u16,
    );
    word(9, data_block as u16);
    word(10, 1);
    if !spec.header_events.is_empty() {
        word(150, 12345);
        word(151, spec.header_events.len() as u16);
    }
    header[0] = spec.param_block.max(2);
    header[1] = 0x50;
    header[12..16].copy_from_slice(&p.f32(spec.scale));
    header[20..24].copy_from_slice(&p.f32(spec.header_rate.unwrap_or(spec.rate)));
    for (i, (label, t)) in spec.header_events.iter().enumerate() {
        header[304 + 4 * i..308 + 4 * i].copy_from_slice(&p.f32(*t));
        let mut l = format!("{label:<4}").into_bytes();
        l.truncate(4);
        header[396 + 4 * i..400 + 4 * i].copy_from_slice(&l);
    }

    let mut file = header;
    file.resize(512 * (param_block - 1), 0);
    file.extend(section);
    let float = spec.scale <= 0.0;
    let word4 = spec
        .valid_word
        .unwrap_or((i16::from(spec.cameras & 0x7f) << 8) | i16::from(spec.residual));
    for frame in &spec.frames {
        for point in frame {
            let (xyz, w) = match point {
                Some(xyz) => (*xyz, word4),
                None => ([0.0; 3], spec.invalid_word),
            };
            if float {
                for c in xyz {
                    file.extend(p.f32(c));
                }
                file.extend(p.f32(f32::from(w)));
            } else {
                for c in xyz {
                    file.extend(p.u16((c / spec.scale).round() as i16 as u16));
                }
                file.extend(p.u16(w as u16));
            }
        }
        for _ in 0..spec.analog_channels {
            if float {
                file.extend(p.f32(0.0));
            } else {
                file.extend(p.u16(0));
            }
        }
    }
    let blocks = file.len().div_ceil(512);
    file.resize(512 * blocks, 0);
    file
}

/// Marker `m` in frame `f`, mm: a formula exact in single precision and on a 0.25 mm grid.
pub fn coordinate(m: usize, f: usize) -> [f32; 3] {
    let (m, f) = (m as f32, f as f32);
    [
        100.0 * (m + 1.0) + 1.5 * f,
        -50.0 * (m + 1.0) + 2.25 * f,
        1000.0 + 10.0 * m - 0.75 * f,
    ]
}

/// `points` markers over `frames` frames at [`coordinate`], all valid.
pub fn grid(points: usize, frames: usize) -> Vec<Vec<Option<[f32; 3]>>> {
    (0..frames)
        .map(|f| (0..points).map(|m| Some(coordinate(m, f))).collect())
        .collect()
}
