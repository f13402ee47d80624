//! `skater report --season`: a season's trends from the table `skater batch` wrote: per
//! athlete, the straights in date order with speed, stroke figures and fitted constants,
//! and their trends as plots.

use super::svg::{Plot, Series, escape};
use crate::batch::SeasonRow;
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;

const COLOURS: [&str; 6] = [
    "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#444444",
];

/// What a trend plot shows: the column, its words and unit.
const TRENDS: [(&str, &str, &str); 6] = [
    ("mean_speed", "mean speed", "m/s"),
    ("stroke_rate", "stroke rate", "strokes/min"),
    ("push_off_angle", "push-off angle", "°"),
    ("work_per_stroke", "work per stroke", "J"),
    ("k1", "air friction k1", "N s²/m²"),
    ("mu", "ice friction μ", "-"),
];

/// The season page of `rows` (read from `source`).
pub fn season_html(rows: &[SeasonRow], source: &Path) -> String {
    let name = super::file_name(source);
    let mut page = super::page_start(
        &format!("skater season: {name}"),
        &format!("Season: {name}"),
    );
    let straights: Vec<&SeasonRow> = rows
        .iter()
        .filter(|r| r.get("straight").and_then(|c| c.number()).is_some())
        .collect();
    let failed = rows.len() - straights.len();
    let _ = write!(
        page,
        "<p>{} straights from {}{}.</p>",
        straights.len(),
        escape(&source.display().to_string()),
        match failed {
            0 => String::new(),
            1 => "; 1 file could not be read (its error is in the table)".into(),
            n => format!("; {n} files could not be read (their errors are in the table)"),
        }
    );
    let mut athletes: BTreeMap<String, Vec<&SeasonRow>> = BTreeMap::new();
    for r in straights {
        let athlete = r.get("athlete").map_or("", |c| c.text());
        athletes
            .entry(if athlete.is_empty() {
                "(not named)".into()
            } else {
                athlete.into()
            })
            .or_default()
            .push(r);
    }
    for (athlete, mut rows) in athletes {
        let key = |r: &&SeasonRow| {
            let text = |k: &str| r.get(k).map_or(String::new(), |c| c.text().to_owned());
            let date = text("date");
            (
                crate::recording::epoch_seconds(&date).map(|s| (s * 1000.0) as i64),
                date,
                text("file"),
                r.get("straight").and_then(|c| c.number()).unwrap_or(0.0) as i64,
            )
        };
        rows.sort_by_cached_key(key);
        let _ = write!(
            page,
            "<section class=\"athlete\"><h2>{}</h2>",
            escape(&athlete)
        );
        table(&mut page, &rows);
        let axis = season_axis(&rows);
        for (column, words, unit) in TRENDS {
            page.push_str(&trend(&rows, &axis, column, words, unit).svg());
        }
        page.push_str("</section>");
    }
    super::page_end(&mut page, &format!("{}.", escape(&name)));
    page
}

fn table(page: &mut String, rows: &[&SeasonRow]) {
    page.push_str("<table class=\"season\"><tr><th>#</th><th class=\"text\">date</th><th class=\"text\">file</th><th>straight</th>");
    for (_, words, unit) in TRENDS {
        let _ = write!(page, "<th>{} [{}]</th>", escape(words), escape(unit));
    }
    page.push_str("</tr>");
    for (i, r) in rows.iter().enumerate() {
        let text = |k: &str| escape(r.get(k).map_or("", |c| c.text()));
        let _ = write!(
            page,
            "<tr class=\"row\"><td>{}</td><td class=\"text\">{}</td><td class=\"text\">{}</td><td>{}</td>",
            i + 1,
            text("date"),
            text("file"),
            r.get("straight")
                .and_then(|c| c.number())
                .map_or("–".into(), |n| format!("{n:.0}"))
        );
        for (column, _, _) in TRENDS {
            let cell = r.get(column).and_then(|c| c.number());
            let digits = if column == "mu" {
                4
            } else if column == "k1" {
                3
            } else {
                2
            };
            let _ = write!(
                page,
                "<td>{}</td>",
                cell.map_or("–".into(), |x| format!("{x:.digits$}"))
            );
        }
        page.push_str("</tr>");
    }
    page.push_str("</table>");
}

