//! The video pane beside the 3D view: the frame of the chosen camera shown at the cursor,
//! frame steps by the clip's own frames (`,` and `.`), and the clip's offset, dragged and
//! saved into the recording.

use super::command::Request;
use super::session::Session;
use crate::recording::video::Video;
use crate::video::{DecodeWorker, frame_period, frame_shown_at, shown_until, step_frame};

/// The decoded pictures the pane keeps around the cursor (about 15 frames of 1080p: the app
/// with a 1-minute 1080p clip played and scrubbed held 523 MB resident with 256 MB here).
const CACHE_BYTES: usize = 128 << 20;

/// How long the pane waits for the decoding thread's frame before it draws the one it has
/// (and asks to be drawn again): long enough for a seek into a group of pictures, so that a
/// frame step shows its own frame; played forward, the frame is decoded ahead and waits.
const WAIT_FOR_FRAME: std::time::Duration = std::time::Duration::from_secs(1);

/// What the pane shows and keeps.
#[derive(Default)]
pub struct VideoPane {
    /// Hidden by View ▸ Video.
    pub hidden: bool,
    /// The camera shown (the recording's first where unset or gone).
    camera: Option<String>,
    /// A's clip on screen.
    a: ClipView,
    /// B's clip on screen, where Compare shows B and B's recording has video.
    b: ClipView,
}

/// One clip's decoder and the frame on screen.
#[derive(Default)]
struct ClipView {
    /// The decoding thread, for the clip it was made for.
    decoder: Option<(ClipKey, DecodeWorker)>,
    /// The frame on screen, and how many times smaller than the clip it was uploaded.
    texture: Option<(ClipKey, usize, u32, egui::TextureHandle)>,
    /// What went wrong with the last frame, said in the pane.
    error: Option<String>,
    /// The clip's frame period, worked out once per clip (a median over all its frames,
    /// too slow for every frame of a long clip).
    period: Option<(ClipKey, f64)>,
}

/// B of the Compare window, for the pane: its time synced to A's cursor, and its clips where
/// B is of another recording (`None`: this recording's).
pub struct BClip<'a> {
    pub t: Option<f64>,
    pub videos: Option<&'a [Video]>,
}

/// A clip told apart from another recording's: its camera, frame count and first frame's
/// position in the clip (the offset can change without the frames changing).
#[derive(Clone, Debug, PartialEq)]
struct ClipKey {
    camera: String,
    frames: usize,
    first_bytes: usize,
}

impl ClipKey {
    fn of(video: &Video) -> Self {
        Self {
            camera: video.camera.clone(),
            frames: video.frames.len(),
            first_bytes: video.frames.first().map_or(0, |f| f.data.len()),
        }
    }
}

impl VideoPane {
    /// Whether the pane has something to show: A's clips, or B's (`b_has_video`, where
    /// Compare shows B).
    pub fn shows(&self, session: &Session, b_has_video: bool) -> bool {
        !self.hidden && (!session.recording().videos.is_empty() || b_has_video)
    }

    /// The index of the clip shown among the recording's videos.
    fn chosen(&self, session: &Session) -> Option<usize> {
        let videos = &session.recording().videos;
        (self.camera.as_ref())
            .and_then(|c| videos.iter().position(|v| &v.camera == c))
            .or((!videos.is_empty()).then_some(0))
    }

