//! Stroke analysis: the strokes of a straight as a table, measured beside the model
//! (`skater-strokes/1`), their curves over 0–100 % of each stroke with the mean ± SD per side
//! ([`normalised`]), and two straights side by side ([`side_by_side`]).
//!
//! Measured strokes are where the measurement separates them (stored events, else the
//! crossing of the skates' normal forces, else the skates' take-off, as the model input);
//! each is matched with the model stroke of the same skate that overlaps it most. The first
//! and last strokes of a straight are cut by its ends unless stored events mark them: they
//! are listed as incomplete and left out of the means.

pub mod audit;
pub mod figures;
pub mod normalised;
pub mod side_by_side;

use crate::model::{Params, Run, Side};
use crate::model_input::{InputError, Segmentation, stroke_starts};
use crate::numeric::mean_sd;
use crate::recording::{Location, Recording};
pub use figures::{Figures, Kinematics};
use serde::Serialize;

/// The `format` tag of a stroke table file.
pub const FORMAT: &str = "skater-strokes/1";

/// One stroke, measured or simulated.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Stroke {
    pub side: Side,
    /// Start [s].
    pub start: f64,
    /// Whether both ends are stroke changes (not the straight's ends).
    pub complete: bool,
    #[serde(flatten)]
    pub figures: Figures,
}

/// A measured stroke with the model's stroke beside it.
#[derive(Clone, Debug, Serialize)]
pub struct StrokeRow {
    #[serde(flatten)]
    pub measured: Stroke,
    /// The model stroke of the same skate overlapping this one most; `None` without a run.
    pub model: Option<Stroke>,
}

/// Mean and standard deviation of each figure over a side's complete strokes.
#[derive(Clone, Debug, Default, Serialize)]
pub struct SideStatistics {
    pub count: usize,
    pub mean: Figures,
    pub sd: Figures,
}

/// Left and right statistics, measured and model.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Statistics {
    pub left: SideStatistics,
    pub right: SideStatistics,
}

/// The stroke table of one straight.
#[derive(Clone, Debug, Serialize)]
pub struct StraightStrokes {
    pub index: usize,
    pub t0: f64,
    pub t1: f64,
    /// What separated the measured strokes.
    pub segmentation: Segmentation,
    pub strokes: Vec<StrokeRow>,
    pub measured: Statistics,
    pub model: Option<Statistics>,
}

/// Why a straight has no stroke table.
#[derive(Debug, thiserror::Error)]
pub enum StrokesError {
    #[error("no body positions (iGPS or motion capture) to find strokes in")]
    NoBody,
    #[error(transparent)]
    Segmentation(#[from] InputError),
}

/// The stroke table of straight `index` ([t0, t1]) of `rec`, with the model strokes of
/// `run` (simulated at `params`) beside the measured ones; `how` overrides the segmentation.
pub fn stroke_table(
    rec: &Recording,
    index: usize,
    (t0, t1): (f64, f64),
    run: Option<&Run>,
    params: &Params,
    how: Option<Segmentation>,
) -> Result<StraightStrokes, StrokesError> {
    let measured = Kinematics::measured(rec).ok_or(StrokesError::NoBody)?;
    let how = how.unwrap_or(Segmentation::best(rec));
    let starts = stroke_starts(rec, t0, t1, how)?;
    let end = (rec.positions(Location::Body))
        .and_then(|b| b.window(t0, t1 + 1e-6).t.last().copied())
        .unwrap_or(t1);
    let spans = spans(&starts, end, how == Segmentation::Events);
    let model_strokes: Vec<Stroke> = run.map_or_else(Vec::new, |run| {
        let k = Kinematics::simulated(run);
        let n = run.strokes.len();
        (run.strokes.iter().enumerate())
            .map(|(j, s)| Stroke {
                side: s.side,
                start: s.t0,
                complete: j > 0 && j + 1 < n,
                figures: k.figures(s.side, s.t0, s.t1, params),
            })
            .collect()
    });
    let strokes: Vec<StrokeRow> = spans
        .iter()
        .map(|&(side, a, b, complete)| StrokeRow {
            measured: Stroke {
                side,
                start: a,
                complete,
                figures: measured.figures(side, a, b, params),
            },
            model: best_overlap(&model_strokes, side, a, b),
        })
        .collect();
    let measured_stats = statistics(strokes.iter().map(|r| &r.measured));
    let model = run.map(|_| statistics(strokes.iter().filter_map(|r| r.model.as_ref())));
    Ok(StraightStrokes {
        index,
        t0,
        t1,
        segmentation: how,
        strokes,
        measured: measured_stats,
        model,
    })
}

/// (side, start, end, complete) of each stroke from its start to the next one's, the last
/// to `end`; complete where both ends are stroke changes (or stored events).
fn spans(starts: &[(f64, Side)], end: f64, events: bool) -> Vec<(Side, f64, f64, bool)> {
    (starts.iter().enumerate())
        .map(|(k, &(a, side))| {
            let next = starts.get(k + 1).map(|n| n.0);
            let b = next.unwrap_or(end);
            (side, a, b, next.is_some() && (k > 0 || events))
        })
        .filter(|(_, a, b, _)| b > a)
        .collect()
}

/// The stroke of `side` in `strokes` that overlaps [a, b] most, at least half of the shorter.
fn best_overlap(strokes: &[Stroke], side: Side, a: f64, b: f64) -> Option<Stroke> {
    let overlap = |s: &Stroke| (b.min(s.start + s.figures.duration) - a.max(s.start)).max(0.0);
    strokes
        .iter()
        .filter(|s| s.side == side)
        .filter(|s| overlap(s) >= 0.5 * (b - a).min(s.figures.duration))
        .max_by(|x, y| overlap(x).total_cmp(&overlap(y)))
        .copied()
}

fn statistics<'a>(strokes: impl Iterator<Item = &'a Stroke> + Clone) -> Statistics {
    let side = |side: Side| {
        let figures: Vec<Figures> = (strokes.clone())
            .filter(|s| s.side == side && s.complete)
            .map(|s| s.figures)
            .collect();
        side_statistics(&figures)
    };
    Statistics {
        left: side(Side::Left),
        right: side(Side::Right),
    }
}

