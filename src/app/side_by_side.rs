//! Two straights side by side (the Compare window): the current straight (A) beside another
//! straight (B) of this recording or of another one (a skater before and after a change, two
//! skaters), synced by time, distance or stroke number. B is drawn as a second skater in the
//! 3D view and as second series in the plots; the window lists the differences (time over
//! the distance, stroke frequency, push-off angle, power) as `skater strokes --against` does.

use super::command::Request;
use super::session::Session;
use crate::compare::Measurement;
use crate::model::Side;
use crate::recording::store;
use crate::replay::Replay;
use crate::scene::SecondSkater;
use crate::strokes::side_by_side::{
    Differences, Path as BodyPath, Straight, SyncBy, Synced, differences,
};
use crate::strokes::{Kinematics, StraightStrokes};
use egui::Ui;
use std::borrow::Cow;
use std::path::{Path, PathBuf};

/// How far to the side B is drawn from A [m]: next to each other, not on top.
const LATERAL: f64 = 1.2;

/// Where B comes from.
pub enum Source {
    ThisRecording,
    /// Another recording, run once, with its measured kinematics made once.
    Other {
        path: PathBuf,
        replay: Box<Replay>,
        kinematics: Option<Box<Kinematics>>,
    },
}

/// What the side by side needs, made once per choice of straights and sync and again when the
/// session's runs change.
pub struct Prepared {
    pub synced: Synced,
    pub differences: Differences,
    /// B's curves on A's time axis, for the plots.
    pub series: Vec<SecondSeries>,
}

/// One of B's curves on A's time axis: the stretches that have a synced time of A.
pub struct SecondSeries {
    /// The id of the plot it goes in (`speed`, `normal force`, `lean`, `power`).
    pub plot: &'static str,
    pub name: String,
    /// (A's time [s], value in SI units) in stretches without a gap.
    pub runs: Vec<Vec<[f64; 2]>>,
}

/// The choice that `Prepared` was made for: A's straight, B's straight, the sync, B's
/// source (counted up each time another file is loaded) and the session's runs
/// ([`Session::revision`]: A's model columns, and B's curves where B is of this recording).
type Key = (usize, usize, SyncBy, u64, u64);

/// The Compare window's state.
pub struct SideBySide {
    pub open: bool,
    /// Whether B is drawn in the 3D view and the plots.
    pub shown: bool,
    pub source: Source,
    /// B's straight.
    pub straight: usize,
    pub sync: SyncBy,
    generation: u64,
    prepared: Option<(Key, Result<Prepared, String>)>,
}

impl Default for SideBySide {
    fn default() -> Self {
        Self {
            open: false,
            shown: true,
            source: Source::ThisRecording,
            straight: 1,
            sync: SyncBy::Distance,
            generation: 0,
            prepared: None,
        }
    }
}

impl SideBySide {
    /// Whether B is drawn: the window open (comparing) and B ticked to show.
    pub fn active(&self) -> bool {
        self.open && self.shown
    }

    /// B's replay.
    pub fn replay<'a>(&'a self, session: &'a Session) -> &'a Replay {
        self.b_side(session).replay
    }

    /// B as [`prepare`] takes it.
    fn b_side<'a>(&'a self, session: &'a Session) -> BSide<'a> {
        match &self.source {
            Source::ThisRecording => BSide {
                replay: &session.replay,
                kinematics: session.measured_kinematics(),
                session: Some(session),
            },
            Source::Other {
                replay, kinematics, ..
            } => BSide {
                replay,
                kinematics: kinematics.as_deref(),
                session: None,
            },
        }
    }

    /// Takes B from the recording at `path`, its first straight.
    pub fn load(&mut self, path: &Path) -> Result<(), store::StoreError> {
        let (recording, _) = store::load(path)?;
        let kinematics = Kinematics::measured(&recording).map(Box::new);
        self.source = Source::Other {
            path: path.to_owned(),
            replay: Box::new(Replay::new(recording)),
            kinematics,
        };
        self.straight = 0;
        self.generation += 1;
        self.open = true;
        self.shown = true;
        Ok(())
    }

    /// Takes B from a replay made here (the optimiser's technique), named `label`.
    pub fn show_replay(&mut self, label: &str, replay: Replay) {
        let kinematics = Kinematics::measured(&replay.recording).map(Box::new);
        self.source = Source::Other {
            path: PathBuf::from(label),
            replay: Box::new(replay),
            kinematics,
        };
        self.straight = 0;
        self.generation += 1;
        self.open = true;
        self.shown = true;
    }

