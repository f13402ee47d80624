//! The open session: a replay, the model changes the user made, the previous run as a ghost,
//! the measurement prepared for comparison, and the bookmarks, saved back into the recording.

use crate::compare::{Comparison, Measurement};
use crate::fit::{FitReport, saved_constants};
use crate::model::{Params, Run, Side};
use crate::model_input::Stance;
use crate::recording::{Event, Recording, store};
use crate::replay::{Overrides, Replay, ReplayError};
use crate::strokes::{Kinematics, StraightStrokes};

/// Why a session could not be saved.
#[derive(Debug, thiserror::Error)]
pub enum SaveError {
    #[error("this session has no file to save into")]
    NoFile,
    #[error("there is no new fit to save")]
    NoFit,
    #[error("{} was changed by another program since it was opened; open it again to see that change, then save", .0.display())]
    ChangedOnDisk(PathBuf),
    #[error("cannot lock {}: {}", .0.display(), crate::files::io_problem(.1))]
    Lock(PathBuf, std::io::Error),
    #[error(transparent)]
    Store(#[from] store::StoreError),
}
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// A recording open in the viewer.
pub struct Session {
    /// Where it came from and where bookmarks are saved; `None` for one built in memory.
    pub path: Option<PathBuf>,
    pub replay: Replay,
    /// What was wrong with the file (damage, truncation), shown once.
    pub warnings: Vec<String>,
    /// The changes the user made, applied to every straight.
    pub overrides: Overrides,
    /// The overrides each straight last ran with.
    applied: Vec<Overrides>,
    /// Counted up whenever a straight's run changes (a re-run, new input): what was made
    /// from the runs (the Compare window's curves) is made again.
    revision: u64,
    /// The run of a straight before the last completed change (a drag released, a value
    /// typed and entered, a preset chosen), for comparison.
    pub ghost: Option<(usize, Run)>,
    /// Whether a change is under way (a slider held, a value being typed): its intermediate
    /// runs do not replace the ghost.
    changing: bool,
    measurements: Vec<Option<Measurement>>,
    /// Each straight's comparison of its current run, computed on first use after a run.
    comparisons: Vec<Option<Comparison>>,
    /// Bookmarks changed since the last save.
    pub unsaved: bool,
    /// The fit shown: the last one made in the app (with its runs, what Save fit stores),
    /// else the recording's saved one.
    pub fit: Option<FitReport>,
    fit_runs: Vec<Run>,
    /// Each straight's stroke table of its current run, made on first use after a run.
    strokes: Vec<OnceLock<Result<StraightStrokes, String>>>,
    /// The measured kinematics of the whole recording, for stroke curves; made on first use.
    measured_kinematics: OnceLock<Option<Kinematics>>,
    /// The model input's switch rule and double stance where the user chose one; `None`:
    /// each straight's attached plan, else the crossover in single stance.
    pub stance: Option<Stance>,
    /// The file as it was read (or last saved): a save refuses to overwrite another
    /// program's change made since.
    stamp: Option<crate::files::FileStamp>,
}

impl Session {
    /// Opens and replays the recording at `path`.
    pub fn open(path: &Path) -> Result<Self, store::StoreError> {
        let stamp = crate::files::FileStamp::of(path);
        let (recording, warnings) = store::load(path)?;
        let mut session = Self::new(recording, Some(path.to_owned()));
        session.warnings = warnings;
        session.stamp = stamp;
        Ok(session)
    }

    /// Replays `recording`.
    pub fn new(recording: Recording, path: Option<PathBuf>) -> Self {
        Self::of_replay(Replay::new(recording), path)
    }

    /// A session over `replay` as it stands (its runs kept, nothing changed yet).
    pub fn of_replay(replay: Replay, path: Option<PathBuf>) -> Self {
        let n = replay.straights.len();
        let fit = FitReport::saved(&replay.recording);
        Self {
            path,
            replay,
            warnings: Vec::new(),
            overrides: Overrides::default(),
            applied: vec![Overrides::default(); n],
            revision: 0,
            ghost: None,
            changing: false,
            measurements: vec![None; n],
            comparisons: vec![None; n],
            unsaved: false,
            fit,
            fit_runs: Vec::new(),
            strokes: (0..n).map(|_| OnceLock::new()).collect(),
            measured_kinematics: OnceLock::new(),
            stance: None,
            stamp: None,
        }
    }

