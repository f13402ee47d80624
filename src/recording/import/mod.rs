//! Measurement in: rows of each stream read from lab files — this project's CSV files, any
//! CSV columns, MATLAB `.mat` variables, C3D markers, analog channels and events — brought
//! into the rink frame, cleaned ([`super::clean`]) and put into a recording. One import map
//! ([`map`], `skater-import-map/1`) says which file, variable or label each stream comes
//! from; the command line's per-sensor files and `--c3d` are maps too.

mod c3d;
mod c3d_defaults;
mod csv;
mod frame;
pub mod map;
mod mat;
pub mod mp4;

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

/// What a lab file holds, channel by channel, as `import` reads it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LabContents {
    /// Each marker (C3D) or numeric column (`.mat`, named `variable[k]`).
    pub channels: Vec<ChannelContents>,
    /// C3D events that are strokes or lift-offs.
    pub events: usize,
}

/// One channel's samples in short: how many, how many seen (not gaps), the first seen
/// value and the mean of the seen first components (positions in metres, analog scaled).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ChannelContents {
    pub label: String,
    /// `marker`, `analog` or `variable`.
    pub kind: &'static str,
    pub samples: usize,
    pub seen: usize,
    pub first: Option<Vec<f64>>,
    pub mean: Option<f64>,
}

impl ChannelContents {
    fn of(label: &str, kind: &'static str, values: &[Option<Vec<f64>>]) -> Self {
        let seen: Vec<&Vec<f64>> = values.iter().flatten().collect();
        let sum: f64 = seen.iter().map(|v| v[0]).sum();
        Self {
            label: label.to_owned(),
            kind,
            samples: values.len(),
            seen: seen.len(),
            first: seen.first().map(|v| (*v).clone()),
            mean: (!seen.is_empty()).then(|| sum / seen.len() as f64),
        }
    }
}

/// Reads everything a lab file holds from its bytes, as `import` would meet it: each C3D
/// marker (the first 256), analog channel (the first 256) and event, or each column of each
/// `.mat` numeric variable (the first 64). `path` names the file in messages; its extension
/// says which kind, else the contents. The fuzz targets and the comparison with other
/// readers drive the readers through this.
pub fn read_lab_file(path: &Path, bytes: &[u8]) -> Result<LabContents, ImportError> {
    let is_mat = bytes.starts_with(b"MATLAB")
        || path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("mat"));
    let mut out = LabContents::default();
    if is_mat {
        let mat = mat::MatData::from_bytes(path, bytes)?;
        for (name, columns) in mat.variables() {
            for k in 0..columns.min(64) {
                let values: Vec<Option<Vec<f64>>> = (mat.vector(&name, Some(k)))
                    .unwrap_or_default()
                    .into_iter()
                    .map(|x| x.is_finite().then(|| vec![x]))
                    .collect();
                let label = format!("{name}[{k}]");
                out.channels
                    .push(ChannelContents::of(&label, "variable", &values));
            }
        }
    } else {
        let c3d = c3d::C3dData::from_bytes(path, bytes)?;
        let (markers, channels) = c3d.labels();
        for (column, label) in markers.iter().enumerate().take(256) {
            let values: Vec<Option<Vec<f64>>> = (c3d.marker_at(column).unwrap_or_default())
                .into_iter()
                .map(|(_, p)| p.map(|p| p.to_vec()))
                .collect();
            out.channels
                .push(ChannelContents::of(label, "marker", &values));
        }
        for (column, label) in channels.iter().enumerate().take(256) {
            let values: Vec<Option<Vec<f64>>> = (c3d.analog_at(column).unwrap_or_default())
                .into_iter()
                .map(|(_, v)| Some(vec![v]))
                .collect();
            out.channels
                .push(ChannelContents::of(label, "analog", &values));
        }
        out.events = c3d.events().len();
    }
    Ok(out)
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
    /// What was read in a way worth saying (a C3D parameter taken as the format's default).
    pub notes: Vec<String>,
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
