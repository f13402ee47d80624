//! Records read with suspicion: every length is checked against the bytes that are there
//! before anything is allocated, and a chunk's contents against its CRC, so that a damaged
//! file costs at most its damaged records.

use mcap::records::{ChunkHeader, Record};
use std::io::Read;

/// Largest uncompressed chunk accepted [bytes]. This writer's chunks hold 256 KiB; other
/// writers' a few MiB.
pub(super) const CHUNK_LIMIT: u64 = 256 << 20;

/// Opcode of a chunk record.
pub(super) const CHUNK: u8 = 0x06;
/// Opcode of the footer record.
pub(super) const FOOTER: u8 = 0x02;

/// One record as it lies in the bytes: its opcode, its body and where it starts.
#[derive(Clone, Copy, Debug)]
pub(super) struct RawRecord<'a> {
    pub(super) opcode: u8,
    pub(super) body: &'a [u8],
    pub(super) offset: usize,
}

/// Walks records (opcode, 8-byte length, body) by their length fields from `start`; stops
/// at the first whose length runs past the end of `data`. [`RawRecords::end`] then says
/// where the last whole record ended.
pub(super) struct RawRecords<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> RawRecords<'a> {
    pub(super) fn new(data: &'a [u8], start: usize) -> Self {
        Self { data, pos: start }
    }

    /// The end of the last whole record walked.
    pub(super) fn end(&self) -> usize {
        self.pos
    }
}

impl<'a> Iterator for RawRecords<'a> {
    type Item = RawRecord<'a>;

    fn next(&mut self) -> Option<RawRecord<'a>> {
        let head = self.data.get(self.pos..self.pos.checked_add(9)?)?;
        let len = u64::from_le_bytes(head[1..9].try_into().expect("8 bytes"));
        let body_start = self.pos + 9;
        let end = usize::try_from(len).ok()?.checked_add(body_start)?;
        let body = self.data.get(body_start..end)?;
        let record = RawRecord {
            opcode: head[0],
            body,
            offset: self.pos,
        };
        self.pos = end;
        Some(record)
    }
}

/// Why a chunk was not read.
#[derive(Debug, thiserror::Error, PartialEq)]
pub(super) enum ChunkDamage {
    #[error("its header is unreadable ({0})")]
    Header(String),
    #[error("it claims {0} bytes uncompressed, more than the limit of {CHUNK_LIMIT}")]
    TooLarge(u64),
    #[error("it is compressed with `{0}`, which this reader does not know")]
    Compression(String),
    #[error("it does not decompress ({0})")]
    Decompression(String),
    #[error("it holds {found} bytes where its header says {stated}")]
    Size { stated: u64, found: u64 },
    #[error("its CRC does not match its contents")]
    Crc,
}

/// A chunk's header and its uncompressed records, checked.
pub(super) struct Chunk {
    pub(super) header: ChunkHeader,
    pub(super) content: Vec<u8>,
}

impl Chunk {
    /// Reads the chunk whose record body is `body`: decompressed into a buffer that grows
    /// with what actually comes out (never sized by the stated length alone), then checked
    /// against the stated size and CRC (a CRC of 0 means none was written).
    pub(super) fn read(body: &[u8]) -> Result<Self, ChunkDamage> {
        let (header, data) = match mcap::parse_record(CHUNK, body) {
            Ok(Record::Chunk { header, data }) => (header, data),
            Ok(_) => unreachable!("a chunk opcode parses as a chunk"),
            Err(e) => return Err(ChunkDamage::Header(e.to_string())),
        };
        let stated = header.uncompressed_size;
        if stated > CHUNK_LIMIT {
            return Err(ChunkDamage::TooLarge(stated));
        }
        let content = match header.compression.as_str() {
            "" => data.to_vec(),
            "zstd" => {
                let mut out = Vec::new();
                zstd::stream::read::Decoder::with_buffer(&data[..])
                    .and_then(|d| d.take(stated + 1).read_to_end(&mut out))
                    .map_err(|e| ChunkDamage::Decompression(e.to_string()))?;
                out
            }
            "lz4" => {
                let mut out = Vec::new();
                lz4_flex::frame::FrameDecoder::new(&data[..])
                    .take(stated + 1)
                    .read_to_end(&mut out)
                    .map_err(|e| ChunkDamage::Decompression(e.to_string()))?;
                out
            }
            other => return Err(ChunkDamage::Compression(other.to_owned())),
        };
        if content.len() as u64 != stated {
            return Err(ChunkDamage::Size {
                stated,
                found: content.len() as u64,
            });
        }
        if header.uncompressed_crc != 0 && crc32fast::hash(&content) != header.uncompressed_crc {
            return Err(ChunkDamage::Crc);
        }
        Ok(Self { header, content })
    }