    /// Brings B's run up to the session's changes where B is a straight of this recording
    /// (the session re-runs a straight when it is shown), while the window is open.
    pub fn refresh(&self, session: &mut Session) {
        if self.open && matches!(self.source, Source::ThisRecording) {
            session.refresh(self.straight);
        }
    }

    /// Drops what was prepared for the session before (another file opened in its place).
    pub fn forget_session(&mut self) {
        self.prepared = None;
    }

    /// The side by side of A = straight `k` of `session` and B as chosen, made on first use
    /// after a change of either.
    pub fn prepared(&mut self, session: &Session, k: usize) -> Option<&Result<Prepared, String>> {
        let key = (
            k,
            self.straight,
            self.sync,
            self.generation,
            session.revision(),
        );
        if self.prepared.as_ref().is_none_or(|(made, _)| *made != key) {
            let made = prepare(session, k, self.b_side(session), self.straight, self.sync);
            self.prepared = Some((key, made));
        }
        self.prepared.as_ref().map(|(_, p)| p)
    }

    /// B's time synced to A's time `t`, where B is shown and has a synced moment.
    pub fn b_time(&mut self, session: &Session, k: usize, t: f64) -> Option<f64> {
        if !self.active() {
            return None;
        }
        self.prepared(session, k)?;
        match &self.prepared {
            Some((_, Ok(p))) => p.synced.b_time(t),
            _ => None,
        }
    }

    /// B's camera clips: its recording's (this one's, where B is of this recording).
    pub fn b_videos<'a>(&'a self, session: &'a Session) -> &'a [crate::recording::video::Video] {
        self.other_videos().unwrap_or(&session.recording().videos)
    }

    /// B's camera clips where B is of another recording (`None`: B's are this recording's).
    pub fn other_videos(&self) -> Option<&[crate::recording::video::Video]> {
        match &self.source {
            Source::Other { replay, .. } => Some(&replay.recording.videos),
            Source::ThisRecording => None,
        }
    }

    /// B's skater for the 3D view with the cursor at A's time `t`; `None` when not shown.
    pub fn second_skater<'a>(
        &'a mut self,
        session: &'a Session,
        k: usize,
        t: f64,
    ) -> Option<SecondSkater<'a>> {
        if !self.active() {
            return None;
        }
        let m = crate::numbering::number(self.straight);
        self.prepared(session, k)?;
        let Some((_, Ok(p))) = &self.prepared else {
            return None;
        };
        let t_b = p.synced.b_time(t);
        let label = match t_b {
            Some(t_b) => format!("B (straight {m}): {}", gap(&p.synced, t, t_b)),
            None => format!("B (straight {m}): no synced moment"),
        };
        let [x, y, z] = p.synced.offset(LATERAL).map(|v| v as f32);
        Some(SecondSkater {
            replay: self.replay(session),
            t: t_b,
            offset: glam::Vec3::new(x, y, z),
            label,
        })
    }

    /// Shows the window for A = straight `k`; returns what it asks of the app.
    /// `area` is the 3D view's, between the panels: the window opens there.
    pub fn ui(
        &mut self,
        ctx: &egui::Context,
        area: egui::Rect,
        session: &Session,
        k: usize,
    ) -> Option<Request> {
        if !self.open {
            return None;
        }
        let mut open = self.open;
        let mut request = None;
        egui::Window::new("Compare two straights")
            .open(&mut open)
            .default_rect(super::dialogs::opening_rect(area, [520.0, 360.0]))
            .show(ctx, |ui| request = self.contents(ui, session, k));
        self.open = open;
        request
    }

    fn contents(&mut self, ui: &mut Ui, session: &Session, k: usize) -> Option<Request> {
        let mut request = None;
        ui.label(format!(
            "A: straight {} of this recording (the cursor's)",
            crate::numbering::number(k)
        ));
        ui.horizontal(|ui| {
            let from = match &self.source {
                Source::ThisRecording => "this recording".to_owned(),
                Source::Other { path, .. } => path.display().to_string(),
            };
            let mut this = matches!(self.source, Source::ThisRecording);
            egui::ComboBox::from_label("B's recording")
                .selected_text(from)
                .show_ui(ui, |ui| {
                    if ui
                        .selectable_value(&mut this, true, "this recording")
                        .clicked()
                    {
                        self.source = Source::ThisRecording;
                        self.generation += 1;
                    }
                    if ui.button("another recording...").clicked() {
                        request = Some(Request::PickSecondRecording);
                    }
                });
            let n = self.replay(session).straights.len();
            self.straight = self.straight.min(n.saturating_sub(1));
            egui::ComboBox::from_label("B's straight")
                .selected_text(format!(
                    "straight {}",
                    crate::numbering::number(self.straight)
                ))
                .show_ui(ui, |ui| {
                    for m in 0..n {
                        let label = format!("straight {}", crate::numbering::number(m));
                        ui.selectable_value(&mut self.straight, m, label);
                    }
                });
        });
        ui.horizontal(|ui| {
            ui.label("synced by");
            for by in SyncBy::ALL {
                ui.radio_value(&mut self.sync, by, by.name());
            }
        });
        ui.checkbox(&mut self.shown, "B in the 3D view and the plots");
        ui.separator();
        match self.prepared(session, k) {
            None => {}
            Some(Err(why)) => {
                ui.colored_label(ui.visuals().error_fg_color, why);
            }
            Some(Ok(p)) => differences_table(ui, p),
        }
        request
    }
}

