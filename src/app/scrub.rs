//! The timeline bar: transport buttons, speed, where playback goes, the loop, where the
//! cursor is in a coach's words, a time ruler (drag a range on it to zoom there,
//! double-click for the whole view) and the scrub bar (straights as bands, stroke ticks,
//! bookmarks, the loop range and the cursor; click or drag to seek, scroll to zoom).

use super::Units;
use super::session::Session;
use super::timeline::{self, PlayMode, Timeline};
use crate::recording::Location;
use egui::{Color32, Pos2, Rect, Ui, pos2, vec2};

/// The cursor's colour, here and in the plots.
pub const CURSOR: Color32 = Color32::from_rgb(240, 80, 20);
const LOOP: Color32 = Color32::from_rgb(240, 190, 40);
const BOOKMARK: Color32 = Color32::from_rgb(230, 60, 60);
/// Shortest span the timeline zooms to [s].
const MIN_SPAN: f64 = 0.2;
/// Least room between time labels [px].
const LABEL_SPACING: f32 = 70.0;

/// The timeline bar under the views and the part of the session it shows.
#[derive(Debug, Default)]
pub struct TimelineBar {
    /// The span the user zoomed to; `None` follows the play mode (the current straight, or
    /// the whole session).
    pub zoom: Option<(f64, f64)>,
    /// Where a range drag on the ruler started [s].
    selecting: Option<f64>,
}

impl TimelineBar {
    /// The span shown: the zoom, else the current straight (a little either side) when
    /// playback stays on it, else the whole session.
    pub fn visible(&self, timeline: &Timeline) -> (f64, f64) {
        let (t0, t1) = timeline.range;
        let (a, b) = match (self.zoom, timeline.mode, timeline.current_span()) {
            (Some(zoom), _, _) => zoom,
            (None, PlayMode::Straight, Some((a, b))) => {
                let pad = 0.03 * (b - a);
                (a - pad, b + pad)
            }
            _ => (t0, t1),
        };
        let (a, b) = (a.max(t0), b.min(t1));
        if b - a >= MIN_SPAN.min(t1 - t0) {
            (a, b)
        } else {
            (t0, t1)
        }
    }

    /// Zooms by `factor` (< 1 in) around `about` [s], within the session.
    pub fn zoom_by(&mut self, timeline: &Timeline, factor: f64, about: f64) {
        let (a, b) = self.visible(timeline);
        let (t0, t1) = timeline.range;
        let span = ((b - a) * factor).clamp(MIN_SPAN.min(t1 - t0), t1 - t0);
        let f = ((about - a) / (b - a)).clamp(0.0, 1.0);
        let start = (about - f * span).clamp(t0, t1 - span);
        self.zoom = Some((start, start + span));
    }

    /// Shows the bar for `timeline` over `session`, `current` the straight the panels show.
    pub fn ui(
        &mut self,
        ui: &mut Ui,
        timeline: &mut Timeline,
        session: &Session,
        current: usize,
        units: Units,
    ) {
        ui.horizontal_wrapped(|ui| {
            transport(ui, timeline);
            ui.separator();
            self.mode_controls(ui, timeline);
        });
        ui.label(context_line(timeline, session, units));
        let visible = self.visible(timeline);
        self.ruler(ui, timeline, visible);
        if let Some(t) = scrub_bar(ui, session, timeline, current, visible, self) {
            timeline.pause();
            timeline.seek(t);
        }
    }