    /// The records inside, in order (parsing stops where a length runs past the chunk).
    pub(super) fn records(&self) -> RawRecords<'_> {
        RawRecords::new(&self.content, 0)
    }

    /// Whether the chunk's messages are all before `end` or all after `start` [ns].
    pub(super) fn overlaps(header: &ChunkHeader, start: u64, end: u64) -> bool {
        header.message_end_time >= start && header.message_start_time < end
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chunk_body(content: &[u8], compression: &str, stated: u64, crc: u32) -> Vec<u8> {
        let data = match compression {
            "zstd" => zstd::encode_all(content, 3).unwrap(),
            "lz4" => {
                use std::io::Write as _;
                let mut frame = lz4_flex::frame::FrameEncoder::new(Vec::new());
                frame.write_all(content).unwrap();
                frame.finish().unwrap()
            }
            _ => content.to_vec(),
        };
        let mut body = Vec::new();
        body.extend(0u64.to_le_bytes());
        body.extend(10u64.to_le_bytes());
        body.extend(stated.to_le_bytes());
        body.extend(crc.to_le_bytes());
        body.extend((compression.len() as u32).to_le_bytes());
        body.extend(compression.as_bytes());
        body.extend((data.len() as u64).to_le_bytes());
        body.extend(data);
        body
    }

    fn record(opcode: u8, body: &[u8]) -> Vec<u8> {
        let mut r = vec![opcode];
        r.extend((body.len() as u64).to_le_bytes());
        r.extend(body);
        r
    }

    #[test]
    fn intact_chunks_read_and_their_records_walk() {
        let inner = [record(0x05, b"abc"), record(0x05, b"de")].concat();
        for compression in ["", "zstd", "lz4"] {
            let body = chunk_body(
                &inner,
                compression,
                inner.len() as u64,
                crc32fast::hash(&inner),
            );
            let chunk = Chunk::read(&body).unwrap();
            let bodies: Vec<&[u8]> = chunk.records().map(|r| r.body).collect();
            assert_eq!(bodies, vec![&b"abc"[..], &b"de"[..]]);
        }
    }

    #[test]
    fn damaged_chunks_are_refused_without_allocating_their_claims() {
        let inner = record(0x05, b"abcdef");
        let crc = crc32fast::hash(&inner);
        let n = inner.len() as u64;
        let err = |body: Vec<u8>| Chunk::read(&body).err().unwrap();
        assert_eq!(
            err(chunk_body(&inner, "zstd", 5_962_323_807_043_593, crc)),
            ChunkDamage::TooLarge(5_962_323_807_043_593)
        );
        assert_eq!(
            err(chunk_body(&inner, "zstd", n + 1, crc)),
            ChunkDamage::Size {
                stated: n + 1,
                found: n
            }
        );
        assert_eq!(
            err(chunk_body(&inner, "zstd", n - 1, crc)),
            ChunkDamage::Size {
                stated: n - 1,
                found: n
            }
        );
        assert_eq!(err(chunk_body(&inner, "", n, crc ^ 4)), ChunkDamage::Crc);
        assert!(matches!(
            err(chunk_body(&inner, "lz5", n, crc)),
            ChunkDamage::Compression(_)
        ));
        let mut flipped = chunk_body(&inner, "zstd", n, crc);
        let last = flipped.len() - 3;
        flipped[last] ^= 0x20;
        assert!(matches!(
            err(flipped),
            ChunkDamage::Crc | ChunkDamage::Decompression(_) | ChunkDamage::Size { .. }
        ));
        let mut short = chunk_body(&inner, "", n, crc);
        short.truncate(short.len() - 2);
        assert!(matches!(err(short), ChunkDamage::Header(_)));
    }

    #[test]
    fn a_length_past_the_end_stops_the_walk_where_the_last_record_ended() {
        let mut data = [record(0x05, b"abc"), record(0x05, b"de")].concat();
        let second = 12;
        data[second + 1..second + 9].copy_from_slice(&u64::MAX.to_le_bytes());
        let mut walk = RawRecords::new(&data, 0);
        assert_eq!(walk.next().map(|r| r.body), Some(&b"abc"[..]));
        assert!(walk.next().is_none());
        assert_eq!(walk.end(), second);
    }
}
