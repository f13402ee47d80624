//! Every action of the app as one [`Command`]: its label, its shortcut and its help text
//! drive the menus, the keyboard and the F1 help alike (as Rerun's `UICommand` does).

use super::Viewer;
use super::exports::Export;
use super::timeline::{next_after, previous_before};
use crate::fit::select::Scope;
use egui::{Key, KeyboardShortcut, Modifiers};

/// What a panel, a window or the menu asks of the app, carried out in one place
/// ([`Viewer::handle`]) once the panels are drawn: the commands with a value, beside the
/// plain [`Command`]s (as Rerun's `SystemCommand` beside its `UICommand`).
#[derive(Clone, Debug, PartialEq)]
pub enum Request {
    /// A plain command (a menu item, a button).
    Run(Command),
    /// Go to this session time, pausing the playback.
    Seek(f64),
    /// Start a fit of this scope (where none runs).
    Fit(Scope),
    /// Put the current straight's fitted constants into the model panel and re-run it.
    ApplyFit,
    /// Write the fit into the recording's file.
    SaveFit,
    /// Write the recording with its bookmarks and its clips' offsets.
    Save,
    /// Let the user pick another recording for B.
    PickSecondRecording,
    /// Optimise the current straight's technique and show it as B.
    OptimiseStraight,
    /// Send the session to Rerun.
    #[cfg(feature = "rerun")]
    SendToRerun(crate::rerun::export::Sink),
}

/// An action of the app.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Command {
    PlayPause,
    PreviousStroke,
    NextStroke,
    FrameBack,
    FrameForward,
    VideoFrameBack,
    VideoFrameForward,
    PreviousStraight,
    NextStraight,
    Start,
    End,
    LoopStart,
    LoopEnd,
    ClearLoop,
    Bookmark,
    SaveBookmarks,
    Open,
    Screenshot,
    ExportGif,
    Report,
    ExportStrokeTable,
    Help,
}

impl Command {
    /// Every command, those with Shift before their plain twins (so that Shift + Right is
    /// taken before Right).
    pub const ALL: [Command; 22] = [
        Command::PlayPause,
        Command::PreviousStroke,
        Command::NextStroke,
        Command::FrameBack,
        Command::FrameForward,
        Command::VideoFrameBack,
        Command::VideoFrameForward,
        Command::PreviousStraight,
        Command::NextStraight,
        Command::Start,
        Command::End,
        Command::LoopStart,
        Command::LoopEnd,
        Command::ClearLoop,
        Command::Bookmark,
        Command::SaveBookmarks,
        Command::Open,
        Command::Screenshot,
        Command::ExportGif,
        Command::Report,
        Command::ExportStrokeTable,
        Command::Help,
    ];

