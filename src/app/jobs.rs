//! Work on threads of its own, so that no frame waits: the GIF export and Send to Rerun, each
//! with its progress and the line that says how it ended.

use super::Viewer;
use super::session::Session;
use super::timeline::Timeline;
use crate::render::{Offscreen, export};
use crate::scene::Scene;
use crate::scene::camera::SmoothCamera;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::thread::JoinHandle;

/// Frames per second of an exported GIF.
const GIF_FPS: u32 = 25;
/// Size of an exported GIF's 3D view [px].
const GIF_SIZE: [u32; 2] = [640, 360];
/// Width of the plots beside it, where the GIF has them [px].
const GIF_PLOTS_WIDTH: u32 = 400;

/// How far a job has come: steps done out of a total.
#[derive(Debug, Default)]
pub struct Progress {
    done: AtomicUsize,
    total: AtomicUsize,
}

impl Progress {
    pub fn set_total(&self, total: usize) {
        self.total.store(total, Ordering::Relaxed);
    }

    pub fn set_done(&self, done: usize) {
        self.done.store(done, Ordering::Relaxed);
    }

    /// Steps done and the total.
    pub fn get(&self) -> (usize, usize) {
        (
            self.done.load(Ordering::Relaxed),
            self.total.load(Ordering::Relaxed),
        )
    }

    /// The share done, in [0, 1].
    pub fn fraction(&self) -> f32 {
        let (done, total) = self.get();
        done as f32 / total.max(1) as f32
    }
}

/// A job on its own thread, ending in a `T` or the reason it failed.
pub struct Job<T> {
    /// What it does, for the line that reports its end.
    pub what: &'static str,
    pub progress: Arc<Progress>,
    handle: JoinHandle<Result<T, String>>,
}

impl<T: Send + 'static> Job<T> {
    /// Starts `work` on a thread; it reports its progress to the [`Progress`] it is given.
    pub fn spawn(
        what: &'static str,
        work: impl FnOnce(&Progress) -> Result<T, String> + Send + 'static,
    ) -> Self {
        let progress = Arc::new(Progress::default());
        let shared = progress.clone();
        Self {
            what,
            progress,
            handle: std::thread::spawn(move || work(&shared)),
        }
    }

    pub fn is_finished(&self) -> bool {
        self.handle.is_finished()
    }

    /// The outcome (waits if the job is still running; a job that panicked failed).
    pub fn join(self) -> Result<T, String> {
        self.handle
            .join()
            .unwrap_or_else(|_| Err("it stopped unexpectedly".into()))
    }
}

/// Takes `slot`'s job out when it has finished.
pub fn finished<T: Send + 'static>(slot: &mut Option<Job<T>>) -> Option<Job<T>> {
    if slot.as_ref().is_some_and(Job::is_finished) {
        slot.take()
    } else {
        None
    }
}

/// The app's jobs, at most one of each kind at a time.
#[derive(Default)]
pub struct Jobs {
    pub gif: Option<Job<String>>,
    pub report: Option<Job<String>>,
    /// The optimum technique for the straight's athlete, and what it gains, in words.
    pub optimum: Option<Job<(crate::replay::Replay, String)>>,
    pub fit: Option<Job<crate::fit::session::RecordingFit>>,
    #[cfg(feature = "rerun")]
    pub rerun: Option<Job<String>>,
}

impl Jobs {
    /// Whether any job is running (frames keep coming to show its progress).
    pub fn busy(&self) -> bool {
        let busy = self.gif.is_some()
            || self.fit.is_some()
            || self.report.is_some()
            || self.optimum.is_some();
        #[cfg(feature = "rerun")]
        let busy = busy || self.rerun.is_some();
        busy
    }
}

/// The plots a GIF shows beside its 3D view: the app's own (speed, force, lean, power of
/// the straight with the cursor), drawn off screen frame by frame.
struct GifPlots {
    offscreen: Offscreen,
    panel: super::plots::PlotsPanel,
    straight: usize,
    units: super::Units,
}

impl GifPlots {
    fn new(straight: usize, units: super::Units) -> Result<Self, crate::render::RenderError> {
        Ok(Self {
            offscreen: Offscreen::new(GIF_PLOTS_WIDTH, GIF_SIZE[1])?,
            panel: super::plots::PlotsPanel::default(),
            straight,
            units,
        })
    }

