//! The bookmarks panel: a label to name the next bookmark, the list to jump to or remove.

use super::command::Request;
use super::session::Session;
use egui::Ui;

/// The bookmarks panel and the label typed for the next bookmark.
#[derive(Debug, Default)]
pub struct BookmarksPanel {
    pub label: String,
}

impl BookmarksPanel {
    /// The next bookmark's label: the one typed (taken), else `bookmark N`.
    pub fn next_label(&mut self, session: &Session) -> String {
        if self.label.trim().is_empty() {
            format!("bookmark {}", session.bookmarks().len() + 1)
        } else {
            std::mem::take(&mut self.label).trim().to_owned()
        }
    }

    /// Shows the panel; `t` is where a new bookmark goes. Asks to go to a bookmark clicked.
    pub fn ui(&mut self, ui: &mut Ui, session: &mut Session, t: f64) -> Option<Request> {
        ui.strong("Bookmarks");
        ui.horizontal(|ui| {
            ui.add(
                egui::TextEdit::singleline(&mut self.label)
                    .hint_text("label")
                    .desired_width(140.0),
            );
            if ui.button("Add (B)").clicked() {
                let label = self.next_label(session);
                session.add_bookmark(t, label);
            }
        });
        let mut remove = None;
        let mut seek = None;
        for (t, label) in session.bookmarks() {
            ui.horizontal(|ui| {
                if ui.link(format!("{t:.2} s  {label}")).clicked() {
                    seek = Some(t);
                }
                if ui.small_button("x").on_hover_text("remove").clicked() {
                    remove = Some((t, label.clone()));
                }
            });
        }
        if let Some((t, label)) = remove {
            session.remove_bookmark(t, &label);
        }
        seek.map(Request::Seek)
    }
}