/// Where the season's straights lie along a trend's x axis, and its words: the days since
/// the first where every straight's date reads as one (RFC 3339, a date-time or a date),
/// else the straight's place in date order.
fn season_axis(rows: &[&SeasonRow]) -> (Vec<f64>, String) {
    let seconds: Option<Vec<f64>> = (rows.iter())
        .map(|r| crate::recording::epoch_seconds(r.get("date").map_or("", |c| c.text())))
        .collect();
    match seconds {
        Some(s) if !s.is_empty() => {
            let first = s.iter().copied().fold(f64::INFINITY, f64::min);
            let day = |x: f64| (x - first) / 86_400.0;
            let since = rows
                .iter()
                .zip(&s)
                .find(|(_, x)| **x == first)
                .map_or(String::new(), |(r, _)| {
                    r.get("date").map_or("", |c| c.text()).to_owned()
                });
            (
                s.into_iter().map(day).collect(),
                format!("days since {}", since.trim()),
            )
        }
        _ => (
            (1..=rows.len()).map(|i| i as f64).collect(),
            "straight, in date order".into(),
        ),
    }
}

/// One column over the season's straights along `axis` (their places and its words, from
/// [`season_axis`]), with the fitted constants' intervals as a band.
fn trend(
    rows: &[&SeasonRow],
    (x, x_label): &(Vec<f64>, String),
    column: &str,
    words: &str,
    unit: &str,
) -> Plot {
    let value = |r: &SeasonRow, k: &str| r.get(k).and_then(|c| c.number());
    let points: Vec<(f64, Option<f64>)> = (rows.iter().zip(x))
        .map(|(r, x)| (*x, value(r, column)))
        .collect();
    let band: Vec<(f64, f64, f64)> = (rows.iter().zip(x))
        .filter_map(|(r, x)| {
            Some((
                *x,
                value(r, &format!("{column}_lo"))?,
                value(r, &format!("{column}_hi"))?,
            ))
        })
        .collect();
    Plot {
        title: format!("{words} over the season"),
        x_label: x_label.clone(),
        y_label: format!("{words} [{unit}]"),
        series: vec![Series {
            name: if band.is_empty() {
                words.into()
            } else {
                format!("{words} with its 95 % interval")
            },
            color: COLOURS[0],
            points,
            dashed: false,
            band,
        }],
    }
}

#[cfg(test)]
mod tests {
    use super::{SeasonRow, season_axis};
    use crate::batch::Cell;

    fn row(date: &str) -> SeasonRow {
        SeasonRow::from([("date".to_owned(), Cell::Text(date.to_owned()))])
    }

    /// Straights lie at their dates (three weeks apart are 21 days apart, not one place);
    /// one date that does not read puts them all back in their order.
    #[test]
    fn the_season_axis_is_the_days_since_the_first_date() {
        let rows = [
            row("2026-01-05"),
            row("2026-01-05T14:30:00"),
            row("2026-01-26"),
        ];
        let refs: Vec<&SeasonRow> = rows.iter().collect();
        let (x, label) = season_axis(&refs);
        assert_eq!(label, "days since 2026-01-05");
        assert_eq!(x[0], 0.0);
        assert!((x[1] - 14.5 / 24.0).abs() < 1e-9, "{x:?}");
        assert_eq!(x[2], 21.0);
        let mixed = [row("2026-01-05"), row("last Tuesday")];
        let refs: Vec<&SeasonRow> = mixed.iter().collect();
        let (x, label) = season_axis(&refs);
        assert_eq!(
            (x, label.as_str()),
            (vec![1.0, 2.0], "straight, in date order")
        );
    }
}
