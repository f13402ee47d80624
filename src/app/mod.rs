//! The interactive app (`skater view`): a 3D viewport of the replay with egui around it, a
//! timeline to scrub, the model panel whose changes re-run the model within the frame, and
//! plots synchronised with the cursor. [`Viewer`] is the whole UI without a window, so that
//! tests drive it with egui_kittest; [`run`] puts it in an eframe window.
//!
//! Every action is a [`Command`] (menus, shortcuts and help alike); each panel is a struct
//! with a `ui` method; work that takes longer than a frame runs as a job on its own thread.

mod bookmarks;
pub mod command;
pub mod dialogs;
mod exports;
mod file_picker;
mod fit_panel;
mod frame_rate;
mod jobs;
#[cfg(feature = "rerun")]
pub mod live;
mod menu;
mod panel;
mod plots;
mod recent;
mod scrub;
pub mod session;
pub mod side_by_side;
mod stance_panel;
pub mod stroke_curves;
pub mod strokes_window;
pub mod timeline;
pub mod video_pane;
mod viewport;
mod window;

pub use bookmarks::BookmarksPanel;
pub use command::Command;
pub use command::Request;
pub use fit_panel::FitPanel;
pub use panel::{ModelPanel, TABLE_18};
pub use plots::PlotsPanel;
pub use recent::RecentFiles;
pub use scrub::TimelineBar;
pub use session::Session;
pub use timeline::Timeline;
pub use window::{CLEAR_COLOR, ViewError, check_display, run};

use crate::scene::camera::SmoothCamera;
use crate::scene::legend::{LEGEND, Present};
use crate::scene::{Beside, Scene, ViewOptions};
use dialogs::Pending;
use egui::Ui;
use file_picker::FilePicker;
use jobs::Jobs;
use side_by_side::SideBySide;
use std::path::{Path, PathBuf};
use std::sync::{Arc, mpsc};
use strokes_window::StrokesWindow;
use viewport::Viewport;

/// What a file picked in the app's picker is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Picking {
    /// To open as the session.
    Session,
    /// As the second straight's recording (the Compare window).
    SecondStraight,
    /// Where an export goes.
    Export(exports::Export),
}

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

/// The whole UI of the app, with or without a GPU behind the 3D view.
pub struct Viewer {
    session: Session,
    timeline: Timeline,
    panel: ModelPanel,
    fit_panel: FitPanel,
    plots: PlotsPanel,
    pub strokes_window: StrokesWindow,
    /// Two straights side by side (the Compare window).
    pub side_by_side: SideBySide,
    bookmarks: BookmarksPanel,
    timeline_bar: TimelineBar,
    /// The straight the panel and plots are showing.
    straight: usize,
    pub view: ViewOptions,
    pub units: Units,
    message: Option<Message>,
    help: bool,
    recent: RecentFiles,
    /// The app's own file picker (File ▸ Open path, or Open without a desktop dialog).
    picker: FilePicker,
    /// What the picked file is for.
    picking: Picking,
    /// What waits for the user's decision about unsaved bookmarks.
    pending: Option<Pending>,
    /// What the menu, the panels and the windows asked this frame, carried out once they
    /// are drawn.
    requests: Vec<Request>,
    /// Whether an exported GIF has the plots beside its 3D view.
    pub gif_with_plots: bool,
    jobs: Jobs,
    camera: SmoothCamera,
    viewport: Option<Viewport>,
    /// The video pane beside the 3D view.
    pub video_pane: video_pane::VideoPane,
    frame_rate: frame_rate::FrameRate,
    screenshot_tx: mpsc::Sender<Arc<egui::ColorImage>>,
    screenshot_rx: mpsc::Receiver<Arc<egui::ColorImage>>,
    /// Where the screenshots asked for go: the next one to request (after the save dialog
    /// has closed, so that it is not in the picture) and the one on its way.
    screenshot_to: exports::ScreenshotTo,
    #[cfg(feature = "rerun")]
    live: Option<live::LiveFeed>,
}

