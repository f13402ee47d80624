//! Plots of the current straight, synchronised with the timeline cursor (click to seek):
//! speed, local normal force and lean angle measured vs model, leg power and friction loss.
//! The ghost (the run before the last change) is in every plot; hovering any plot reads
//! out every series of every plot at that time.

use super::Units;
use super::command::Request;
use super::scrub::{CURSOR, decimals, tick_step};
use super::session::Session;
use super::side_by_side::SecondSeries;
use crate::compare::Measurement;
use crate::model::{Run, Sample, Side};
use crate::recording::{Location, Track};
use crate::scene::palette::{self, Color};
use egui::{Color32, Ui};
use egui_plot::{Legend, Line, LineStyle, Plot, PlotPoints, VLine, uniform_grid_spacer};

/// Seconds shown where there is no straight.
const LAST_SECONDS: f64 = 10.0;

/// A palette colour for egui (linear RGBA → sRGB bytes as the scene shows them).
pub fn color32(c: Color) -> Color32 {
    let [r, g, b, a] = c.map(|x| (x.clamp(0.0, 1.0) * 255.0).round() as u8);
    Color32::from_rgba_unmultiplied(r, g, b, a)
}

const MODEL: Color = palette::MODEL_TRACK;
const LEFT: Color = palette::LEFT;
const RIGHT: Color = palette::RIGHT;

/// One curve.
struct Curve {
    name: String,
    color: Color,
    ghost: bool,
    points: Vec<[f64; 2]>,
}

impl Curve {
    fn new(name: impl Into<String>, color: Color, points: Vec<[f64; 2]>) -> Self {
        Self {
            name: name.into(),
            color,
            ghost: false,
            points,
        }
    }

    /// The same quantity of the ghost run, in the ghost's colour and dashed.
    fn ghost_of(name: impl Into<String>, points: Vec<[f64; 2]>) -> Self {
        Self {
            name: name.into(),
            color: palette::GHOST,
            ghost: true,
            points,
        }
    }

    /// The curve's value at `t`, linearly between its points; `None` outside them.
    fn at(&self, t: f64) -> Option<f64> {
        let p = &self.points;
        crate::numeric::bracket(p.len(), |i| p[i][0], t).map(|b| b.lerp(|i| p[i][1]))
    }
}

/// One plot: what it shows, its unit and its curves.
struct PlotSpec {
    id: &'static str,
    title: String,
    unit: &'static str,
    decimals: usize,
    curves: Vec<Curve>,
    /// Whether the plot has a measured quantity (the power is the model's alone), and how
    /// many measured points it got.
    measured: Option<usize>,
}

impl PlotSpec {
    /// What the plot says over its curves where nothing is measured: at the cursor (a
    /// curve of the track, between the straights) or anywhere (the recording lacks it).
    fn not_measured(&self, in_straight: bool) -> Option<&'static str> {
        match self.measured {
            Some(0) => Some("not measured in this recording"),
            Some(_) if !in_straight => Some("curve: not measured here"),
            _ => None,
        }
    }
}

pub(crate) use crate::numeric::axis_step;

/// The plots beside the 3D view, and the time the pointer last hovered in one of them.
#[derive(Debug, Default)]
pub struct PlotsPanel {
    /// The time under the pointer in any plot (the previous frame's), read out in all.
    hover: Option<f64>,
}

