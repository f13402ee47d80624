//! The interactive app (`skater view`): a 3D viewport of the replay with egui around it, a
//! timeline to scrub, the model panel whose changes re-run the model within the frame, and
//! plots synchronised with the cursor. [`Viewer`] is the whole UI without a window, so that
//! tests drive it with egui_kittest; [`run`] puts it in an eframe window.

#[cfg(feature = "rerun")]
pub mod live;
mod panel;
mod plots;
mod recent;
pub mod session;
pub mod timeline;
mod viewport;

pub use panel::{ModelPanel, TABLE_18};
pub use recent::RecentFiles;
pub use session::Session;
pub use timeline::Timeline;

use crate::recording::Location;
use crate::render::{Offscreen, export};
use crate::scene::camera::{CameraMode, SmoothCamera};
use crate::scene::{Scene, ViewOptions};
use egui::{Key, KeyboardShortcut, Modifiers, Ui};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, mpsc};
use timeline::{next_after, previous_before};
use viewport::Viewport;

/// How speeds are shown.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Units {
    #[default]
    MetresPerSecond,
    KilometresPerHour,
}

impl Units {
    pub fn speed_value(self, v: f64) -> f64 {
        match self {
            Units::MetresPerSecond => v,
            Units::KilometresPerHour => v * 3.6,
        }
    }

    pub fn speed_unit(self) -> &'static str {
        match self {
            Units::MetresPerSecond => "m/s",
            Units::KilometresPerHour => "km/h",
        }
    }

    pub fn speed(self, v: f64) -> String {
        format!("{:.2} {}", self.speed_value(v), self.speed_unit())
    }

    pub fn speed_delta(self, dv: f64) -> String {
        format!("{:+.3} {}", self.speed_value(dv), self.speed_unit())
    }
}

/// A message shown in the bar under the menu until dismissed.
#[derive(Clone, Debug, PartialEq)]
pub struct Message {
    pub error: bool,
    pub text: String,
}

/// Keyboard shortcuts, as listed in the help overlay.
const SHORTCUTS: [(&str, &str); 13] = [
    ("Space", "play / pause"),
    ("Left / Right", "one frame back / forward"),
    ("Shift + Left / Right", "previous / next stroke"),
    ("Page Up / Down", "previous / next straight"),
    ("Home / End", "start / end (of the loop)"),
    ("[ / ]", "loop start / end at the cursor"),
    ("Esc", "clear the loop, close this help"),
    ("B", "bookmark the cursor"),
    ("Ctrl + S", "save bookmarks into the recording"),
    ("Ctrl + O", "open a recording"),
    ("Ctrl + P", "screenshot to PNG"),
    ("drag / scroll", "orbit / zoom the 3D view"),
    ("F1", "this help"),
];

/// Frames per second of an exported GIF.
const GIF_FPS: u32 = 25;
/// Size of an exported GIF [px].
const GIF_SIZE: [u32; 2] = [640, 360];

/// A GIF export running on its own thread.
struct GifJob {
    done: Arc<AtomicUsize>,
    total: usize,
    /// What to say when it is done, or why it failed.
    handle: std::thread::JoinHandle<Result<String, String>>,
}

/// The whole UI of the app, with or without a GPU behind the 3D view.
pub struct Viewer {
    session: Session,
    timeline: Timeline,
    panel: ModelPanel,
    /// The straight the panel and plots are showing.
    straight: usize,
    pub view: ViewOptions,
    pub units: Units,
    message: Option<Message>,
    help: bool,
    recent: RecentFiles,
    open_path: String,
    /// What waits for the user's decision about unsaved bookmarks.
    pending: Option<Pending>,
    new_bookmark: String,
    gif: Option<GifJob>,
    camera: SmoothCamera,
    viewport: Option<Viewport>,
    screenshot_tx: mpsc::Sender<Arc<egui::ColorImage>>,
    screenshot_rx: mpsc::Receiver<Arc<egui::ColorImage>>,
    #[cfg(feature = "rerun")]
    live: Option<live::LiveFeed>,
    /// A "send to Rerun" running on its own thread.
    #[cfg(feature = "rerun")]
    rerun_job: Option<std::thread::JoinHandle<Result<String, String>>>,
}

