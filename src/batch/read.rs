//! A season table read back (what `skater batch` wrote, as Parquet or CSV), for the season
//! report.

use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::record::Field;
use std::collections::BTreeMap;
use std::path::Path;

/// One cell of a season table.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    Text(String),
    Number(f64),
    Missing,
}

impl Cell {
    pub fn number(&self) -> Option<f64> {
        match self {
            Cell::Number(x) if x.is_finite() => Some(*x),
            _ => None,
        }
    }

    pub fn text(&self) -> &str {
        match self {
            Cell::Text(s) => s,
            _ => "",
        }
    }
}

/// A row: column name (without its unit) → cell.
pub type SeasonRow = BTreeMap<String, Cell>;

/// The rows of the season table at `path`: Parquet where the file starts with its magic,
/// else CSV with `name [unit]` headers.
pub fn read_season(path: &Path) -> Result<Vec<SeasonRow>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    if bytes.starts_with(b"PAR1") {
        parquet_rows(path)
            .map_err(|e| format!("{}: not a readable Parquet file: {e}", path.display()))
    } else {
        csv_rows(&bytes)
            .map_err(|e| format!("{}: not a readable season table: {e}", path.display()))
    }
}

fn parquet_rows(path: &Path) -> Result<Vec<SeasonRow>, parquet::errors::ParquetError> {
    let file = std::fs::File::open(path)
        .map_err(|e| parquet::errors::ParquetError::External(Box::new(e)))?;
    let reader = SerializedFileReader::new(file)?;
    let mut out = Vec::new();
    for row in reader.get_row_iter(None)? {
        let row = row?;
        let cells = (row.get_column_iter())
            .map(|(name, field)| {
                let cell = match field {
                    Field::Str(s) => Cell::Text(s.clone()),
                    Field::Double(x) => Cell::Number(*x),
                    Field::Float(x) => Cell::Number(f64::from(*x)),
                    Field::Long(x) => Cell::Number(*x as f64),
                    Field::Int(x) => Cell::Number(f64::from(*x)),
                    Field::Null => Cell::Missing,
                    other => Cell::Text(other.to_string()),
                };
                (name.clone(), cell)
            })
            .collect();
        out.push(cells);
    }
    Ok(out)
}

fn csv_rows(bytes: &[u8]) -> Result<Vec<SeasonRow>, csv::Error> {
    let mut reader = csv::Reader::from_reader(bytes);
    let names: Vec<String> = (reader.headers()?.iter())
        .map(|h| h.split(" [").next().unwrap_or(h).trim().to_owned())
        .collect();
    let mut out = Vec::new();
    for record in reader.records() {
        let record = record?;
        let cells = (names.iter().zip(record.iter()))
            .map(|(name, value)| {
                let cell = if value.is_empty() {
                    Cell::Missing
                } else {
                    match value.parse::<f64>() {
                        Ok(x) if name != "file" && name != "athlete" && name != "date" => {
                            Cell::Number(x)
                        }
                        _ => Cell::Text(value.to_owned()),
                    }
                };
                (name.clone(), cell)
            })
            .collect();
        out.push(cells);
    }
    Ok(out)
}