    /// `view` with the plots of `session` at `t` to its right.
    fn beside(
        &mut self,
        session: &mut Session,
        view: image::RgbaImage,
        t: f64,
    ) -> Result<image::RgbaImage, crate::render::RenderError> {
        let (panel, straight, units) = (&mut self.panel, self.straight, self.units);
        let picture = self.offscreen.render_ui(|ui| {
            egui::CentralPanel::default().show(ui, |ui| {
                panel.ui(ui, session, straight, t, units, &[]);
            });
        })?;
        let mut out = image::RgbaImage::new(view.width() + picture.width(), view.height());
        image::imageops::replace(&mut out, &view, 0, 0);
        image::imageops::replace(&mut out, &picture, i64::from(view.width()), 0);
        Ok(out)
    }
}

impl Viewer {
    /// Reports the jobs that have ended.
    pub(super) fn poll_jobs(&mut self) {
        if let Some(job) = finished(&mut self.jobs.gif) {
            self.report_job(job);
        }
        if let Some(job) = finished(&mut self.jobs.report) {
            self.report_job(job);
        }
        if let Some(job) = finished(&mut self.jobs.optimum) {
            match job.join() {
                Ok((replay, words)) => {
                    self.side_by_side.show_replay("the optimum", replay);
                    self.info(words);
                }
                Err(e) => self.error(format!("the optimiser found nothing: {e}")),
            }
        }
        #[cfg(feature = "rerun")]
        if let Some(job) = finished(&mut self.jobs.rerun) {
            self.report_job(job);
        }
        if let Some(job) = finished(&mut self.jobs.fit) {
            match job.join() {
                Ok(fitted) => {
                    let runs = fitted.runs();
                    self.session.set_fit(fitted.report, runs);
                    self.apply_fit();
                    self.info("fit done: the fitted constants are in the model (Fitted)".into());
                }
                Err(e) => self.error(format!("the fit failed: {e}")),
            }
        }
    }

    /// Shows how a job ended: its message, or why it failed.
    fn report_job(&mut self, job: Job<String>) {
        let what = job.what;
        match job.join() {
            Ok(text) => self.info(text),
            Err(e) => self.error(format!("{what} failed: {e}")),
        }
    }

    /// Renders the loop range (else the current straight) to a GIF at `path` off the UI
    /// thread.
    pub(super) fn export_gif(&mut self, path: PathBuf) {
        if self.jobs.gif.is_some() {
            return;
        }
        let (a, b) = self.timeline.loop_range.unwrap_or_else(|| {
            self.session
                .replay
                .straights
                .get(self.straight)
                .map_or(self.timeline.range, |s| (s.t0, s.t1))
        });
        // A frame at each end: 0.8 s is 21 frames, though (t0 + 2.8) - (t0 + 2.0) is a hair
        // under 0.8.
        let total = (((b - a) * f64::from(GIF_FPS) + 1e-6).floor() as usize + 1).min(2000);
        let replay = self.session.replay.clone();
        let view = self.view;
        // The clip of the video pane, where it shows one, beside the 3D view (the replay's
        // own copy of it).
        let camera = (self.video_pane.shown_clip(&self.session)).map(|v| v.camera.clone());
        let plots = self.gif_with_plots.then_some((self.straight, self.units));
        self.jobs.gif = Some(Job::spawn("GIF export", move |progress| {
            progress.set_total(total);
            let mut offscreen =
                Offscreen::new(GIF_SIZE[0], GIF_SIZE[1]).map_err(|e| e.to_string())?;
            // The replay as a session of its own, which the plots read as the app's do.
            let mut session = Session::of_replay(replay, None);
            let mut plots = match plots {
                Some((k, units)) => Some(GifPlots::new(k, units).map_err(|e| e.to_string())?),
                None => None,
            };
            let clip = (camera.as_ref()).and_then(|c| {
                let videos = &session.replay.recording.videos;
                videos.iter().position(|v| &v.camera == c)
            });
            let mut decoder = match clip {
                Some(_) => {
                    Some(crate::video::ClipDecoder::new(64 << 20).map_err(|e| e.to_string())?)
                }
                None => None,
            };
            let mut camera = SmoothCamera::default();
            let mut frames = Vec::with_capacity(total);
            for i in 0..total {
                let t = a + i as f64 / f64::from(GIF_FPS);
                let mut scene = Scene::build(&session.replay, t, &view);
                scene.camera = camera.update(scene.camera, 1.0 / GIF_FPS as f32);
                let mut frame = offscreen.render(&scene).map_err(|e| e.to_string())?;
                if let Some(plots) = &mut plots {
                    frame = (plots.beside(&mut session, frame, t)).map_err(|e| e.to_string())?;
                }
                if let (Some(k), Some(decoder)) = (clip, &mut decoder) {
                    let video = &session.replay.recording.videos[k];
                    frame = crate::render::video::beside_view(video, decoder, t, &frame)
                        .map_err(|e| format!("camera {}: {e}", video.camera))?;
                }
                frames.push(frame);
                progress.set_done(i + 1);
            }
            export::save_gif(frames, GIF_FPS, &path).map_err(|e| e.to_string())?;
            Ok(format!("GIF saved to {}", path.display()))
        }));
    }