impl Viewer {
    pub fn new(session: Session, recent: RecentFiles) -> Self {
        let timeline = new_timeline(&session);
        let (screenshot_tx, screenshot_rx) = mpsc::channel();
        let mut viewer = Self {
            panel: ModelPanel::recorded(&session, 0),
            session,
            timeline,
            straight: 0,
            view: ViewOptions::default(),
            units: Units::default(),
            message: None,
            help: false,
            recent,
            open_path: String::new(),
            pending: None,
            new_bookmark: String::new(),
            gif: None,
            camera: SmoothCamera::default(),
            viewport: None,
            screenshot_tx,
            screenshot_rx,
            #[cfg(feature = "rerun")]
            live: None,
            #[cfg(feature = "rerun")]
            rerun_job: None,
        };
        viewer.announce_warnings();
        viewer
    }

    /// Shows what `feed` receives as it arrives.
    #[cfg(feature = "rerun")]
    pub fn with_live(mut self, feed: live::LiveFeed) -> Self {
        let record = feed.record.as_ref().map_or(String::new(), |p| {
            format!(", recording into {}", p.display())
        });
        self.info(format!("listening on {}{record}", feed.url));
        self.live = Some(feed);
        self
    }

    /// Takes the samples the live feed received and keeps the cursor at the newest one
    /// when it was there.
    #[cfg(feature = "rerun")]
    fn poll_live(&mut self, ctx: &egui::Context) {
        let Some(feed) = &self.live else {
            return;
        };
        let at_end = self.timeline.t >= self.timeline.range.1 - 1e-6;
        for update in feed.take() {
            match update {
                live::Update::Samples(samples) => {
                    live::append(&mut self.session.replay.recording, &samples);
                }
                live::Update::Unknown(entities) => {
                    let names: Vec<&str> = entities.keys().map(String::as_str).collect();
                    self.info(format!(
                        "ignoring entities that are not input paths: {}",
                        names.join(", ")
                    ));
                }
                live::Update::Error(e) => self.error(format!("live feed: {e}")),
            }
        }
        if let Some(range) = self.session.recording().time_range() {
            self.timeline.range = range;
            if at_end {
                self.timeline.t = range.1;
            } else {
                self.timeline.seek(self.timeline.t);
            }
        }
        ctx.request_repaint_after(std::time::Duration::from_millis(50));
    }

    /// Logs the session and its current model runs to Rerun off the UI thread.
    #[cfg(feature = "rerun")]
    fn send_to_rerun(&mut self, sink: crate::rerun::export::Sink) {
        if self.rerun_job.is_some() {
            return;
        }
        let replay = self.session.replay.clone();
        self.rerun_job = Some(std::thread::spawn(move || {
            crate::rerun::export::export(&replay, &sink)
                .map(|logged| {
                    let place = match &sink {
                        crate::rerun::export::Sink::Save(path) => path.display().to_string(),
                        crate::rerun::export::Sink::Connect(url) => url.clone(),
                        crate::rerun::export::Sink::Spawn => "a new Rerun viewer".into(),
                    };
                    format!("sent {} entities to {place}", logged.entities.len())
                })
                .map_err(|e| e.to_string())
        }));
    }

    #[cfg(feature = "rerun")]
    fn poll_rerun(&mut self) {
        if self.rerun_job.as_ref().is_some_and(|j| j.is_finished())
            && let Some(job) = self.rerun_job.take()
        {
            self.job_ended(job.join(), "sending to Rerun");
        }
    }

    #[cfg(feature = "rerun")]
    fn rerun_menu(&mut self, ui: &mut Ui) {
        use crate::rerun::export::Sink;
        ui.add_enabled_ui(self.rerun_job.is_none(), |ui| {
            ui.menu_button("Send to Rerun", |ui| {
                if ui.button("a new viewer (rerun on PATH)").clicked() {
                    ui.close();
                    self.send_to_rerun(Sink::Spawn);
                }
                if ui.button(re_sdk::DEFAULT_CONNECT_URL).clicked() {
                    ui.close();
                    self.send_to_rerun(Sink::Connect(re_sdk::DEFAULT_CONNECT_URL.into()));
                }
                if ui.button("an .rrd file in the working directory").clicked() {
                    ui.close();
                    let path = self.output_path("rrd");
                    self.send_to_rerun(Sink::Save(path));
                }
            });
        });
    }

