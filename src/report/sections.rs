//! The report's sections.

use super::svg::{Plot, Series, escape};
use crate::compare::Measurement;
use crate::fit::report::FitReport;
use crate::model::{Run, Sample, Side};
use crate::numbering::number;
use crate::provenance::{InputFile, Program};
use crate::recording::{Location, Recording};
use crate::replay::Replay;
use crate::strokes::audit::StraightAudit;
use crate::strokes::figures::Figures;
use crate::strokes::normalised::{POINTS, Quantity, band, overlay};
use crate::strokes::{Kinematics, StraightStrokes};
use base64::Engine;
use std::fmt::Write;
use std::path::Path;

const LEFT: &str = "#1f77b4";
const RIGHT: &str = "#d62728";
const MODEL: &str = "#444444";
const FRICTION: &str = "#2ca02c";

/// Athlete, date, sensors with their coverage, provenance.
pub(super) fn header(
    page: &mut String,
    replay: &Replay,
    input: &Path,
    program: &Program,
    file: Option<InputFile>,
) {
    let rec = &replay.recording;
    let m = &rec.meta;
    let or_dash = |s: &str| {
        if s.is_empty() {
            "–".to_owned()
        } else {
            escape(s)
        }
    };
    let _ = write!(
        page,
        "<table class=\"session\"><tr><th class=\"text\">athlete</th><td class=\"text\">{}</td></tr><tr><th class=\"text\">date</th><td class=\"text\">{}</td></tr><tr><th class=\"text\">rink</th><td class=\"text\">{}</td></tr><tr><th class=\"text\">mass</th><td class=\"text\">{:.1} kg{}</td></tr>",
        or_dash(&m.skater),
        or_dash(&m.date),
        or_dash(&m.rink),
        m.params().mass,
        if m.mass > 0.0 {
            ""
        } else {
            " (not in the recording: the model's default)"
        }
    );
    if m.synthetic {
        page.push_str("<tr><th class=\"text\">note</th><td class=\"text\">a SYNTHETIC session: the model seen through sensor models, not a skater</td></tr>");
    }
    let _ = write!(
        page,
        "<tr><th class=\"text\">file</th><td class=\"text\">{}{}</td></tr><tr><th class=\"text\">written by</th><td class=\"text\">{} {}</td></tr></table>",
        escape(&input.display().to_string()),
        file.map_or(String::new(), |f| format!(", {} bytes", f.bytes)),
        escape(&program.name),
        escape(&program.version)
    );
    let spans: Vec<(f64, f64)> = replay.straights.iter().map(|s| (s.t0, s.t1)).collect();
    let measured: f64 = spans.iter().map(|(a, b)| b - a).sum();
    page.push_str("<h3>Sensors</h3><table class=\"sensors\"><tr><th class=\"text\">stream</th><th class=\"text\">sensor</th><th>samples</th><th>rate [Hz]</th><th>coverage of the straights [%]</th><th class=\"text\">follows</th></tr>");
    for (id, track) in rec.streams() {
        let rate = track
            .nominal_period()
            .map_or("–".to_owned(), |p| format!("{:.1}", 1.0 / p));
        let covered: f64 = (spans.iter())
            .map(|(a, b)| track.coverage_in(*a, *b) * (b - a))
            .sum();
        let coverage = 100.0 * covered / measured.max(1e-9);
        let follows = if id.is_position() {
            match id {
                crate::recording::StreamId::Igps(Location::Body)
                | crate::recording::StreamId::Mocap(Location::Body) => {
                    m.body_point(&id.path()).to_owned()
                }
                _ => String::new(),
            }
        } else {
            String::new()
        };
        let _ = write!(
            page,
            "<tr><td class=\"text\">{}</td><td class=\"text\">{}</td><td>{}</td><td>{rate}</td><td>{coverage:.1}</td><td class=\"text\">{}</td></tr>",
            id.path(),
            id.sensor(),
            track.times().len(),
            escape(&follows)
        );
    }
    page.push_str("</table>");
    if !rec.videos.is_empty() {
        let cameras: Vec<&str> = rec.videos.iter().map(|v| v.camera.as_str()).collect();
        let _ = write!(
            page,
            "<p class=\"note\">Video: camera {}; the pictures at each take-off show camera {}'s frame beside the 3D view.</p>",
            escape(&cameras.join(", ")),
            escape(cameras[0])
        );
    }
}

