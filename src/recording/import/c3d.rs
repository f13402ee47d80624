//! C3D motion-capture files (Qualisys, Vicon) through the `c3dio` crate: markers by label in
//! metres (POINT:UNITS honoured), a negative fourth word as a gap, times from the frame rate and
//! the first frame; analog channels by label at the analog rate, scaled (ANALOG:SCALE, OFFSET
//! and GEN_SCALE, applied by the reader); `Foot Strike` / `Foot Off` events.

use super::{ImportError, error};
use crate::model::Side;
use crate::recording::Event;
use c3dio::C3d;
use std::path::{Path, PathBuf};

/// An opened C3D file.
pub(super) struct C3dData {
    path: PathBuf,
    c3d: C3d,
    /// EVENT:TIMES [s], read from the parameter section (where the reader keeps only the
    /// header's copy of the first 18).
    event_times: Option<Vec<f64>>,
    /// Whether each marker sample was seen (frame-major), from its fourth word as the file
    /// holds it; `None` where the data section could not be read that way.
    seen: Option<Vec<bool>>,
    /// The parameters the file lacked, read as the format's defaults.
    defaulted: Vec<String>,
}

/// One marker's samples: time [s] and position [m], `None` where the marker was not seen.
pub(super) type Marker = Vec<(f64, Option<[f64; 3]>)>;

/// A label as written, without the spaces and NULs that pad it to its field's width.
fn unpadded(label: &str) -> &str {
    label.trim_matches(|c: char| c == '\0' || c.is_whitespace())
}

/// Labels as compared: unpadded, upper case.
fn key(label: &str) -> String {
    unpadded(label).to_uppercase()
}

impl C3dData {
    pub(super) fn open(path: &Path) -> Result<Self, ImportError> {
        Self::from_bytes(path, &super::read_input(path)?)
    }

    /// Parses the contents of a C3D file (`path` names it in messages); parameters it
    /// lacks that the format gives defaults for are read as those defaults (and named in
    /// [`C3dData::defaulted`]).
    pub(super) fn from_bytes(path: &Path, bytes: &[u8]) -> Result<Self, ImportError> {
        // The layouts c3dio misreads, mended in one copy of the file at most.
        let mut file = std::borrow::Cow::Borrowed(bytes);
        if let Some(moved) = super::c3d_defaults::parameters_at_block_2(&file) {
            file = std::borrow::Cow::Owned(moved);
        }
        if let Some(word) = super::c3d_defaults::mended_analog_word(&file) {
            file.to_mut()[4..6].copy_from_slice(&word);
        }
        let bytes = &file[..];
        let patched = super::c3d_defaults::with_defaults(bytes);
        let (bytes, defaulted) = match &patched {
            Some((bytes, names)) => (&bytes[..], names.clone()),
            None => (bytes, Vec::new()),
        };
        let mut data = Self::from_complete_bytes(path, bytes)?;
        data.defaulted = defaulted;
        Ok(data)
    }

    /// The parameters the file lacked, read as the format's defaults (`POINT:UNITS`, …).
    pub(super) fn defaulted(&self) -> &[String] {
        &self.defaulted
    }

