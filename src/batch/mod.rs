//! `skater batch`: a season of straights as one table, a row per straight of every
//! recording (read in parallel): who and when, distance, speed, stroke figures, the fitted
//! constants with their intervals, the residuals and the audit's missing force. A file
//! that cannot be read is a row with its error, not the end of the run.

mod parquet;
mod read;
mod table;

pub use parquet::parquet_bytes;
pub use read::{Cell, SeasonRow, read_season};
pub use table::{Column, Values, columns, csv};

use crate::centre_of_mass::{BodyChoice, into_body};
use crate::fit::select::Scope;
use crate::fit::session::{FitRequest, fit_recording};
use crate::fit::{Constant, report::FitReport};
use crate::model_input::Stance;
use crate::numeric::mean_sd;
use crate::recording::{Location, Recording, store::load};
use crate::replay::Replay;
use crate::strokes::audit::audit_straights;
use std::collections::BTreeMap;
use std::path::Path;

/// What each straight is given beside its measurement.
#[derive(Clone, Debug, Default)]
pub struct BatchOptions {
    /// Fit these constants on each straight alone; `None`: the fit saved in the recording,
    /// where there is one.
    pub fit: Option<Vec<Constant>>,
    /// The model's body point (`--body`).
    pub body: Option<BodyChoice>,
}

/// A fitted constant: value and 95 % interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fitted {
    pub value: f64,
    pub lo: f64,
    pub hi: f64,
}

/// One straight of one recording, or a file that gave none (its `error` then says why).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Row {
    pub file: String,
    pub athlete: String,
    pub date: String,
    /// Numbered from 1; `None` on a file's error row.
    pub straight: Option<usize>,
    pub t0: Option<f64>,
    pub t1: Option<f64>,
    /// Along the straight [m].
    pub distance: Option<f64>,
    pub mean_speed: Option<f64>,
    pub strokes: Option<usize>,
    /// Strokes per minute.
    pub stroke_rate: Option<f64>,
    /// Mean over the complete strokes of both sides [°].
    pub push_off_angle: Option<f64>,
    pub glide: Option<f64>,
    /// The measured work per stroke [J].
    pub work_per_stroke: Option<f64>,
    /// Constant name → value and interval.
    pub constants: BTreeMap<String, Fitted>,
    /// Mean absolute residuals R_j (5.2.5): x_b, y_b [m], vx_b, vy_b [m/s], f_n [N].
    pub residuals: Option<[f64; 5]>,
    /// The net error J (5.2.2).
    pub j: Option<f64>,
    /// Where the constants came from: `fitted`, `saved` or empty.
    pub fit_source: String,
    /// The mean propulsion the model lacks [N] (negative: it pushes more than needed).
    pub missing_force: Option<f64>,
    /// What the model's B was taken from, in words.
    pub body_point: String,
    /// What reading the file warned of (damage skipped, messages not taken), joined by `; `.
    pub warnings: String,
    /// Why this row has no figures (a file that cannot be read, a straight without model
    /// input); empty otherwise.
    pub error: String,
}

/// The rows of the recording at `path`: one per straight, or one with the file's error.
pub fn rows_of(path: &Path, options: &BatchOptions) -> Vec<Row> {
    let file = path.display().to_string();
    let failed = |error: String, warnings: &[String]| {
        vec![Row {
            file: file.clone(),
            error,
            warnings: warnings.join("; "),
            ..Row::default()
        }]
    };
    let (rec, warnings) = match load(path) {
        Ok(read) => read,
        Err(e) => return failed(e.to_string(), &[]),
    };
    let (rec, used) = match into_body(rec, options.body) {
        Ok(chosen) => chosen,
        Err(e) => return failed(e.to_string(), &warnings),
    };
    let replay = Replay::new(rec);
    if replay.straights.is_empty() {
        return failed("no straights found".into(), &warnings);
    }
    let rec = &replay.recording;
    let indices: Vec<usize> = (0..replay.straights.len()).collect();
    let audits = audit_straights(rec, &indices, Stance::default(), &rec.meta.params());
    let fit = fit_report(rec, options);
    (indices.iter().zip(audits))
        .map(|(&k, audit)| {
            let mut row = straight_row(&replay, k);
            row.file = file.clone();
            row.warnings = warnings.join("; ");
            row.body_point = used.words();
            row.missing_force = audit.ok().and_then(|a| a.missing_force);
            if let Some((report, source)) = &fit {
                fill_fit(&mut row, report, source, &replay, k);
            }
            row
        })
        .collect()
}