    /// Writes the HTML report of the current straight (`skater report --straight`) to
    /// `path`, off the UI thread.
    pub(super) fn export_report(&mut self, path: PathBuf) {
        if self.jobs.report.is_some() || self.session.replay.straights.is_empty() {
            return;
        }
        let replay = self.session.replay.clone();
        // A fit made here (saved or not) is the one the page shows.
        let fit = self
            .session
            .fit
            .clone()
            .map(|f| (f, "the fit made in the app"));
        let k = self.straight.min(replay.straights.len() - 1);
        let source = (self.session.path.clone()).unwrap_or_else(|| PathBuf::from("session"));
        // The camera the video pane shows.
        let camera = (self.video_pane.shown_clip(&self.session)).map(|v| v.camera.clone());
        self.jobs.report = Some(Job::spawn("the report", move |_| {
            let mut pictures =
                crate::render::video::ReportPictures::new(&replay, [600, 375], camera.as_deref())
                    .map_err(|e| e.to_string())?;
            let mut picture = |t: f64| pictures.png_at(t);
            let page = crate::report::html(&replay, &source, Some(k), fit, &mut picture);
            crate::files::write_atomic(&path, |w| w.write_all(page.as_bytes()))
                .map_err(|e| e.to_string())?;
            Ok(format!("report saved to {}", path.display()))
        }));
    }

    /// Finds the fastest steady straight for this straight's athlete at its mean leg power
    /// (`skater optimize --from`), off the UI thread; the result runs as B beside the
    /// straight (Compare two straights: the 3D view, the plots, the differences).
    pub(super) fn optimise_straight(&mut self) {
        if self.jobs.optimum.is_some() || self.session.replay.straights.is_empty() {
            return;
        }
        let replay = self.session.replay.clone();
        let k = self.straight.min(replay.straights.len() - 1);
        self.jobs.optimum = Some(Job::spawn("the optimiser", move |_| {
            use crate::optimize::{Athlete, Objective, OptimizeOptions, feedback, optimize};
            let s = &replay.straights[k];
            let mut athlete = Athlete {
                format: crate::optimize::ATHLETE_FORMAT.into(),
                leg_max: replay.recording.meta.leg(),
                stroke_time: None,
                // Mass, constants and mean power: the straight's (below).
                mass: 0.0,
                alpha: 0.0,
                k1: 0.0,
                mu: 0.0,
                power_mean: 0.0,
                power_peak: 0.0,
            };
            let measured =
                feedback::athlete_at(&replay, k, &mut athlete).map_err(|e| e.to_string())?;
            // The straight's own peak leaves the technique no room: a sprinter's.
            athlete.power_peak = (3.0 * measured.mean_power).max(1200.0);
            let options = OptimizeOptions {
                starts: 4,
                ..OptimizeOptions::default()
            };
            let optimum = optimize(&athlete, Objective::MaxSpeed, &options, &|| {})
                .ok_or("no steady straight within the athlete's limits")?;
            let e = optimum.evaluation;
            let words = format!(
                "the optimum at this straight's {:.0} W: {:.2} m/s ({:+.2} m/s against its {:.2}), strokes of {:.2} s, push-off angle {:.1}°; shown as B in Compare two straights",
                measured.mean_power,
                e.mean_speed,
                e.mean_speed - measured.mean_speed,
                measured.mean_speed,
                optimum.knobs.stroke_time,
                optimum.knobs.theta.to_degrees()
            );
            // As many of its strokes as cover the measured straight's time (a steady
            // straight keeps its speed over more of them), so that B runs beside A throughout.
            let duration = s.t1 - s.t0;
            let strokes =
                ((duration / optimum.knobs.stroke_time).ceil() as usize).clamp(options.strokes, 60);
            Ok((optimum_replay(optimum.knobs.plan(&athlete, strokes)), words))
        }));
    }