impl PlotsPanel {
    /// Draws the plots of straight `k` with the cursor at `t`; asks to go to a time clicked.
    pub fn ui(
        &mut self,
        ui: &mut Ui,
        session: &mut Session,
        k: usize,
        t: f64,
        units: Units,
        second: &[SecondSeries],
    ) -> Option<Request> {
        let straight = session.replay.straights.get(k);
        let (t0, t1) = straight.map_or((t - LAST_SECONDS, t), |s| (s.t0, s.t1));
        // With straights, a cursor outside this one is on a curve; a live feed has none.
        let in_straight = straight.is_none_or(|s| t >= s.t0 && t <= s.t1);
        let mut specs = plot_specs(session, k, t, units);
        add_second(&mut specs, second, units);
        // Narrow plots (a GIF's, a narrowed panel) have no room for a legend inside: one key
        // above them all names the curves instead, and covers none.
        let compact = ui.available_width() - 70.0 < COMPACT_WIDTH;
        if compact {
            curve_key(ui, &specs);
        }
        // Narrow plots may be low too (a GIF's 360 px for four).
        let least = if compact { 48.0 } else { 80.0 };
        let height = ((ui.available_height() - 8.0) / specs.len() as f32 - 8.0).max(least);
        let group = egui::Id::unique("plots");
        let hover = self.hover.take();
        // Round time steps with room for their labels (egui_plot's own are powers of ten:
        // on an 8 s straight in a narrow panel that labels 0 alone).
        let plot_width = (ui.available_width() - 70.0).max(60.0);
        let mut seek = None;
        for spec in specs {
            // The read-out names every series in its colour: the legend steps aside for it.
            let legend = (hover.is_none() && !compact).then(Legend::default);
            let mut plot = Plot::new(spec.id);
            if let Some(legend) = legend {
                plot = plot.legend(legend);
            }
            let response = plot
                .x_grid_spacer(uniform_grid_spacer(move |input| {
                    let major = tick_step(input.bounds.1 - input.bounds.0, plot_width);
                    [major / 5.0, major, major * 10.0]
                }))
                .y_grid_spacer(uniform_grid_spacer(move |input| {
                    let major = axis_step(input.bounds.1 - input.bounds.0, height - 30.0);
                    [major / 5.0, major, major * 10.0]
                }))
                // As many decimals as the marks' step needs: two marks never read alike.
                .x_axis_formatter(|mark, _| format!("{:.*}", decimals(mark.step_size), mark.value))
                .y_axis_formatter(|mark, _| format!("{:.*}", decimals(mark.step_size), mark.value))
                .height(height)
                .link_axis(group, [true, false])
                .link_cursor(group, [true, false])
                .x_axis_label("time [s]")
                // A low plot has room along its axis for the unit alone.
                .y_axis_label(if height < 100.0 {
                    format!("[{}]", spec.unit)
                } else {
                    format!("{} [{}]", spec.title, spec.unit)
                })
                .show_x(false)
                .show_y(false)
                .allow_scroll(false)
                .include_x(t0)
                .include_x(t1)
                .show(ui, |plot_ui| {
                    let cursor = VLine::new("", t).color(CURSOR).width(2.0);
                    plot_ui.vline(cursor);
                    for c in &spec.curves {
                        let mut line =
                            Line::new(c.name.clone(), PlotPoints::from(c.points.clone()))
                                .color(color32(c.color))
                                .width(if c.ghost { 1.5 } else { 1.8 });
                        if c.ghost {
                            line = line.style(LineStyle::dashed_dense());
                        }
                        plot_ui.line(line);
                    }
                });
            let plot_rect = response.response.rect;
            if let Some(words) = spec.not_measured(in_straight) {
                // A label over the plot's middle, in its own layer: the layout of the plots
                // stays as it is, and screen readers (and kittests) read it.
                egui::Area::new(egui::Id::unique(("not measured", spec.id)))
                    .fixed_pos(plot_rect.center())
                    .pivot(egui::Align2::CENTER_CENTER)
                    .interactable(false)
                    .order(egui::Order::Foreground)
                    .show(ui.ctx(), |ui| {
                        ui.label(egui::RichText::new(words).size(14.0).weak());
                    });
            }
            if let Some(pos) = response.response.hover_pos() {
                self.hover = Some(response.transform.value_from_position(pos).x);
            }
            if let Some(at) = hover {
                let x = response.transform.position_from_point_x(at);
                if plot_rect.x_range().contains(x) {
                    read_out(ui, plot_rect, x, at, &spec);
                }
            }
            if response.response.clicked()
                && let Some(pos) = response.response.interact_pointer_pos()
            {
                seek = Some(response.transform.value_from_position(pos).x);
            }
        }
        seek.map(Request::Seek)
    }
}

/// Plot width [points] below which the plots share one key above them instead of each a
/// legend inside.
const COMPACT_WIDTH: f32 = 360.0;

/// One line of the curves of all `specs`, each once: a stroke of its line (dashed for a
/// ghost) and its name in its colour.
fn curve_key(ui: &mut Ui, specs: &[PlotSpec]) {
    let mut named: Vec<(&str, Color, bool)> = Vec::new();
    for c in specs.iter().flat_map(|s| &s.curves) {
        if !named.iter().any(|(name, _, _)| *name == c.name) {
            named.push((&c.name, c.color, c.ghost));
        }
    }
    ui.horizontal_wrapped(|ui| {
        ui.spacing_mut().item_spacing.x = 10.0;
        for (name, color, ghost) in named {
            let color = color32(color).to_opaque();
            // A stroke of the curve's line, then its name (which reads as the curve's own).
            let (mark, _) = ui.allocate_exact_size(egui::vec2(16.0, 12.0), egui::Sense::hover());
            let ends = [mark.left_center(), mark.right_center()];
            let stroke = egui::Stroke::new(1.8, color);
            if ghost {
                (ui.painter()).extend(egui::Shape::dashed_line(&ends, stroke, 3.0, 2.0));
            } else {
                ui.painter().line_segment(ends, stroke);
            }
            ui.label(egui::RichText::new(name).color(color).size(12.0));
        }
    });
}

