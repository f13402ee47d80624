//! Parameters that the C3D format gives defaults for, added to a file that lacks them
//! before c3dio reads it (c3dio 0.8 refuses such files: "ParameterNotFound"). ezc3d reads
//! them with the same defaults: POINT:UNITS `mm`, POINT:FRAMES the header's frame count;
//! ANALOG:UNITS blank, ANALOG:RATE the
//! point rate times the analog samples per frame, ANALOG:GEN_SCALE 1, ANALOG:SCALE 1 and
//! ANALOG:OFFSET 0 per channel. The records go at the end of the parameter section (C3D
//! User Guide, "The parameter section"), which grows by whole blocks where it is full.
//! A parameter section that starts after block 2 is moved there first
//! ([`parameters_at_block_2`]): c3dio reads it from block 2 only; a header that gives the
//! analog channel count where the samples per frame belong is mended
//! ([`mended_analog_word`]).

use super::c3d::{float, reader_processor, word};

/// A parameter or group record as the section holds it.
struct Record {
    /// Where it starts in the section.
    start: usize,
    /// Negative for a group, else the group's number.
    group: i8,
    name: String,
}

/// Longest chain of records followed (real files have a few hundred).
const MAX_RECORDS: usize = 20_000;

/// The records of the parameter `section` (its first 4 bytes the section header) and
/// where the chain ends, as c3dio follows it; `None` where it does not end cleanly.
fn records(section: &[u8], processor: u8) -> Option<(Vec<Record>, usize)> {
    records_until(section, processor, false)
}

/// [`records`], where `zero_ends` also takes a record whose offset is 0 as the last (as
/// the C3D User Guide has it; c3dio does not, so records are never added after one).
fn records_until(section: &[u8], processor: u8, zero_ends: bool) -> Option<(Vec<Record>, usize)> {
    let mut out = Vec::new();
    let mut index = 4;
    for _ in 0..MAX_RECORDS {
        if index + 1 >= section.len() || section[index + 1] as i8 == 0 {
            return (index <= section.len()).then_some((out, index));
        }
        let length = usize::from((section[index] as i8).unsigned_abs());
        let name = section.get(index + 2..index + 2 + length)?;
        let at = index + 2 + length;
        let offset = usize::from(word(section, at, processor)?);
        out.push(Record {
            start: index,
            group: section[index + 1] as i8,
            name: String::from_utf8_lossy(name).trim().to_uppercase(),
        });
        if offset == 0 && zero_ends {
            return Some((out, index));
        }
        if offset == 0 || at + offset <= index {
            return None;
        }
        index = at + offset;
    }
    None
}

/// A 16-bit word in the byte order of `processor` (the inverse of [`word`]).
fn u16_bytes(value: u16, processor: u8) -> [u8; 2] {
    match processor {
        86 => value.to_be_bytes(),
        _ => value.to_le_bytes(),
    }
}

/// A float in the format of `processor` (the inverse of [`float`]).
fn float_bytes(value: f32, processor: u8) -> [u8; 4] {
    match processor {
        86 => value.to_be_bytes(),
        85 => {
            let b = (value * 4.0).to_le_bytes();
            [b[2], b[3], b[0], b[1]]
        }
        _ => value.to_le_bytes(),
    }
}

/// A parameter's type, dimensions and data.
struct Value {
    kind: i8,
    dimensions: Vec<u8>,
    data: Vec<u8>,
}

impl Value {
    fn text(words: &[&str], width: usize) -> Self {
        let data = (words.iter())
            .flat_map(|w| format!("{w:<width$}").into_bytes().into_iter().take(width))
            .collect();
        let dimensions = if words.len() == 1 {
            vec![width as u8]
        } else {
            vec![width as u8, words.len() as u8]
        };
        Self {
            kind: -1,
            dimensions,
            data,
        }
    }

    fn floats(values: &[f32], processor: u8) -> Self {
        let data = values.iter().flat_map(|v| float_bytes(*v, processor));
        Self::numbers(4, values.len(), data.collect())
    }

    fn integers(values: &[i16], processor: u8) -> Self {
        let data = values.iter().flat_map(|v| u16_bytes(*v as u16, processor));
        Self::numbers(2, values.len(), data.collect())
    }

    /// `count` numbers of C3D type `kind` as `data`: a scalar, or a list of one dimension.
    fn numbers(kind: i8, count: usize, data: Vec<u8>) -> Self {
        let dimensions = if count == 1 {
            vec![]
        } else {
            vec![count as u8]
        };
        Self {
            kind,
            dimensions,
            data,
        }
    }