    pub fn session(&self) -> &Session {
        &self.session
    }

    pub fn timeline(&self) -> &Timeline {
        &self.timeline
    }

    pub fn message(&self) -> Option<&Message> {
        self.message.as_ref()
    }

    /// Opens `path`; on failure the current session stays and the error is shown.
    pub fn open(&mut self, path: &Path) {
        if self.session.unsaved && self.pending.is_none() {
            self.pending = Some(Pending::Open(path.to_owned()));
            return;
        }
        self.pending = None;
        match Session::open(path) {
            Ok(session) => {
                self.timeline = new_timeline(&session);
                self.panel = ModelPanel::recorded(&session, 0);
                self.session = session;
                self.straight = 0;
                self.message = None;
                self.recent.push(path);
                self.announce_warnings();
            }
            Err(e) => self.error(format!("could not open the recording: {e}")),
        }
    }

    fn announce_warnings(&mut self) {
        if !self.session.warnings.is_empty() {
            self.message = Some(Message {
                error: true,
                text: format!("opened with problems: {}", self.session.warnings.join("; ")),
            });
        }
    }

    fn error(&mut self, text: String) {
        self.message = Some(Message { error: true, text });
    }

    fn info(&mut self, text: String) {
        self.message = Some(Message { error: false, text });
    }