    /// The clip the pane shows, where it is shown (what a GIF puts beside the 3D view).
    pub fn shown_clip<'a>(&self, session: &'a Session) -> Option<&'a Video> {
        let k = self.chosen(session).filter(|_| !self.hidden)?;
        session.recording().videos.get(k)
    }

    /// The start of the frame `by` frames from the one at `t` of the clip shown.
    pub fn step(&self, session: &Session, t: f64, by: i64) -> Option<f64> {
        let k = self.chosen(session)?;
        step_frame(&session.recording().videos[k], t, by).map(|(_, t)| t)
    }

    /// The pane: A's camera choice, its offset and its frame at `t` (scaled to fit, with its
    /// number and time), and under it B's frame at B's synced time where Compare shows B.
    /// With video in B's recording only, B's frame alone.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        session: &mut Session,
        t: f64,
        b: Option<BClip<'_>>,
    ) -> Option<Request> {
        let a = self.chosen(session);
        let request = a.and_then(|k| self.a_header(ui, session, k, t));
        let a_video = a.map(|k| &session.recording().videos[k]);
        let b_clip = b.and_then(|b| {
            let videos = b.videos.unwrap_or(&session.recording().videos);
            let same = a_video.and_then(|a| videos.iter().find(|v| v.camera == a.camera));
            Some((same.or(videos.first())?, b.t))
        });
        // With both, each clip takes half the pane's height.
        let height = match (a_video, b_clip) {
            (Some(_), Some(_)) => ui.available_height() / 2.0 - 24.0,
            _ => ui.available_height() - 24.0,
        };
        if let Some(video) = a_video {
            if let Some(f) = frame_shown_at(video, t) {
                self.a.show(ui, video, f, height);
            }
            self.a.say_error(ui);
        }
        if let Some((b_video, t_b)) = b_clip {
            if a_video.is_some() {
                ui.separator();
            }
            self.b_part(ui, b_video, t_b, height);
        }
        request
    }

    /// A's camera choice, offset, frame steps and frame number.
    fn a_header(
        &mut self,
        ui: &mut egui::Ui,
        session: &mut Session,
        k: usize,
        t: f64,
    ) -> Option<Request> {
        let cameras: Vec<String> = (session.recording().videos.iter())
            .map(|v| v.camera.clone())
            .collect();
        ui.horizontal(|ui| {
            egui::ComboBox::from_label("Camera")
                .selected_text(&cameras[k])
                .show_ui(ui, |ui| {
                    for c in &cameras {
                        if ui.selectable_label(*c == cameras[k], c).clicked() {
                            self.camera = Some(c.clone());
                        }
                    }
                });
        });
        let k = self.chosen(session)?;
        let mut request = self.offset_row(ui, session, k);
        let video = &session.recording().videos[k];
        let frame = frame_shown_at(video, t);
        let period = self.a.period(video);
        ui.horizontal(|ui| {
            for (text, by, hover) in [
                ("‹", -1, "one video frame back (,)"),
                ("›", 1, "one video frame forward (.)"),
            ] {
                if ui.small_button(text).on_hover_text(hover).clicked() {
                    request = step_frame(video, t, by).map(|(_, t)| Request::Seek(t));
                }
            }
            ui.label(match frame {
                Some(f) => format!(
                    "frame {} of {} · {:.3} s into the clip · {:.1} fps",
                    f + 1,
                    video.frames.len(),
                    video.frames[f].t - video.offset,
                    1.0 / period
                ),
                None => format!(
                    "no frame at {t:.2} s: the clip runs from {:.2} to {:.2} s",
                    video.frames[0].t,
                    shown_until(video, period).unwrap_or(video.frames[0].t)
                ),
            });
        });
        request
    }

    /// B's frame at its synced time `t_b`, with its camera and number.
    fn b_part(&mut self, ui: &mut egui::Ui, video: &Video, t_b: Option<f64>, height: f32) {
        let f = t_b.and_then(|t_b| frame_shown_at(video, t_b));
        ui.label(match (f, t_b) {
            (Some(f), Some(t_b)) => format!(
                "B · camera {} · frame {} at {t_b:.3} s",
                video.camera,
                f + 1
            ),
            (None, Some(t_b)) => format!("B · camera {}: no frame at {t_b:.2} s", video.camera),
            (_, None) => format!("B · camera {}: no synced moment", video.camera),
        });
        if let Some(f) = f {
            self.b.show(ui, video, f, height);
        }
        self.b.say_error(ui);
    }

    /// The offset: dragged by frames, typed in seconds; saved into the recording on request.
    fn offset_row(
        &mut self,
        ui: &mut egui::Ui,
        session: &mut Session,
        k: usize,
    ) -> Option<Request> {
        let video = &session.recording().videos[k];
        let (mut offset, period, sync) = (video.offset, self.a.period(video), video.sync.clone());
        let mut request = None;
        ui.horizontal(|ui| {
            let label = ui.label("Offset");
            let drag = ui
                .add(
                    egui::DragValue::new(&mut offset)
                        .speed(period / 4.0)
                        .suffix(" s")
                        .max_decimals(3),
                )
                .labelled_by(label.id)
                .on_hover_text(format!(
                    "the session time of the clip's first frame; drag to shift the clip (set: {sync})"
                ));
            if drag.changed() && offset.is_finite() {
                let video = &mut session.replay.recording.videos[k];
                video.set_offset(offset);
                video.sync = "manual".into();
                session.unsaved = true;
            }
            let can_save = session.path.is_some() && session.unsaved;
            if ui
                .add_enabled(can_save, egui::Button::new("Save"))
                .on_hover_text("write the recording with this offset (and the bookmarks)")
                .clicked()
            {
                request = Some(Request::Save);
            }
        });
        request
    }
}

