//! The app's own file picker: a path to type (Enter opens it) above the folder's recordings
//! and subfolders to click through. It opens where no desktop file dialog is (no portal on
//! the session bus: a bare X server, a container), and as File ▸ Open path. In its save mode
//! (an export's place) it proposes a name, lists the folder's files of that kind, and asks
//! before it replaces one.

use egui::{Key, Ui};
use std::path::{Path, PathBuf};

/// Which files the list shows when opening.
const EXTENSIONS: [&str; 1] = ["mcap"];
/// Most entries listed from one folder.
const MOST_ENTRIES: usize = 2000;

/// One line of the folder's listing.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Entry {
    name: String,
    folder: bool,
}

/// The picker window's state; closed by default.
#[derive(Debug, Default)]
pub struct FilePicker {
    open: bool,
    /// The folder listed.
    folder: PathBuf,
    /// What the path field holds.
    pub path: String,
    entries: Vec<Entry>,
    /// Why the folder could not be listed.
    problem: Option<String>,
    /// The path field takes the keyboard on the next frame.
    focus: bool,
    /// Whether entries were left out of a huge folder.
    truncated: bool,
    /// Save mode: the extension of the file to write (`None`: opening a recording).
    save: Option<&'static str>,
    /// In save mode, the existing file the user was asked about (a second Save replaces it).
    replace: Option<PathBuf>,
}

impl FilePicker {
    /// Opens the picker on `folder` with the path field focused.
    pub fn show_in(&mut self, folder: &Path) {
        self.save = None;
        self.open = true;
        self.focus = true;
        self.list(folder);
        if self.path.is_empty() {
            self.path = with_separator(folder);
        }
    }

    /// Opens the picker to choose where a file of `extension` goes, proposing `name` in
    /// `folder`.
    pub fn show_save(&mut self, folder: &Path, name: &str, extension: &'static str) {
        self.save = Some(extension);
        self.replace = None;
        self.open = true;
        self.focus = true;
        self.list(folder);
        self.path = folder.join(name).display().to_string();
    }

    pub fn is_open(&self) -> bool {
        self.open
    }

    pub fn close(&mut self) {
        self.open = false;
    }

    /// Lists `folder` (subfolders first, then the recordings, by name).
    fn list(&mut self, folder: &Path) {
        self.folder = folder.to_owned();
        self.entries.clear();
        self.problem = None;
        self.truncated = false;
        let read = match std::fs::read_dir(folder) {
            Ok(read) => read,
            Err(e) => {
                self.problem = Some(format!(
                    "cannot list {}: {}",
                    folder.display(),
                    crate::files::io_problem(&e)
                ));
                return;
            }
        };
        for entry in read.flatten() {
            if self.entries.len() >= MOST_ENTRIES {
                self.truncated = true;
                break;
            }
            let name = entry.file_name().to_string_lossy().into_owned();
            let folder = entry.path().is_dir();
            let listed: &[&str] = match &self.save {
                Some(extension) => std::slice::from_ref(extension),
                None => &EXTENSIONS,
            };
            let wanted = folder
                || Path::new(&name)
                    .extension()
                    .is_some_and(|e| listed.iter().any(|x| e.eq_ignore_ascii_case(x)));
            if wanted && !name.starts_with('.') {
                self.entries.push(Entry { name, folder });
            }
        }
        self.entries
            .sort_by(|a, b| b.folder.cmp(&a.folder).then_with(|| a.name.cmp(&b.name)));
    }

    /// Shows the window in the top left of `area` (the 3D view between the panels); returns
    /// the file to open when one is chosen.
    pub fn ui(&mut self, ctx: &egui::Context, area: egui::Rect) -> Option<PathBuf> {
        if !self.open {
            return None;
        }
        let mut chosen = None;
        let mut open = true;
        let title = match self.save {
            Some(extension) => format!("Save as .{extension}"),
            None => "Open a recording".to_owned(),
        };
        egui::Window::new(title)
            .collapsible(false)
            .default_pos(super::dialogs::opening_rect(area, [460.0, 420.0]).min)
            .default_width(460.0)
            .open(&mut open)
            .show(ctx, |ui| chosen = self.contents(ui));
        if !open || chosen.is_some() {
            self.open = false;
        }
        chosen
    }