    /// The record of parameter `name` in group `group`.
    fn record(&self, group: i8, name: &str, processor: u8) -> Vec<u8> {
        let mut out = vec![name.len() as u8, group as u8];
        out.extend(name.as_bytes());
        let size = 2 + 2 + self.dimensions.len() + self.data.len() + 1;
        out.extend(u16_bytes(size as u16, processor));
        out.push(self.kind as u8);
        out.push(self.dimensions.len() as u8);
        out.extend(&self.dimensions);
        out.extend(&self.data);
        out.push(0);
        out
    }
}

/// The file with its parameter section moved to block 2, where c3dio 0.8 reads it whatever
/// the header's first byte says. The format lets the section start later (c3d.org's
/// `TESTBPI` puts it at block 11, Vicon's analysis sample at block 3), with the blocks
/// before it unused. `None` where it starts at block 2 already, or where the header's
/// parameter and data blocks do not hold together (the checks after this say so).
pub(super) fn parameters_at_block_2(bytes: &[u8]) -> Option<Vec<u8>> {
    let first = usize::from(*bytes.first()?);
    if first <= 2 || bytes.get(1) != Some(&0x50) {
        return None;
    }
    let section = (first - 1) * 512;
    let processor = *bytes.get(section + 3)?;
    let data_block = usize::from(word(bytes, 16, processor)?);
    if data_block <= first {
        return None;
    }
    let data = (data_block - 1) * 512;
    let parameters = bytes.get(section..data)?;
    let moved_data_block = u16::try_from(2 + (data_block - first)).ok()?;
    let mut out = Vec::with_capacity(bytes.len() - (section - 512));
    out.extend(&bytes[..512]);
    out[0] = 2;
    out[16..18].copy_from_slice(&u16_bytes(moved_data_block, processor));
    out.extend(parameters);
    out.extend(&bytes[data..]);
    Some(out)
}

/// The header's analog word (word 3, bytes 4–5: analog samples per frame, all channels
/// together) as it should read, in the file's byte order: ANALOG:USED times the samples per
/// channel per frame (word 10), where a writer put the channel count there instead (The
/// MotionMonitor's sample: 16 for 16 channels at 7 samples a frame) and the data hold the
/// frames that the parameters describe. c3dio takes the word as written and refuses the
/// file; ezc3d reads it by its parameters. `None` where the word is right or the data do not
/// bear the other reading out.
pub(super) fn mended_analog_word(bytes: &[u8]) -> Option<[u8; 2]> {
    let processor = reader_processor(bytes);
    let header = |k: usize| word(bytes, 2 * k, processor).map(usize::from);
    let (points, analog, first, last) = (header(1)?, header(2)?, header(3)?, header(4)?);
    let (data_block, per_channel) = (header(8)?, header(9)?);
    let data_start = data_block.checked_sub(1)? * 512;
    let section = bytes.get(512..data_start)?;
    let (list, _) = records_until(section, processor, true)?;
    let group = (list.iter()).find(|r| r.group < 0 && r.name == "ANALOG")?;
    let channels = used_channels(section, &list, -group.group, processor)?;
    let frames = (last + 1).checked_sub(first)?;
    if per_channel < 2 || channels == 0 || analog != channels {
        return None;
    }
    // Integer data in words, float data (a negative POINT scale) in 4-byte floats.
    let scale = float(bytes.get(12..16)?.try_into().ok()?, processor);
    let value_bytes = if scale < 0.0 { 4 } else { 2 };
    let frame_bytes = (points * 4 + channels * per_channel) * value_bytes;
    if bytes.len() - data_start < frames.checked_mul(frame_bytes)? {
        return None;
    }
    let samples = u16::try_from(channels * per_channel).ok()?;
    Some(u16_bytes(samples, processor))
}