/// Lap times (from one straight's start to the next: one lap) and the stroke rate per lap.
pub(super) fn laps(page: &mut String, replay: &Replay) {
    let straights = &replay.straights;
    if straights.len() < 2 {
        return;
    }
    page.push_str("<h2>Laps</h2><p class=\"note\">A lap runs from the start of one measured straight to the start of the next; the stroke rate is that of the straight's strokes.</p><table class=\"laps\"><tr><th>lap</th><th>lap time [s]</th><th>split: total [s]</th><th>strokes on the straight</th><th>stroke rate [strokes/min]</th></tr>");
    let mut total = 0.0;
    let strokes = replay.recording.strokes();
    for (k, pair) in straights.windows(2).enumerate() {
        let lap = pair[1].t0 - pair[0].t0;
        total += lap;
        let on: Vec<f64> = (strokes.iter())
            .filter(|(t, _)| *t >= pair[0].t0 - 1e-6 && *t <= pair[0].t1)
            .map(|(t, _)| *t)
            .collect();
        let rate = match (on.first(), on.last()) {
            (Some(a), Some(b)) if on.len() > 1 && b > a => {
                format!("{:.1}", 60.0 * (on.len() - 1) as f64 / (b - a))
            }
            _ => "–".into(),
        };
        let _ = write!(
            page,
            "<tr><td>{}</td><td>{lap:.2}</td><td>{total:.2}</td><td>{}</td><td>{rate}</td></tr>",
            number(k),
            on.len()
        );
    }
    page.push_str("</table>");
}

/// What a straight's section shows beside the recording.
pub(super) struct Straight<'a> {
    pub k: usize,
    pub audit: Option<StraightAudit>,
    /// The fit to show, and what it is.
    pub fit: Option<&'a (FitReport, &'static str)>,
}

/// One straight: summary, strokes, plots, curves, constants, audit, pictures.
pub(super) fn straight(
    page: &mut String,
    replay: &Replay,
    straight: &Straight<'_>,
    picture: &mut super::Picture<'_>,
) {
    let k = straight.k;
    let s = &replay.straights[k];
    let rec = &replay.recording;
    let _ = write!(
        page,
        "<section class=\"straight\" id=\"straight-{}\"><h2>Straight {} ({:.2}–{:.2} s)</h2>",
        number(k),
        number(k),
        s.t0,
        s.t1
    );
    let run = s.run.as_ref().ok();
    if let Err(e) = &s.run {
        let _ = write!(
            page,
            "<p class=\"note\">No model run: {}.</p>",
            escape(&e.to_string())
        );
    }
    let table = replay.stroke_table(k, None).and_then(Result::ok);
    match &table {
        Some(t) => stroke_table(page, t),
        None => {
            page.push_str("<p class=\"note\">No stroke table: the strokes could not be found.</p>")
        }
    }
    let measurement = Measurement::new(rec, s.t0, s.t1);
    for plot in time_plots(rec, &measurement, run, (s.t0, s.t1)) {
        page.push_str(&plot.svg());
    }
    if let Some(t) = &table {
        page.push_str("<h3>Over each stroke (0–100 %), mean ± SD per side</h3>");
        let measured = Kinematics::measured(rec);
        let plan = s.plan.as_ref().ok();
        for quantity in [Quantity::Speed, Quantity::NormalForce, Quantity::Lean] {
            let drawn = overlay(quantity, t, measured.as_ref(), run, plan);
            page.push_str(&stroke_plot(quantity, &drawn).svg());
        }
    }
    constants(page, straight.fit, s.t0, s.t1);
    if let Some(a) = &straight.audit {
        audit_summary(page, a);
    }
    if let Some(run) = run {
        pictures(page, run, picture);
    }
    page.push_str("</section>");
}

