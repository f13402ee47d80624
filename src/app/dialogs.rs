//! The app's windows over the main view: the keyboard help, the file picker, and the
//! question about unsaved bookmarks before opening another file or closing.

use super::command::{HELP, help_keys};
use super::{Picking, Viewer};
use std::path::PathBuf;

/// What each part of the window shows.
pub const SCREEN: [(&str, &str); 5] = [
    (
        "3D view (middle)",
        "the skater on the rink at the cursor's time: the model's upper body B (orange ball) with a trunk and head, a leg of fixed thigh and shank length to each skate, the knee and hip angles of the leg on the ice; a skate farther than the leg reaches is joined by a dashed crimson line and a warning. Between straights nothing was measured: the view says \"curve — not measured\" and draws no skater.",
    ),
    (
        "Model panel (left)",
        "the mechanical constants (ice and air friction, mass, mass at the skates) and the simulated upper-body motion as sliders; every change re-runs the model on this straight. Below: the end speed, the powers, the misfit of each variable, the Fit panel (estimate the constants from the measurement) and the bookmarks.",
    ),
    (
        "Plots (right)",
        "speed, skate force, lean and power over time: measurement solid, model in green, the run before the last change (the ghost) dashed; hover to read every curve at one time, click to jump there.",
    ),
    (
        "Timeline (bottom)",
        "the ruler and the scrub bar: straights as bands, stroke ticks, bookmarks, the loop range and the cursor; drag to scrub, drag on the ruler to zoom.",
    ),
    (
        "Windows",
        "View menu, Strokes: the stroke table and the curves over each stroke; View menu, Compare two straights: another straight beside this one.",
    ),
];

/// The help window's contents: the screen, the colours and shapes, the keys.
fn help_contents(ui: &mut egui::Ui) {
    ui.heading("The screen");
    egui::Grid::new("screen").num_columns(2).show(ui, |ui| {
        for (part, what) in SCREEN {
            ui.strong(part);
            ui.add(egui::Label::new(what).wrap());
            ui.end_row();
        }
    });
    ui.separator();
    ui.heading("Colours and shapes");
    egui::Grid::new("colours").num_columns(2).show(ui, |ui| {
        let swatch = |ui: &mut egui::Ui, c: crate::scene::Color| {
            let [r, g, b, _] = c.map(|x| (x * 255.0) as u8);
            let (rect, _) = ui.allocate_exact_size(egui::vec2(14.0, 14.0), egui::Sense::hover());
            ui.painter()
                .rect_filled(rect, 2.0, egui::Color32::from_rgb(r, g, b));
        };
        for item in &crate::scene::legend::LEGEND {
            swatch(ui, item.color);
            ui.label(item.name);
            ui.end_row();
        }
        swatch(ui, crate::scene::palette::WARNING);
        ui.label(
            "! a skate beyond the leg's reach (a dashed line from the end of the straight leg)",
        );
        ui.end_row();
    });
    ui.separator();
    ui.heading("Keys");
    egui::Grid::new("shortcuts").num_columns(2).show(ui, |ui| {
        for (commands, what) in HELP {
            ui.strong(help_keys(commands));
            ui.label(what);
            ui.end_row();
        }
        ui.strong("drag / scroll");
        ui.label("orbit / zoom the 3D view");
        ui.end_row();
    });
}

/// An action held back until the user decides about unsaved bookmarks or an unsaved fit.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Pending {
    Open(PathBuf),
    Close,
}

impl Viewer {
    /// The help, the file picker and the unsaved-changes question, opening in `area` (the
    /// 3D view between the panels) so that they cover no panel.
    pub(super) fn dialogs(&mut self, ctx: &egui::Context, area: egui::Rect) {
        if self.help {
            let rect = opening_rect(area, [620.0, 600.0]);
            egui::Window::new("Help: the screen and the keys")
                .collapsible(false)
                .default_rect(rect)
                .max_width(rect.width())
                .open(&mut self.help)
                .show(ctx, |ui| {
                    egui::ScrollArea::both()
                        .max_height(rect.height() - 40.0)
                        .show(ui, help_contents);
                });
        }
        if let Some(path) = self.picker.ui(ctx, area) {
            match std::mem::replace(&mut self.picking, Picking::Session) {
                Picking::Session => self.open(&path),
                Picking::SecondStraight => self.load_second(&path),
                Picking::Export(export) => self.export_to(export, path),
            }
        }
        if let Some(pending) = self.pending.clone() {
            self.unsaved_dialog(ctx, &pending);
        }
    }

    /// Takes the recording at `path` as the second straight's (the Compare window).
    pub(super) fn load_second(&mut self, path: &std::path::Path) {
        match self.side_by_side.load(path) {
            Ok(()) => self.info(format!("comparing with {}", path.display())),
            Err(e) => self.error(format!("could not open the recording to compare: {e}")),
        }
    }

    fn unsaved_dialog(&mut self, ctx: &egui::Context, pending: &Pending) {
        let what = self.session.unsaved_words();
        let question = match pending {
            Pending::Open(path) => format!(
                "Save {what} of this session before opening {}?",
                path.display()
            ),
            Pending::Close => format!("Save {what} of this session before closing?"),
        };
        egui::Window::new("Unsaved changes")
            .collapsible(false)
            .resizable(false)
            .show(ctx, |ui| {
                ui.label(question);
                ui.horizontal(|ui| {
                    let save = ui.button("Save").clicked();
                    if save {
                        // The fit's save writes the whole recording, bookmarks included.
                        if self.session.fit_unsaved() {
                            self.handle(super::Request::SaveFit);
                        } else {
                            self.save();
                        }
                    }
                    let discard = ui.button("Discard").clicked();
                    if (save && !self.session.has_unsaved()) || discard {
                        self.session.discard_unsaved();
                        match pending {
                            Pending::Open(path) => self.open(path),
                            Pending::Close => {
                                self.pending = None;
                                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                            }
                        }
                    }
                    if ui.button("Cancel").clicked() {
                        self.pending = None;
                    }
                });
            });
    }

    /// Holds a window close while bookmarks or a fit are unsaved, and asks.
    pub(super) fn guard_close(&mut self, ctx: &egui::Context) {
        if ctx.input(|i| i.viewport().close_requested()) && self.session.has_unsaved() {
            ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
            self.pending = Some(Pending::Close);
        }
    }
}

/// Where a window of `size` opens: in the top left of `area` (the 3D view, between the
/// panels), as large as it may be there, so that it covers no panel.
pub(super) fn opening_rect(area: egui::Rect, size: [f32; 2]) -> egui::Rect {
    let margin = egui::vec2(8.0, 30.0);
    let room = (area.size() - 2.0 * margin).max(egui::vec2(200.0, 120.0));
    egui::Rect::from_min_size(area.min + margin, egui::vec2(size[0], size[1]).min(room))
}