    /// Logs the session and its current model runs to Rerun off the UI thread.
    #[cfg(feature = "rerun")]
    pub(super) fn send_to_rerun(&mut self, sink: crate::rerun::export::Sink) {
        use crate::rerun::export::{Sink, export};
        if self.jobs.rerun.is_some() {
            return;
        }
        let replay = self.session.replay.clone();
        self.jobs.rerun = Some(Job::spawn("sending to Rerun", move |_| {
            let logged = export(&replay, &sink).map_err(|e| e.to_string())?;
            let place = match &sink {
                Sink::Save(path) => path.display().to_string(),
                Sink::Connect(url) => url.clone(),
                Sink::Spawn => "a new Rerun viewer".into(),
            };
            Ok(format!(
                "sent {} entities to {place}",
                logged.entities.len()
            ))
        }));
    }
}

/// A replay of `plan` alone: one straight with its strokes, no measurement.
fn optimum_replay(plan: crate::model::StrokePlan) -> crate::replay::Replay {
    use crate::recording::Recording;
    let t0 = plan.strokes.first().map_or(0.0, |s| s.t0);
    let t1 = plan.strokes.last().map_or(t0, |s| s.t1());
    let mut rec = Recording::default();
    rec.meta.mass = plan.params.mass;
    rec.meta.synthetic = true;
    rec.meta.notes = "the optimiser's technique: the model's own run, not a measurement".into();
    // The run as its own "measurement" (labelled synthetic above): what Compare reads to
    // find B's strokes and curves.
    if let Ok(run) = crate::model::simulate(&plan) {
        for s in &run.samples {
            (rec.mocap
                .entry(crate::recording::Location::Body)
                .or_default())
            .push(s.t, [s.x_b, s.y_b, s.z_b]);
            let skate = crate::recording::Location::skate(s.side);
            (rec.mocap.entry(skate).or_default()).push(s.t, [s.x_s, s.y_s, s.z_s]);
            for side in [crate::model::Side::Left, crate::model::Side::Right] {
                let f_n = if side == s.side { s.f_n } else { 0.0 };
                (rec.force.entry(side).or_default()).push(s.t, [f_n, 0.0]);
                let lean = if side == s.side { s.lean_deg } else { 0.0 };
                (rec.lean.entry(side).or_default()).push(s.t, [lean]);
            }
        }
    }
    rec.add_planned_straight(plan, t0, t1);
    crate::replay::Replay::new(rec)
}

/// The name of an export of straight `k` at the timeline's loop or cursor (see
/// [`Viewer::output_path`]).
pub(super) fn export_name(stem: &str, session: &Session, k: usize, timeline: &Timeline) -> String {
    let straight = session.replay.straights.get(k);
    let mut name = format!("{stem}-straight-{}", crate::numbering::number(k));
    let strokes: Vec<f64> = match straight {
        Some(s) => (session.stroke_starts().into_iter())
            .map(|(t, _)| t)
            .filter(|t| *t >= s.t0 - 1e-6 && *t <= s.t1)
            .collect(),
        None => Vec::new(),
    };
    // The stroke (counted from 1) under time `t`.
    let stroke_at = |t: f64| strokes.iter().rposition(|s| *s <= t + 1e-9).map(|i| i + 1);
    match timeline.loop_range {
        Some((a, b)) => match (stroke_at(a), stroke_at(b - 1e-6)) {
            (Some(x), Some(y)) if x == y => name += &format!("-stroke-{x}"),
            (Some(x), Some(y)) => name += &format!("-strokes-{x}-{y}"),
            _ => name += &format!("-{a:.2}-{b:.2}s"),
        },
        None => name += &format!("-at-{:.2}s", timeline.t),
    }
    name
}

#[cfg(test)]
mod export_tests {
    use super::*;

    #[test]
    fn an_export_is_named_after_its_straight_and_the_strokes_of_its_loop() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("recordings/sample.mcap");
        let session = Session::open(&path).unwrap();
        let s = &session.replay.straights[1];
        let mut timeline = Timeline::new(session.replay.time_range(), 0.01);
        timeline.seek(s.t0 + 0.5);
        assert_eq!(
            export_name("sample", &session, 1, &timeline),
            format!("sample-straight-2-at-{:.2}s", s.t0 + 0.5)
        );
        // A loop from the third stroke's start into the fourth (1.1 s strokes).
        timeline.loop_range = Some((s.t0 + 2.2, s.t0 + 3.9));
        assert_eq!(
            export_name("sample", &session, 1, &timeline),
            "sample-straight-2-strokes-3-4"
        );
    }
}
