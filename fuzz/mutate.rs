//! Mutations driven by `arbitrary`'s `Unstructured` (its bytes come from a seeded ChaCha
//! stream, so every case is reproducible from the seed and its index): raw bytes, and
//! structure-aware ones for MCAP (records, chunk contents recompressed with a valid CRC so
//! that damage reaches the message decoders), CSV (cells, rows, header) and JSON (values).

use arbitrary::{Result, Unstructured};

/// Numbers that break parsers: limits, signs, sub-normals, the clock's edges.
const NUMBERS: [f64; 16] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    1e-300,
    1e-320,
    1e300,
    -1e308,
    1.7e308,
    1.5e17,
    2e10,
    1.0000000001,
    4294967296.0,
    9.3e18,
    0.5,
    1e-9,
];

/// Cell texts that break CSV readers.
const CELLS: [&str; 16] = [
    "",
    " ",
    "nan",
    "NaN",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1e-320",
    "0x10",
    "\"",
    "1,2",
    "\u{1b}[31m",
    "\u{0}",
    "9999999999999999999999",
    "-0",
];

/// Integers that break length fields.
const LENGTHS: [u64; 10] = [
    0,
    1,
    8,
    255,
    65_535,
    1 << 31,
    u32::MAX as u64,
    1 << 40,
    i64::MAX as u64,
    u64::MAX,
];

/// One to four raw byte mutations of `data`.
pub fn bytes(u: &mut Unstructured, data: &mut Vec<u8>) -> Result<()> {
    for _ in 0..u.int_in_range(1..=4)? {
        if data.is_empty() {
            data.push(u.arbitrary()?);
            continue;
        }
        let at = u.choose_index(data.len())?;
        match u.int_in_range(0..=7)? {
            0 => data[at] ^= 1 << u.int_in_range(0..=7)?,
            1 => data[at] = *u.choose(&[0, 0xff, 0x7f, 0x80, b'\n', b',', b'"'])?,
            2 => {
                let value = *u.choose(&LENGTHS)?;
                let width = *u.choose(&[2usize, 4, 8])?;
                let end = (at + width).min(data.len());
                data[at..end].copy_from_slice(&value.to_le_bytes()[..end - at]);
            }
            3 => {
                let n = u.int_in_range(1..=16)?;
                let insert: Vec<u8> = (0..n).map(|_| u.arbitrary()).collect::<Result<_>>()?;
                data.splice(at..at, insert);
            }
            4 => {
                let end = (at + u.int_in_range(1..=64)?).min(data.len());
                data.drain(at..end);
            }
            5 => {
                let end = (at + u.int_in_range(1..=64)?).min(data.len());
                let copy = data[at..end].to_vec();
                data.splice(at..at, copy);
            }
            6 => data.truncate(at),
            _ => data[at] = u.arbitrary()?,
        }
    }
    Ok(())
}

/// A record as walked: opcode and body.
type Record = (u8, Vec<u8>);

/// The records of `data` from `start` (opcode, 8-byte length, body), and whatever trails
/// the last whole one.
fn records(data: &[u8], start: usize) -> (Vec<Record>, Vec<u8>) {
    let mut out = Vec::new();
    let mut pos = start;
    while let Some(head) = data.get(pos..pos + 9) {
        let len = u64::from_le_bytes(head[1..9].try_into().expect("8 bytes"));
        let Some(end) = usize::try_from(len)
            .ok()
            .and_then(|l| l.checked_add(pos + 9))
        else {
            break;
        };
        let Some(body) = data.get(pos + 9..end) else {
            break;
        };
        out.push((head[0], body.to_vec()));
        pos = end;
    }
    (out, data[pos.min(data.len())..].to_vec())
}