    fn mode_controls(&mut self, ui: &mut Ui, tl: &mut Timeline) {
        let before = tl.mode;
        egui::ComboBox::from_label("playback")
            .selected_text(match tl.mode {
                PlayMode::Straight => "stay on this straight",
                PlayMode::Session => "whole session",
            })
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut tl.mode, PlayMode::Straight, "stay on this straight")
                    .on_hover_text("play the straight under the cursor, Home/End at its ends");
                ui.selectable_value(&mut tl.mode, PlayMode::Session, "whole session")
                    .on_hover_text("straight after straight, skipping the curves (not measured)");
            })
            .response
            .on_hover_text("where playback goes");
        if tl.mode != before {
            self.zoom = None;
        }
        ui.checkbox(&mut tl.repeat, "repeat")
            .on_hover_text("start over at the end instead of stopping");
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
        if self.zoom.is_some() && ui.small_button("unzoom").clicked() {
            self.zoom = None;
        }
        if let Some(achieved) = tl.achieved_speed()
            && achieved < 0.9 * tl.speed
        {
            ui.colored_label(
                ui.visuals().warn_fg_color,
                format!("playing at {achieved:.1}× (frames cannot keep up)"),
            )
            .on_hover_text(format!(
                "asked for {:.1}×; each frame takes too long to show real time",
                tl.speed
            ));
        }
    }

    /// The time ruler: labels at round times, the cursor's time; drag a range to zoom to it,
    /// double-click to show the whole straight or session again.
    fn ruler(&mut self, ui: &mut Ui, timeline: &Timeline, visible: (f64, f64)) {
        let (rect, response) = ui.allocate_exact_size(
            vec2(ui.available_width(), 18.0),
            egui::Sense::click_and_drag(),
        );
        let axis = Axis::new(rect, visible);
        let painter = ui.painter_at(rect);
        let text = ui.visuals().text_color();
        let step = tick_step(visible.1 - visible.0, rect.width());
        let decimals = decimals(step);
        let first = (visible.0 / step).ceil() as i64;
        let last = (visible.1 / step).floor() as i64;
        for i in first..=last {
            let t = i as f64 * step;
            let x = axis.x(t);
            painter.line_segment(
                [pos2(x, rect.bottom() - 4.0), pos2(x, rect.bottom())],
                (1.0, text),
            );
            let galley = painter.layout_no_wrap(
                format!("{t:.decimals$} s"),
                egui::FontId::proportional(11.0),
                text,
            );
            // Centred on its tick, but inside the ruler at either end.
            let width = galley.size().x;
            let left =
                (x - 0.5 * width).clamp(rect.left(), (rect.right() - width).max(rect.left()));
            painter.galley(pos2(left, rect.top()), galley, text);
        }
        if let Some(start) = self.selecting {
            let t = response
                .interact_pointer_pos()
                .map_or(start, |p| axis.t(p.x));
            let band =
                Rect::from_x_y_ranges(axis.x(start.min(t))..=axis.x(start.max(t)), rect.y_range());
            painter.rect_filled(band, 1.0, Color32::from_white_alpha(50));
        }
        let hover = "drag a range to zoom to it, double-click to unzoom, scroll to zoom";
        let response = response.on_hover_text(hover);
        if response.drag_started()
            && let Some(p) = response.interact_pointer_pos()
        {
            self.selecting = Some(axis.t(p.x));
        }
        if response.drag_stopped()
            && let (Some(start), Some(p)) = (self.selecting.take(), response.interact_pointer_pos())
        {
            let end = axis.t(p.x);
            if (end - start).abs() >= MIN_SPAN {
                self.zoom = Some((start.min(end), start.max(end)));
            }
        }
        if response.double_clicked() {
            self.zoom = None;
        }
        self.scroll_zoom(ui, &response, timeline, &axis);
    }

    /// Scrolling over the ruler or the bar zooms around the pointer.
    fn scroll_zoom(
        &mut self,
        ui: &Ui,
        response: &egui::Response,
        timeline: &Timeline,
        axis: &Axis,
    ) {
        if !response.hovered() {
            return;
        }
        let (scroll, pointer) = ui.input(|i| (i.smooth_scroll_delta, i.pointer.hover_pos()));
        let delta = if scroll.y != 0.0 { scroll.y } else { scroll.x };
        if let (true, Some(p)) = (delta != 0.0, pointer) {
            let factor = (-f64::from(delta) * 0.005).exp();
            self.zoom_by(timeline, factor, axis.t(p.x));
        }
    }
}