impl Viewer {
    pub fn new(session: Session, recent: RecentFiles) -> Self {
        let timeline = new_timeline(&session);
        let (screenshot_tx, screenshot_rx) = mpsc::channel();
        let mut viewer = Self {
            panel: ModelPanel::recorded(&session, 0),
            session,
            timeline,
            fit_panel: FitPanel,
            plots: PlotsPanel::default(),
            strokes_window: StrokesWindow::default(),
            side_by_side: SideBySide::default(),
            bookmarks: BookmarksPanel::default(),
            timeline_bar: TimelineBar::default(),
            straight: 0,
            view: ViewOptions::default(),
            units: Units::default(),
            message: None,
            help: false,
            recent,
            picker: FilePicker::default(),
            picking: Picking::Session,
            pending: None,
            requests: Vec::new(),
            gif_with_plots: true,
            jobs: Jobs::default(),
            camera: SmoothCamera::default(),
            viewport: None,
            video_pane: Default::default(),
            frame_rate: Default::default(),
            screenshot_tx,
            screenshot_rx,
            screenshot_to: Default::default(),
            #[cfg(feature = "rerun")]
            live: None,
        };
        viewer.announce_warnings();
        viewer
    }

    pub fn session(&self) -> &Session {
        &self.session
    }

    pub fn timeline(&self) -> &Timeline {
        &self.timeline
    }

    pub fn timeline_mut(&mut self) -> &mut Timeline {
        &mut self.timeline
    }

    /// The span of the session the timeline bar shows [s].
    pub fn visible_time(&self) -> (f64, f64) {
        self.timeline_bar.visible(&self.timeline)
    }

    pub fn message(&self) -> Option<&Message> {
        self.message.as_ref()
    }

    /// Opens `path`; on failure the current session stays and the error is shown.
    pub fn open(&mut self, path: &Path) {
        if self.session.has_unsaved() && self.pending.is_none() {
            self.pending = Some(Pending::Open(path.to_owned()));
            return;
        }
        self.pending = None;
        match Session::open(path) {
            Ok(session) => {
                self.timeline = new_timeline(&session);
                self.timeline_bar = TimelineBar::default();
                self.panel = ModelPanel::recorded(&session, 0);
                self.session = session;
                self.side_by_side.forget_session();
                self.straight = 0;
                // A new recording starts with the default camera, not the last file's orbit.
                self.view.camera = ViewOptions::default().camera;
                self.view.orbit = ViewOptions::default().orbit;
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

    pub(super) fn error(&mut self, text: String) {
        self.message = Some(Message { error: true, text });
    }

    pub(super) fn info(&mut self, text: String) {
        self.message = Some(Message { error: false, text });
    }

    /// One frame of the UI; `gpu` draws the 3D view where there is one.
    pub fn ui(&mut self, ui: &mut Ui, gpu: Option<&egui_wgpu::RenderState>) {
        let ctx = ui.ctx().clone();
        self.guard_close(&ctx);
        self.shortcuts(&ctx);
        self.dropped_files(&ctx);
        self.screenshots(&ctx);
        self.poll_jobs();
        #[cfg(feature = "rerun")]
        self.poll_live(&ctx);
        self.timeline.advance_to(ctx.input(|i| i.time));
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
            .show(ui, |ui| {
                self.timeline_bar.ui(
                    ui,
                    &mut self.timeline,
                    &self.session,
                    self.straight,
                    self.units,
                )
            });
        egui::Panel::left("model")
            .default_size(300.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    self.panel
                        .ui(ui, &mut self.session, self.straight, self.units);
                    ui.separator();
                    let running = self.jobs.fit.as_ref().map(|j| &*j.progress);
                    self.requests.extend(self.fit_panel.ui(
                        ui,
                        &self.session,
                        self.straight,
                        running,
                    ));
                    ui.separator();
                    self.requests
                        .extend(self.bookmarks.ui(ui, &mut self.session, self.timeline.t));
                });
            });
        // The model panel's changes re-ran A's straight; B's, where it is of this recording,
        // follows before its curves are drawn.
        self.side_by_side.refresh(&mut self.session);
        egui::Panel::right("plots")
            .default_size(420.0)
            .show(ui, |ui| {
                let k = self.straight;
                let second = match self.side_by_side.active() {
                    true => match self.side_by_side.prepared(&self.session, k) {
                        Some(Ok(p)) => p.series.as_slice(),
                        _ => &[],
                    },
                    false => &[],
                };
                self.requests.extend((self.plots).ui(
                    ui,
                    &mut self.session,
                    k,
                    self.timeline.t,
                    self.units,
                    second,
                ));
            });
        let b_has_video =
            self.side_by_side.active() && !self.side_by_side.b_videos(&self.session).is_empty();
        if self.video_pane.shows(&self.session, b_has_video) {
            let t = self.timeline.t;
            let b_t = (self.side_by_side).b_time(&self.session, self.straight, t);
            let b = (self.side_by_side.active()).then(|| video_pane::BClip {
                t: b_t,
                videos: self.side_by_side.other_videos(),
            });
            let request = egui::Panel::left("video")
                .resizable(true)
                .default_size(380.0)
                .show(ui, |ui| self.video_pane.ui(ui, &mut self.session, t, b))
                .inner;
            self.requests.extend(request);
        }
        let view = egui::CentralPanel::default()
            .frame(egui::Frame::NONE)
            .show(ui, |ui| self.viewport_ui(ui, gpu))
            .response
            .rect;
        let t = self.timeline.t;
        self.requests
            .extend((self.strokes_window).ui(&ctx, view, &self.session, self.straight, t));
        self.requests
            .extend((self.side_by_side).ui(&ctx, view, &self.session, self.straight));
        let requests = std::mem::take(&mut self.requests);
        if !requests.is_empty() {
            // What they change shows in the next frame.
            ctx.request_repaint();
        }
        for request in requests {
            self.handle(request);
        }
        self.dialogs(&ctx, view);
        if self.timeline.playing || self.jobs.busy() {
            ctx.request_repaint();
        }
    }