    /// One frame of the UI; `gpu` draws the 3D view where there is one.
    pub fn ui(&mut self, ui: &mut Ui, gpu: Option<&egui_wgpu::RenderState>) {
        let ctx = ui.ctx().clone();
        self.guard_close(&ctx);
        self.shortcuts(&ctx);
        self.dropped_files(&ctx);
        self.screenshots();
        self.poll_gif();
        #[cfg(feature = "rerun")]
        {
            self.poll_live(&ctx);
            self.poll_rerun();
        }
        self.timeline
            .advance(f64::from(ctx.input(|i| i.stable_dt)).min(0.1));
        self.follow_straight();

        egui::Panel::top("menu").show(ui, |ui| self.menu(ui));
        if let Some(m) = self.message.clone() {
            egui::Panel::top("message").show(ui, |ui| {
                ui.horizontal(|ui| {
                    let color = if m.error {
                        ui.visuals().error_fg_color
                    } else {
                        ui.visuals().text_color()
                    };
                    ui.colored_label(color, &m.text);
                    if ui.small_button("x").on_hover_text("dismiss").clicked() {
                        self.message = None;
                    }
                });
            });
        }
        egui::Panel::bottom("timeline")
            .resizable(false)
            .show(ui, |ui| self.timeline_ui(ui));
        egui::Panel::left("model")
            .default_size(300.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    self.panel
                        .ui(ui, &mut self.session, self.straight, self.units);
                    ui.separator();
                    self.bookmarks_ui(ui);
                });
            });
        egui::Panel::right("plots")
            .default_size(420.0)
            .show(ui, |ui| {
                let seek = plots::plots(
                    ui,
                    &mut self.session,
                    self.straight,
                    self.timeline.t,
                    self.units,
                );
                if let Some(t) = seek {
                    self.timeline.playing = false;
                    self.timeline.seek(t);
                }
            });
        egui::CentralPanel::default()
            .frame(egui::Frame::NONE)
            .show(ui, |ui| self.viewport_ui(ui, gpu));
        self.dialogs(&ctx);
        let busy = self.gif.is_some();
        #[cfg(feature = "rerun")]
        let busy = busy || self.rerun_job.is_some();
        if self.timeline.playing || busy {
            ctx.request_repaint();
        }
    }

    /// Keeps the panel on the straight under the cursor, re-running it with the current
    /// changes when the cursor moves to another one.
    fn follow_straight(&mut self) {
        let Some(k) = self.session.replay.straight_index(self.timeline.t) else {
            return;
        };
        if k != self.straight {
            self.straight = k;
            self.session.refresh(k);
        }
    }

    fn shortcuts(&mut self, ctx: &egui::Context) {
        if ctx.egui_wants_keyboard_input() {
            return;
        }
        let pressed = |modifiers: Modifiers, key: Key| {
            ctx.input_mut(|i| i.consume_shortcut(&KeyboardShortcut::new(modifiers, key)))
        };
        let strokes: Vec<f64> = self.session.stroke_starts().iter().map(|s| s.0).collect();
        let straights: Vec<f64> = self.session.replay.straights.iter().map(|s| s.t0).collect();
        let t = self.timeline.t;
        if pressed(Modifiers::COMMAND, Key::S) {
            self.save();
        }
        if pressed(Modifiers::COMMAND, Key::O) {
            self.open_dialog();
        }
        if pressed(Modifiers::COMMAND, Key::P) {
            self.request_screenshot(ctx);
        }
        if pressed(Modifiers::NONE, Key::Space) {
            self.timeline.toggle_play();
        }
        if pressed(Modifiers::SHIFT, Key::ArrowRight) {
            self.jump(next_after(&strokes, t));
        }
        if pressed(Modifiers::SHIFT, Key::ArrowLeft) {
            self.jump(previous_before(&strokes, t));
        }
        if pressed(Modifiers::NONE, Key::ArrowRight) {
            self.timeline.step(1);
        }
        if pressed(Modifiers::NONE, Key::ArrowLeft) {
            self.timeline.step(-1);
        }
        if pressed(Modifiers::NONE, Key::PageDown) {
            self.jump(next_after(&straights, t));
        }
        if pressed(Modifiers::NONE, Key::PageUp) {
            self.jump(previous_before(&straights, t));
        }
        if pressed(Modifiers::NONE, Key::Home) {
            self.jump(Some(self.timeline.start()));
        }
        if pressed(Modifiers::NONE, Key::End) {
            self.jump(Some(self.timeline.end()));
        }
        if pressed(Modifiers::NONE, Key::OpenBracket) {
            self.timeline.set_loop_start();
        }
        if pressed(Modifiers::NONE, Key::CloseBracket) {
            self.timeline.set_loop_end();
        }
        if pressed(Modifiers::NONE, Key::Escape) {
            if self.help {
                self.help = false;
            } else {
                self.timeline.loop_range = None;
            }
        }
        if pressed(Modifiers::NONE, Key::B) {
            self.bookmark();
        }
        if pressed(Modifiers::NONE, Key::F1) {
            self.help = !self.help;
        }
    }

    fn jump(&mut self, t: Option<f64>) {
        if let Some(t) = t {
            self.timeline.playing = false;
            self.timeline.seek(t);
        }
    }

    fn bookmark(&mut self) {
        let label = if self.new_bookmark.trim().is_empty() {
            format!("bookmark {}", self.session.bookmarks().len() + 1)
        } else {
            std::mem::take(&mut self.new_bookmark).trim().to_owned()
        };
        self.session.add_bookmark(self.timeline.t, label);
    }

    fn save(&mut self) {
        match self.session.save() {
            Ok(path) => self.info(format!("saved bookmarks into {}", path.display())),
            Err(e) => self.error(format!("could not save: {e}")),
        }
    }

    fn open_dialog(&mut self) {
        let mut dialog = rfd::FileDialog::new().add_filter("MCAP recording", &["mcap"]);
        if let Some(dir) = self
            .session
            .path
            .as_ref()
            .and_then(|p| p.parent())
            .filter(|d| d.is_dir())
        {
            dialog = dialog.set_directory(dir);
        }
        match dialog.pick_file() {
            Some(path) => self.open(&path),
            None => self.info(
                "no file chosen (without a desktop file dialog: type a path in File > Open path, or drop a file on the window)".into(),
            ),
        }
    }

    fn dropped_files(&mut self, ctx: &egui::Context) {
        let dropped: Vec<PathBuf> = ctx.input(|i| {
            i.raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_owned())
                .collect()
        });
        if let Some(path) = dropped.first() {
            self.open(path);
        }
    }

    /// Asks the window for a screenshot; [`Viewer::screenshots`] saves it when it arrives.
    fn request_screenshot(&self, ctx: &egui::Context) {
        let (tx, repaint) = (self.screenshot_tx.clone(), ctx.clone());
        ctx.request_screenshot(move |image| {
            let _ = tx.send(image);
            repaint.request_repaint();
        });
    }

    fn screenshots(&mut self) {
        while let Ok(shot) = self.screenshot_rx.try_recv() {
            let [w, h] = shot.size;
            let pixels = shot
                .pixels
                .iter()
                .flat_map(|c| c.to_srgba_unmultiplied())
                .collect();
            let path = self.output_path("png");
            let saved = image::RgbaImage::from_raw(w as u32, h as u32, pixels)
                .ok_or_else(|| "the screenshot has the wrong size".to_owned())
                .and_then(|img| export::save_png(&img, &path).map_err(|e| e.to_string()));
            match saved {
                Ok(()) => self.info(format!("screenshot saved to {}", path.display())),
                Err(e) => self.error(format!("could not save the screenshot: {e}")),
            }
        }
    }

    /// `skater-<recording>-<t>.<ext>` in the working directory.
    fn output_path(&self, ext: &str) -> PathBuf {
        let stem = self
            .session
            .path
            .as_ref()
            .and_then(|p| p.file_stem())
            .map_or("session".into(), |s| s.to_string_lossy().into_owned());
        PathBuf::from(format!("skater-{stem}-{:.2}s.{ext}", self.timeline.t))
    }

    /// Renders the loop range (else the current straight) to a GIF off the UI thread.
    fn export_gif(&mut self) {
        if self.gif.is_some() {
            return;
        }
        let (a, b) = self.timeline.loop_range.unwrap_or_else(|| {
            self.session
                .replay
                .straights
                .get(self.straight)
                .map_or(self.timeline.range, |s| (s.t0, s.t1))
        });
        let total = (((b - a) * f64::from(GIF_FPS)).floor() as usize + 1).min(2000);
        let replay = self.session.replay.clone();
        let view = self.view;
        let path = self.output_path("gif");
        let done = Arc::new(AtomicUsize::new(0));
        let counter = done.clone();
        let handle = std::thread::spawn(move || {
            let mut offscreen =
                Offscreen::new(GIF_SIZE[0], GIF_SIZE[1]).map_err(|e| e.to_string())?;
            let mut camera = SmoothCamera::default();
            let mut frames = Vec::with_capacity(total);
            for i in 0..total {
                let t = a + i as f64 / f64::from(GIF_FPS);
                let mut scene = Scene::build(&replay, t, &view);
                scene.camera = camera.update(scene.camera, 1.0 / GIF_FPS as f32);
                frames.push(offscreen.render(&scene).map_err(|e| e.to_string())?);
                counter.store(i + 1, Ordering::Relaxed);
            }
            export::save_gif(frames, GIF_FPS, &path).map_err(|e| e.to_string())?;
            Ok(format!("GIF saved to {}", path.display()))
        });
        self.gif = Some(GifJob {
            done,
            total,
            handle,
        });
    }

    fn poll_gif(&mut self) {
        if self.gif.as_ref().is_some_and(|j| j.handle.is_finished())
            && let Some(job) = self.gif.take()
        {
            self.job_ended(job.handle.join(), "GIF export");
        }
    }

    /// Shows how a job on its own thread ended: its message, or why `what` failed.
    fn job_ended(&mut self, outcome: std::thread::Result<Result<String, String>>, what: &str) {
        match outcome {
            Ok(Ok(text)) => self.info(text),
            Ok(Err(e)) => self.error(format!("{what} failed: {e}")),
            Err(_) => self.error(format!("{what} failed")),
        }
    }

    fn menu(&mut self, ui: &mut Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui.button("Open...  (Ctrl+O)").clicked() {
                    ui.close();
                    self.open_dialog();
                }
                ui.menu_button("Open path", |ui| {
                    let edit = ui.text_edit_singleline(&mut self.open_path);
                    let enter = edit.lost_focus() && ui.input(|i| i.key_pressed(Key::Enter));
                    if ui.button("Open").clicked() || enter {
                        let path = PathBuf::from(self.open_path.trim());
                        ui.close();
                        self.open(&path);
                    }
                });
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
                let can_save = self.session.path.is_some();
                if ui
                    .add_enabled(can_save, egui::Button::new("Save bookmarks  (Ctrl+S)"))
                    .clicked()
                {
                    ui.close();
                    self.save();
                }
                if ui.button("Screenshot  (Ctrl+P)").clicked() {
                    ui.close();
                    self.request_screenshot(ui.ctx());
                }
                if ui
                    .add_enabled(self.gif.is_none(), egui::Button::new("Export loop as GIF"))
                    .on_hover_text("the loop range, else the current straight")
                    .clicked()
                {
                    ui.close();
                    self.export_gif();
                }
                #[cfg(feature = "rerun")]
                self.rerun_menu(ui);
            });
            ui.menu_button("View", |ui| {
                let v = &mut self.view;
                ui.checkbox(&mut v.igps, "iGPS points");
                ui.checkbox(&mut v.lpm, "LPM line");
                ui.checkbox(&mut v.model_track, "model trajectory");
                ui.checkbox(&mut v.glyphs, "force and lean glyphs");
                ui.checkbox(&mut v.leg_force, "leg force");
                ui.checkbox(&mut v.ghost, "ghost of the previous run");
                ui.checkbox(&mut v.rink_markings, "rink markings");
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
            });
            if ui.button("Help  (F1)").clicked() {
                self.help = !self.help;
            }
            if let Some(job) = &self.gif {
                let done = job.done.load(Ordering::Relaxed);
                ui.add(
                    egui::ProgressBar::new(done as f32 / job.total.max(1) as f32)
                        .desired_width(160.0)
                        .text(format!("GIF {done}/{}", job.total)),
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

    fn timeline_ui(&mut self, ui: &mut Ui) {
        let tl = &mut self.timeline;
        ui.horizontal(|ui| {
            if ui.button("|<").on_hover_text("start (Home)").clicked() {
                tl.playing = false;
                tl.seek(tl.start());
            }
            if ui
                .button("< frame")
                .on_hover_text("one frame back (Left)")
                .clicked()
            {
                tl.step(-1);
            }
            let play = if tl.playing { "pause" } else { "play" };
            if ui.button(play).on_hover_text("Space").clicked() {
                tl.toggle_play();
            }
            if ui
                .button("frame >")
                .on_hover_text("one frame forward (Right)")
                .clicked()
            {
                tl.step(1);
            }
            if ui.button(">|").on_hover_text("end (End)").clicked() {
                tl.playing = false;
                tl.seek(tl.end());
            }
            let mut speed = tl.speed;
            ui.add(
                egui::Slider::new(&mut speed, timeline::SPEEDS.0..=timeline::SPEEDS.1)
                    .logarithmic(true)
                    .fixed_decimals(1)
                    .suffix("×")
                    .text("speed"),
            );
            tl.set_speed(speed);
            match tl.loop_range {
                Some((a, b)) => {
                    ui.label(format!("loop {a:.2}–{b:.2} s"));
                    if ui.small_button("clear loop").clicked() {
                        tl.loop_range = None;
                    }
                }
                None => {
                    ui.label("no loop ([ and ] set one)");
                }
            }
        });
        ui.label(self.context_line());
        let seek = scrub_bar(ui, &self.session, &self.timeline, self.straight);
        if let Some(t) = seek {
            self.timeline.playing = false;
            self.timeline.seek(t);
        }
    }

    /// Where the cursor is, in the words of a coach: time, lap, straight and stroke.
    fn context_line(&self) -> String {
        let t = self.timeline.t;
        let mut line = format!("t = {t:.2} s");
        let straights = &self.session.replay.straights;
        match straights.iter().position(|s| t >= s.t0 && t <= s.t1) {
            Some(k) => {
                line += &format!("   lap {} of {}, home straight", k + 1, straights.len());
                let strokes: Vec<(f64, crate::model::Side)> = self
                    .session
                    .stroke_starts()
                    .into_iter()
                    .filter(|s| s.0 >= straights[k].t0 - 1e-6 && s.0 <= straights[k].t1)
                    .collect();
                if let Some(i) = strokes.iter().rposition(|s| s.0 <= t + 1e-9) {
                    line += &format!(
                        ", stroke {} of {} ({})",
                        i + 1,
                        strokes.len(),
                        strokes[i].1.name()
                    );
                }
            }
            None if straights.is_empty() => line += "   no straights found (yet)",
            None => line += "   between straights (curve, not measured)",
        }
        if let Some(s) = self.session.replay.sample_at(t)
            && straights.iter().any(|st| t >= st.t0 && t <= st.t1)
        {
            line += &format!("   model speed {}", self.units.speed(s.vx_b.hypot(s.vy_b)));
        }
        line
    }

    fn bookmarks_ui(&mut self, ui: &mut Ui) {
        ui.strong("Bookmarks");
        ui.horizontal(|ui| {
            ui.add(
                egui::TextEdit::singleline(&mut self.new_bookmark)
                    .hint_text("label")
                    .desired_width(140.0),
            );
            if ui.button("Add (B)").clicked() {
                self.bookmark();
            }
        });
        let mut remove = None;
        for (t, label) in self.session.bookmarks() {
            ui.horizontal(|ui| {
                if ui.link(format!("{t:.2} s  {label}")).clicked() {
                    self.timeline.playing = false;
                    self.timeline.seek(t);
                }
                if ui.small_button("x").on_hover_text("remove").clicked() {
                    remove = Some((t, label.clone()));
                }
            });
        }
        if let Some((t, label)) = remove {
            self.session.remove_bookmark(t, &label);
        }
    }

    fn viewport_ui(&mut self, ui: &mut Ui, gpu: Option<&egui_wgpu::RenderState>) {
        let Some(gpu) = gpu else {
            ui.centered_and_justified(|ui| {
                ui.label("3D view off: no GPU device (skater render draws off-screen)");
            });
            return;
        };
        let viewport = self.viewport.get_or_insert_with(|| Viewport::new(gpu));
        let k = self.straight;
        let ghost = self.session.ghost_of(k);
        let mut scene =
            Scene::build_with_ghost(&self.session.replay, self.timeline.t, &self.view, ghost);
        let goal = scene.camera;
        scene.camera = self.camera.update(goal, ui.input(|i| i.stable_dt));
        let easing = (scene.camera.eye - goal.eye).length() > 1e-3;
        let response = viewport.show(ui, gpu, &scene);
        let orbited =
            viewport::orbit_from_input(&response, ui, &mut self.view.camera, &mut self.view.orbit);
        if easing || orbited {
            ui.ctx().request_repaint();
        }
    }

    fn dialogs(&mut self, ctx: &egui::Context) {
        if self.help {
            egui::Window::new("Keyboard shortcuts")
                .collapsible(false)
                .resizable(false)
                .open(&mut self.help)
                .show(ctx, |ui| {
                    egui::Grid::new("shortcuts").num_columns(2).show(ui, |ui| {
                        for (keys, what) in SHORTCUTS {
                            ui.strong(keys);
                            ui.label(what);
                            ui.end_row();
                        }
                    });
                });
        }
        if let Some(pending) = self.pending.clone() {
            let question = match &pending {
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
                            match &pending {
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
    }

    /// Holds a window close while bookmarks are unsaved, and asks.
    fn guard_close(&mut self, ctx: &egui::Context) {
        if ctx.input(|i| i.viewport().close_requested()) && self.session.unsaved {
            ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
            self.pending = Some(Pending::Close);
        }
    }
}

/// An action held back until the user decides about unsaved bookmarks.
#[derive(Clone, Debug, PartialEq)]
enum Pending {
    Open(PathBuf),
    Close,
}

fn new_timeline(session: &Session) -> Timeline {
    let mut timeline = Timeline::new(session.replay.time_range(), 0.01);
    if let Some(first) = session.replay.straights.first() {
        timeline.seek(first.t0);
    }
    timeline
}

/// The scrub bar: straights as bands, stroke ticks, bookmarks, the loop range and the
/// cursor; click or drag to seek.
fn scrub_bar(ui: &mut Ui, session: &Session, timeline: &Timeline, current: usize) -> Option<f64> {
    let size = egui::vec2(ui.available_width(), 34.0);
    let (rect, response) = ui.allocate_exact_size(size, egui::Sense::click_and_drag());
    let (t0, t1) = timeline.range;
    let span = (t1 - t0).max(1e-9);
    let x = |t: f64| rect.left() + ((t - t0) / span) as f32 * rect.width();
    let painter = ui.painter_at(rect);
    let visuals = ui.visuals();
    painter.rect_filled(rect, 3.0, visuals.extreme_bg_color);
    for (k, s) in session.replay.straights.iter().enumerate() {
        let band = egui::Rect::from_x_y_ranges(x(s.t0)..=x(s.t1), rect.y_range());
        let color = if k == current {
            egui::Color32::from_rgb(120, 160, 210)
        } else {
            egui::Color32::from_rgb(70, 100, 140)
        };
        painter.rect_filled(band, 2.0, color);
    }
    for (t, _) in session.stroke_starts() {
        let top = rect.top() + 0.55 * rect.height();
        painter.line_segment(
            [egui::pos2(x(t), top), egui::pos2(x(t), rect.bottom())],
            egui::Stroke::new(1.0, egui::Color32::WHITE),
        );
    }
    if let Some((a, b)) = timeline.loop_range {
        let band = egui::Rect::from_x_y_ranges(x(a)..=x(b), rect.top()..=rect.top() + 6.0);
        painter.rect_filled(band, 1.0, egui::Color32::from_rgb(240, 190, 40));
    }
    for (t, label) in session.bookmarks() {
        let p = egui::pos2(x(t), rect.top() + 2.0);
        painter.add(egui::Shape::convex_polygon(
            vec![p, p + egui::vec2(8.0, 4.0), p + egui::vec2(0.0, 8.0)],
            egui::Color32::from_rgb(230, 60, 60),
            egui::Stroke::NONE,
        ));
        painter.text(
            p + egui::vec2(10.0, 0.0),
            egui::Align2::LEFT_TOP,
            label,
            egui::FontId::proportional(11.0),
            egui::Color32::WHITE,
        );
    }
    let cx = x(timeline.t);
    painter.line_segment(
        [egui::pos2(cx, rect.top()), egui::pos2(cx, rect.bottom())],
        egui::Stroke::new(2.5, egui::Color32::from_rgb(240, 80, 20)),
    );
    let has_data = session.recording().igps.contains_key(&Location::Body);
    let response = response.on_hover_text(if has_data {
        "click or drag to scrub"
    } else {
        "click or drag to scrub (no iGPS body track in this recording)"
    });
    if response.clicked() || response.dragged() {
        response
            .interact_pointer_pos()
            .map(|p| t0 + f64::from((p.x - rect.left()) / rect.width()) * span)
    } else {
        None
    }
}

/// Why the window could not be shown.
#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    #[error(
        "no display available (DISPLAY is not set): `skater view` needs a window; `skater render` draws images off-screen"
    )]
    NoDisplay,
    #[error("the window could not be opened: {0}")]
    Window(String),
}

/// The eframe application: the viewer with eframe's wgpu device.
struct App {
    viewer: Viewer,
}

impl eframe::App for App {
    fn ui(&mut self, ui: &mut Ui, frame: &mut eframe::Frame) {
        self.viewer.ui(ui, frame.wgpu_render_state());
    }
}

/// Whether a window can be opened at all (on X11 systems: `DISPLAY` is set).
pub fn check_display() -> Result<(), ViewError> {
    if cfg!(all(unix, not(target_os = "macos"))) && std::env::var_os("DISPLAY").is_none() {
        return Err(ViewError::NoDisplay);
    }
    Ok(())
}

/// Opens the app window on `viewer` and runs until it is closed.
pub fn run(viewer: Viewer) -> Result<(), ViewError> {
    check_display()?;
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("skater")
            .with_inner_size([1440.0, 880.0])
            .with_drag_and_drop(true),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    eframe::run_native(
        "skater",
        options,
        Box::new(move |_| Ok(Box::new(App { viewer }))),
    )
    .map_err(|e| ViewError::Window(e.to_string()))
}
