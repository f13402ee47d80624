//! CSV files: this project's own, one per sensor and location, header row, SI units
//! (`t,x,y,z` iGPS and mocap, `t,x,y` LPM, `t,roll_deg` Xsens, `t,f_n,f_lat` force skate;
//! each name may carry its unit, `t [s],x [m]`, as exports write them), and any CSV with a
//! header whose columns an import map names. Empty lines are skipped; a
//! blank or NaN cell makes its row a gap.

use super::{ImportError, Row, error};
use crate::files::write_atomic;
use crate::recording::{Event, MAX_WIDTH, Recording, StreamId, clock};
use std::path::{Path, PathBuf};

/// A CSV file's header and its cells as numbers (`None`: blank or NaN), row after row in one
/// flat list (a row is `header.len()` cells).
pub(super) struct Table {
    pub(super) header: Vec<String>,
    cells: Vec<Option<f64>>,
    /// Each row's line in the file.
    pub(super) lines: Vec<u64>,
}

impl Table {
    /// Reads `path`, streamed (the file is never in memory whole); every cell must be a
    /// number, blank or NaN.
    pub(super) fn read(path: &Path) -> Result<Self, ImportError> {
        let file = crate::files::open_input(path, super::MAX_INPUT)
            .map_err(|problem| error(path, problem))?;
        Self::parse(path, file)
    }

    /// Parses the contents of a CSV file (`path` names it in messages).
    pub(super) fn parse(path: &Path, input: impl std::io::Read) -> Result<Self, ImportError> {
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_reader(input);
        let header: Vec<String> = reader
            .headers()
            .map_err(|e| error(path, csv_problem(&e)))?
            .iter()
            .map(str::to_owned)
            .collect();
        if header.iter().all(String::is_empty) {
            return Err(error(path, "empty file: no header row"));
        }
        let (mut cells, mut lines) = (Vec::new(), Vec::new());
        let mut record = csv::StringRecord::new();
        loop {
            match reader.read_record(&mut record) {
                Ok(true) => {}
                Ok(false) => break,
                Err(e) => return Err(error(path, csv_problem(&e))),
            }
            let line = record.position().map_or(0, |p| p.line());
            for (k, text) in record.iter().enumerate() {
                if text.is_empty() || text.eq_ignore_ascii_case("nan") {
                    cells.push(None);
                    continue;
                }
                match text.parse::<f64>() {
                    Ok(x) if x.is_finite() => cells.push(Some(x)),
                    _ => {
                        return Err(error(
                            path,
                            format!(
                                "line {line}, column `{}`: not a number: `{}`",
                                crate::files::excerpt(&header[k]),
                                crate::files::excerpt(text)
                            ),
                        ));
                    }
                }
            }
            lines.push(line);
        }
        Ok(Self {
            header,
            cells,
            lines,
        })
    }

    /// The rows, each `header.len()` cells.
    pub(super) fn rows(&self) -> std::slice::ChunksExact<'_, Option<f64>> {
        self.cells.chunks_exact(self.header.len())
    }

    /// Number of rows.
    pub(super) fn len(&self) -> usize {
        self.lines.len()
    }

    /// Index of the column `name` (trimmed, case-insensitive).
    pub(super) fn column(&self, name: &str) -> Option<usize> {
        let name = name.trim();
        self.header
            .iter()
            .position(|h| h.eq_ignore_ascii_case(name))
    }
}

/// Reads one stream's CSV in this project's format (header `t` and the stream's columns)
/// into rows.
pub fn read_rows(path: &Path, id: StreamId) -> Result<Vec<Row>, ImportError> {
    let table = Table::read(path).map_err(|e| header_hint(e, id))?;
    rows_of(path, table, id)
}

/// The rows of stream `id` in the contents of a CSV file in this project's format (`path`
/// names it in messages): [`read_rows`] without the disk.
pub fn parse_rows(path: &Path, bytes: &[u8], id: StreamId) -> Result<Vec<Row>, ImportError> {
    let table = Table::parse(path, bytes).map_err(|e| header_hint(e, id))?;
    rows_of(path, table, id)
}

/// The columns of stream `id`'s CSV: `t` and the stream's own.
fn expected_columns(id: StreamId) -> Vec<&'static str> {
    std::iter::once("t")
        .chain(id.columns().iter().copied())
        .collect()
}

/// An empty file's error with the header it should have had.
fn header_hint(e: ImportError, id: StreamId) -> ImportError {
    if e.problem.starts_with("empty file") {
        let expected = expected_columns(id).join(",");
        error(
            &e.path,
            format!("empty file: expected the header `{expected}`"),
        )
    } else {
        e
    }
}