    /// Builds every straight's model input again with `stance` (`None`: the attached plans)
    /// and re-runs them with the current overrides; the ghost goes (it ran on other input).
    pub fn set_stance(&mut self, stance: Option<Stance>) {
        if stance == self.stance {
            return;
        }
        let recording = std::mem::take(&mut self.replay.recording);
        self.replay = Replay::with_input(recording, &self.overrides, stance);
        let n = self.replay.straights.len();
        self.stance = stance;
        self.revision += 1;
        self.applied = vec![self.overrides; n];
        self.ghost = None;
        self.comparisons = vec![None; n];
        self.strokes = (0..n).map(|_| OnceLock::new()).collect();
    }

    pub fn recording(&self) -> &Recording {
        &self.replay.recording
    }

    /// The constants straight `k`'s own input carries (the recording's, before any change).
    pub fn recorded_params(&self, k: usize) -> Params {
        self.replay
            .straights
            .get(k)
            .and_then(|s| s.plan.as_ref().ok())
            .map_or_else(|| self.recording().meta.params(), |p| p.params)
    }

    /// Sets the overrides and re-runs straight `k` at once; the other straights re-run when
    /// they are shown ([`Session::refresh`]). The run before a change becomes the ghost when
    /// the change starts; the runs while it goes on (a drag, typing) do not replace it, until
    /// [`Session::finish_change`].
    pub fn set_overrides(&mut self, k: usize, overrides: Overrides) {
        if overrides == self.overrides && self.applied.get(k) == Some(&overrides) {
            return;
        }
        let starting = !self.changing || self.ghost.as_ref().is_none_or(|(g, _)| *g != k);
        self.overrides = overrides;
        self.changing = true;
        if let Some(Ok(previous)) = self.rerun(k)
            && starting
        {
            self.ghost = Some((k, previous));
        }
    }

    /// Ends the change under way (the slider let go, the value entered): the next change
    /// keeps the run as it is now as its ghost.
    pub fn finish_change(&mut self) {
        self.changing = false;
    }

    /// Brings straight `k` up to date with the current overrides.
    pub fn refresh(&mut self, k: usize) {
        if self.applied.get(k).is_some_and(|a| *a != self.overrides) {
            self.rerun(k);
        }
    }

    /// Re-runs straight `k` with the current overrides; returns its previous run.
    fn rerun(&mut self, k: usize) -> Option<Result<Run, ReplayError>> {
        let previous = self.replay.rerun(k, &self.overrides)?;
        self.revision += 1;
        self.applied[k] = self.overrides;
        self.comparisons[k] = None;
        self.strokes[k] = OnceLock::new();
        Some(previous)
    }

    /// Counted up whenever a straight's run changes.
    pub fn revision(&self) -> u64 {
        self.revision
    }

    /// The previous run of straight `k`, if the last change was made there.
    pub fn ghost_of(&self, k: usize) -> Option<&Run> {
        self.ghost.as_ref().filter(|(g, _)| *g == k).map(|(_, r)| r)
    }

    /// The measurement of straight `k`, prepared on first use.
    pub fn measurement(&mut self, k: usize) -> Option<&Measurement> {
        let (t0, t1) = {
            let s = self.replay.straights.get(k)?;
            (s.t0, s.t1)
        };
        let slot = self.measurements.get_mut(k)?;
        Some(slot.get_or_insert_with(|| Measurement::new(&self.replay.recording, t0, t1)))
    }

    /// Residuals and J of straight `k`'s current run against its measurement.
    pub fn comparison(&mut self, k: usize) -> Option<Comparison> {
        if let Some(Some(c)) = self.comparisons.get(k) {
            return Some(c.clone());
        }
        self.measurement(k)?;
        let run = self.replay.straights[k].run.as_ref().ok()?;
        let c = self.measurements[k].as_ref()?.compare(run, 0.0);
        self.comparisons[k] = Some(c.clone());
        Some(c)
    }

    /// The stroke table of straight `k`'s current run (`skater strokes`), or why there is
    /// none; made on first use after each run.
    pub fn strokes(&self, k: usize) -> Option<&Result<StraightStrokes, String>> {
        let slot = self.strokes.get(k)?;
        Some(slot.get_or_init(|| {
            (self.replay.stroke_table(k, None)).map_or_else(
                || {
                    Err(crate::numbering::out_of_range(
                        "straight",
                        crate::numbering::number(k),
                        self.replay.straights.len(),
                    ))
                },
                |t| t.map_err(|e| e.to_string()),
            )
        }))
    }