/// One structural mutation of a list of records: a body's bytes, its length field (by
/// writing the record with another length), its opcode, or the records' order and number.
fn mutate_records(u: &mut Unstructured, list: &mut Vec<Record>) -> Result<Option<(usize, u64)>> {
    if list.is_empty() {
        return Ok(None);
    }
    let k = u.choose_index(list.len())?;
    match u.int_in_range(0..=5)? {
        0 | 1 => bytes(u, &mut list[k].1)?,
        2 => {
            list[k].0 = *u.choose(&[0x00, 0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x09, 0x7f, 0xff])?
        }
        3 => {
            list.remove(k);
        }
        4 => {
            let copy = list[k].clone();
            list.insert(k, copy);
        }
        _ => {
            let delta = *u.choose(&LENGTHS)?;
            return Ok(Some((k, delta)));
        }
    }
    Ok(None)
}

/// Writes records, the `k`-th with its length field replaced by `length` (if given).
fn join_with_length(records: &[Record], length: Option<(usize, u64)>, out: &mut Vec<u8>) {
    for (i, (opcode, body)) in records.iter().enumerate() {
        out.push(*opcode);
        let len = match length {
            Some((k, l)) if k == i => l,
            _ => body.len() as u64,
        };
        out.extend(len.to_le_bytes());
        out.extend(body);
    }
}

/// A chunk body's parts: the header fields before the data, and the compressed data.
struct ChunkParts {
    start: u64,
    end: u64,
    compression: Vec<u8>,
    content: Vec<u8>,
}

fn chunk_parts(body: &[u8]) -> Option<ChunkParts> {
    let u64_at = |at: usize| Some(u64::from_le_bytes(body.get(at..at + 8)?.try_into().ok()?));
    let name_len = u32::from_le_bytes(body.get(28..32)?.try_into().ok()?) as usize;
    let compression = body.get(32..32 + name_len)?.to_vec();
    let size = u64_at(32 + name_len)? as usize;
    let data = body.get(40 + name_len..40 + name_len + size)?;
    let content = match compression.as_slice() {
        b"zstd" => zstd::decode_all(data).ok()?,
        b"lz4" => {
            use std::io::Read as _;
            let mut out = Vec::new();
            lz4_flex::frame::FrameDecoder::new(data)
                .read_to_end(&mut out)
                .ok()?;
            out
        }
        b"" => data.to_vec(),
        _ => return None,
    };
    Some(ChunkParts {
        start: u64_at(0)?,
        end: u64_at(8)?,
        compression,
        content,
    })
}

/// `content` as one LZ4 frame.
fn lz4_frame(content: &[u8]) -> Vec<u8> {
    use std::io::Write as _;
    let mut frame = lz4_flex::frame::FrameEncoder::new(Vec::new());
    frame.write_all(content).expect("LZ4 encodes in memory");
    frame.finish().expect("LZ4 encodes in memory")
}

/// `seed` with every chunk compressed as `compression` (`lz4`, `zstd` or ``), and without
/// its summary (whose offsets the new sizes would break): an index-free file, read
/// linearly.
pub fn recompressed(seed: &[u8], compression: &[u8]) -> Vec<u8> {
    const DATA_END: u8 = 0x0f;
    const FOOTER: u8 = 0x02;
    let magic = 8.min(seed.len());
    let (list, trailer) = records(seed, magic);
    let end = (list.iter().position(|r| r.0 == DATA_END)).map_or(list.len(), |k| k + 1);
    let mut list: Vec<Record> = (list.into_iter().take(end))
        .map(|(opcode, body)| match chunk_parts(&body) {
            Some(mut parts) if opcode == 0x06 => {
                parts.compression = compression.to_vec();
                (opcode, chunk_body(&parts))
            }
            // The data section's CRC no longer holds: 0 says none was computed.
            _ if opcode == DATA_END => (opcode, vec![0; 4]),
            _ => (opcode, body),
        })
        .collect();
    // A footer that points at no summary.
    list.push((FOOTER, vec![0; 20]));
    let mut out = seed[..magic].to_vec();
    join_with_length(&list, None, &mut out);
    out.extend(trailer);
    out
}

