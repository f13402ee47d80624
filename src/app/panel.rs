//! The model panel: the constants and the upper-body motion as sliders with units and safe
//! ranges, presets, and what the current run gives (end speed, powers, residuals, J).

use super::Units;
use super::session::Session;
use crate::model::Params;
use crate::model::SimulatedUpperBody;
use crate::replay::Overrides;
use egui::{Slider, Ui};

/// Slider ranges: wide around the thesis' values and always valid model input.
const MU: (f64, f64) = (0.0, 0.03);
const K1: (f64, f64) = (0.05, 1.0);
const MASS: (f64, f64) = (40.0, 120.0);
const ALPHA: (f64, f64) = (0.0, 0.6);
const AMPLITUDE_PCT: (f64, f64) = (0.0, 20.0);
const PERIOD: (f64, f64) = (0.4, 2.5);

/// Thesis Table 18: the constants fitted to straights 1 and 2.
pub const TABLE_18: [(&str, Params); 2] = [
    (
        "Table 18, straight 1",
        Params {
            mass: 77.0,
            alpha: 0.0,
            k1: 0.2816,
            mu: 0.001,
            g: 9.81,
        },
    ),
    (
        "Table 18, straight 2",
        Params {
            mass: 77.0,
            alpha: 0.1478,
            k1: 0.3133,
            mu: 0.001,
            g: 9.81,
        },
    ),
];

/// What the sliders hold.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelPanel {
    pub params: Params,
    /// Replace the recorded upper-body height by the simulated motion (5.2.3).
    pub simulate_upper_body: bool,
    pub upper_body: SimulatedUpperBody,
}

impl ModelPanel {
    /// The panel showing straight `k`'s recorded input, unchanged.
    pub fn recorded(session: &Session, k: usize) -> Self {
        Self {
            params: session.recorded_params(k),
            simulate_upper_body: false,
            upper_body: SimulatedUpperBody::default(),
        }
    }

    pub fn overrides(&self) -> Overrides {
        Overrides {
            params: Some(self.params),
            upper_body: self.simulate_upper_body.then_some(self.upper_body),
        }
    }

    /// Shows the panel for straight `k`; re-runs the model when anything changed.
    pub fn ui(&mut self, ui: &mut Ui, session: &mut Session, k: usize, units: Units) {
        let before = *self;
        ui.heading("Model");
        self.presets(ui, session, k);
        ui.separator();
        egui::Grid::new("constants").num_columns(2).show(ui, |ui| {
            let p = &mut self.params;
            row(ui, "ice friction μ", &mut p.mu, MU, "", 4);
            row(ui, "air friction k1", &mut p.k1, K1, "N s²/m²", 3);
            row(ui, "mass m", &mut p.mass, MASS, "kg", 1);
            row(ui, "mass distribution α", &mut p.alpha, ALPHA, "", 3);
        });
        ui.checkbox(
            &mut self.simulate_upper_body,
            "simulated upper-body motion (5.2.3)",
        );
        ui.add_enabled_ui(self.simulate_upper_body, |ui| {
            egui::Grid::new("upper body").num_columns(2).show(ui, |ui| {
                let b = &mut self.upper_body;
                let mut pct = b.amplitude * 100.0;
                row(
                    ui,
                    "amplitude",
                    &mut pct,
                    AMPLITUDE_PCT,
                    "% of mean height",
                    1,
                );
                b.amplitude = pct / 100.0;
                let mut per_stroke = b.period.is_none();
                let label = ui.label("period");
                ui.horizontal(|ui| {
                    ui.checkbox(&mut per_stroke, "one stroke");
                    let mut period = b.period.unwrap_or(1.2);
                    ui.add_enabled(
                        !per_stroke,
                        Slider::new(&mut period, PERIOD.0..=PERIOD.1)
                            .suffix(" s")
                            .fixed_decimals(2),
                    )
                    .labelled_by(label.id);
                    b.period = (!per_stroke).then_some(period);
                });
                ui.end_row();
                row(ui, "phase t_d/T", &mut b.phase, (0.0, 1.0), "", 2);
            });
        });
        if *self != before {
            session.set_overrides(k, self.overrides());
        }
        ui.separator();
        results(ui, session, k, units);
    }

    /// Takes α, k1 and μ from `fitted` (`name → value`), where it has them.
    pub fn apply_fitted(&mut self, fitted: &std::collections::BTreeMap<String, f64>) {
        let p = &mut self.params;
        for (name, value) in [
            ("alpha", &mut p.alpha),
            ("k1", &mut p.k1),
            ("mu", &mut p.mu),
        ] {
            if let Some(v) = fitted.get(name) {
                *value = *v;
            }
        }
    }