/// The fit the rows report: each straight fitted now where asked, else the saved one.
fn fit_report(rec: &Recording, options: &BatchOptions) -> Option<(FitReport, &'static str)> {
    match &options.fit {
        Some(constants) => {
            let request = FitRequest {
                scope: Scope::EachStraight,
                constants: constants.iter().map(|c| (*c, c.default_bounds())).collect(),
                ..FitRequest::default()
            };
            let fitted = fit_recording(rec, None, &request, &|_| {}).ok()?;
            Some((fitted.report, "fitted"))
        }
        None => FitReport::saved(rec).map(|r| (r, "saved")),
    }
}

fn fill_fit(row: &mut Row, report: &FitReport, source: &'static str, replay: &Replay, k: usize) {
    let s = &replay.straights[k];
    let Some(segment) = report.segment_over(s.t0, s.t1) else {
        return;
    };
    row.fit_source = source.into();
    row.constants = (segment.constants.iter())
        .map(|(name, c)| {
            let fitted = Fitted {
                value: c.value,
                lo: c.lo,
                hi: c.hi,
            };
            (name.clone(), fitted)
        })
        .collect();
    let r = &segment.residuals;
    row.residuals = Some([r.x_b, r.y_b, r.vx_b, r.vy_b, r.f_n]);
    row.j = Some(segment.j);
}

/// The measured figures of straight `k`.
fn straight_row(replay: &Replay, k: usize) -> Row {
    let rec = &replay.recording;
    let s = &replay.straights[k];
    let mut row = Row {
        athlete: rec.meta.skater.clone(),
        date: rec.meta.date.clone(),
        straight: Some(crate::numbering::number(k)),
        t0: Some(s.t0),
        t1: Some(s.t1),
        ..Row::default()
    };
    if let Some(body) = rec
        .positions(Location::Body)
        .map(|b| b.window(s.t0, s.t1 + 1e-9))
        && let (Some(a), Some(b)) = (body.v.first(), body.v.last())
    {
        let distance = (b[1] - a[1]).abs();
        let duration = body.t[body.t.len() - 1] - body.t[0];
        row.distance = Some(distance);
        row.mean_speed = (duration > 0.0).then(|| distance / duration);
    }
    let table = match replay.stroke_table(k, None) {
        Some(Ok(table)) => table,
        Some(Err(e)) => {
            row.error = format!("no stroke table: {e}");
            return row;
        }
        None => return row,
    };
    let starts: Vec<f64> = table.strokes.iter().map(|r| r.measured.start).collect();
    row.strokes = Some(starts.len());
    if let (Some(a), Some(b)) = (starts.first(), starts.last())
        && starts.len() > 1
        && b > a
    {
        row.stroke_rate = Some(60.0 * (starts.len() - 1) as f64 / (b - a));
    }
    let complete = || {
        (table.strokes.iter())
            .filter(|r| r.measured.complete)
            .map(|r| &r.measured.figures)
    };
    let mean = |f: &dyn Fn(&crate::strokes::figures::Figures) -> Option<f64>| {
        let values: Vec<f64> = complete().filter_map(f).collect();
        mean_sd(&values).map(|(m, _)| m)
    };
    row.push_off_angle = mean(&|f| f.theta_takeoff).map(f64::to_degrees);
    row.glide = mean(&|f| f.glide);
    row.work_per_stroke = mean(&|f| f.work);
    row
}
