//! The fit panel: fit the current straight or the whole session on a thread of its own
//! (frames keep coming, a bar shows how far it is), show the constants with their 95 %
//! intervals and whether the data determine them, apply them, save them into the recording.

use super::command::Request;
use super::jobs::{Job, Progress};
use super::session::Session;
use crate::fit::select::Scope;
use crate::fit::session::{FitRequest, RecordingFit, fit_recording};
use egui::Ui;

/// The fit panel (its state is the session's fit and the app's fit job).
#[derive(Debug, Default)]
pub struct FitPanel;

impl FitPanel {
    /// Shows the panel for straight `k`; `running` is the fit job's progress while one runs.
    pub fn ui(
        &mut self,
        ui: &mut Ui,
        session: &Session,
        k: usize,
        running: Option<&Progress>,
    ) -> Option<Request> {
        let mut action = None;
        ui.strong("Fit (thesis 5.3)")
            .on_hover_text("estimate the constants that cannot be measured (α, k1, μ) by fitting the model to the measurement");
        ui.horizontal_wrapped(|ui| {
            let idle = running.is_none();
            if ui
                .add_enabled(idle, egui::Button::new("Fit this straight"))
                .on_hover_text("α, k1 and μ from this straight alone (at one speed k1 and μ trade off)")
                .clicked()
            {
                action = Some(Request::Fit(Scope::Straight(k)));
            }
            if ui
                .add_enabled(idle, egui::Button::new("Fit the session"))
                .on_hover_text("all straights together: laps at different speeds separate air from ice friction")
                .clicked()
            {
                action = Some(Request::Fit(Scope::Joint));
            }
        });
        if let Some(progress) = running {
            let (done, total) = progress.get();
            ui.add(
                egui::ProgressBar::new(progress.fraction())
                    .text(format!("fitting: {done} of {total} descents")),
            );
        }
        let Some(report) = &session.fit else {
            if running.is_none() {
                ui.label("no fit yet");
            }
            return action;
        };
        let (t0, t1) = (session.replay.straights.get(k)).map_or((0.0, 0.0), |s| (s.t0, s.t1));
        if let Some(segment) = report.segment_over(t0, t1) {
            egui::Grid::new("fit").num_columns(3).striped(true).show(ui, |ui| {
                ui.label("");
                ui.label("fitted");
                ui.label("95 % interval");
                ui.end_row();
                for (name, c) in &segment.constants {
                    ui.label(name);
                    ui.label(format!("{:.4} {}", c.value, c.unit).trim_end().to_owned());
                    let interval = format!("[{:.4}, {:.4}]", c.lo, c.hi);
                    if c.identifiable {
                        ui.label(interval);
                    } else {
                        ui.colored_label(ui.visuals().warn_fg_color, format!("{interval} not identifiable"))
                            .on_hover_text("the interval spans the whole search range: these data do not determine it");
                    }
                    ui.end_row();
                }
            });
            ui.label(format!("{}, χ² {:.2}", segment.name(), segment.chi2))
                .on_hover_text("χ²: the precision-weighted error; about 1 where the model explains the data to their noise");
        } else {
            ui.label("the last fit does not cover this straight");
        }
        ui.horizontal(|ui| {
            if ui
                .button("Apply")
                .on_hover_text("put the fitted constants into the model")
                .clicked()
            {
                action = Some(Request::ApplyFit);
            }
            let can_save = session.path.is_some() && session.fit_unsaved();
            if ui
                .add_enabled(can_save, egui::Button::new("Save fit"))
                .on_hover_text("write the fit into the recording, as `skater fit --save` does")
                .on_disabled_hover_text("no new fit, or this session has no file")
                .clicked()
            {
                action = Some(Request::SaveFit);
            }
        });
        action
    }
}

/// Starts fitting `session`'s recording as `scope` says, on a thread of its own.
pub fn start_fit(session: &Session, scope: Scope) -> Job<RecordingFit> {
    let recording = session.recording().clone();
    let path = session.path.clone();
    let request = FitRequest {
        scope,
        ..FitRequest::default()
    };
    Job::spawn("the fit", move |progress| {
        let jobs = match scope {
            Scope::EachStraight => crate::model_input::straights(&recording).len(),
            _ => 1,
        };
        progress.set_total(request.steps(jobs));
        let done = std::sync::atomic::AtomicUsize::new(0);
        let tick = |_| {
            let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            progress.set_done(n);
        };
        fit_recording(&recording, path.as_deref(), &request, &tick).map_err(|e| e.to_string())
    })
}