fn stroke_table(page: &mut String, t: &StraightStrokes) {
    page.push_str("<h3>Strokes</h3><p class=\"note\">Each cell: measured, and the model's in brackets.</p><table class=\"strokes\"><tr><th>stroke</th><th class=\"text\">skate</th>");
    for r in Figures::READINGS {
        let _ = write!(
            page,
            "<th title=\"{}\">{} [{}]</th>",
            escape(r.help),
            escape(r.label),
            escape(r.unit)
        );
    }
    page.push_str("</tr>");
    for (i, row) in t.strokes.iter().enumerate() {
        let _ = write!(
            page,
            "<tr class=\"stroke\"><td>{}{}</td><td class=\"text\">{}</td>",
            number(i),
            if row.measured.complete { "" } else { " (part)" },
            row.measured.side.name()
        );
        let model = row.model.map(|m| m.figures.values());
        for (j, (v, r)) in row
            .measured
            .figures
            .values()
            .iter()
            .zip(Figures::READINGS)
            .enumerate()
        {
            let show = |v: Option<f64>| {
                v.map_or("–".to_owned(), |v| {
                    format!("{:.*}", r.decimals, v * r.scale)
                })
            };
            let m = model
                .map(|m| format!(" ({})", show(m[j])))
                .unwrap_or_default();
            let _ = write!(page, "<td>{}{m}</td>", show(*v));
        }
        page.push_str("</tr>");
    }
    page.push_str("</table>");
}

/// Speed, skate force, lean and power over the straight, the model beside the measurement.
fn time_plots(
    rec: &Recording,
    m: &Measurement,
    run: Option<&Run>,
    (t0, t1): (f64, f64),
) -> Vec<Plot> {
    let model = |name: &str, color: &'static str, f: &dyn Fn(&Sample) -> f64| Series {
        name: name.into(),
        color,
        points: run.map_or_else(Vec::new, |r| {
            r.samples.iter().map(|s| (s.t, Some(f(s)))).collect()
        }),
        dashed: true,
        ..Series::default()
    };
    let gappy = |t: &[f64], v: &dyn Fn(usize) -> f64| -> Vec<(f64, Option<f64>)> {
        let mut out = Vec::with_capacity(t.len());
        for i in 0..t.len() {
            if i > 0 && t[i] - t[i - 1] > 0.2 {
                out.push((t[i - 1], None));
            }
            out.push((t[i], Some(v(i))));
        }
        out
    };
    let speed = Series {
        name: "measured".into(),
        color: LEFT,
        points: gappy(&m.velocity.t, &|i| {
            m.velocity.v[i][0].hypot(m.velocity.v[i][1])
        }),
        ..Series::default()
    };
    let side_series = |side: Side, what: &str, points| Series {
        name: format!("{} skate, {what}", side.name()),
        color: if side == Side::Left { LEFT } else { RIGHT },
        points,
        ..Series::default()
    };
    let forces: Vec<Series> = [Side::Left, Side::Right]
        .into_iter()
        .zip(&m.force)
        .map(|(side, f)| side_series(side, "measured", gappy(&f.t, &|i| f.v[i][0])))
        .collect();
    let leans: Vec<Series> = [Side::Left, Side::Right]
        .into_iter()
        .filter_map(|side| {
            let tr = rec.lean.get(&side)?.window(t0, t1 + 1e-6);
            Some(side_series(side, "measured", gappy(&tr.t, &|i| tr.v[i][0])))
        })
        .collect();
    let plot = |title: &str, unit: &str, mut series: Vec<Series>, first: Series| {
        series.insert(0, first);
        Plot {
            title: title.into(),
            x_label: "time [s]".into(),
            y_label: format!("{title} [{unit}]"),
            series,
        }
    };
    vec![
        plot(
            "speed",
            "m/s",
            vec![speed],
            model("model", MODEL, &|s| s.vx_b.hypot(s.vy_b)),
        ),
        plot(
            "skate force f_n",
            "N",
            forces,
            model("model", MODEL, &|s| s.f_n),
        ),
        plot("lean", "°", leans, model("model", MODEL, &|s| s.lean_deg)),
        plot(
            "power",
            "W",
            vec![model("model friction loss P_w", FRICTION, &|s| s.p_w)],
            model("model leg power P_h", MODEL, &|s| s.p_h),
        ),
    ]
}

