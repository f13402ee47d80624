//! The batch's columns as a Parquet file (the arrow-rs `parquet` crate's column writers,
//! without Arrow): one row group, every column optional, text as UTF-8 byte arrays; each
//! column's unit in the file's key-value metadata under `skater.units` (JSON), beside
//! `skater.program`.

use super::{Column, Values};
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::errors::ParquetError;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;
use std::sync::Arc;

/// The columns as the bytes of a Parquet file.
pub fn parquet_bytes(columns: &[Column]) -> Result<Vec<u8>, ParquetError> {
    let fields = columns.iter().map(field).collect::<Result<Vec<_>, _>>()?;
    let schema = Type::group_type_builder("season")
        .with_fields(fields.into_iter().map(Arc::new).collect())
        .build()?;
    let units: serde_json::Map<String, serde_json::Value> = (columns.iter())
        .map(|c| (c.name.clone(), c.unit.into()))
        .collect();
    let program = crate::provenance::Program::this();
    let properties = WriterProperties::builder()
        .set_key_value_metadata(Some(vec![
            KeyValue::new(
                "skater.units".into(),
                serde_json::Value::Object(units).to_string(),
            ),
            KeyValue::new(
                "skater.program".into(),
                format!("{} {}", program.name, program.version),
            ),
        ]))
        .build();
    let mut out = Vec::new();
    let mut writer = SerializedFileWriter::new(&mut out, Arc::new(schema), Arc::new(properties))?;
    let mut group = writer.next_row_group()?;
    let mut k = 0;
    while let Some(mut column) = group.next_column()? {
        let levels = |present: &dyn Fn(usize) -> bool, n: usize| -> Vec<i16> {
            (0..n).map(|i| i16::from(present(i))).collect()
        };
        match &columns[k].values {
            Values::Text(v) => {
                let values: Vec<ByteArray> =
                    v.iter().map(|s| ByteArray::from(s.as_str())).collect();
                let defined = levels(&|_| true, v.len());
                column
                    .typed::<ByteArrayType>()
                    .write_batch(&values, Some(&defined), None)?;
            }
            Values::Number(v) => {
                let values: Vec<f64> = v.iter().flatten().copied().collect();
                let defined = levels(&|i| v[i].is_some(), v.len());
                column
                    .typed::<DoubleType>()
                    .write_batch(&values, Some(&defined), None)?;
            }
            Values::Count(v) => {
                let values: Vec<i64> = v.iter().flatten().copied().collect();
                let defined = levels(&|i| v[i].is_some(), v.len());
                column
                    .typed::<Int64Type>()
                    .write_batch(&values, Some(&defined), None)?;
            }
        }
        column.close()?;
        k += 1;
    }
    group.close()?;
    writer.close()?;
    Ok(out)
}

/// The schema field of a column: optional, its physical type and, for text, UTF-8.
fn field(column: &Column) -> Result<Type, ParquetError> {
    use parquet::basic::{LogicalType, Repetition, Type as Physical};
    let (physical, logical) = match column.values {
        Values::Text(_) => (Physical::BYTE_ARRAY, Some(LogicalType::String)),
        Values::Number(_) => (Physical::DOUBLE, None),
        Values::Count(_) => (Physical::INT64, None),
    };
    Type::primitive_type_builder(&column.name, physical)
        .with_repetition(Repetition::OPTIONAL)
        .with_logical_type(logical)
        .build()
}