    /// The command's name in menus and buttons.
    pub fn label(self) -> &'static str {
        match self {
            Command::PlayPause => "Play / pause",
            Command::PreviousStroke => "Previous stroke",
            Command::NextStroke => "Next stroke",
            Command::FrameBack => "One frame back",
            Command::FrameForward => "One frame forward",
            Command::VideoFrameBack => "One video frame back",
            Command::VideoFrameForward => "One video frame forward",
            Command::PreviousStraight => "Previous straight",
            Command::NextStraight => "Next straight",
            Command::Start => "Start (of the loop)",
            Command::End => "End (of the loop)",
            Command::LoopStart => "Loop start at the cursor",
            Command::LoopEnd => "Loop end at the cursor",
            Command::ClearLoop => "Clear the loop",
            Command::Bookmark => "Bookmark the cursor",
            Command::SaveBookmarks => "Save bookmarks",
            Command::Open => "Open...",
            Command::Screenshot => "Screenshot",
            Command::ExportGif => "Export loop as GIF",
            Command::Report => "Report of this straight (HTML)",
            Command::ExportStrokeTable => "Stroke table of this straight (CSV)",
            Command::Help => "Help",
        }
    }

    /// The keys that run it, if any.
    pub fn shortcut(self) -> Option<KeyboardShortcut> {
        let key = |modifiers: Modifiers, key: Key| Some(KeyboardShortcut::new(modifiers, key));
        match self {
            Command::PlayPause => key(Modifiers::NONE, Key::Space),
            Command::PreviousStroke => key(Modifiers::SHIFT, Key::ArrowLeft),
            Command::NextStroke => key(Modifiers::SHIFT, Key::ArrowRight),
            Command::FrameBack => key(Modifiers::NONE, Key::ArrowLeft),
            Command::FrameForward => key(Modifiers::NONE, Key::ArrowRight),
            Command::VideoFrameBack => key(Modifiers::NONE, Key::Comma),
            Command::VideoFrameForward => key(Modifiers::NONE, Key::Period),
            Command::PreviousStraight => key(Modifiers::NONE, Key::PageUp),
            Command::NextStraight => key(Modifiers::NONE, Key::PageDown),
            Command::Start => key(Modifiers::NONE, Key::Home),
            Command::End => key(Modifiers::NONE, Key::End),
            Command::LoopStart => key(Modifiers::NONE, Key::OpenBracket),
            Command::LoopEnd => key(Modifiers::NONE, Key::CloseBracket),
            Command::ClearLoop => key(Modifiers::NONE, Key::Escape),
            Command::Bookmark => key(Modifiers::NONE, Key::B),
            Command::SaveBookmarks => key(Modifiers::COMMAND, Key::S),
            Command::Open => key(Modifiers::COMMAND, Key::O),
            Command::Screenshot => key(Modifiers::COMMAND, Key::P),
            Command::ExportGif | Command::Report | Command::ExportStrokeTable => None,
            Command::Help => key(Modifiers::NONE, Key::F1),
        }
    }

    /// The shortcut as the help writes it: `Ctrl + S`, `Shift + Left`.
    pub fn shortcut_text(self) -> Option<String> {
        let shortcut = self.shortcut()?;
        let mut text = String::new();
        if shortcut.modifiers.command {
            text += "Ctrl + ";
        }
        if shortcut.modifiers.shift {
            text += "Shift + ";
        }
        text += key_name(shortcut.logical_key);
        Some(text)
    }

    /// A menu button's text: the label with its shortcut.
    pub fn menu_text(self) -> String {
        match self.shortcut_text() {
            Some(keys) => format!("{}  ({keys})", self.label()),
            None => self.label().to_owned(),
        }
    }
}

/// A key as the help names it.
fn key_name(key: Key) -> &'static str {
    match key {
        Key::ArrowLeft => "Left",
        Key::ArrowRight => "Right",
        Key::PageUp => "Page Up",
        Key::PageDown => "Page Down",
        Key::OpenBracket => "[",
        Key::CloseBracket => "]",
        Key::Escape => "Esc",
        Key::Comma => ",",
        Key::Period => ".",
        other => other.name(),
    }
}

/// The help's rows: commands that go in pairs share one (`Shift + Left / Right`).
pub const HELP: [(&[Command], &str); 13] = [
    (&[Command::PlayPause], "play / pause"),
    (
        &[Command::FrameBack, Command::FrameForward],
        "one frame back / forward",
    ),
    (
        &[Command::VideoFrameBack, Command::VideoFrameForward],
        "one video frame back / forward (by the clip's own frames)",
    ),
    (
        &[Command::PreviousStroke, Command::NextStroke],
        "previous / next stroke",
    ),
    (
        &[Command::PreviousStraight, Command::NextStraight],
        "previous / next straight",
    ),
    (&[Command::Start, Command::End], "start / end (of the loop)"),
    (
        &[Command::LoopStart, Command::LoopEnd],
        "loop start / end at the cursor",
    ),
    (
        &[Command::ClearLoop],
        "close this help or the open dialog, else clear the loop",
    ),
    (&[Command::Bookmark], "bookmark the cursor"),
    (
        &[Command::SaveBookmarks],
        "save bookmarks into the recording",
    ),
    (&[Command::Open], "open a recording"),
    (&[Command::Screenshot], "screenshot to PNG"),
    (&[Command::Help], "this help"),
];

/// The keys of a help row: `Shift + Left / Right` for a pair with the same modifiers.
pub fn help_keys(commands: &[Command]) -> String {
    let texts: Vec<String> = commands.iter().filter_map(|c| c.shortcut_text()).collect();
    match texts.as_slice() {
        [a, b] => {
            let prefix_len = a
                .rfind(" + ")
                .map_or(0, |i| i + 3)
                .min(b.rfind(" + ").map_or(0, |i| i + 3));
            if a[..prefix_len] == b[..prefix_len] {
                format!("{a} / {}", &b[prefix_len..])
            } else {
                format!("{a} / {b}")
            }
        }
        _ => texts.join(" / "),
    }
}

