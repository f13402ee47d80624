//! The app's windows over the main view: the keyboard help, the file picker, and the
//! question about unsaved bookmarks before opening another file or closing.

use super::command::{HELP, help_keys};
use super::{Picking, Viewer};
use std::path::PathBuf;

/// An action held back until the user decides about unsaved bookmarks.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Pending {
    Open(PathBuf),
    Close,
}

impl Viewer {
    pub(super) fn dialogs(&mut self, ctx: &egui::Context) {
        if self.help {
            egui::Window::new("Keyboard shortcuts")
                .collapsible(false)
                .resizable(false)
                .open(&mut self.help)
                .show(ctx, |ui| {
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
                });
        }
        if let Some(path) = self.picker.ui(ctx) {
            match std::mem::replace(&mut self.picking, Picking::Session) {
                Picking::Session => self.open(&path),
                Picking::SecondStraight => self.load_second(&path),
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
        let question = match pending {
            Pending::Open(path) => format!(
                "Save the bookmarks of this session before opening {}?",
                path.display()
            ),
            Pending::Close => "Save the bookmarks of this session before closing?".into(),
        };
        egui::Window::new("Unsaved bookmarks")
            .collapsible(false)
            .resizable(false)
            .show(ctx, |ui| {
                ui.label(question);
                ui.horizontal(|ui| {
                    let save = ui.button("Save").clicked();
                    if save {
                        self.save();
                    }
                    let discard = ui.button("Discard").clicked();
                    if (save && !self.session.unsaved) || discard {
                        self.session.unsaved = false;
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

    /// Holds a window close while bookmarks are unsaved, and asks.
    pub(super) fn guard_close(&mut self, ctx: &egui::Context) {
        if ctx.input(|i| i.viewport().close_requested()) && self.session.unsaved {
            ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
            self.pending = Some(Pending::Close);
        }
    }
}