/// How far B is behind A: in time for the same distance, in metres for the same time or
/// the same stroke phase.
fn gap(synced: &Synced, t_a: f64, t_b: f64) -> String {
    match synced.by {
        SyncBy::Time | SyncBy::Stroke => {
            let along = |s: &Straight, t| s.path.covered_at(t);
            match (along(&synced.a, t_a), along(&synced.b, t_b)) {
                (Some(a), Some(b)) => behind_or_ahead(a - b, "m"),
                _ => "–".into(),
            }
        }
        SyncBy::Distance => {
            let since = |s: &Straight, t: f64| s.path.span().map(|(t0, _)| t - t0);
            match (since(&synced.a, t_a), since(&synced.b, t_b)) {
                (Some(a), Some(b)) => behind_or_ahead(b - a, "s"),
                _ => "–".into(),
            }
        }
    }
}

fn behind_or_ahead(behind: f64, unit: &str) -> String {
    let decimals = if unit == "s" { 3 } else { 2 };
    let shown = format!("{:.decimals$}", behind.abs());
    if rounds_to_zero(&shown) {
        return "level".into();
    }
    let word = if behind > 0.0 { "behind" } else { "ahead" };
    format!("{shown} {unit} {word}")
}

/// Whether a number as shown (without its sign) is zero: only zeros and a point.
fn rounds_to_zero(shown: &str) -> bool {
    shown.bytes().all(|b| b == b'0' || b == b'.')
}

/// `v` with its sign, `+0` for what rounds to zero (no "-0.000").
fn signed(v: Option<f64>, decimals: usize) -> String {
    v.map_or_else(
        || "–".into(),
        |v| {
            let shown = format!("{v:+.decimals$}");
            match rounds_to_zero(shown.trim_start_matches(['+', '-'])) {
                true => format!("+{}", &shown[1..]),
                false => shown,
            }
        },
    )
}

/// B's recording as the side by side reads it: its replay, its measured kinematics (`None`
/// without body positions) and, where B is of this recording, the session, whose stroke
/// tables are made once per run.
struct BSide<'a> {
    replay: &'a Replay,
    kinematics: Option<&'a Kinematics>,
    session: Option<&'a Session>,
}

impl BSide<'_> {
    /// The stroke table of B's straight `m`.
    fn table(&self, m: usize) -> Result<Cow<'_, StraightStrokes>, String> {
        let table = match self.session {
            Some(session) => {
                (session.strokes(m)).map(|t| t.as_ref().map(Cow::Borrowed).map_err(Clone::clone))
            }
            None => (self.replay.stroke_table(m, None))
                .map(|t| t.map(Cow::Owned).map_err(|e| e.to_string())),
        };
        match table {
            Some(Ok(t)) => Ok(t),
            Some(Err(why)) => Err(format!("B has no stroke table: {why}")),
            None => Err(format!(
                "B: {}",
                crate::numbering::out_of_range(
                    "straight",
                    crate::numbering::number(m),
                    self.replay.straights.len()
                )
            )),
        }
    }
}