fn transport(ui: &mut Ui, tl: &mut Timeline) {
    if ui.button("|<").on_hover_text("start (Home)").clicked() {
        tl.pause();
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
        tl.pause();
        tl.seek(tl.end());
    }
    let mut speed = tl.speed;
    ui.add(
        egui::Slider::new(&mut speed, timeline::SPEEDS.0..=timeline::SPEEDS.1)
            .logarithmic(true)
            .fixed_decimals(1)
            .suffix("×")
            .text("speed"),
    )
    .on_hover_text("playback speed, 1× = real time");
    tl.set_speed(speed);
}

/// Times to pixels across a rectangle and back.
struct Axis {
    rect: Rect,
    t0: f64,
    span: f64,
}

impl Axis {
    fn new(rect: Rect, (t0, t1): (f64, f64)) -> Self {
        Self {
            rect,
            t0,
            span: (t1 - t0).max(1e-9),
        }
    }

    fn x(&self, t: f64) -> f32 {
        self.rect.left() + ((t - self.t0) / self.span) as f32 * self.rect.width()
    }

    fn t(&self, x: f32) -> f64 {
        self.t0 + f64::from((x - self.rect.left()) / self.rect.width().max(1.0)) * self.span
    }
}

/// A round time step (1, 2 or 5 × 10ⁿ s) with labels at least [`LABEL_SPACING`] apart.
pub fn tick_step(span: f64, width: f32) -> f64 {
    round_step(span, width, LABEL_SPACING)
}

pub use crate::numeric::{round_step, tick_decimals as decimals};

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

/// The scrub bar over `visible`: straights as bands, stroke ticks, bookmarks (labels where
/// there is room, all of them on hover), the loop range and the cursor; click or drag to
/// seek.
fn scrub_bar(
    ui: &mut Ui,
    session: &Session,
    timeline: &Timeline,
    current: usize,
    visible: (f64, f64),
    bar: &mut TimelineBar,
) -> Option<f64> {
    let size = vec2(ui.available_width(), 40.0);
    let (rect, response) = ui.allocate_exact_size(size, egui::Sense::click_and_drag());
    let axis = Axis::new(rect, visible);
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 3.0, ui.visuals().extreme_bg_color);
    for (k, s) in session.replay.straights.iter().enumerate() {
        let band = Rect::from_x_y_ranges(axis.x(s.t0)..=axis.x(s.t1), rect.y_range());
        let color = if k == current {
            Color32::from_rgb(120, 160, 210)
        } else {
            Color32::from_rgb(70, 100, 140)
        };
        painter.rect_filled(band, 2.0, color);
    }
    for (t, _) in session.stroke_starts() {
        let top = rect.top() + 0.6 * rect.height();
        painter.line_segment(
            [pos2(axis.x(t), top), pos2(axis.x(t), rect.bottom())],
            (1.0, Color32::WHITE),
        );
    }
    if let Some((a, b)) = timeline.loop_range {
        let band =
            Rect::from_x_y_ranges(axis.x(a)..=axis.x(b), rect.bottom() - 5.0..=rect.bottom());
        painter.rect_filled(band, 1.0, LOOP);
    }
    let bookmarks = session.bookmarks();
    let hovered_bookmarks = draw_bookmarks(&painter, &axis, &bookmarks, response.hover_pos());
    let cx = axis.x(timeline.t);
    painter.line_segment(
        [pos2(cx, rect.top()), pos2(cx, rect.bottom())],
        (2.5, CURSOR),
    );
    painter.add(egui::Shape::convex_polygon(
        vec![
            pos2(cx - 5.0, rect.top()),
            pos2(cx + 5.0, rect.top()),
            pos2(cx, rect.top() + 6.0),
        ],
        CURSOR,
        egui::Stroke::NONE,
    ));
    let has_data = session.recording().positions(Location::Body).is_some();
    let response = response.on_hover_ui(|ui| {
        if let Some(p) = ui.ctx().pointer_hover_pos() {
            ui.label(format!("{:.2} s", axis.t(p.x)));
        }
        for label in &hovered_bookmarks {
            ui.label(format!("bookmark: {label}"));
        }
        ui.label(if has_data {
            "click or drag to scrub, scroll to zoom"
        } else {
            "click or drag to scrub (no iGPS or mocap body track in this recording)"
        });
    });
    bar.scroll_zoom(ui, &response, timeline, &axis);
    if response.clicked() || response.dragged() {
        response.interact_pointer_pos().map(|p| {
            let (a, b) = visible;
            axis.t(p.x).clamp(a, b)
        })
    } else {
        None
    }
}