    fn presets(&mut self, ui: &mut Ui, session: &Session, k: usize) {
        ui.horizontal_wrapped(|ui| {
            if ui
                .button("Reset")
                .on_hover_text("the recording's own input and constants")
                .clicked()
            {
                *self = Self::recorded(session, k);
            }
            for (name, params) in TABLE_18 {
                if ui.button(name).clicked() {
                    self.params = params;
                }
            }
            let (t0, t1) = session
                .replay
                .straights
                .get(k)
                .map_or((0.0, 0.0), |s| (s.t0, s.t1));
            let fitted = session.fitted_constants(t0, t1);
            let button = ui
                .add_enabled(!fitted.is_empty(), egui::Button::new("Fitted"))
                .on_hover_text("the constants of the fit (Fit below, or skater fit --save)")
                .on_disabled_hover_text(
                    "no fit for this straight yet (Fit below, or skater fit --save)",
                );
            if button.clicked() {
                self.apply_fitted(&fitted);
            }
            if ui
                .button("Defaults")
                .on_hover_text("the spec's defaults")
                .clicked()
            {
                self.params = Params::default();
            }
        });
    }
}

fn row(ui: &mut Ui, name: &str, value: &mut f64, range: (f64, f64), unit: &str, decimals: usize) {
    let label = ui.label(name);
    // Shown to `decimals` places but kept as they are: a fitted constant applied here stays
    // the fitted value (fixed decimals would round it).
    let mut slider = Slider::new(value, range.0..=range.1)
        .custom_formatter(move |v, _| format!("{v:.decimals$}"))
        .clamping(egui::SliderClamping::Always);
    if !unit.is_empty() {
        slider = slider.suffix(format!(" {unit}"));
    }
    ui.add(slider).labelled_by(label.id);
    ui.end_row();
}

/// What the current run of straight `k` gives, and how it compares with the measurement.
fn results(ui: &mut Ui, session: &mut Session, k: usize, units: Units) {
    let Some(straight) = session.replay.straights.get(k) else {
        ui.label("no straight in this recording");
        return;
    };
    let run = match &straight.run {
        Ok(run) => run,
        Err(e) => {
            ui.colored_label(ui.visuals().error_fg_color, format!("model failed: {e}"));
            return;
        }
    };
    let (Some(first), Some(last)) = (run.samples.first(), run.samples.last()) else {
        ui.label("the model run is empty");
        return;
    };
    let summary = crate::model::Summary::of(run);
    let end_speed = last.vx_b.hypot(last.vy_b);
    ui.label(format!("End speed {}", units.speed(end_speed)));
    if let Some((_, ghost)) = &session.ghost
        && let Some(g) = ghost.samples.last()
    {
        let change = end_speed - g.vx_b.hypot(g.vy_b);
        ui.label(format!(
            "  change from the ghost {}",
            units.speed_delta(change)
        ));
    }
    egui::Grid::new("run").num_columns(2).show(ui, |ui| {
        let mut line = |name: &str, value: String| {
            ui.label(name);
            ui.label(value);
            ui.end_row();
        };
        line("mean speed", units.speed(summary.mean_speed));
        line("distance", format!("{:.2} m", last.y_b - first.y_b));
        line("duration", format!("{:.2} s", last.t - first.t));
        line("mean P_h", format!("{:.0} W", summary.mean_p_h));
        line("mean P_h,abs", format!("{:.0} W", summary.mean_p_h_abs));
        line("mean P_w", format!("{:.0} W", summary.mean_p_w));
    });
    ui.separator();
    ui.strong("Model vs measurement");
    match session.comparison(k) {
        Some(c) if c.samples.iter().any(|&n| n > 0) => {
            egui::Grid::new("residuals")
                .num_columns(3)
                .striped(true)
                .show(ui, |ui| {
                    ui.label("");
                    ui.label("R_j");
                    ui.label("% of range");
                    ui.end_row();
                    let r = c.residuals;
                    let p = c.percent;
                    for (name, value, pct, unit) in [
                        ("x_B", r.x_b, p.x_b, "m"),
                        ("y_B", r.y_b, p.y_b, "m"),
                        ("vx_B", r.vx_b, p.vx_b, "m/s"),
                        ("vy_B", r.vy_b, p.vy_b, "m/s"),
                        ("f_n", r.f_n, p.f_n, "N"),
                    ] {
                        ui.label(name);
                        ui.label(finite(value, unit));
                        ui.label(finite(pct, "%"));
                        ui.end_row();
                    }
                });
            ui.label(format!("J = {}", finite(c.j, "")));
        }
        _ => {
            ui.label("no measurement to compare with on this straight");
        }
    }
}

/// A number with its unit, or a dash where there is none.
fn finite(value: f64, unit: &str) -> String {
    if value.is_finite() {
        format!("{value:.3} {unit}").trim_end().to_owned()
    } else {
        "–".into()
    }
}
