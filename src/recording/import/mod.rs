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

pub use csv::{export_csv, file_name, read_rows};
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

/// Reads a whole input file: a regular file (not a FIFO or a device) of at most
/// [`MAX_INPUT`] bytes.
pub fn read_input(path: &Path) -> Result<Vec<u8>, ImportError> {
    let meta = std::fs::metadata(path).map_err(|e| error(path, crate::files::io_problem(&e)))?;
    if !meta.is_file() {
        return Err(error(path, "not a regular file"));
    }
    if meta.len() > MAX_INPUT {
        return Err(error(
            path,
            format!("{} bytes: larger than the limit of {MAX_INPUT}", meta.len()),
        ));
    }
    std::fs::read(path).map_err(|e| error(path, crate::files::io_problem(&e)))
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