    fn from_complete_bytes(path: &Path, bytes: &[u8]) -> Result<Self, ImportError> {
        // A C3D file starts with the parameter block's number and the key 0x50.
        if bytes.len() < 512 || bytes[1] != 0x50 {
            return Err(error(path, "not a C3D file (no C3D header)"));
        }
        if !header_fits(bytes) {
            return Err(error(
                path,
                "damaged C3D file: its header claims more frames and markers than the file holds",
            ));
        }
        if !parameter_chain_ends(bytes) {
            return Err(error(
                path,
                "damaged C3D file: its parameter records do not hold together (offsets that point back, too many records, or a parameter larger than the section or of no C3D type)",
            ));
        }
        let c3d = std::panic::catch_unwind(|| C3d::from_bytes(bytes).map_err(|e| format!("{e:?}")))
            .map_err(|_| error(path, "damaged C3D file"))?
            .map_err(|e| error(path, format!("damaged C3D file: {e}")))?;
        let declared = usize::from(c3d.points.last_frame)
            .saturating_sub(usize::from(c3d.points.first_frame))
            + 1;
        if c3d.points.cols() == 0 && c3d.analog.cols() == 0 {
            // Not a short file: its parameters name nothing to read (ezc3d reads nothing
            // either), whatever the header counts.
            let processor = reader_processor(bytes);
            let header = |at: usize| word(bytes, at, processor).unwrap_or(0);
            return Err(error(
                path,
                format!(
                    "no marker and no analog channel can be read from the C3D file's parameters (POINT:USED and ANALOG:USED 0 or unreadable; its header counts {} markers and {} analog words a frame): nothing to import",
                    header(2),
                    header(4)
                ),
            ));
        }
        // An analog-only file (no markers) holds its frames in the analog data.
        let per_frame = usize::from(c3d.analog.samples_per_channel_per_frame.max(1));
        let held = if c3d.points.cols() == 0 {
            c3d.analog.rows() / per_frame
        } else {
            c3d.points.rows()
        };
        if held < declared {
            return Err(error(
                path,
                format!("truncated C3D file: {held} of its {declared} frames are there"),
            ));
        }
        if !(c3d.points.frame_rate.is_finite() && c3d.points.frame_rate > 0.0) {
            return Err(error(
                path,
                format!("the point frame rate is {}", c3d.points.frame_rate),
            ));
        }
        Ok(Self {
            path: path.to_owned(),
            seen: seen_samples(bytes, &c3d),
            event_times: parameter(bytes, "EVENT", "TIMES").and_then(|p| p.times()),
            c3d,
            defaulted: Vec::new(),
        })
    }

    /// Metres per unit of the point data (POINT:UNITS: mm, cm or m, also written out or
    /// cut short, "millimeters", "mete", and padded with NULs or blanks, as ezc3d takes
    /// them).
    fn metres_per_unit(&self) -> Result<f64, ImportError> {
        let units: String = self.c3d.points.units.iter().collect();
        let units = units.trim_matches(|c: char| c == '\0' || c.is_whitespace());
        let units = units.to_lowercase();
        let is = |short: &str, long: &str| {
            units == short
                || (units.len() >= 3 && long.starts_with(&units))
                || (units.len() >= 3 && units.starts_with(long))
        };
        match units.as_str() {
            _ if is("mm", "millimeters") || is("mm", "millimetres") => Ok(1e-3),
            _ if is("cm", "centimeters") || is("cm", "centimetres") => Ok(1e-2),
            _ if is("m", "meters") || is("m", "metres") => Ok(1.0),
            other => Err(error(
                &self.path,
                format!("POINT:UNITS `{other}`: mm, cm or m expected"),
            )),
        }
    }

    /// Time of frame `i` (0 for the file's first) [s].
    fn frame_time(&self, i: usize) -> f64 {
        let points = &self.c3d.points;
        (f64::from(points.first_frame.max(1)) - 1.0 + i as f64) / f64::from(points.frame_rate)
    }

    /// The samples of the marker labelled `label`; a label that several markers share is
    /// refused (which of them is meant cannot be told).
    pub(super) fn marker(&self, label: &str) -> Result<Marker, ImportError> {
        self.marker_at(self.column(&self.c3d.points.labels, label, "marker")?)
    }

