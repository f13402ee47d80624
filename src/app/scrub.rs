//! The timeline bar: transport buttons, speed and loop, where the cursor is in a coach's
//! words, and the scrub bar (straights as bands, stroke ticks, bookmarks, the loop range and
//! the cursor; click or drag to seek).

use super::Units;
use super::session::Session;
use super::timeline::{self, Timeline};
use crate::recording::Location;
use egui::Ui;

/// The timeline bar under the views.
#[derive(Debug, Default)]
pub struct TimelineBar;

impl TimelineBar {
    /// Shows the bar for `timeline` over `session`, `current` the straight the panels show.
    pub fn ui(
        &mut self,
        ui: &mut Ui,
        timeline: &mut Timeline,
        session: &Session,
        current: usize,
        units: Units,
    ) {
        let tl = &mut *timeline;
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
        ui.label(context_line(timeline, session, units));
        let seek = scrub_bar(ui, session, timeline, current);
        if let Some(t) = seek {
            timeline.playing = false;
            timeline.seek(t);
        }
    }
}

/// Where the cursor is, in the words of a coach: time, lap, straight and stroke.
fn context_line(timeline: &Timeline, session: &Session, units: Units) -> String {
    let t = timeline.t;
    let mut line = format!("t = {t:.2} s");
    let straights = &session.replay.straights;
    match straights.iter().position(|s| t >= s.t0 && t <= s.t1) {
        Some(k) => {
            line += &format!("   lap {} of {}, home straight", k + 1, straights.len());
            let strokes: Vec<(f64, crate::model::Side)> = session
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
    if let Some(s) = session.replay.sample_at(t)
        && straights.iter().any(|st| t >= st.t0 && t <= st.t1)
    {
        line += &format!("   model speed {}", units.speed(s.vx_b.hypot(s.vy_b)));
    }
    line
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
    let has_data = session.recording().positions(Location::Body).is_some();
    let response = response.on_hover_text(if has_data {
        "click or drag to scrub"
    } else {
        "click or drag to scrub (no iGPS or mocap body track in this recording)"
    });
    if response.clicked() || response.dragged() {
        response
            .interact_pointer_pos()
            .map(|p| t0 + f64::from((p.x - rect.left()) / rect.width()) * span)
    } else {
        None
    }
}
