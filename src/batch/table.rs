//! The batch's rows as columns: CSV with units in the header, and the same columns for
//! Parquet.

use super::Row;
use crate::provenance::significant;

/// A column's values.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    Text(Vec<String>),
    Number(Vec<Option<f64>>),
    Count(Vec<Option<i64>>),
}

/// One column: a name for programs (`mean_speed`), its unit (`m/s`, empty for text and pure
/// numbers) and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    pub name: String,
    pub unit: &'static str,
    pub values: Values,
}

/// The columns of `rows`, in a fixed order; each fitted constant (the union over the rows)
/// as three columns: value, lower and upper end of its 95 % interval.
pub fn columns(rows: &[Row]) -> Vec<Column> {
    let text = |name: &str, f: &dyn Fn(&Row) -> String| Column {
        name: name.into(),
        unit: "",
        values: Values::Text(rows.iter().map(f).collect()),
    };
    let number = |name: &str, unit: &'static str, f: &dyn Fn(&Row) -> Option<f64>| Column {
        name: name.into(),
        unit,
        values: Values::Number(rows.iter().map(f).collect()),
    };
    let count = |name: &str, f: &dyn Fn(&Row) -> Option<usize>| Column {
        name: name.into(),
        unit: "",
        values: Values::Count(rows.iter().map(|r| f(r).map(|v| v as i64)).collect()),
    };
    let mut out = vec![
        text("file", &|r| r.file.clone()),
        text("athlete", &|r| r.athlete.clone()),
        text("date", &|r| r.date.clone()),
        count("straight", &|r| r.straight),
        number("t0", "s", &|r| r.t0),
        number("t1", "s", &|r| r.t1),
        number("distance", "m", &|r| r.distance),
        number("mean_speed", "m/s", &|r| r.mean_speed),
        count("strokes", &|r| r.strokes),
        number("stroke_rate", "1/min", &|r| r.stroke_rate),
        number("push_off_angle", "deg", &|r| r.push_off_angle),
        number("glide", "s", &|r| r.glide),
        number("work_per_stroke", "J", &|r| r.work_per_stroke),
    ];
    let mut names: Vec<&String> = rows.iter().flat_map(|r| r.constants.keys()).collect();
    names.sort();
    names.dedup();
    for name in names {
        let unit = crate::fit::Constant::named(name).map_or("", |c| match c.unit() {
            "-" => "",
            u => u,
        });
        let get = |f: fn(&super::Fitted) -> f64| move |r: &Row| r.constants.get(name).map(f);
        out.push(number(name, unit, &get(|c| c.value)));
        out.push(number(&format!("{name}_lo"), unit, &get(|c| c.lo)));
        out.push(number(&format!("{name}_hi"), unit, &get(|c| c.hi)));
    }
    for (k, (name, unit)) in [
        ("x_b", "m"),
        ("y_b", "m"),
        ("vx_b", "m/s"),
        ("vy_b", "m/s"),
        ("f_n", "N"),
    ]
    .into_iter()
    .enumerate()
    {
        out.push(number(&format!("residual_{name}"), unit, &|r| {
            r.residuals.map(|v| v[k])
        }));
    }
    out.extend([
        number("J", "", &|r| r.j),
        text("fit_source", &|r| r.fit_source.clone()),
        number("missing_force", "N", &|r| r.missing_force),
        text("body_point", &|r| r.body_point.clone()),
        text("warnings", &|r| r.warnings.clone()),
        text("error", &|r| r.error.clone()),
    ]);
    out
}

/// The columns as CSV: a header of names with their units (`mean_speed [m/s]`), numbers as
/// the shortest text that reads back to them (15 significant digits), blanks where a value
/// is missing.
pub fn csv(columns: &[Column]) -> Result<String, csv::Error> {
    let rows = columns.first().map_or(0, |c| match &c.values {
        Values::Text(v) => v.len(),
        Values::Number(v) => v.len(),
        Values::Count(v) => v.len(),
    });
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(columns.iter().map(|c| match c.unit {
        "" => c.name.clone(),
        u => format!("{} [{u}]", c.name),
    }))?;
    for i in 0..rows {
        w.write_record(columns.iter().map(|c| match &c.values {
            Values::Text(v) => v[i].clone(),
            Values::Number(v) => v[i].map_or_else(String::new, |x| significant(x).to_string()),
            Values::Count(v) => v[i].map_or_else(String::new, |x| x.to_string()),
        }))?;
    }
    let bytes = w.into_inner().map_err(|e| e.into_error())?;
    Ok(String::from_utf8(bytes).expect("CSV of UTF-8 text"))
}