impl ClipView {
    /// Asks the clip's decoding thread for frame `f` where it is not the one on screen, and
    /// draws it to fit the pane.
    fn show(&mut self, ui: &mut egui::Ui, video: &Video, f: usize, height: f32) {
        let key = ClipKey::of(video);
        let room = egui::vec2(ui.available_width(), height.max(16.0));
        // Shrunk to about the pane's pixels before the upload: a 1080p frame is 8 MB to
        // convert and send each frame, the pane shows a fifth of it each way.
        let pixels = room * ui.pixels_per_point();
        let (w, h) = (
            f32::from(video.width.max(1)),
            f32::from(video.height.max(1)),
        );
        let factor = ((w / pixels.x).min(h / pixels.y).floor() as u32).clamp(1, 8);
        let on_screen = matches!(&self.texture,
            Some((k, i, shrink, _)) if *k == key && *i == f && *shrink == factor);
        if !on_screen {
            if !matches!(&self.decoder, Some((k, _)) if *k == key) {
                self.decoder = DecodeWorker::new(video, CACHE_BYTES)
                    .map(|d| (key.clone(), d))
                    .map_err(|e| self.error = Some(e.to_string()))
                    .ok();
            }
            let Some((_, decoder)) = &mut self.decoder else {
                return;
            };
            match decoder.picture(f, WAIT_FOR_FRAME) {
                // Not decoded yet: the frame on screen stays until it is.
                None => ui.ctx().request_repaint(),
                Some(Ok(picture)) => {
                    let small = picture.shrunk(factor);
                    let size = [small.width as usize, small.height as usize];
                    let image = egui::ColorImage::from_rgba_unmultiplied(size, &small.rgba);
                    let options = egui::TextureOptions::LINEAR;
                    let texture = match self.texture.take() {
                        // The same texture, written again: no allocation per frame.
                        Some((_, _, _, mut texture)) => {
                            texture.set(image, options);
                            texture
                        }
                        None => ui.ctx().load_texture("video frame", image, options),
                    };
                    self.texture = Some((key.clone(), f, factor, texture));
                    self.error = None;
                }
                Some(Err(e)) => self.error = Some(format!("camera {}: {e}", video.camera)),
            }
        }
        if let Some((_, _, _, texture)) = &self.texture {
            let size = texture.size_vec2();
            let scale = (room.x / size.x).min(room.y / size.y).max(0.01);
            ui.image((texture.id(), size * scale));
        }
    }

    /// The clip's frame period [s], from the cache where it is this clip's.
    fn period(&mut self, video: &Video) -> f64 {
        let key = ClipKey::of(video);
        match &self.period {
            Some((k, period)) if *k == key => *period,
            _ => {
                let period = frame_period(video);
                self.period = Some((key, period));
                period
            }
        }
    }

    fn say_error(&self, ui: &mut egui::Ui) {
        if let Some(e) = &self.error {
            ui.colored_label(ui.visuals().error_fg_color, e);
        }
    }
}
