//! The menu bar: File (open, recent, save, screenshot, GIF, Rerun), View (layers, cameras,
//! units), Help; its buttons run [`Command`]s.

use super::command::{Command, Request};
use super::{Units, Viewer};
use crate::scene::camera::CameraMode;
use crate::scene::legend::Present;
use egui::Ui;

impl Viewer {
    /// A menu button for `command`, enabled as it is; runs it when clicked.
    fn command_button(&mut self, ui: &mut Ui, command: Command, hover: Option<&str>) {
        let mut response = ui.add_enabled(
            self.enabled(command),
            egui::Button::new(command.menu_text()),
        );
        if let Some(text) = hover {
            response = response.on_hover_text(text);
        }
        if response.clicked() {
            ui.close();
            self.requests.push(Request::Run(command));
        }
    }

    pub(super) fn menu(&mut self, ui: &mut Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| self.file_menu(ui));
            ui.menu_button("View", |ui| self.view_menu(ui));
            if ui.button(Command::Help.menu_text()).clicked() {
                self.help = !self.help;
            }
            if let Some(job) = &self.jobs.gif {
                let (done, total) = job.progress.get();
                ui.add(
                    egui::ProgressBar::new(job.progress.fraction())
                        .desired_width(160.0)
                        .text(format!("GIF {done}/{total}")),
                );
            }
            ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                let name = self
                    .session
                    .path
                    .as_ref()
                    .map_or("(in memory)".into(), |p| p.display().to_string());
                let star = if self.session.unsaved { " *" } else { "" };
                ui.label(format!("{name}{star}"));
            });
        });
    }

    fn file_menu(&mut self, ui: &mut Ui) {
        self.command_button(ui, Command::Open, None);
        if ui
            .button("Open path...")
            .on_hover_text("type a path, or pick one in the app's own file list")
            .clicked()
        {
            ui.close();
            self.open_path();
        }
        ui.menu_button("Recent", |ui| {
            if self.recent.paths().is_empty() {
                ui.label("none yet");
            }
            for path in self.recent.paths().to_vec() {
                if ui.button(path.display().to_string()).clicked() {
                    ui.close();
                    self.open(&path);
                }
            }
        });
        ui.separator();
        self.command_button(ui, Command::SaveBookmarks, None);
        self.command_button(ui, Command::Screenshot, None);
        self.command_button(
            ui,
            Command::ExportGif,
            Some("the loop range, else the current straight"),
        );
        ui.checkbox(&mut self.gif_with_plots, "GIF with the plots")
            .on_hover_text("speed, force, lean and power with the moving cursor to the right of the 3D view (and the video pane's clip to its left)");
        self.command_button(
            ui,
            Command::Report,
            Some("one page to send, beside the recording: strokes, plots, constants, audit, pictures"),
        );
        self.command_button(
            ui,
            Command::ExportStrokeTable,
            Some("the strokes measured beside the model, a row each, units in the header (as skater strokes --csv)"),
        );
        #[cfg(feature = "rerun")]
        self.rerun_menu(ui);
    }

    #[cfg(feature = "rerun")]
    fn rerun_menu(&mut self, ui: &mut Ui) {
        use crate::rerun::export::Sink;
        ui.add_enabled_ui(self.jobs.rerun.is_none(), |ui| {
            ui.menu_button("Send to Rerun", |ui| {
                if ui.button("a new viewer (rerun on PATH)").clicked() {
                    ui.close();
                    self.requests.push(Request::SendToRerun(Sink::Spawn));
                }
                if ui.button(re_sdk::DEFAULT_CONNECT_URL).clicked() {
                    ui.close();
                    let url = re_sdk::DEFAULT_CONNECT_URL.into();
                    self.requests.push(Request::SendToRerun(Sink::Connect(url)));
                }
                if ui.button("an .rrd file...").clicked() {
                    ui.close();
                    self.ask_export(super::exports::Export::Rerun);
                }
            });
        });
    }

    fn view_menu(&mut self, ui: &mut Ui) {
        ui.checkbox(&mut self.strokes_window.open, "Strokes: table and curves")
            .on_hover_text("the straight's strokes measured beside the model, sortable; their curves over 0–100 % of each stroke");
        ui.checkbox(&mut self.side_by_side.open, "Compare two straights")
            .on_hover_text("another straight of this or another recording beside this one: in the 3D view, the plots and a table of differences");
        let b_videos = !self.side_by_side.b_videos(&self.session).is_empty();
        if !self.session.recording().videos.is_empty() || b_videos {
            let mut shown = !self.video_pane.hidden;
            ui.checkbox(&mut shown, "Video beside the 3D view")
                .on_hover_text(
                    "the recording's camera clips at the cursor; , and . step by the clip's frames",
                );
            self.video_pane.hidden = !shown;
        }
        let optimising = self.jobs.optimum.is_some();
        let label = if optimising {
            "Optimising..."
        } else {
            "Optimise this straight's technique"
        };
        if ui
            .add_enabled(!optimising, egui::Button::new(label))
            .on_hover_text("the fastest steady straight for this athlete at this straight's mean leg power (skater optimize --from), shown beside it as B")
            .clicked()
        {
            ui.close();
            self.requests.push(Request::OptimiseStraight);
        }
        ui.separator();
        let k = self.straight;
        let present = Present::of(
            &self.session.replay,
            self.session.ghost_of(k).is_some(),
            self.side_by_side.open,
        );
        super::legend_toggles(ui, &mut self.view, false, &present);
        let v = &mut self.view;
        let mut whole = v.trail.is_none();
        if ui
            .checkbox(&mut whole, "whole straight (no trail)")
            .changed()
        {
            v.trail = if whole { None } else { Some(3.0) };
        }
        ui.separator();
        for mode in CameraMode::ALL {
            ui.radio_value(&mut v.camera, mode, format!("{} camera", mode.name()));
        }
        ui.separator();
        ui.radio_value(&mut self.units, Units::MetresPerSecond, "m/s");
        ui.radio_value(&mut self.units, Units::KilometresPerHour, "km/h");
    }
}
