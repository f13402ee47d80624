//! A stroke-normalised overlay drawn with egui_plot: each stroke a thin line in its side's
//! colour, the mean thick with ±SD lines, the model dashed; hovering a line names its stroke.
//! The Strokes window draws it, and `skater strokes --png` off screen.

use super::plots::color32;
use crate::model::Side;
use crate::scene::palette;
use crate::strokes::normalised::{self, Band, Overlay, POINTS};
use egui::{Color32, Ui};
use egui_plot::{Legend, Line, LineStyle, Plot, PlotPoints};

/// The colour of a skate's strokes.
pub fn side_color(side: Side) -> Color32 {
    color32(palette::of_side(side))
}

/// Draws `overlay` into `ui` as a plot over 0–100 % of the stroke. The legend lists the
/// means (one entry per source and side); the strokes' own thin lines are left out of it,
/// so that it stays small and off the curves.
pub fn plot(ui: &mut Ui, overlay: &Overlay) {
    let values = || {
        (overlay.series.iter())
            .flat_map(|s| s.curves.iter().flat_map(|c| c.values.iter().flatten()))
    };
    let low = values().copied().fold(f64::INFINITY, f64::min);
    let high = values().copied().fold(f64::NEG_INFINITY, f64::max);
    // A flat curve (a leg extension held constant) gets a tenth of its size either side,
    // not egui_plot's ±50.
    let margin = match high - low {
        span if span.is_finite() && span < 1e-9 => 0.1 * low.abs().max(1.0),
        _ => 0.0,
    };
    let mut chart = Plot::new(("stroke curves", overlay.straight));
    if margin > 0.0 {
        chart = chart.include_y(low - margin).include_y(high + margin);
    }
    chart
        .legend(Legend::default())
        .x_axis_label("% of the stroke")
        .y_axis_label(overlay.quantity.label())
        .show(ui, |plot| {
            for series in &overlay.series {
                let style = match series.source {
                    "model" => LineStyle::dashed_loose(),
                    _ => LineStyle::Solid,
                };
                let source = series.source;
                for side in [Side::Left, Side::Right] {
                    let own = || series.curves.iter().filter(move |c| c.side == side);
                    for curve in own() {
                        for points in runs(&curve.values) {
                            // Egui_plot leaves lines named "" out of the legend.
                            plot.line(
                                Line::new("", points)
                                    .color(side_color(side).gamma_multiply(0.45))
                                    .style(style),
                            );
                        }
                    }
                    let Band { mean, sd } = normalised::band(own());
                    let name = format!("{source} {} mean ± SD", side.name());
                    let shifted = |sign: f64| -> Vec<Option<f64>> {
                        (mean.iter().zip(&sd))
                            .map(|(m, s)| Some(m.as_ref()? + sign * s.as_ref()?))
                            .collect()
                    };
                    for (values, width) in [
                        (mean.clone(), 3.0),
                        (shifted(1.0), 1.0),
                        (shifted(-1.0), 1.0),
                    ] {
                        for points in runs(&values) {
                            plot.line(
                                Line::new(name.clone(), points)
                                    .color(side_color(side))
                                    .width(width)
                                    .style(style),
                            );
                        }
                    }
                }
            }
        });
}

/// The stretches of `values` without gaps, as plot points over 0–100 %.
fn runs(values: &[Option<f64>]) -> Vec<PlotPoints<'static>> {
    let percent = |i: usize| i as f64 * 100.0 / (POINTS - 1) as f64;
    let mut out = Vec::new();
    let mut current: Vec<[f64; 2]> = Vec::new();
    for (i, v) in values.iter().enumerate() {
        match v {
            Some(v) => current.push([percent(i), *v]),
            None if !current.is_empty() => out.push(std::mem::take(&mut current).into()),
            None => {}
        }
    }
    if !current.is_empty() {
        out.push(current.into());
    }
    out
}

/// `overlay` drawn off screen as a picture of `size` pixels (light theme, a title naming
/// the straight and the quantity), as `skater strokes --png` writes it.
pub fn picture(
    offscreen: &mut crate::render::Offscreen,
    overlay: &Overlay,
    title: &str,
) -> Result<image::RgbaImage, crate::render::RenderError> {
    offscreen.render_ui(|ctx| {
        ctx.set_visuals(egui::Visuals::light());
        egui::CentralPanel::default().show(ctx, |ui| {
            ui.heading(title);
            plot(ui, overlay);
        });
    })
}