/// The values of every curve of `spec` at `t`, in a box beside a line at the pointer's
/// time `x`.
fn read_out(ui: &Ui, plot: egui::Rect, x: f32, t: f64, spec: &PlotSpec) {
    let font = egui::FontId::proportional(12.0);
    let painter = ui.painter_at(plot);
    painter.vline(x, plot.y_range(), (1.0, Color32::from_white_alpha(90)));
    let decimals = spec.decimals;
    let mut lines = vec![(format!("{t:.2} s"), ui.visuals().text_color())];
    // A curve in stretches (B across a gap in its sync) is one line of the read-out.
    let mut named: Vec<(&str, Color, Option<f64>)> = Vec::new();
    for c in &spec.curves {
        match named.iter_mut().find(|(name, _, _)| *name == c.name) {
            Some(entry) => entry.2 = entry.2.or(c.at(t)),
            None => named.push((&c.name, c.color, c.at(t))),
        }
    }
    for (name, color, value) in named {
        let value = value.map_or("–".into(), |v| format!("{v:.decimals$} {}", spec.unit));
        lines.push((format!("{name}: {value}"), color32(color).to_opaque()));
    }
    let galleys: Vec<_> = lines
        .into_iter()
        .map(|(text, color)| painter.layout_no_wrap(text, font.clone(), color))
        .collect();
    let width = galleys.iter().map(|g| g.size().x).fold(0.0, f32::max) + 8.0;
    let height = galleys.iter().map(|g| g.size().y).sum::<f32>() + 6.0;
    let left = if x + 12.0 + width < plot.right() {
        x + 12.0
    } else {
        x - 12.0 - width
    };
    let top = plot.top() + 4.0;
    let box_rect = egui::Rect::from_min_size(egui::pos2(left, top), egui::vec2(width, height));
    painter.rect_filled(
        box_rect,
        3.0,
        ui.visuals().extreme_bg_color.gamma_multiply(0.9),
    );
    let mut y = top + 3.0;
    for galley in galleys {
        let h = galley.size().y;
        painter.galley(egui::pos2(left + 4.0, y), galley, Color32::WHITE);
        y += h;
    }
}

/// The four plots of straight `k` (or of the last seconds before `t` without one).
fn plot_specs(session: &mut Session, k: usize, t: f64, units: Units) -> Vec<PlotSpec> {
    let (speed_measured, force) = session
        .measurement(k)
        .map(|m| measured_curves(m, units))
        // No straight (a live feed, a recording without straights): the last seconds.
        .unwrap_or_else(|| {
            let m = Measurement::new(session.recording(), t - LAST_SECONDS, t);
            measured_curves(&m, units)
        });
    let straight = session.replay.straights.get(k);
    let (t0, t1) = straight.map_or((t - LAST_SECONDS, t), |s| (s.t0, s.t1));
    let run = straight.and_then(|s| s.run.as_ref().ok());
    let ghost = session.ghost_of(k);
    let rec = session.recording();
    let lean: Vec<Curve> = [(Side::Left, LEFT), (Side::Right, RIGHT)]
        .into_iter()
        .filter_map(|(side, color)| {
            let tr = rec.lean.get(&side)?.window(t0, t1 + 1e-6);
            Some(Curve::new(
                format!("{} (Xsens)", side.name()),
                color,
                points(&tr),
            ))
        })
        .collect();
    let speed_unit = units.speed_unit();
    let speed = move |s: &Sample| units.speed_value(s.vx_b.hypot(s.vy_b));
    let sensor = (rec.position(Location::Body)).map_or("measured", |(id, _)| id.sensor());
    // The model and the ghost of one quantity, then the measured curves.
    let with_model = |name: &str, f: &dyn Fn(&Sample) -> f64, measured: Vec<Curve>| {
        let mut curves = vec![Curve::new(name, MODEL, series(run, f))];
        if ghost.is_some() {
            curves.push(Curve::ghost_of(format!("{name} ghost"), series(ghost, f)));
        }
        curves.extend(measured);
        curves
    };
    let measured = |curves: &[Curve]| curves.iter().map(|c| c.points.len()).sum::<usize>();
    let (n_speed, n_force, n_lean) = (speed_measured.len(), measured(&force), measured(&lean));
    let mut power = with_model("leg power P_h", &|s| s.p_h, Vec::new());
    let friction = with_model("friction loss P_w", &|s| s.p_w, Vec::new());
    for mut c in friction {
        if !c.ghost {
            c.color = palette::FRICTION;
        }
        power.push(c);
    }
    vec![
        PlotSpec {
            id: "speed",
            title: "speed".into(),
            unit: speed_unit,
            decimals: 2,
            curves: with_model(
                "model",
                &speed,
                vec![Curve::new(sensor, LEFT, speed_measured)],
            ),
            measured: Some(n_speed),
        },
        PlotSpec {
            id: "normal force",
            title: "skate force f_n".into(),
            unit: "N",
            decimals: 0,
            curves: with_model("model", &|s| s.f_n, force),
            measured: Some(n_force),
        },
        PlotSpec {
            id: "lean",
            title: "lean".into(),
            unit: "°",
            decimals: 1,
            curves: with_model("model", &|s| s.lean_deg, lean),
            measured: Some(n_lean),
        },
        PlotSpec {
            id: "power",
            title: "power".into(),
            unit: "W",
            decimals: 0,
            curves: power,
            measured: None,
        },
    ]
}

