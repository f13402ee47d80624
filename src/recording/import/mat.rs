//! MATLAB `.mat` files (level 5, compressed or not) through the `matfile` crate: numeric
//! variables by name, a vector or one column of a 2-D array. A v7.3 file is HDF5 underneath
//! and is refused with a line that says so.

use super::{ImportError, error};
use matfile::{MatFile, NumericData};
use std::path::{Path, PathBuf};

/// The signature of HDF5, which v7.3 `.mat` files are (at byte 512, after MATLAB's header).
const HDF5: &[u8; 8] = b"\x89HDF\r\n\x1a\n";

/// An opened `.mat` file.
pub(super) struct MatData {
    path: PathBuf,
    file: MatFile,
}

impl MatData {
    pub(super) fn open(path: &Path) -> Result<Self, ImportError> {
        Self::from_bytes(path, &super::read_input(path)?)
    }

    /// Parses the contents of a `.mat` file (`path` names it in messages).
    pub(super) fn from_bytes(path: &Path, bytes: &[u8]) -> Result<Self, ImportError> {
        if bytes.get(512..520) == Some(HDF5) || bytes.starts_with(HDF5) {
            return Err(error(
                path,
                "a MATLAB v7.3 (HDF5) file, which this reader cannot open: save it with `save(..., '-v7')` (or scipy.io.savemat)",
            ));
        }
        if !bytes.starts_with(b"MATLAB 5.0 MAT-file") {
            return Err(error(
                path,
                "not a MATLAB level-5 .mat file (no `MATLAB 5.0 MAT-file` header)",
            ));
        }
        let file = std::panic::catch_unwind(|| MatFile::parse(bytes))
            .map_err(|_| error(path, "damaged .mat file"))?
            .map_err(|e| error(path, format!("damaged .mat file: {e}")))?;
        Ok(Self {
            path: path.to_owned(),
            file,
        })
    }

    /// Each numeric variable's name and number of columns.
    pub(super) fn variables(&self) -> Vec<(String, usize)> {
        (self.file.arrays().iter())
            .map(|a| (a.name().to_owned(), a.size().get(1).copied().unwrap_or(1)))
            .collect()
    }

    /// The names of the numeric variables, for messages.
    fn names(&self) -> String {
        let names: Vec<&str> = self.file.arrays().iter().map(|a| a.name()).collect();
        names.join(", ")
    }

    /// Variable `name` as numbers: a vector, or column `column` of a 2-D array.
    pub(super) fn vector(
        &self,
        name: &str,
        column: Option<usize>,
    ) -> Result<Vec<f64>, ImportError> {
        let array = self.file.find_by_name(name.trim()).ok_or_else(|| {
            error(
                &self.path,
                format!(
                    "no numeric variable `{name}` (the file has: {})",
                    self.names()
                ),
            )
        })?;
        let values = real_values(array.data()).ok_or_else(|| {
            error(
                &self.path,
                format!("`{name}` is complex; a real variable is needed"),
            )
        })?;
        let size = array.size();
        let (rows, columns) = match size.as_slice() {
            [r, c] => (*r, *c),
            _ => {
                return Err(error(
                    &self.path,
                    format!(
                        "`{name}` has {} dimensions; vectors and 2-D arrays only",
                        size.len()
                    ),
                ));
            }
        };
        if rows.checked_mul(columns) != Some(values.len()) {
            return Err(error(
                &self.path,
                format!(
                    "`{name}` says {rows}×{columns} but holds {} values (damaged file?)",
                    values.len()
                ),
            ));
        }
        match column {
            None if rows == 1 || columns == 1 => Ok(values),
            None => Err(error(
                &self.path,
                format!("`{name}` is {rows}×{columns}: say which column (\"column\": k)"),
            )),
            Some(k) if k < columns => Ok(values[k * rows..(k + 1) * rows].to_vec()),
            Some(k) => Err(error(
                &self.path,
                format!("`{name}` is {rows}×{columns}: it has no column {k}"),
            )),
        }
    }
}

/// Numeric data as f64 (column-major, as MATLAB stores it); `None` for complex data, whose
/// imaginary part a real series would drop.
fn real_values(data: &NumericData) -> Option<Vec<f64>> {
    fn all<T: Copy + Into<f64>>(v: &[T], imag: &Option<Vec<T>>) -> Option<Vec<f64>> {
        imag.is_none()
            .then(|| v.iter().map(|&x| x.into()).collect())
    }
    fn wide<T: Copy>(v: &[T], imag: &Option<Vec<T>>, f: fn(T) -> f64) -> Option<Vec<f64>> {
        imag.is_none().then(|| v.iter().map(|&x| f(x)).collect())
    }
    match data {
        NumericData::Int8 { real, imag } => all(real, imag),
        NumericData::UInt8 { real, imag } => all(real, imag),
        NumericData::Int16 { real, imag } => all(real, imag),
        NumericData::UInt16 { real, imag } => all(real, imag),
        NumericData::Int32 { real, imag } => all(real, imag),
        NumericData::UInt32 { real, imag } => all(real, imag),
        NumericData::Int64 { real, imag } => wide(real, imag, |x| x as f64),
        NumericData::UInt64 { real, imag } => wide(real, imag, |x| x as f64),
        NumericData::Single { real, imag } => all(real, imag),
        NumericData::Double { real, imag } => all(real, imag),
    }
}