/// The file with the defaults it lacks added, and their names (`POINT:UNITS`, …); `None`
/// when it lacks none or its parameters cannot be followed.
pub(super) fn with_defaults(bytes: &[u8]) -> Option<(Vec<u8>, Vec<String>)> {
    let processor = reader_processor(bytes);
    let data_block = usize::from(word(bytes, 16, processor)?);
    let data_start = data_block.checked_sub(1)? * 512;
    let section = bytes.get(512..data_start)?;
    let (list, end) = records(section, processor)?;
    let group = |name: &str| {
        (list.iter())
            .find(|r| r.group < 0 && r.name == name)
            .map(|r| -r.group)
    };
    let has = |g: i8, name: &str| list.iter().any(|r| r.group == g && r.name == name);
    let mut added: Vec<(i8, &str, Value)> = Vec::new();
    if let Some(point) = group("POINT")
        && !has(point, "UNITS")
    {
        added.push((point, "UNITS", Value::text(&["mm"], 2)));
    }
    // Without POINT:FRAMES c3dio reads no frame at all; the header's frame range is the
    // default (as ezc3d takes it). A range that runs backwards gives none (the header check
    // refuses such a file); the other defaults do not depend on it.
    let (first, last) = (word(bytes, 6, processor)?, word(bytes, 8, processor)?);
    let frames = usize::from(last)
        .checked_sub(usize::from(first))
        .map(|n| n + 1);
    if let Some(point) = group("POINT")
        && !has(point, "FRAMES")
        && let Some(frames) = frames
    {
        let value = match i16::try_from(frames) {
            Ok(n) => Value::integers(&[n], processor),
            Err(_) => Value::floats(&[frames as f32], processor),
        };
        added.push((point, "FRAMES", value));
    }
    let analog_per_frame = usize::from(word(bytes, 4, processor)?);
    if let Some(analog) = group("ANALOG")
        && analog_per_frame > 0
    {
        // Per-channel lists of more than 255 need a second parameter (SCALE2, …): not
        // made here.
        let channels = used_channels(section, &list, analog, processor)?.min(255);
        let per_channel = analog_per_frame / channels.max(1);
        let rate = float(bytes.get(20..24)?.try_into().ok()?, processor);
        let blanks = vec![" "; channels];
        let defaults = [
            ("UNITS", Value::text(&blanks, 1)),
            (
                "RATE",
                Value::floats(&[rate * per_channel as f32], processor),
            ),
            ("GEN_SCALE", Value::floats(&[1.0], processor)),
            ("SCALE", Value::floats(&vec![1.0; channels], processor)),
            ("OFFSET", Value::integers(&vec![0; channels], processor)),
        ];
        for (name, value) in defaults {
            // A per-channel list shorter than the channels (some writers leave SCALE and
            // OFFSET empty) is replaced: the later record is the one read.
            let per_channel = matches!(name, "UNITS" | "SCALE" | "OFFSET");
            let short = per_channel
                && (list.iter())
                    .find(|r| r.group == analog && r.name == name)
                    .and_then(|r| elements(section, r))
                    .is_some_and(|n| n < channels);
            if (!has(analog, name) || short) && channels > 0 {
                added.push((analog, name, value));
            }
        }
    }
    if added.is_empty() {
        return None;
    }
    let records: Vec<u8> = (added.iter())
        .flat_map(|(g, name, value)| value.record(*g, name, processor))
        .chain([0, 0])
        .collect();
    let needed = 512 + end + records.len();
    let blocks = needed.saturating_sub(data_start).div_ceil(512);
    let mut out = bytes[..512 + end].to_vec();
    out.extend(&records);
    out.resize(data_start + blocks * 512, 0);
    out.extend(&bytes[data_start..]);
    if blocks > 0 {
        let block = u16::try_from(data_block + blocks).ok()?;
        out[16..18].copy_from_slice(&u16_bytes(block, processor));
        out[512 + 2] = out[512 + 2].checked_add(u8::try_from(blocks).ok()?)?;
    }
    let names = (added.iter())
        .map(|(g, name, _)| {
            let group = list.iter().find(|r| r.group == -g).map_or("", |r| &r.name);
            format!("{group}:{name}")
        })
        .collect();
    Some((out, names))
}

/// The type byte of `record` (a parameter) and where its dimensions start.
fn body(section: &[u8], record: &Record) -> Option<(i8, usize)> {
    let at = record.start + 2 + record.name.len() + 2;
    Some((*section.get(at)? as i8, at + 1))
}

/// The number of elements of parameter `record` (strings count once each).
fn elements(section: &[u8], record: &Record) -> Option<usize> {
    let (kind, at) = body(section, record)?;
    let ndims = usize::from(*section.get(at)?);
    let dims = section.get(at + 1..at + 1 + ndims)?;
    let dims = if kind == -1 && !dims.is_empty() {
        &dims[1..]
    } else {
        dims
    };
    // Counted without overflow: a damaged list can claim 255⁹ elements.
    (dims.iter()).try_fold(1usize, |n, d| n.checked_mul(usize::from(*d)))
}

/// ANALOG:USED, the number of analog channels.
fn used_channels(section: &[u8], list: &[Record], analog: i8, processor: u8) -> Option<usize> {
    let record = list
        .iter()
        .find(|r| r.group == analog && r.name == "USED")?;
    let (kind, at) = body(section, record)?;
    let data = at + 1 + usize::from(*section.get(at)?);
    match kind {
        2 => Some(usize::from(word(section, data, processor)?)),
        1 => Some(usize::from(*section.get(data)?)),
        _ => None,
    }
}
