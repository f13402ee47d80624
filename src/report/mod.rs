//! `skater report`: one self-contained HTML page to send after training (styles and
//! pictures inline, no script, no network): the session, lap and split times, and per
//! straight the stroke table, the time plots with the model beside the measurement, the
//! stroke-normalised curves (mean ± SD per side), the saved fit's constants, the energy
//! audit and the 3D view at each stroke's take-off.

mod season;
mod sections;
pub mod svg;

pub use season::season_html;

use crate::fit::report::FitReport;
use crate::fit::select::Scope;
use crate::fit::session::{FitRequest, fit_recording};
use crate::model_input::Stance;
use crate::provenance::{InputFile, Program};
use crate::replay::Replay;
use crate::strokes::audit::audit_straights;
use std::fmt::Write;
use std::path::Path;
use svg::escape;

/// A picture of the 3D view at a time, as PNG bytes; `None` where it cannot be drawn.
pub type Picture<'a> = dyn FnMut(f64) -> Option<Vec<u8>> + 'a;

/// The report of `replay` (read from `input`), of straight `only` or every straight, with
/// the 3D view at each take-off from `picture`; the constants of `fit` (a fit and what it
/// is), else of the recording's saved fit, else of a fit made for the report.
pub fn html(
    replay: &Replay,
    input: &Path,
    only: Option<usize>,
    fit: Option<(FitReport, &'static str)>,
    picture: &mut Picture<'_>,
) -> String {
    let rec = &replay.recording;
    let file = file_name(input);
    let mut page = page_start(
        &format!("skater report: {file}"),
        &format!("Training report: {file}"),
    );
    sections::header(
        &mut page,
        replay,
        input,
        &Program::this(),
        InputFile::of(input),
    );
    sections::laps(&mut page, replay);
    let indices: Vec<usize> = match only {
        Some(k) => vec![k],
        None => (0..replay.straights.len()).collect(),
    };
    let params = rec.meta.params();
    let audits = audit_straights(rec, &indices, Stance::default(), &params);
    let fit = fit.or_else(|| fit_of(rec, only));
    for (k, audit) in indices.iter().zip(audits) {
        let straight = sections::Straight {
            k: *k,
            audit: audit.ok(),
            fit: fit.as_ref(),
        };
        sections::straight(&mut page, replay, &straight, picture);
    }
    page_end(
        &mut page,
        &format!(
            "{}. Units SI; angles in degrees. Model: the three-point-mass skater of van der Kruk (2013), as the program's docs/model.md sets out.",
            escape(&file)
        ),
    );
    page
}

/// The file name of `path` (its whole path where it has none).
fn file_name(path: &Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// A page's head (its `title`, the styles) and its first heading.
fn page_start(title: &str, heading: &str) -> String {
    format!(
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title><style>{STYLE}</style></head><body><h1>{}</h1>",
        escape(title),
        escape(heading)
    )
}

/// The footer (`what` the page was made from, already escaped) and the page's end.
fn page_end(page: &mut String, what: &str) {
    let _ = writeln!(
        page,
        "<footer>Written by {} {} from {what}</footer></body></html>",
        env!("CARGO_PKG_NAME"),
        env!("CARGO_PKG_VERSION")
    );
}

/// The fit the report shows: the one saved in the recording, else a fit of each reported
/// straight made now (the default constants α, k1, μ), and which it is.
fn fit_of(
    rec: &crate::recording::Recording,
    only: Option<usize>,
) -> Option<(FitReport, &'static str)> {
    if let Some(saved) = FitReport::saved(rec) {
        return Some((saved, "the fit saved in the recording"));
    }
    let request = FitRequest {
        scope: only.map_or(Scope::EachStraight, Scope::Straight),
        ..FitRequest::default()
    };
    let fitted = fit_recording(rec, None, &request, &|_| {}).ok()?;
    Some((
        fitted.report,
        "fitted for this report (each straight alone; no fit was saved)",
    ))
}

/// The page's styles: readable on a screen, and on paper (no backgrounds, plots whole).
pub(crate) const STYLE: &str = "body{font-family:system-ui,sans-serif;margin:2em auto;max-width:960px;color:#222}\
h1{font-size:1.6em}h2{margin-top:2em;border-bottom:2px solid #ccc}h3{margin-top:1.4em}\
table{border-collapse:collapse;margin:0.6em 0;font-size:0.9em}th,td{border:1px solid #ccc;padding:2px 6px;text-align:right}\
th{background:#f2f2f2}td.text,th.text{text-align:left}.note{color:#555;font-size:0.9em}\
svg.plot{display:block;margin:0.8em 0;max-width:100%;height:auto}svg .title{font-size:14px;font-weight:600}\
svg .tick,svg .legend,svg .axis{font-size:11px;fill:#333}svg .none{font-size:16px;fill:#888}\
svg .frame{fill:none;stroke:#999}svg .grid{stroke:#e4e4e4}\
figure{display:inline-block;margin:4px}figure img{width:300px;border:1px solid #ccc}figcaption{font-size:0.8em;color:#555}\
footer{margin-top:3em;font-size:0.8em;color:#666}\
@media print{h2{break-before:page}svg.plot,figure{break-inside:avoid}th{background:none}}";