impl Viewer {
    /// Whether `command` can run now.
    pub fn enabled(&self, command: Command) -> bool {
        match command {
            Command::SaveBookmarks => self.session.path.is_some(),
            Command::ExportGif => self.jobs.gif.is_none(),
            Command::Report => {
                self.jobs.report.is_none() && !self.session.replay.straights.is_empty()
            }
            Command::ExportStrokeTable => !self.session.replay.straights.is_empty(),
            _ => true,
        }
    }

    /// Runs the commands whose shortcuts were pressed, unless a text field has the keyboard
    /// or a menu is open (its keys are the menu's: Esc closes it and nothing else).
    pub(super) fn shortcuts(&mut self, ctx: &egui::Context) {
        if ctx.egui_wants_keyboard_input() || egui::Popup::is_any_open(ctx) {
            return;
        }
        for command in Command::ALL {
            let Some(shortcut) = command.shortcut() else {
                continue;
            };
            if ctx.input_mut(|i| i.consume_shortcut(&shortcut)) && self.enabled(command) {
                self.execute(command);
            }
        }
    }

    /// Carries out `request`.
    pub fn handle(&mut self, request: Request) {
        match request {
            Request::Run(command) => self.execute(command),
            Request::Seek(t) => self.jump(Some(t)),
            Request::Fit(scope) => {
                if self.jobs.fit.is_none() {
                    self.jobs.fit = Some(super::fit_panel::start_fit(&self.session, scope));
                }
            }
            Request::ApplyFit => self.apply_fit(),
            Request::SaveFit => match self.session.save_fit() {
                Ok(path) => self.info(format!("saved the fit into {}", path.display())),
                Err(e) => self.error(format!("could not save the fit: {e}")),
            },
            Request::Save => self.save(),
            Request::PickSecondRecording => {
                self.picking = super::Picking::SecondStraight;
                let folder = self.folder();
                self.picker.show_in(&folder);
            }
            Request::OptimiseStraight => self.optimise_straight(),
            #[cfg(feature = "rerun")]
            Request::SendToRerun(sink) => self.send_to_rerun(sink),
        }
    }

    /// Runs `command`.
    pub fn execute(&mut self, command: Command) {
        let t = self.timeline.t;
        let strokes: Vec<f64> = self.session.stroke_starts().iter().map(|s| s.0).collect();
        let straights: Vec<f64> = self.session.replay.straights.iter().map(|s| s.t0).collect();
        match command {
            Command::PlayPause => self.timeline.toggle_play(),
            Command::PreviousStroke => self.jump(previous_before(&strokes, t)),
            Command::NextStroke => self.jump(next_after(&strokes, t)),
            Command::FrameBack => self.timeline.step(-1),
            Command::FrameForward => self.timeline.step(1),
            Command::VideoFrameBack => self.jump(self.video_pane.step(&self.session, t, -1)),
            Command::VideoFrameForward => self.jump(self.video_pane.step(&self.session, t, 1)),
            Command::PreviousStraight => self.jump(previous_before(&straights, t)),
            Command::NextStraight => self.jump(next_after(&straights, t)),
            Command::Start => self.jump(Some(self.timeline.start())),
            Command::End => self.jump(Some(self.timeline.end())),
            Command::LoopStart => self.timeline.set_loop_start(),
            Command::LoopEnd => self.timeline.set_loop_end(),
            Command::ClearLoop => {
                if self.help {
                    self.help = false;
                } else if self.picker.is_open() {
                    self.picker.close();
                } else {
                    self.timeline.loop_range = None;
                }
            }
            Command::Bookmark => self.bookmark(),
            Command::SaveBookmarks => self.save(),
            Command::Open => self.open_dialog(),
            Command::Screenshot => self.ask_export(Export::Screenshot),
            Command::ExportGif => self.ask_export(Export::Gif),
            Command::Report => self.ask_export(Export::Report),
            Command::ExportStrokeTable => self.ask_export(Export::StrokeTable),
            Command::Help => self.help = !self.help,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairs_share_their_modifiers_in_the_help() {
        assert_eq!(
            help_keys(&[Command::PreviousStroke, Command::NextStroke]),
            "Shift + Left / Right"
        );
        assert_eq!(help_keys(&[Command::Start, Command::End]), "Home / End");
        assert_eq!(help_keys(&[Command::SaveBookmarks]), "Ctrl + S");
    }

    #[test]
    fn every_shortcut_is_distinct() {
        let keys: Vec<KeyboardShortcut> =
            Command::ALL.iter().filter_map(|c| c.shortcut()).collect();
        for (i, a) in keys.iter().enumerate() {
            assert!(keys[i + 1..].iter().all(|b| b != a), "{a:?} twice");
        }
    }
}