/// The side by side of A = straight `k` of `session` and B = straight `m` of `b`, synced
/// `by`.
fn prepare(
    session: &Session,
    k: usize,
    b: BSide<'_>,
    m: usize,
    by: SyncBy,
) -> Result<Prepared, String> {
    let a_table = match session.strokes(k) {
        Some(Ok(t)) => t,
        Some(Err(why)) => return Err(format!("A has no stroke table: {why}")),
        None => {
            return Err(crate::numbering::out_of_range(
                "straight",
                crate::numbering::number(k),
                session.replay.straights.len(),
            ));
        }
    };
    let a_kinematics = (session.measured_kinematics()).ok_or("A has no body positions")?;
    let b_table = b.table(m)?;
    let b_kinematics = b.kinematics.ok_or("B has no body positions")?;
    let path =
        |k: &Kinematics, t: &StraightStrokes| BodyPath::new(&k.body, &k.body_velocity, t.t0, t.t1);
    let (path_a, path_b) = (path(a_kinematics, a_table), path(b_kinematics, &b_table));
    let differences = differences((a_table, &path_a), (&b_table, &path_b));
    let synced = Synced {
        by,
        a: Straight::new(path_a, a_table),
        b: Straight::new(path_b, &b_table),
    };
    let series = second_series(b.replay, &b_table, &synced);
    Ok(Prepared {
        synced,
        differences,
        series,
    })
}

/// B's measured speed, normal forces and lean and its model's leg power, on A's time axis.
fn second_series(b: &Replay, table: &StraightStrokes, synced: &Synced) -> Vec<SecondSeries> {
    let (t0, t1) = (table.t0, table.t1);
    let measurement = Measurement::new(&b.recording, t0, t1);
    let on_a = |plot, name: String, points: &mut dyn Iterator<Item = (f64, f64)>| {
        let mut runs: Vec<Vec<[f64; 2]>> = vec![Vec::new()];
        for (t_b, v) in points {
            match synced.a_time(t_b) {
                Some(t_a) => runs.last_mut().expect("one run").push([t_a, v]),
                None if runs.last().is_some_and(|r| !r.is_empty()) => runs.push(Vec::new()),
                None => {}
            }
        }
        runs.retain(|r| !r.is_empty());
        SecondSeries { plot, name, runs }
    };
    let velocity = &measurement.velocity;
    let mut out = vec![on_a(
        "speed",
        "B measured".into(),
        &mut velocity
            .t
            .iter()
            .zip(&velocity.v)
            .map(|(t, v)| (*t, v[0].hypot(v[1]))),
    )];
    for (side, force) in [Side::Left, Side::Right]
        .into_iter()
        .zip(&measurement.force)
    {
        out.push(on_a(
            "normal force",
            format!("B {} (measured)", side.name()),
            &mut force.t.iter().zip(&force.v).map(|(t, f)| (*t, f[0])),
        ));
    }
    for side in [Side::Left, Side::Right] {
        if let Some(lean) = b.recording.lean.get(&side) {
            let w = lean.window(t0, t1 + 1e-6);
            out.push(on_a(
                "lean",
                format!("B {} (Xsens)", side.name()),
                &mut w.t.iter().zip(&w.v).map(|(t, v)| (*t, v[0])),
            ));
        }
    }
    if let Some(Ok(run)) = b.straights.get(table.index).map(|s| &s.run) {
        out.push(on_a(
            "power",
            "B leg power P_h".into(),
            &mut run.samples.iter().map(|s| (s.t, s.p_h)),
        ));
    }
    out.retain(|s| !s.runs.is_empty());
    out
}

fn differences_table(ui: &mut Ui, p: &Prepared) {
    let d = &p.differences;
    let cell = |v: Option<f64>, decimals: usize| {
        v.map_or_else(|| "–".into(), |v| format!("{v:.decimals$}"))
    };
    egui::Grid::new("compare differences")
        .striped(true)
        .num_columns(4)
        .show(ui, |ui| {
            for h in ["", "A", "B", "B - A"] {
                ui.strong(h);
            }
            ui.end_row();
            for (name, a, b, diff, decimals) in d.rows() {
                ui.label(name);
                ui.label(cell(a, decimals));
                ui.label(cell(b, decimals));
                ui.label(signed(diff, decimals));
                ui.end_row();
            }
        });
    if d.extrapolated > 0.0 {
        ui.weak(format!(
            "B ends {:.2} m short: its time covers those at its end speed",
            d.extrapolated
        ));
    }
    let (na, nb) = (p.synced.a.strokes.len(), p.synced.b.strokes.len());
    ui.weak(format!(
        "{na} and {nb} complete strokes; by stroke number, the first {} are paired",
        na.min(nb)
    ));
}