/// Bookmark flags along the top of the bar with their labels in two rows where they fit
/// (a flag without room keeps its label for the hover); returns the labels of the flags
/// under `pointer`.
fn draw_bookmarks(
    painter: &egui::Painter,
    axis: &Axis,
    bookmarks: &[(f64, String)],
    pointer: Option<Pos2>,
) -> Vec<String> {
    let font = egui::FontId::proportional(11.0);
    let top = axis.rect.top() + 1.0;
    let mut row_ends = [f32::NEG_INFINITY; 2];
    let mut under_pointer = Vec::new();
    for (t, label) in bookmarks {
        let x = axis.x(*t);
        if x < axis.rect.left() - 1.0 || x > axis.rect.right() + 1.0 {
            continue;
        }
        let flag = pos2(x, top);
        painter.add(egui::Shape::convex_polygon(
            vec![flag, flag + vec2(8.0, 4.0), flag + vec2(0.0, 8.0)],
            BOOKMARK,
            egui::Stroke::NONE,
        ));
        if pointer.is_some_and(|p| (p.x - x).abs() <= 6.0) {
            under_pointer.push(label.clone());
        }
        let galley = painter.layout_no_wrap(label.clone(), font.clone(), Color32::WHITE);
        let width = galley.size().x;
        if let Some(row) = (0..2).find(|&r| x + 10.0 >= row_ends[r] + 4.0) {
            let at = pos2(x + 10.0, top + 11.0 * row as f32);
            painter.galley(at, galley, Color32::WHITE);
            row_ends[row] = x + 10.0 + width;
        }
    }
    under_pointer
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_leave_room_for_their_labels() {
        assert_eq!(tick_step(100.0, 700.0), 10.0);
        assert_eq!(tick_step(8.4, 700.0), 1.0);
        assert_eq!(tick_step(8.4, 300.0), 2.0);
        assert_eq!(tick_step(0.5, 700.0), 0.05);
        for (span, width) in [(100.0, 700.0), (3.3, 1200.0), (0.25, 90.0)] {
            let step = tick_step(span, width);
            let labels = span / step;
            assert!(labels <= f64::from(width / LABEL_SPACING).max(1.0) + 1e-9);
        }
        assert_eq!(decimals(1.0), 0);
        assert_eq!(decimals(0.05), 2);
    }

    #[test]
    fn zoom_stays_inside_the_session_and_around_the_pointer() {
        let mut tl = Timeline::new((0.0, 100.0), 0.01);
        tl.mode = PlayMode::Session;
        let mut bar = TimelineBar::default();
        assert_eq!(bar.visible(&tl), (0.0, 100.0));
        bar.zoom_by(&tl, 0.1, 50.0);
        let (a, b) = bar.visible(&tl);
        assert!(
            (a - 45.0).abs() < 1e-9 && (b - 55.0).abs() < 1e-9,
            "{a} {b}"
        );
        bar.zoom_by(&tl, 100.0, 99.0);
        assert_eq!(bar.visible(&tl), (0.0, 100.0));
        bar.zoom_by(&tl, 1e-9, 0.0);
        let (a, b) = bar.visible(&tl);
        assert!((b - a - MIN_SPAN).abs() < 1e-9 && a == 0.0);
    }
}