/// The second straight's curves (two straights side by side) into the plots they belong
/// to, in its colour.
fn add_second(specs: &mut [PlotSpec], second: &[SecondSeries], units: Units) {
    for series in second {
        let Some(spec) = specs.iter_mut().find(|s| s.id == series.plot) else {
            continue;
        };
        for run in &series.runs {
            let points = run
                .iter()
                .map(|&[t, v]| {
                    [
                        t,
                        if spec.id == "speed" {
                            units.speed_value(v)
                        } else {
                            v
                        },
                    ]
                })
                .collect();
            (spec.curves).push(Curve::new(
                series.name.clone(),
                palette::SECOND_SUIT,
                points,
            ));
        }
    }
}

/// `f` of every sample of `run` (none without a run).
fn series(run: Option<&Run>, f: &dyn Fn(&Sample) -> f64) -> Vec<[f64; 2]> {
    run.iter()
        .flat_map(|r| r.samples.iter().map(|s| [s.t, f(s)]))
        .collect()
}

fn points(track: &Track<1>) -> Vec<[f64; 2]> {
    track
        .t
        .iter()
        .zip(&track.v)
        .map(|(t, v)| [*t, v[0]])
        .collect()
}

/// The measured speed and the measured normal force of each skate.
fn measured_curves(m: &Measurement, units: Units) -> (Vec<[f64; 2]>, Vec<Curve>) {
    let speed = m
        .velocity
        .t
        .iter()
        .zip(&m.velocity.v)
        .map(|(t, v)| [*t, units.speed_value(v[0].hypot(v[1]))])
        .collect();
    let force = [(Side::Left, LEFT), (Side::Right, RIGHT)]
        .into_iter()
        .zip(&m.force)
        .map(|((side, color), f)| {
            let points = f.t.iter().zip(&f.v).map(|(t, f)| [*t, f[0]]).collect();
            Curve::new(format!("{} (measured)", side.name()), color, points)
        })
        .collect();
    (speed, force)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_value_axis_has_at_least_three_distinct_marks() {
        // Speeds from 7.6 to 8.4 m/s in a low plot, forces over 1000 N in a tall one.
        for (lo, hi, pixels) in [(7.6, 8.4, 50.0), (7.9, 8.1, 60.0), (0.0, 1000.0, 300.0)] {
            let step = axis_step(hi - lo, pixels);
            let first = (lo / step).ceil() as i64;
            let last = (hi / step).floor() as i64;
            let labels: Vec<String> = (first..=last)
                .map(|k| format!("{:.*}", decimals(step), k as f64 * step))
                .collect();
            assert!(labels.len() >= 3, "{lo}–{hi}: {labels:?}");
            let mut distinct = labels.clone();
            distinct.dedup();
            assert_eq!(distinct, labels, "marks reading alike");
        }
    }

    #[test]
    fn a_read_out_interpolates_and_says_nothing_outside_the_curve() {
        let c = Curve::new("c", MODEL, vec![[1.0, 10.0], [2.0, 20.0], [4.0, 0.0]]);
        assert_eq!(c.at(1.5), Some(15.0));
        assert_eq!(c.at(3.0), Some(10.0));
        assert_eq!(c.at(1.0), Some(10.0));
        assert_eq!(c.at(0.5), None);
        assert_eq!(c.at(4.5), None);
        assert_eq!(c.at(f64::NAN), None);
    }
}