fn chunk_body(parts: &ChunkParts) -> Vec<u8> {
    let data = match parts.compression.as_slice() {
        b"zstd" => zstd::encode_all(&parts.content[..], 1).expect("zstd encodes in memory"),
        b"lz4" => lz4_frame(&parts.content),
        _ => parts.content.clone(),
    };
    let mut body = Vec::new();
    body.extend(parts.start.to_le_bytes());
    body.extend(parts.end.to_le_bytes());
    body.extend((parts.content.len() as u64).to_le_bytes());
    body.extend(crc32fast::hash(&parts.content).to_le_bytes());
    body.extend((parts.compression.len() as u32).to_le_bytes());
    body.extend(&parts.compression);
    body.extend((data.len() as u64).to_le_bytes());
    body.extend(data);
    body
}

/// An MCAP file mutated: raw bytes, a top-level record, or the records inside a chunk
/// (recompressed with a valid size and CRC, or left with a stale one).
pub fn mcap(u: &mut Unstructured, seed: &[u8]) -> Result<Vec<u8>> {
    let mut data = seed.to_vec();
    let magic = 8.min(data.len());
    let (mut list, trailer) = records(&data, magic);
    let mut out = data[..magic].to_vec();
    match u.int_in_range(0..=9)? {
        0 | 1 => {
            bytes(u, &mut data)?;
            return Ok(data);
        }
        2 | 3 => {
            let length = mutate_records(u, &mut list)?;
            join_with_length(&list, length, &mut out);
        }
        _ => {
            let chunks: Vec<usize> = (0..list.len()).filter(|&i| list[i].0 == 0x06).collect();
            if chunks.is_empty() {
                bytes(u, &mut data)?;
                return Ok(data);
            }
            let k = *u.choose(&chunks)?;
            if let Some(mut parts) = chunk_parts(&list[k].1) {
                let (mut inner, rest) = records(&parts.content, 0);
                let length = match u.int_in_range(0..=2)? {
                    // A message's log time or channel, the fields no CRC can vouch for.
                    0 => {
                        let messages: Vec<usize> =
                            (0..inner.len()).filter(|&i| inner[i].0 == 0x05).collect();
                        if let Some(&m) = messages.get(u.choose_index(messages.len().max(1))?) {
                            let body = &mut inner[m].1;
                            let field = *u.choose(&[0usize, 6, 14])?;
                            let value = match field {
                                0 => u64::from(u.int_in_range(0..=6u8)?),
                                _ => *u.choose(&LENGTHS)?,
                            };
                            let width = if field == 0 { 2 } else { 8 };
                            if body.len() >= field + width {
                                body[field..field + width]
                                    .copy_from_slice(&value.to_le_bytes()[..width]);
                            }
                        }
                        None
                    }
                    _ => mutate_records(u, &mut inner)?,
                };
                let mut content = Vec::new();
                join_with_length(&inner, length, &mut content);
                content.extend(rest);
                parts.content = content;
                // Recompressed now and then; stored plainly otherwise (compressing costs
                // more than reading, and the plain path is a reader's path too).
                if !u.ratio(1, 4)? {
                    parts.compression.clear();
                }
                let stale_crc = u.ratio(1, 8)?;
                let body = chunk_body(&parts);
                if stale_crc {
                    let mut stale = body.clone();
                    stale[24..28].copy_from_slice(&list[k].1[24..28]);
                    list[k].1 = stale;
                } else {
                    list[k].1 = body;
                }
            } else {
                bytes(u, &mut list[k].1)?;
            }
            join_with_length(&list, None, &mut out);
        }
    }
    out.extend(trailer);
    Ok(out)
}

