//! Measurement in: rows of each stream read from lab files — this project's CSV files, any
//! CSV columns, MATLAB `.mat` variables, C3D markers, analog channels and events — brought
//! into the rink frame, cleaned ([`super::clean`]) and put into a recording. One import map
//! ([`map`], `skater-import-map/1`) says which file, variable or label each stream comes
//! from; the command line's per-sensor files and `--c3d` are maps too.

mod c3d;
mod csv;
mod frame;
pub mod map;
mod mat;

pub use csv::{export_csv, file_name, parse_rows, read_rows};
pub use frame::Frame;
pub use map::{ImportMap, MAP_FORMAT};

use super::clean::{CleanOptions, clean};
use super::{Event, MAX_WIDTH, Recording, StreamId, UnalignedSegment};
use std::path::{Path, PathBuf};

/// Why a file was refused.
#[derive(Debug, thiserror::Error)]
#[error("{}: {problem}", path.display())]
pub struct ImportError {
    pub path: PathBuf,
    pub problem: String,
}

/// An [`ImportError`] for `path`.
pub fn error(path: &Path, problem: impl Into<String>) -> ImportError {
    ImportError {
        path: path.to_owned(),
        problem: problem.into(),
    }
}

/// Largest input file read [bytes] (2 GiB).
pub const MAX_INPUT: u64 = 2 << 30;

/// Reads a whole input file: a regular file of at most [`MAX_INPUT`] bytes.
pub fn read_input(path: &Path) -> Result<Vec<u8>, ImportError> {
    crate::files::read_input(path, MAX_INPUT).map_err(|problem| error(path, problem))
}

/// Reads everything a lab file holds from its bytes, as `import` would meet it: each C3D
/// marker, analog channel and event, or each column of each `.mat` numeric variable
/// (`path` names the file in messages; its extension says which kind, else the contents).
/// Returns how many values came out. The fuzz targets drive the readers through this.
pub fn read_lab_file(path: &Path, bytes: &[u8]) -> Result<usize, ImportError> {
    let is_mat = bytes.starts_with(b"MATLAB")
        || path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("mat"));
    let mut values = 0;
    if is_mat {
        let mat = mat::MatData::from_bytes(path, bytes)?;
        for (name, columns) in mat.variables() {
            for k in 0..columns.min(64) {
                values += mat.vector(&name, Some(k)).map_or(0, |v| v.len());
            }
        }
    } else {
        let c3d = c3d::C3dData::from_bytes(path, bytes)?;
        let (markers, channels) = c3d.labels();
        for label in markers.iter().take(256) {
            values += c3d.marker(label).map_or(0, |m| m.len());
        }
        for label in channels.iter().take(256) {
            values += c3d.analog(label).map_or(0, |a| a.len());
        }
        values += c3d.events().len();
    }
    Ok(values)
}

/// One row of a stream as read: its time and values (the stream's columns, padded to
/// [`MAX_WIDTH`]), `None` for a gap (a blank, NaN or invalid cell).
pub type Row = (f64, Option<[f64; MAX_WIDTH]>);

/// A stream's rows as read from a file, in file order, before cleaning.
#[derive(Clone, Debug, PartialEq)]
pub struct RawStream {
    pub id: StreamId,
    pub rows: Vec<Row>,
}

/// What a source file gives besides its streams.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Extras {
    /// Stroke starts and lift-offs (C3D `Foot Strike` / `Foot Off`).
    pub events: Vec<Event>,
    /// Streams left out, and why.
    pub warnings: Vec<String>,
}

/// Cleans each stream (outliers of positions judged against the sensor's accuracy, unless
/// `accuracy` overrides it) and puts it into `recording` with its cleaning report; pieces
/// after unplaced clock resets are kept apart as unaligned segments.
pub fn add_streams(
    recording: &mut Recording,
    streams: Vec<RawStream>,
    options: &CleanOptions,
    accuracy: Option<f64>,
) {
    for RawStream { id, rows } in streams {
        let options = CleanOptions {
            remove_outliers: options.remove_outliers && id.removes_outliers(),
            accuracy: accuracy.or(id.accuracy()).unwrap_or(0.0),
            ..*options
        };
        let cleaned = clean(rows, &options);
        let track = recording.stream_mut(id);
        for (t, v) in cleaned.track.t.iter().zip(&cleaned.track.v) {
            track.push_row(*t, *v);
        }
        for (k, piece) in cleaned.unaligned.into_iter().enumerate() {
            recording.unaligned.push(UnalignedSegment {
                stream: id,
                index: k + 1,
                positions: piece,
            });
        }
        recording.reports.insert(id.path(), cleaned.report);
    }
}