    /// Puts the fitted constants of the current straight into the model panel and re-runs it.
    pub(super) fn apply_fit(&mut self) {
        let k = self.straight;
        let Some(straight) = self.session.replay.straights.get(k) else {
            return;
        };
        let fitted = self.session.fitted_constants(straight.t0, straight.t1);
        self.panel.apply_fitted(&fitted);
        self.session.set_overrides(k, self.panel.overrides());
    }

    /// Whether a fit is running.
    pub fn fitting(&self) -> bool {
        self.jobs.fit.is_some()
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

    pub(super) fn jump(&mut self, t: Option<f64>) {
        if let Some(t) = t {
            self.timeline.pause();
            self.timeline.seek(t);
        }
    }

    pub(super) fn bookmark(&mut self) {
        let label = self.bookmarks.next_label(&self.session);
        self.session.add_bookmark(self.timeline.t, label);
    }

    pub(super) fn save(&mut self) {
        match self.session.save() {
            Ok(path) => self.info(format!("saved bookmarks into {}", path.display())),
            Err(e) => self.error(format!("could not save: {e}")),
        }
    }

    /// Open: the desktop's file dialog where there is one, else the app's own picker.
    pub(super) fn open_dialog(&mut self) {
        self.picking = Picking::Session;
        let folder = self.folder();
        if !file_picker::desktop_dialog_available() {
            self.picker.show_in(&folder);
            return;
        }
        let asked = std::time::Instant::now();
        let dialog = rfd::FileDialog::new()
            .add_filter("MCAP recording", &["mcap"])
            .set_directory(&folder);
        match dialog.pick_file() {
            Some(path) => self.open(&path),
            // Nobody answers a dialog this fast: the portal is not there after all.
            None if asked.elapsed() < std::time::Duration::from_millis(300) => {
                self.picker.show_in(&folder);
            }
            None => self.info("no file chosen".into()),
        }
    }

    /// File ▸ Open path: the app's picker with its path field focused.
    pub(super) fn open_path(&mut self) {
        self.picking = Picking::Session;
        let folder = self.folder();
        self.picker.show_in(&folder);
    }

    /// Where dialogs start: the open recording's folder, else the working directory.
    pub(super) fn folder(&self) -> PathBuf {
        (self.session.path.as_ref())
            .and_then(|p| p.parent())
            .filter(|d| d.is_dir())
            .map(Path::to_owned)
            .or_else(|| std::env::current_dir().ok())
            .unwrap_or_else(|| PathBuf::from("."))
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
        // The legend is drawn by egui over the view, as toggles.
        let view = ViewOptions {
            legend: false,
            ..self.view
        };
        let t = self.timeline.t;
        let second = (self.side_by_side).second_skater(&self.session, k, t);
        let beside = Beside {
            ghost,
            second: second.as_ref(),
        };
        let mut scene = Scene::build_beside(&self.session.replay, t, &view, beside);
        let present = Present::of(&self.session.replay, ghost.is_some(), second.is_some());
        let goal = scene.camera;
        scene.camera = self.camera.update(goal, ui.input(|i| i.stable_dt));
        let easing = (scene.camera.eye - goal.eye).length() > 1e-3;
        let response = viewport.show(ui, gpu, &scene);
        legend_overlay(ui, response.rect, &mut self.view, &present);
        self.frame_rate.record(ui.input(|i| i.time));
        if let Some(rate) = self.frame_rate.summary() {
            let corner = response.rect.right_top() + egui::vec2(-8.0, 6.0);
            ui.painter().text(
                corner,
                egui::Align2::RIGHT_TOP,
                rate.text(),
                egui::FontId::monospace(12.0),
                egui::Color32::from_gray(90),
            );
        }
        let orbited = viewport::orbit_from_input(
            &response,
            ui,
            (&mut self.view.camera, &mut self.view.orbit),
            (scene.camera.eye, scene.focus),
        );
        // The camera in use, and how to change it.
        ui.painter().text(
            response.rect.right_bottom() + egui::vec2(-8.0, -6.0),
            egui::Align2::RIGHT_BOTTOM,
            format!(
                "camera: {} · drag to orbit · the View menu has the others",
                self.view.camera.name()
            ),
            egui::FontId::proportional(13.0),
            egui::Color32::from_gray(30),
        );
        if easing || orbited {
            ui.ctx().request_repaint();
        }
    }
}

/// The smallest 3D view [points] whose legend opens unfolded.
const LEGEND_OPEN_WIDTH: f32 = 700.0;
const LEGEND_OPEN_HEIGHT: f32 = 600.0;

/// The legend in the 3D view's bottom left corner: each item's colour and short name
/// (hover for the meaning in full), ticked where shown (the same list as the View menu).
fn legend_overlay(ui: &mut Ui, rect: egui::Rect, view: &mut ViewOptions, present: &Present) {
    egui::Area::new(ui.scope_id().with("legend"))
        .pivot(egui::Align2::LEFT_BOTTOM)
        .fixed_pos(rect.left_bottom() + egui::vec2(8.0, -8.0))
        .order(egui::Order::Foreground)
        .show(ui.ctx(), |ui| {
            egui::Frame::popup(ui.style()).show(ui, |ui| {
                // Folded into its header where the view is small, so that it covers little.
                egui::CollapsingHeader::new("legend")
                    .default_open(
                        rect.width() >= LEGEND_OPEN_WIDTH && rect.height() >= LEGEND_OPEN_HEIGHT,
                    )
                    .show(ui, |ui| legend_toggles(ui, view, true, present));
            });
        });
}

/// A tick box per legend item that the view has (`present`), in its colour: its short name
/// (the meaning in full on hover) or its full name.
pub(crate) fn legend_toggles(ui: &mut Ui, view: &mut ViewOptions, short: bool, present: &Present) {
    for item in LEGEND.iter().filter(|item| (item.present)(present)) {
        let [r, g, b, _] = item.color.map(|c| (c * 255.0) as u8);
        let name = if short { item.short } else { item.name };
        let text = egui::RichText::new(name).color(egui::Color32::from_rgb(r, g, b));
        ui.checkbox((item.toggle)(view), text)
            .on_hover_text(item.name);
    }
}

fn new_timeline(session: &Session) -> Timeline {
    let spans = session.replay.straights.iter().map(|s| (s.t0, s.t1));
    let mut timeline = Timeline::new(session.replay.time_range(), 0.01).with_spans(spans);
    if let Some(first) = session.replay.straights.first() {
        timeline.seek(first.t0);
    }
    timeline
}