/// One quantity over each stroke: the mean ± SD per side, measured solid, model dashed.
fn stroke_plot(quantity: Quantity, drawn: &crate::strokes::normalised::Overlay) -> Plot {
    let mut series = Vec::new();
    for source in &drawn.series {
        for side in [Side::Left, Side::Right] {
            let b = band(source.curves.iter().filter(|c| c.side == side));
            let x = |k: usize| k as f64 * 100.0 / (POINTS - 1) as f64;
            series.push(Series {
                name: format!("{} skate, {}", side.name(), source.source),
                color: if side == Side::Left { LEFT } else { RIGHT },
                points: (0..POINTS).map(|k| (x(k), b.mean[k])).collect(),
                dashed: source.source == "model",
                band: (0..POINTS)
                    .filter_map(|k| Some((x(k), b.mean[k]? - b.sd[k]?, b.mean[k]? + b.sd[k]?)))
                    .filter(|_| source.source == "measured")
                    .collect(),
            });
        }
    }
    Plot {
        title: format!("{} over the stroke", quantity.label()),
        x_label: "stroke [%]".into(),
        y_label: quantity.label().into(),
        series,
    }
}

/// The saved fit's constants over the straight, with their intervals and units.
fn constants(page: &mut String, fit: Option<&(FitReport, &'static str)>, t0: f64, t1: f64) {
    page.push_str("<h3>Fitted constants</h3>");
    let Some((report, what)) = fit else {
        page.push_str("<p class=\"note\">No fit: none was saved in the recording and none could be made now.</p>");
        return;
    };
    let Some(segment) = report.segment_over(t0, t1) else {
        page.push_str("<p class=\"note\">The saved fit does not cover this straight.</p>");
        return;
    };
    let _ = write!(
        page,
        "<table class=\"constants\"><tr><th class=\"text\">constant</th><th>value</th><th>95 % interval</th><th class=\"text\">unit</th><th class=\"text\">note</th></tr>"
    );
    for (name, c) in &segment.constants {
        let words = crate::fit::Constant::named(name).map_or(name.as_str(), |c| c.words());
        let unit = if c.unit == "-" {
            "(a pure number)"
        } else {
            c.unit.as_str()
        };
        let _ = write!(
            page,
            "<tr><td class=\"text\">{}</td><td>{:.4}</td><td>{:.4} – {:.4}</td><td class=\"text\">{}</td><td class=\"text\">{}</td></tr>",
            escape(words),
            c.value,
            c.lo,
            c.hi,
            escape(unit),
            if c.identifiable {
                ""
            } else {
                "not identifiable from these data"
            }
        );
    }
    let _ = write!(
        page,
        "</table><p class=\"note\">{}: over {} ({:.2}–{:.2} s, {} strokes); net error J {:.3e}.</p>",
        escape(what),
        escape(&segment.kind),
        segment.t0,
        segment.t1,
        segment.strokes,
        segment.j
    );
}

fn audit_summary(page: &mut String, a: &StraightAudit) {
    page.push_str("<h3>Energy audit</h3><table class=\"audit\"><tr><th class=\"text\">phase</th><th>time [s]</th><th>required [J]</th><th>model leg work [J]</th><th>deficit [J]</th></tr>");
    for (name, x) in [("single stance", &a.single), ("double stance", &a.double)] {
        let _ = write!(
            page,
            "<tr><td class=\"text\">{name}</td><td>{:.2}</td><td>{:.0}</td><td>{:.0}</td><td>{:.0}</td></tr>",
            x.duration, x.required, x.model_leg, x.deficit
        );
    }
    page.push_str("</table>");
    if let Some(words) = a.missing_force_words() {
        let _ = write!(page, "<p>{}.</p>", escape(&words));
    }
}

/// The 3D view at each model stroke's take-off.
fn pictures(page: &mut String, run: &Run, picture: &mut super::Picture<'_>) {
    let mut drawn = String::new();
    for (i, s) in run.strokes.iter().enumerate() {
        let t = s.t1;
        let Some(png) = picture(t) else { continue };
        let data = base64::engine::general_purpose::STANDARD.encode(png);
        let _ = write!(
            drawn,
            "<figure><img alt=\"the skater at stroke {}'s take-off\" src=\"data:image/png;base64,{data}\"><figcaption>stroke {} ({}), take-off at {t:.2} s</figcaption></figure>",
            number(i),
            number(i),
            s.side.name()
        );
    }
    if !drawn.is_empty() {
        page.push_str("<h3>At each take-off</h3>");
        page.push_str(&drawn);
    }
}