    /// The measured kinematics of the recording (body, skates, forces, lean), for stroke
    /// curves; `None` without body positions.
    pub fn measured_kinematics(&self) -> Option<&Kinematics> {
        (self.measured_kinematics)
            .get_or_init(|| Kinematics::measured(&self.replay.recording))
            .as_ref()
    }

    /// Stroke start times: the recording's stroke events, else the model's strokes.
    pub fn stroke_starts(&self) -> Vec<(f64, Side)> {
        let recorded = self.recording().strokes();
        if !recorded.is_empty() {
            return recorded;
        }
        let mut starts: Vec<(f64, Side)> = self
            .replay
            .straights
            .iter()
            .filter_map(|s| s.run.as_ref().ok())
            .flat_map(|r| r.strokes.iter().map(|s| (s.t0, s.side)))
            .collect();
        starts.sort_by(|a, b| a.0.total_cmp(&b.0));
        starts
    }

    /// Bookmarks `(t, label)` in time order.
    pub fn bookmarks(&self) -> Vec<(f64, String)> {
        self.recording().bookmarks()
    }

    pub fn add_bookmark(&mut self, t: f64, label: String) {
        self.replay
            .recording
            .events
            .push(Event::Bookmark { t, label });
        self.unsaved = true;
    }

    /// Removes the bookmark at `t` with `label`.
    pub fn remove_bookmark(&mut self, t: f64, label: &str) {
        let events = &mut self.replay.recording.events;
        if let Some(i) = events.iter().position(
            |e| matches!(e, Event::Bookmark { t: bt, label: l } if *bt == t && l == label),
        ) {
            events.remove(i);
            self.unsaved = true;
        }
    }

    /// Keeps `fit` as the session's fit (shown, applied, saved on request).
    pub fn set_fit(&mut self, fit: FitReport, runs: Vec<Run>) {
        self.fit = Some(fit);
        self.fit_runs = runs;
    }

    /// The fitted constants for [t0, t1]: of the app's fit, else of the recording's saved
    /// fit (`skater fit --save`); empty without either.
    pub fn fitted_constants(&self, t0: f64, t1: f64) -> crate::fit::Fitted {
        match &self.fit {
            Some(fit) => fit.constants_over(t0, t1),
            None => saved_constants(self.recording(), t0, t1),
        }
    }

    /// Whether anything made here is not in the file yet: bookmarks or a fit.
    pub fn has_unsaved(&self) -> bool {
        self.unsaved || self.fit_unsaved()
    }

    /// What is unsaved, in words (`the bookmarks and the fit made here`); empty where nothing.
    pub fn unsaved_words(&self) -> String {
        match (self.unsaved, self.fit_unsaved()) {
            (true, true) => "the bookmarks and the fit made here".into(),
            (true, false) => "the bookmarks".into(),
            (false, true) => "the fit made here".into(),
            (false, false) => String::new(),
        }
    }

    /// Forgets what is unsaved (the user chose to discard it).
    pub fn discard_unsaved(&mut self) {
        self.unsaved = false;
        self.fit_runs.clear();
    }

    /// Whether the fit shown was made in the app and is not in the file yet.
    pub fn fit_unsaved(&self) -> bool {
        !self.fit_runs.is_empty()
    }

    /// Writes the app's fit into the recording (as `skater fit --save` does) and the
    /// recording to its file.
    pub fn save_fit(&mut self) -> Result<PathBuf, SaveError> {
        let fit = (self.fit.clone())
            .filter(|_| self.fit_unsaved())
            .ok_or(SaveError::NoFit)?;
        fit.save_into(&mut self.replay.recording, &self.fit_runs);
        let path = self.save()?;
        self.fit_runs.clear();
        Ok(path)
    }

    /// Writes the recording with its bookmarks back to its file (atomically).
    pub fn save(&mut self) -> Result<PathBuf, SaveError> {
        let path = self.path.clone().ok_or(SaveError::NoFile)?;
        let _lock = crate::files::RewriteLock::acquire(&path)
            .map_err(|e| SaveError::Lock(path.clone(), e))?;
        if self.stamp.is_some() && crate::files::FileStamp::of(&path) != self.stamp {
            return Err(SaveError::ChangedOnDisk(path));
        }
        store::save(self.recording(), &path)?;
        self.stamp = crate::files::FileStamp::of(&path);
        self.unsaved = false;
        Ok(path)
    }
}