/// Mean and sample SD of each figure; a figure missing in any stroke is missing.
fn side_statistics(figures: &[Figures]) -> SideStatistics {
    let of = |k: usize| -> (Option<f64>, Option<f64>) {
        let values: Option<Vec<f64>> = figures.iter().map(|f| f.values()[k]).collect();
        values.as_deref().and_then(mean_sd).unzip()
    };
    let (mean, sd): (Vec<_>, Vec<_>) = (0..Figures::NAMES.len()).map(of).unzip();
    let figures_of =
        |v: Vec<Option<f64>>| Figures::from_values(v.try_into().expect("a value per name"));
    SideStatistics {
        count: figures.len(),
        mean: figures_of(mean),
        sd: figures_of(sd),
    }
}

/// The stroke tables of a whole file (`skater-strokes/1`).
#[derive(Clone, Debug, Serialize)]
pub struct StrokesFile {
    pub format: &'static str,
    pub straights: Vec<StraightStrokes>,
}

/// Which headings a stroke table's CSV has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Headings {
    /// The figures' names in SI units (`theta_takeoff [rad]`): for scripts.
    Names,
    /// The words and units a person reads (`push-off angle [°]`), the values in those units.
    Words,
}

impl StraightStrokes {
    /// The measured strokes both of whose ends are stroke changes.
    pub fn complete_strokes(&self) -> impl Iterator<Item = &Stroke> {
        self.strokes
            .iter()
            .map(|r| &r.measured)
            .filter(|s| s.complete)
    }

    /// The table as CSV: one row per stroke, measured then model columns, units in the
    /// header; straights and strokes numbered from 1, as every other output a person reads.
    /// The columns are the figures' names in SI units (`theta_takeoff [rad]`), for scripts.
    pub fn csv(&self) -> String {
        self.csv_with(Headings::Names)
    }

    /// The table as CSV with `headings`: [`Headings::Names`] as [`StraightStrokes::csv`];
    /// [`Headings::Words`] the app's words and units (`push-off angle [°]`, the values in
    /// them), for a coach's spreadsheet.
    pub fn csv_with(&self, headings: Headings) -> String {
        let (columns, scales): (Vec<String>, Vec<f64>) = match headings {
            Headings::Names => (Figures::NAMES.iter())
                .map(|n| ((*n).to_owned(), 1.0))
                .chain([("start [s]".to_owned(), 1.0)])
                .unzip(),
            Headings::Words => (Figures::READINGS.iter())
                .map(|r| (r.heading(), r.scale))
                .chain([("stroke start [s]".to_owned(), 1.0)])
                .unzip(),
        };
        let mut out = String::from(match headings {
            Headings::Names => "straight,stroke,side,complete",
            Headings::Words => "straight,stroke,skate,complete stroke",
        });
        for prefix in ["", "model "] {
            for c in &columns {
                out.push(',');
                out.push_str(prefix);
                out.push_str(c);
            }
        }
        out.push('\n');
        let cells = |s: Option<&Stroke>| -> Vec<String> {
            let values = s.map_or([None; 10], |s| s.figures.values());
            (values.into_iter().chain([s.map(|s| s.start)]).zip(&scales))
                .map(|(v, scale)| v.map_or_else(String::new, |v| format!("{:.6}", v * scale)))
                .collect()
        };
        for (k, row) in self.strokes.iter().enumerate() {
            let mut line = vec![
                crate::numbering::number(self.index).to_string(),
                crate::numbering::number(k).to_string(),
                row.measured.side.name().to_string(),
                row.measured.complete.to_string(),
            ];
            line.extend(cells(Some(&row.measured)));
            line.extend(cells(row.model.as_ref()));
            out.push_str(&line.join(","));
            out.push('\n');
        }
        out
    }
}