    fn contents(&mut self, ui: &mut Ui) -> Option<PathBuf> {
        let mut chosen = None;
        ui.horizontal(|ui| {
            let hint = match self.save {
                Some(_) => "path of the file to write",
                None => "path of an .mcap recording",
            };
            let field = ui.add(
                egui::TextEdit::singleline(&mut self.path)
                    .hint_text(hint)
                    .desired_width(360.0),
            );
            if std::mem::take(&mut self.focus) {
                field.request_focus();
            }
            let entered = field.lost_focus() && ui.input(|i| i.key_pressed(Key::Enter));
            let verb = if self.save.is_some() { "Save" } else { "Open" };
            if ui.button(verb).clicked() || entered {
                chosen = self.take_path();
            }
        });
        ui.horizontal(|ui| {
            if ui.button("up").on_hover_text("the folder above").clicked()
                && let Some(parent) = self.folder.parent().map(Path::to_owned)
            {
                self.list(&parent);
            }
            ui.label(self.folder.display().to_string());
        });
        if let Some(problem) = &self.problem {
            ui.colored_label(ui.visuals().error_fg_color, problem);
        }
        let mut enter = None;
        egui::ScrollArea::vertical()
            .max_height(320.0)
            .show(ui, |ui| {
                if self.entries.is_empty() && self.problem.is_none() {
                    ui.label(match self.save {
                        Some(extension) => format!("no .{extension} files or folders here"),
                        None => "no recordings or folders here".to_owned(),
                    });
                }
                for entry in &self.entries {
                    let text = if entry.folder {
                        format!("{}/", entry.name)
                    } else {
                        entry.name.clone()
                    };
                    let response = ui.selectable_label(false, text);
                    if response.clicked() || response.double_clicked() {
                        enter = Some((entry.clone(), response.double_clicked()));
                    }
                }
                if self.truncated {
                    ui.label(format!("(the first {MOST_ENTRIES} entries)"));
                }
            });
        match enter {
            Some((Entry { name, folder: true }, _)) => {
                let folder = self.folder.join(name);
                self.path = with_separator(&folder);
                self.list(&folder);
            }
            Some((Entry { name, .. }, double)) => {
                self.path = self.folder.join(name).display().to_string();
                if double {
                    chosen = self.take_path();
                }
            }
            None => {}
        }
        chosen
    }

    /// The typed path: a folder is listed instead, a file is the choice. In save mode the
    /// extension is added where it is missing, and an existing file is the choice only when
    /// Save is pressed again for it.
    fn take_path(&mut self) -> Option<PathBuf> {
        let mut path = PathBuf::from(self.path.trim());
        if path.as_os_str().is_empty() {
            return None;
        }
        if path.is_dir() {
            self.list(&path);
            return None;
        }
        let Some(extension) = self.save else {
            return Some(path);
        };
        let has = (path.extension()).is_some_and(|e| e.eq_ignore_ascii_case(extension));
        if !has {
            path = PathBuf::from(format!("{}.{extension}", path.display()));
            self.path = path.display().to_string();
        }
        if path.exists() && self.replace.as_ref() != Some(&path) {
            self.problem = Some(format!(
                "{} exists: Save again to replace it",
                path.display()
            ));
            self.replace = Some(path);
            return None;
        }
        Some(path)
    }
}

/// `folder` as the path field shows it, ending in a separator.
fn with_separator(folder: &Path) -> String {
    let mut text = folder.display().to_string();
    if !text.ends_with(std::path::MAIN_SEPARATOR) {
        text.push(std::path::MAIN_SEPARATOR);
    }
    text
}

/// Whether a desktop file dialog can answer: rfd asks the XDG desktop portal over the
/// session bus, which a bare X server (Xvfb, a container, ssh -X) does not have.
pub fn desktop_dialog_available() -> bool {
    let bus = std::env::var_os("DBUS_SESSION_BUS_ADDRESS").is_some_and(|a| !a.is_empty())
        || std::env::var_os("XDG_RUNTIME_DIR")
            .is_some_and(|dir| Path::new(&dir).join("bus").exists());
    bus && std::env::var_os("SKATER_NO_DESKTOP_DIALOG").is_none()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_listing_shows_folders_then_recordings_and_nothing_else() {
        let dir = tempfile::tempdir().unwrap();
        for name in ["b.mcap", "a.MCAP", "notes.txt", ".hidden.mcap"] {
            std::fs::write(dir.path().join(name), b"").unwrap();
        }
        std::fs::create_dir(dir.path().join("z-laps")).unwrap();
        let mut picker = FilePicker::default();
        picker.show_in(dir.path());
        let names: Vec<&str> = picker.entries.iter().map(|e| e.name.as_str()).collect();
        assert_eq!(names, ["z-laps", "a.MCAP", "b.mcap"]);
        assert!(picker.is_open());
        picker.path = dir.path().join("z-laps").display().to_string();
        assert_eq!(picker.take_path(), None, "a folder is entered, not opened");
        assert!(picker.entries.is_empty());
        picker.list(&dir.path().join("missing"));
        assert!(picker.problem.as_deref().unwrap().contains("cannot list"));
    }

    #[test]
    fn saving_proposes_a_name_adds_the_extension_and_asks_before_replacing() {
        let dir = tempfile::tempdir().unwrap();
        for name in ["old.gif", "s.mcap"] {
            std::fs::write(dir.path().join(name), b"").unwrap();
        }
        let mut picker = FilePicker::default();
        picker.show_save(dir.path(), "s-straight-2-strokes-3-4.gif", "gif");
        let names: Vec<&str> = picker.entries.iter().map(|e| e.name.as_str()).collect();
        assert_eq!(names, ["old.gif"], "the folder's GIFs only");
        assert_eq!(
            picker.take_path(),
            Some(dir.path().join("s-straight-2-strokes-3-4.gif"))
        );
        picker.path = dir.path().join("mine").display().to_string();
        assert_eq!(picker.take_path(), Some(dir.path().join("mine.gif")));
        picker.path = dir.path().join("old.gif").display().to_string();
        assert_eq!(picker.take_path(), None, "asked first");
        assert!(
            picker
                .problem
                .as_deref()
                .unwrap()
                .contains("Save again to replace")
        );
        assert_eq!(picker.take_path(), Some(dir.path().join("old.gif")));
    }
}
