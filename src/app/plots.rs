//! Plots of the current straight, synchronised with the timeline cursor (click to seek):
//! speed, local normal force and lean angle measured vs model, human and friction power.

use super::Units;
use super::session::Session;
use crate::compare::Measurement;
use crate::model::{Run, Side};
use crate::recording::Location;
use crate::scene::palette::{self, Color};
use egui::{Color32, Ui};
use egui_plot::{Legend, Line, Plot, PlotPoints, VLine};

/// Seconds shown where there is no straight.
const LAST_SECONDS: f64 = 10.0;

/// A palette colour for egui (linear RGBA → sRGB bytes as the scene shows them).
pub fn color32(c: Color) -> Color32 {
    let [r, g, b, a] = c.map(|x| (x.clamp(0.0, 1.0) * 255.0).round() as u8);
    Color32::from_rgba_unmultiplied(r, g, b, a)
}

const MODEL: Color = palette::MODEL_TRACK;
const GHOST: Color = palette::GHOST;
const LEFT: Color = palette::LEFT;
const RIGHT: Color = palette::RIGHT;

/// One curve.
struct Curve {
    name: String,
    color: Color,
    points: Vec<[f64; 2]>,
}

/// The plots beside the 3D view.
#[derive(Debug, Default)]
pub struct PlotsPanel;

impl PlotsPanel {
    /// Draws the plots of straight `k` with the cursor at `t`; returns the time clicked.
    pub fn ui(
        &mut self,
        ui: &mut Ui,
        session: &mut Session,
        k: usize,
        t: f64,
        units: Units,
    ) -> Option<f64> {
        plots(ui, session, k, t, units)
    }
}

fn plots(ui: &mut Ui, session: &mut Session, k: usize, t: f64, units: Units) -> Option<f64> {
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
    let window = |tr: &crate::recording::Track<1>| tr.window(t0, t1 + 1e-6);
    let lean: Vec<Curve> = [(Side::Left, LEFT), (Side::Right, RIGHT)]
        .into_iter()
        .filter_map(|(side, color)| {
            let tr = window(rec.lean.get(&side)?);
            Some(Curve {
                name: format!("{} (Xsens)", side.name()),
                color,
                points: tr.t.iter().zip(&tr.v).map(|(t, v)| [*t, v[0]]).collect(),
            })
        })
        .collect();

    let model = |f: fn(&crate::model::Sample) -> f64, run: Option<&Run>| -> Vec<[f64; 2]> {
        run.iter()
            .flat_map(|r| r.samples.iter().map(move |s| [s.t, f(s)]))
            .collect()
    };
    let speed = |s: &crate::model::Sample| s.vx_b.hypot(s.vy_b);
    let mut model_speed = model(speed, run);
    let mut ghost_speed = model(speed, ghost);
    for p in model_speed.iter_mut().chain(ghost_speed.iter_mut()) {
        p[1] = units.speed_value(p[1]);
    }

    let height = ((ui.available_height() - 24.0) / 4.0).max(60.0);
    let group = egui::Id::unique("plots");
    let mut seek = None;
    let mut plot = |ui: &mut Ui, id: &str, unit: String, curves: Vec<Curve>| {
        let response = Plot::new(id)
            .height(height)
            .link_axis(group, [true, false])
            .link_cursor(group, [true, false])
            .legend(Legend::default())
            .y_axis_label(unit)
            .allow_scroll(false)
            .include_x(t0)
            .include_x(t1)
            .show(ui, |plot_ui| {
                for c in curves {
                    plot_ui.line(
                        Line::new(c.name, PlotPoints::from(c.points))
                            .color(color32(c.color))
                            .width(1.5),
                    );
                }
                plot_ui.vline(VLine::new("", t).color(Color32::DARK_GRAY));
            });
        if response.response.clicked()
            && let Some(pos) = response.response.interact_pointer_pos()
        {
            seek = Some(response.transform.value_from_position(pos).x);
        }
    };
    let mut speed_curves = vec![
        Curve {
            name: "model".into(),
            color: MODEL,
            points: model_speed,
        },
        Curve {
            name: (session.recording().position(Location::Body))
                .map_or("measured", |(id, _)| id.sensor())
                .into(),
            color: LEFT,
            points: speed_measured,
        },
    ];
    if !ghost_speed.is_empty() {
        speed_curves.push(Curve {
            name: "ghost".into(),
            color: GHOST,
            points: ghost_speed,
        });
    }
    plot(
        ui,
        "speed",
        format!("speed [{}]", units.speed_unit()),
        speed_curves,
    );
    let with_model = |f: fn(&crate::model::Sample) -> f64, measured: Vec<Curve>| {
        let curve = Curve {
            name: "model".into(),
            color: MODEL,
            points: model(f, run),
        };
        std::iter::once(curve).chain(measured).collect()
    };
    plot(
        ui,
        "normal force",
        "f_n [N]".into(),
        with_model(|s| s.f_n, force),
    );
    plot(
        ui,
        "lean",
        "lean [°]".into(),
        with_model(|s| s.lean_deg, lean),
    );
    plot(
        ui,
        "power",
        "power [W]".into(),
        vec![
            Curve {
                name: "P_h".into(),
                color: MODEL,
                points: model(|s| s.p_h, run),
            },
            Curve {
                name: "P_w".into(),
                color: palette::FRICTION,
                points: model(|s| s.p_w, run),
            },
        ],
    );
    seek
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
        .map(|((side, color), f)| Curve {
            name: format!("{} (measured)", side.name()),
            color,
            points: f.t.iter().zip(&f.v).map(|(t, f)| [*t, f[0]]).collect(),
        })
        .collect();
    (speed, force)
}