/// The rows of stream `id` in `table`, whose header must be the stream's.
fn rows_of(path: &Path, table: Table, id: StreamId) -> Result<Vec<Row>, ImportError> {
    let expected = expected_columns(id);
    let units: Vec<String> = std::iter::once("s".to_owned())
        .chain(
            id.header()
                .iter()
                .skip(1)
                .map(|h| unit_of(h).1.unwrap_or("").to_owned()),
        )
        .collect();
    let found: Vec<String> = (table.header.iter())
        .map(|h| unit_of(h).0.to_ascii_lowercase())
        .collect();
    for ((cell, name), unit) in table.header.iter().zip(&expected).zip(&units) {
        if let (_, Some(given)) = unit_of(cell)
            && given != unit
        {
            return Err(error(
                path,
                format!("column `{name}` is in {given}; this format takes {unit}"),
            ));
        }
    }
    if found != expected {
        return Err(error(
            path,
            format!(
                "header must be `{}`, found `{}`",
                expected.join(","),
                table.header.join(",")
            ),
        ));
    }
    let mut rows = Vec::with_capacity(table.len());
    for (cells, line) in table.rows().zip(&table.lines) {
        let Some(t) = cells[0] else {
            rows.push((f64::NAN, None));
            continue;
        };
        if let Some(problem) = clock::problem(t) {
            return Err(error(path, format!("line {line}: {problem}")));
        }
        let mut values = [0.0; MAX_WIDTH];
        let mut complete = true;
        for (v, cell) in values.iter_mut().zip(&cells[1..]) {
            match cell {
                Some(x) => *v = *x,
                None => complete = false,
            }
        }
        rows.push((t, complete.then_some(values)));
    }
    if rows.iter().all(|(_, v)| v.is_none()) {
        return Err(error(path, "no samples"));
    }
    Ok(rows)
}

/// A header cell's name and unit: `x [m]` → (`x`, `m`), `x` → (`x`, none).
fn unit_of(cell: &str) -> (&str, Option<&str>) {
    let cell = cell.trim();
    match cell.strip_suffix(']').and_then(|c| c.rsplit_once('[')) {
        Some((name, unit)) => (name.trim(), Some(unit.trim())),
        None => (cell, None),
    }
}

fn csv_problem(e: &csv::Error) -> String {
    match e.kind() {
        csv::ErrorKind::UnequalLengths {
            pos,
            expected_len,
            len,
        } => format!(
            "line {}: {len} cells where the header has {expected_len}",
            pos.as_ref().map_or(0, |p| p.line())
        ),
        _ => e.to_string(),
    }
}

/// CSV file name of a stream in an export directory: `igps_body.csv`, `force_left_skate.csv`.
pub fn file_name(id: StreamId) -> String {
    format!("{}.csv", id.path().replace('/', "_"))
}

/// The events file of an export directory.
pub const EVENTS_FILE: &str = "events.csv";

/// Writes the events of `recording` (strokes, lift-offs, straights, bookmarks) into
/// `dir/events.csv`: `t [s],kind,side,t1 [s],label` (`side` for strokes and lift-offs, `t1`
/// the end of a straight, `label` a bookmark's).
fn export_events(recording: &Recording, dir: &Path) -> std::io::Result<PathBuf> {
    let path = dir.join(EVENTS_FILE);
    write_atomic(&path, |w| {
        let mut csv = csv::Writer::from_writer(w);
        csv.write_record(["t [s]", "kind", "side", "t1 [s]", "label"])?;
        let mut events = recording.events.clone();
        events.sort_by(|a, b| a.t().total_cmp(&b.t()));
        for e in &events {
            let t = e.t().to_string();
            let row: [&str; 5] = match e {
                Event::Stroke { side, .. } => [&t, "stroke", side.name(), "", ""],
                Event::LiftOff { side, .. } => [&t, "lift_off", side.name(), "", ""],
                Event::Straight { t1, .. } => [&t, "straight", "", &t1.to_string(), ""],
                Event::Bookmark { label, .. } => [&t, "bookmark", "", "", label],
            };
            csv.write_record(row)?;
        }
        csv.flush()
    })?;
    Ok(path)
}

/// Writes every stream of `recording` into `dir` in the import format, and its events;
/// returns the stream files.
pub fn export_csv(recording: &Recording, dir: &Path) -> std::io::Result<Vec<(StreamId, PathBuf)>> {
    let mut written = Vec::new();
    let ids: Vec<StreamId> = recording.streams().map(|(id, _)| id).collect();
    for id in ids {
        let rows = recording.rows(id).unwrap_or_default();
        let path = dir.join(file_name(id));
        write_atomic(&path, |w| {
            let mut csv = csv::Writer::from_writer(w);
            csv.write_record(id.header())?;
            for row in &rows {
                csv.write_record(row.iter().map(|x| x.to_string()))?;
            }
            csv.flush()
        })?;
        written.push((id, path));
    }
    if !recording.events.is_empty() {
        export_events(recording, dir)?;
    }
    Ok(written)
}