    /// The one column of `labels` labelled `label` (a `what`: marker, analog channel).
    fn column(&self, labels: &[String], label: &str, what: &str) -> Result<usize, ImportError> {
        let columns: Vec<usize> = (labels.iter().enumerate())
            .filter(|(_, l)| key(l) == key(label))
            .map(|(k, _)| k)
            .collect();
        match columns[..] {
            [column] => Ok(column),
            [] => Err(error(
                &self.path,
                format!(
                    "no {what} `{label}` (the file has: {})",
                    (labels.iter().map(|l| unpadded(l)))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )),
            _ => Err(error(
                &self.path,
                format!(
                    "{} {what}s are labelled `{label}` (numbers {}); relabel them in the file",
                    columns.len(),
                    (columns.iter().map(|k| (k + 1).to_string()))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )),
        }
    }

    /// The samples of the marker in column `column` (counted from 0).
    pub(super) fn marker_at(&self, column: usize) -> Result<Marker, ImportError> {
        let points = &self.c3d.points;
        let label = points.labels.get(column).map_or("", |l| unpadded(l));
        let scale = self.metres_per_unit()?;
        if column >= points.cols() {
            return Err(error(
                &self.path,
                format!("marker `{label}` is labelled but has no data (damaged file?)"),
            ));
        }
        Ok((0..points.rows())
            .filter_map(|i| points.get(i, column).map(|p| (i, p)))
            .map(|(i, p)| {
                let word_says = (self.seen.as_ref())
                    .and_then(|seen| seen.get(i * points.cols() + column).copied())
                    .unwrap_or(true);
                let seen = word_says && p.point.iter().all(|x| x.is_finite());
                let at = p.point.map(|x| f64::from(x) * scale);
                (self.frame_time(i), seen.then_some(at))
            })
            .collect())
    }

    /// The samples of the analog channel labelled `label`, scaled, at the analog rate (a
    /// label that several channels share is refused).
    pub(super) fn analog(&self, label: &str) -> Result<Vec<(f64, f64)>, ImportError> {
        self.analog_at(self.column(&self.c3d.analog.labels, label, "analog channel")?)
    }

    /// The samples of the analog channel in column `column` (counted from 0).
    pub(super) fn analog_at(&self, column: usize) -> Result<Vec<(f64, f64)>, ImportError> {
        let analog = &self.c3d.analog;
        let label = analog.labels.get(column).map_or("", |l| unpadded(l));
        let per_frame = usize::from(analog.samples_per_channel_per_frame.max(1));
        let rate = f64::from(self.c3d.points.frame_rate) * per_frame as f64;
        let start = self.frame_time(0);
        if column >= analog.cols() {
            return Err(error(
                &self.path,
                format!("analog channel `{label}` is labelled but has no data (damaged file?)"),
            ));
        }
        Ok((0..analog.rows())
            .filter_map(|j| analog.get(j, column).map(|v| (start + j as f64 / rate, *v)))
            .collect())
    }

    /// The labels of the markers and of the analog channels.
    pub(super) fn labels(&self) -> (Vec<String>, Vec<String>) {
        let unpadded = |labels: &[String]| labels.iter().map(|l| unpadded(l).to_owned()).collect();
        (
            unpadded(&self.c3d.points.labels),
            unpadded(&self.c3d.analog.labels),
        )
    }

    /// Stroke starts (`Foot Strike`) and lift-offs (`Foot Off`) of the left and right skate.
    pub(super) fn events(&self) -> Vec<Event> {
        let mut out = Vec::new();
        for (k, e) in self.c3d.events.iter().enumerate() {
            let side = match key(&e.context).as_str() {
                "LEFT" => Side::Left,
                "RIGHT" => Side::Right,
                _ => continue,
            };
            let t = (self.event_times.as_ref())
                .and_then(|times| times.get(k).copied())
                .unwrap_or(f64::from(e.time));
            match key(&e.label).as_str() {
                "FOOT STRIKE" => out.push(Event::Stroke { t, side }),
                "FOOT OFF" => out.push(Event::LiftOff { t, side }),
                _ => {}
            }
        }
        out
    }
}

/// A parameter's data as read from the parameter section.
struct Parameter {
    /// 4 for floats, 2 for 16-bit integers, 1 for bytes, -1 for characters.
    kind: i8,
    dimensions: Vec<usize>,
    data: Vec<u8>,
    /// The processor type: 84 Intel, 85 DEC, 86 MIPS (big-endian).
    processor: u8,
}

impl Parameter {
    /// The floats of the parameter.
    fn floats(&self) -> Option<Vec<f32>> {
        (self.kind == 4).then(|| {
            (self.data.chunks_exact(4))
                .map(|b| float([b[0], b[1], b[2], b[3]], self.processor))
                .collect()
        })
    }

    /// EVENT:TIMES as seconds: (minutes, seconds) pairs.
    fn times(&self) -> Option<Vec<f64>> {
        let floats = self.floats()?;
        (self.dimensions.first() == Some(&2)).then(|| {
            (floats.chunks_exact(2))
                .map(|m| 60.0 * f64::from(m[0]) + f64::from(m[1]))
                .collect()
        })
    }
}

/// Parameter `group:name` from the parameter section of C3D `bytes` (C3D User Guide,
/// "The parameter section"); `None` where it is missing or the section is damaged.
fn parameter(bytes: &[u8], group: &str, name: &str) -> Option<Parameter> {
    let start = (usize::from(*bytes.first()?).checked_sub(1)?) * 512;
    let head = bytes.get(start..start + 4)?;
    let (blocks, processor) = (usize::from(head[2]), head[3]);
    let end = (start + blocks * 512).min(bytes.len());
    let word = |at: usize| word(bytes, at, processor).map(|w| w as i16);
    let mut groups: Vec<(i8, String)> = Vec::new();
    let mut found: Vec<(i8, String, Parameter)> = Vec::new();
    let mut at = start + 4;
    while at + 2 <= end {
        let length = usize::from((*bytes.get(at)? as i8).unsigned_abs());
        let id = *bytes.get(at + 1)? as i8;
        if length == 0 || id == 0 {
            break;
        }
        let label = String::from_utf8_lossy(bytes.get(at + 2..at + 2 + length)?).to_uppercase();
        let next_at = at + 2 + length;
        let offset = word(next_at)?;
        if id < 0 {
            groups.push((-id, label));
        } else {
            let body = next_at + 2;
            let kind = *bytes.get(body)? as i8;
            let ndims = usize::from(*bytes.get(body + 1)?);
            let dimensions: Vec<usize> = (bytes.get(body + 2..body + 2 + ndims)?)
                .iter()
                .map(|d| usize::from(*d))
                .collect();
            let count: usize = (dimensions.iter())
                .try_fold(1usize, |n, d| n.checked_mul(*d))?
                .max(1);
            let size = usize::from(kind.unsigned_abs()).checked_mul(count)?;
            let data_at = body + 2 + ndims;
            let data = bytes.get(data_at..data_at + size)?.to_vec();
            let parameter = Parameter {
                kind,
                dimensions,
                data,
                processor,
            };
            found.push((id, label, parameter));
        }
        if offset <= 0 {
            break;
        }
        at = next_at + usize::try_from(offset).ok()?;
    }
    let group_id = groups.iter().find(|(_, g)| g.trim() == group)?.0;
    (found.into_iter())
        .find(|(id, label, _)| *id == group_id && label.trim() == name)
        .map(|(_, _, p)| p)
}

/// Whether the parameter records of a C3D file hold together: followed by their offsets as the reader
/// follows them (from byte 512 up to the data's first block; an offset counts from its own
/// position), only ever move forward and are at most [`MAX_PARAMETERS`], so that reading them
/// ends soon. A damaged offset that points back makes the reader loop and grow without
/// bound; tiny offsets make it read millions of records.
fn parameter_chain_ends(bytes: &[u8]) -> bool {
    let processor = reader_processor(bytes);
    let u16_at = |b: &[u8], at: usize| word(b, at, processor).map(usize::from);
    let Some(data_start) = u16_at(bytes, 16) else {
        return true;
    };
    let end = (512 * data_start.saturating_sub(1)).min(bytes.len());
    let Some(section) = bytes.get(512..end) else {
        return true;
    };
    let mut index = 4;
    for _ in 0..=MAX_PARAMETERS {
        if index + 1 >= section.len() || section[index + 1] as i8 == 0 {
            return true;
        }
        // A name of -128 characters has no absolute value in an i8 (the reader's index
        // would run backwards).
        if section[index] == 0x80 {
            return false;
        }
        let name = usize::from((section[index] as i8).unsigned_abs());
        let at = index + 2 + name;
        let Some(offset) = u16_at(section, at) else {
            return true;
        };
        let next = at + offset;
        if next <= index {
            return false;
        }
        // A parameter (a positive id; groups have negative ones) holds `ndims` dimensions and
        // its data of a C3D type (-1 char, 1 byte, 2 int16, 4 float), all within the section.
        if section[index + 1] as i8 > 0 {
            let body = at + 2;
            let (Some(&kind), Some(&ndims)) = (section.get(body), section.get(body + 1)) else {
                return false;
            };
            let Some(dims) = section.get(body + 2..body + 2 + usize::from(ndims)) else {
                return false;
            };
            // Counted without overflow: a damaged dimension list can claim 255⁹ elements.
            let size = (dims.iter()).try_fold(usize::from((kind as i8).unsigned_abs()), |n, &d| {
                n.checked_mul(usize::from(d))
            });
            let fits =
                size.is_some_and(|size| body + 2 + usize::from(ndims) + size <= section.len());
            if ![-1, 1, 2, 4].contains(&(kind as i8)) || !fits {
                return false;
            }
        }
        index = next;
    }
    false
}

/// Most parameter records a C3D file may have (real ones have a few hundred).
const MAX_PARAMETERS: usize = 20_000;

/// Whether the header's frame range and marker count fit the file: the reader sizes its
/// grid from them before it reads a sample (a last frame before the first wraps around to
/// 65 536 frames), at 8 bytes a marker and frame at the least.
fn header_fits(bytes: &[u8]) -> bool {
    let processor = reader_processor(bytes);
    let word = |at: usize| word(bytes, at, processor).map(usize::from);
    let (Some(markers), Some(first), Some(last)) = (word(2), word(6), word(8)) else {
        return false;
    };
    last >= first && (last - first + 1) * markers.max(1) * 8 <= bytes.len() + 8 * markers
}

/// A float in the format of C3D `processor` (86 MIPS: big-endian IEEE; 85 DEC: F-float;
/// else little-endian IEEE).
pub(super) fn float(b: [u8; 4], processor: u8) -> f32 {
    match processor {
        86 => f32::from_be_bytes(b),
        // DEC F-float: the 16-bit halves swapped, and the exponent off by 2.
        85 => f32::from_le_bytes([b[2], b[3], b[0], b[1]]) / 4.0,
        _ => f32::from_le_bytes(b),
    }
}

/// Whether each marker sample was seen, frame by frame, by the fourth word of its record
/// (C3D User Guide, "3D point data"): a negative word marks a sample not seen; otherwise
/// its high byte is the mask of the cameras that saw it and its low byte the residual. In
/// a float file the word is the float's value. Read here because c3dio 0.8 takes the low
/// byte alone as a signed residual (a residual byte of 128 or more reads as a gap) and
/// drops the word's sign (a word of −32768 reads as seen).
fn seen_samples(bytes: &[u8], c3d: &C3d) -> Option<Vec<bool>> {
    let processor = reader_processor(bytes);
    let data_start = usize::from(word(bytes, 16, processor)?).checked_sub(1)? * 512;
    let points = &c3d.points;
    let w = match points.format {
        c3dio::DataFormat::Float => 4,
        c3dio::DataFormat::Integer => 2,
    };
    let markers = points.cols();
    let frame = markers * 4 * w + usize::from(c3d.analog.samples_per_frame) * w;
    let mut seen = Vec::with_capacity(points.rows() * markers);
    for i in 0..points.rows() {
        for j in 0..markers {
            let at = data_start + i * frame + j * 4 * w + 3 * w;
            let fourth = bytes.get(at..at + w)?;
            let negative = match w {
                4 => float(fourth.try_into().ok()?, processor) < 0.0,
                _ => (word(fourth, 0, processor)? as i16) < 0,
            };
            seen.push(!negative);
        }
    }
    Some(seen)
}

/// The 16-bit word at `at`, in the byte order of C3D `processor` (86: MIPS, big-endian;
/// Intel and DEC little-endian).
pub(super) fn word(bytes: &[u8], at: usize, processor: u8) -> Option<u16> {
    let w = bytes.get(at..at + 2)?;
    Some(match processor {
        86 => u16::from_be_bytes([w[0], w[1]]),
        _ => u16::from_le_bytes([w[0], w[1]]),
    })
}

/// The processor type as c3dio reads it: from the parameter section's header, which it takes
/// to start at byte 512.
pub(super) fn reader_processor(bytes: &[u8]) -> u8 {
    bytes.get(512 + 3).copied().unwrap_or(84)
}