/// A CSV file mutated by cells, rows and header (or, now and then, raw bytes).
pub fn csv(u: &mut Unstructured, seed: &str) -> Result<Vec<u8>> {
    if u.ratio(1, 5)? {
        let mut data = seed.as_bytes().to_vec();
        bytes(u, &mut data)?;
        return Ok(data);
    }
    let mut rows: Vec<Vec<String>> = seed
        .lines()
        .map(|l| l.split(',').map(str::to_owned).collect())
        .collect();
    for _ in 0..u.int_in_range(1..=3)? {
        if rows.is_empty() {
            break;
        }
        let r = u.choose_index(rows.len())?;
        let cells = rows[r].len().max(1);
        let c = u.choose_index(cells)?;
        match u.int_in_range(0..=8)? {
            0 | 1 => {
                if let Some(cell) = rows[r].get_mut(c) {
                    *cell = (*u.choose(&CELLS)?).to_owned();
                }
            }
            2 | 3 => {
                if let Some(cell) = rows[r].get_mut(c) {
                    *cell = format!("{:e}", u.choose(&NUMBERS)?);
                }
            }
            4 => {
                let last = rows[r].len().saturating_sub(1);
                if !rows[r].is_empty() {
                    rows[r].remove(c.min(last));
                }
            }
            5 => rows[r].push((*u.choose(&CELLS)?).to_owned()),
            6 => {
                let copy = rows[r].clone();
                rows.insert(r, copy);
            }
            7 => {
                let other = u.choose_index(rows.len())?;
                rows.swap(r, other);
            }
            _ => {
                let header = &mut rows[0];
                if let Some(cell) = header.get_mut(c) {
                    *cell =
                        (*u.choose(&["t [ms]", "x [mm]", "T", "x [m]", "", "roll_deg [rad]"])?)
                            .to_owned();
                }
            }
        }
    }
    let text: Vec<String> = rows.iter().map(|r| r.join(",")).collect();
    Ok((text.join("\n") + "\n").into_bytes())
}

/// A JSON document mutated by value (a number at the limits, another type, a key gone, an
/// array grown), or now and then by raw bytes.
pub fn json(u: &mut Unstructured, seed: &serde_json::Value) -> Result<Vec<u8>> {
    if u.ratio(1, 5)? {
        let mut data = seed.to_string().into_bytes();
        bytes(u, &mut data)?;
        return Ok(data);
    }
    let mut doc = seed.clone();
    for _ in 0..u.int_in_range(1..=3)? {
        mutate_value(u, &mut doc, 0)?;
    }
    Ok(doc.to_string().into_bytes())
}

fn mutate_value(u: &mut Unstructured, value: &mut serde_json::Value, depth: usize) -> Result<()> {
    use serde_json::Value;
    let descend = depth < 8 && u.ratio(3, 4)?;
    match value {
        Value::Object(map) if descend && !map.is_empty() => {
            let keys: Vec<String> = map.keys().cloned().collect();
            let key = u.choose(&keys)?.clone();
            if u.ratio(1, 10)? {
                map.remove(&key);
                return Ok(());
            }
            mutate_value(u, map.get_mut(&key).expect("a key of the map"), depth + 1)
        }
        Value::Array(items) if descend && !items.is_empty() => {
            let k = u.choose_index(items.len())?;
            match u.int_in_range(0..=9)? {
                0 => {
                    items.remove(k);
                    Ok(())
                }
                1 => {
                    let copy = items[k].clone();
                    let n = *u.choose(&[1usize, 2, 50, 500])?;
                    items.splice(k..k, std::iter::repeat_n(copy, n));
                    Ok(())
                }
                _ => mutate_value(u, &mut items[k], depth + 1),
            }
        }
        _ => {
            *value = match u.int_in_range(0..=5)? {
                0..=2 => serde_json::json!(*u.choose(&NUMBERS)?),
                3 => Value::String((*u.choose(&CELLS)?).to_owned()),
                4 => Value::Null,
                _ => serde_json::json!([]),
            };
            Ok(())
        }
    }
}
