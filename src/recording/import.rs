//! CSV import and export, one file per sensor and location, header row, SI units:
//! `t,x,y,z` (iGPS), `t,x,y` (LPM), `t,roll_deg` (Xsens), `t,f_n,f_lat` (force skate).
//! Empty lines are skipped; a blank or NaN cell makes its row a gap.

use super::clean::{CleanOptions, Cleaned, clean};
use super::{Recording, StreamId, Track, UnalignedSegment};
use crate::files::write_atomic;
use std::path::{Path, PathBuf};

/// Why a CSV file was refused.
#[derive(Debug, thiserror::Error)]
#[error("{}: {problem}", path.display())]
pub struct ImportError {
    pub path: PathBuf,
    pub problem: String,
}

fn error(path: &Path, problem: impl Into<String>) -> ImportError {
    ImportError {
        path: path.to_owned(),
        problem: problem.into(),
    }
}

/// One CSV row: its time and values, `None` for a gap row.
pub type Row<const N: usize> = (f64, Option<[f64; N]>);

/// Reads one stream's CSV into rows.
pub fn read_rows<const N: usize>(path: &Path, id: StreamId) -> Result<Vec<Row<N>>, ImportError> {
    let expected: Vec<&str> = std::iter::once("t")
        .chain(id.columns().iter().copied())
        .collect();
    assert_eq!(expected.len(), N + 1, "stream {id} has {N} value columns");
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| error(path, format!("cannot read: {}", csv_problem(&e))))?;
    let header = reader
        .headers()
        .map_err(|e| error(path, csv_problem(&e)))?
        .clone();
    if header.is_empty() || header.iter().all(str::is_empty) {
        return Err(error(
            path,
            format!("empty file: expected the header `{}`", expected.join(",")),
        ));
    }
    let found: Vec<String> = header.iter().map(str::to_ascii_lowercase).collect();
    if found != expected {
        return Err(error(
            path,
            format!(
                "header must be `{}`, found `{}`",
                expected.join(","),
                header.iter().collect::<Vec<_>>().join(",")
            ),
        ));
    }
    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| error(path, csv_problem(&e)))?;
        let line = record.position().map_or(0, |p| p.line());
        let cell = |k: usize| -> Result<Option<f64>, ImportError> {
            let text = &record[k];
            if text.is_empty() || text.eq_ignore_ascii_case("nan") {
                return Ok(None);
            }
            match text.parse::<f64>() {
                Ok(x) if x.is_finite() => Ok(Some(x)),
                _ => Err(error(
                    path,
                    format!(
                        "line {line}, column `{}`: not a number: `{text}`",
                        expected[k]
                    ),
                )),
            }
        };
        let Some(t) = cell(0)? else {
            rows.push((f64::NAN, None));
            continue;
        };
        if t < 0.0 {
            return Err(error(
                path,
                format!("line {line}: time must not be negative, got {t}"),
            ));
        }
        let mut values = [0.0; N];
        let mut complete = true;
        for (k, v) in values.iter_mut().enumerate() {
            match cell(k + 1)? {
                Some(x) => *v = x,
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

/// Reads and cleans one stream's CSV.
pub fn import_stream<const N: usize>(
    path: &Path,
    id: StreamId,
    options: &CleanOptions,
) -> Result<Cleaned<N>, ImportError> {
    let rows = read_rows::<N>(path, id)?;
    let options = CleanOptions {
        remove_outliers: options.remove_outliers && id.removes_outliers(),
        ..*options
    };
    Ok(clean(rows, &options))
}

/// Imports every given stream into `recording`, keeping the cleaning report of each.
pub fn import_into(
    recording: &mut Recording,
    files: &[(StreamId, PathBuf)],
    options: &CleanOptions,
) -> Result<(), ImportError> {
    for (id, path) in files {
        let name = id.path();
        let report = match *id {
            StreamId::Igps(l) => {
                let c = import_stream::<3>(path, *id, options)?;
                for (k, piece) in c.unaligned.into_iter().enumerate() {
                    recording.unaligned.push(UnalignedSegment {
                        stream: *id,
                        index: k + 1,
                        positions: piece,
                    });
                }
                recording.igps.insert(l, c.track);
                c.report
            }
            StreamId::Lpm(l) => {
                let c = import_stream::<2>(path, *id, options)?;
                for (k, piece) in c.unaligned.into_iter().enumerate() {
                    let positions = Track {
                        t: piece.t,
                        v: piece.v.iter().map(|p| [p[0], p[1], 0.0]).collect(),
                    };
                    recording.unaligned.push(UnalignedSegment {
                        stream: *id,
                        index: k + 1,
                        positions,
                    });
                }
                recording.lpm.insert(l, c.track);
                c.report
            }
            StreamId::Lean(s) => {
                let c = import_stream::<1>(path, *id, options)?;
                recording.lean.insert(s, c.track);
                c.report
            }
            StreamId::Force(s) => {
                let c = import_stream::<2>(path, *id, options)?;
                recording.force.insert(s, c.track);
                c.report
            }
        };
        recording.reports.insert(name, report);
    }
    Ok(())
}

/// CSV file name of a stream in an export directory: `igps_body.csv`, `force_left_skate.csv`.
pub fn file_name(id: StreamId) -> String {
    format!("{}.csv", id.path().replace('/', "_"))
}

/// Writes every stream of `recording` into `dir` in the import format; returns the files.
pub fn export_csv(recording: &Recording, dir: &Path) -> std::io::Result<Vec<(StreamId, PathBuf)>> {
    std::fs::create_dir_all(dir)?;
    let mut written = Vec::new();
    let ids: Vec<StreamId> = recording.streams().map(|(id, _)| id).collect();
    for id in ids {
        let rows = recording.rows(id).unwrap_or_default();
        let path = dir.join(file_name(id));
        write_atomic(&path, |w| {
            let mut csv = csv::Writer::from_writer(w);
            csv.write_record(std::iter::once("t").chain(id.columns().iter().copied()))?;
            for row in &rows {
                csv.write_record(row.iter().map(|x| x.to_string()))?;
            }
            csv.flush()
        })?;
        written.push((id, path));
    }
    Ok(written)
}
