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

    /// Shows the panel for straight `k`; re-runs the model when anything changed. A change
    /// is finished (and the next one keeps this run as its ghost) once no slider is held
    /// and no value is being typed.
    pub fn ui(&mut self, ui: &mut Ui, session: &mut Session, k: usize, units: Units) {
        let before = *self;
        ui.heading("Model");
        self.presets(ui, session, k);
        ui.separator();
        let mut changing = false;
        egui::Grid::new("constants").num_columns(2).show(ui, |ui| {
            let p = &mut self.params;
            for (constant, value) in [
                (&ICE_FRICTION, &mut p.mu),
                (&AIR_FRICTION, &mut p.k1),
                (&MASS_ROW, &mut p.mass),
                (&MASS_DISTRIBUTION, &mut p.alpha),
            ] {
                changing |= constant.row(ui, value);
            }
        });
        ui.checkbox(&mut self.simulate_upper_body, "simulated upper-body motion")
            .on_hover_text(
                "replace the measured height of the upper body by a sine, \
                 w(t) = z_ave (1 + a sin(2π (t − t_d)/T)) (thesis 5.2.3)",
            );
        ui.add_enabled_ui(self.simulate_upper_body, |ui| {
            egui::Grid::new("upper body").num_columns(2).show(ui, |ui| {
                let b = &mut self.upper_body;
                let mut pct = b.amplitude * 100.0;
                changing |= AMPLITUDE.row(ui, &mut pct);
                b.amplitude = pct / 100.0;
                let mut per_stroke = b.period.is_none();
                let label = ui.label("period T").on_hover_text(
                    "period of the up-and-down motion [s]: one stroke's duration, or a fixed \
                     period (thesis 5.2.3)",
                );
                ui.horizontal(|ui| {
                    ui.checkbox(&mut per_stroke, "one stroke");
                    let mut period = b.period.unwrap_or(1.2);
                    let slider = ui
                        .add_enabled(
                            !per_stroke,
                            Slider::new(&mut period, PERIOD.0..=PERIOD.1)
                                .suffix(" s")
                                .fixed_decimals(2),
                        )
                        .labelled_by(label.id);
                    changing |= slider.dragged() || slider.has_focus();
                    b.period = (!per_stroke).then_some(period);
                });
                ui.end_row();
                changing |= PHASE.row(ui, &mut b.phase);
            });
        });
        if *self != before {
            session.set_overrides(k, self.overrides());
        }
        if !changing {
            session.finish_change();
        }
        ui.separator();
        super::stance_panel::stance_ui(ui, session);
        ui.separator();
        results(ui, session, k, units);
    }

    /// Takes α, k1 and μ from `fitted`, where it has them.
    pub fn apply_fitted(&mut self, fitted: &[(crate::fit::Constant, f64)]) {
        self.params = crate::fit::with_fitted(self.params, fitted);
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
                let help = format!(
                    "the constants the thesis fitted to its {} (Table 18): μ {}, k1 {}, α {}",
                    name.trim_start_matches("Table 18, "),
                    params.mu,
                    params.k1,
                    params.alpha
                );
                if ui.button(preset_name(name)).on_hover_text(help).clicked() {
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

/// A Table 18 preset's button: `thesis straight 1`.
fn preset_name(table_name: &str) -> String {
    format!("thesis {}", table_name.trim_start_matches("Table 18, "))
}

/// A model value on the panel: its name in plain words with the thesis symbol, its range,
/// unit and what it is.
struct Constant {
    name: &'static str,
    range: (f64, f64),
    unit: &'static str,
    decimals: usize,
    help: &'static str,
}

const ICE_FRICTION: Constant = Constant {
    name: "ice friction μ",
    range: MU,
    unit: "",
    decimals: 4,
    help: "ice friction coefficient μ [-]: the friction on the gliding blade is μ m g \
           (thesis 2.6, spec: Forces)",
};
const AIR_FRICTION: Constant = Constant {
    name: "air friction k1",
    range: K1,
    unit: "N s²/m²",
    decimals: 3,
    help: "air friction coefficient k1 [N s²/m²]: the drag on the skater is k1 v² (thesis 2.6)",
};
const MASS_ROW: Constant = Constant {
    name: "skater mass m",
    range: MASS,
    unit: "kg",
    decimals: 1,
    help: "total mass of the skater m [kg] (thesis 2.2)",
};
const MASS_DISTRIBUTION: Constant = Constant {
    name: "mass at the skates α",
    range: ALPHA,
    unit: "",
    decimals: 3,
    help: "mass distribution α [-]: the share of the mass at the two skates, α m/2 each, the \
           rest (1 − α) m at the upper body (thesis 2.2)",
};
const AMPLITUDE: Constant = Constant {
    name: "amplitude a",
    range: AMPLITUDE_PCT,
    unit: "% of mean height",
    decimals: 1,
    help: "how far the upper body moves up and down, as a share of its mean height \
           (thesis 5.2.3)",
};
const PHASE: Constant = Constant {
    name: "phase t_d/T",
    range: (0.0, 1.0),
    unit: "",
    decimals: 2,
    help: "when in the stroke the upper body is highest, as a share of the period \
           (thesis 5.2.3)",
};

impl Constant {
    /// A labelled slider row; returns whether the slider is held or its value being typed.
    fn row(&self, ui: &mut Ui, value: &mut f64) -> bool {
        let label = ui.label(self.name).on_hover_text(self.help);
        let decimals = self.decimals;
        // Shown to `decimals` places but kept as they are: a fitted constant applied here
        // stays the fitted value (fixed decimals would round it).
        let mut slider = Slider::new(value, self.range.0..=self.range.1)
            .custom_formatter(move |v, _| format!("{v:.decimals$}"))
            .clamping(egui::SliderClamping::Always);
        if !self.unit.is_empty() {
            slider = slider.suffix(format!(" {}", self.unit));
        }
        let response = ui
            .add(slider)
            .labelled_by(label.id)
            .on_hover_text(self.help);
        ui.end_row();
        response.dragged() || response.has_focus()
    }
}

/// A value of the results with what it is.
fn value_row(ui: &mut Ui, name: &str, value: String, help: &str) {
    ui.label(name).on_hover_text(help);
    ui.label(value).on_hover_text(help);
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
    ui.label(format!("End speed {}", units.speed(end_speed)))
        .on_hover_text("speed of the upper body at the end of the straight in this run");
    if let Some(g) = session.ghost_of(k).and_then(|g| g.samples.last()) {
        let change = end_speed - g.vx_b.hypot(g.vy_b);
        ui.label(format!(
            "  change from the ghost {}",
            units.speed_delta(change)
        ))
        .on_hover_text("end speed now minus the end speed of the run before the last change");
    }
    egui::Grid::new("run").num_columns(2).show(ui, |ui| {
        let speed = "mean speed of the upper body over the straight";
        value_row(ui, "mean speed", units.speed(summary.mean_speed), speed);
        let distance = "how far the upper body went along the straight [m]";
        value_row(
            ui,
            "distance",
            format!("{:.2} m", last.y_b - first.y_b),
            distance,
        );
        let duration = "time the model ran over this straight [s]";
        value_row(
            ui,
            "duration",
            format!("{:.2} s", last.t - first.t),
            duration,
        );
        let help = "mean power the legs put in, P_h = F_leg · ṙ [W] (thesis 5.5.3)";
        value_row(
            ui,
            "leg power P_h",
            format!("{:.0} W", summary.mean_p_h),
            help,
        );
        let help = "mean of the absolute power of each leg movement (extension, sideways, \
                    up-down, turning), P_h,abs [W]: work done and taken back both count \
                    (thesis 5.5.3)";
        value_row(
            ui,
            "leg power, absolute P_h,abs",
            format!("{:.0} W", summary.mean_p_h_abs),
            help,
        );
        let help = "mean power lost to air and ice friction, P_w [W] (thesis 5.5.3)";
        value_row(
            ui,
            "friction loss P_w",
            format!("{:.0} W", summary.mean_p_w),
            help,
        );
    });
    ui.separator();
    ui.strong("Model vs measurement")
        .on_hover_text("how far this run is from what was measured on this straight (thesis 5.2)");
    match session.comparison(k) {
        Some(c) if c.samples.iter().any(|&n| n > 0) => comparison_grid(ui, &c),
        _ => {
            ui.label("no measurement to compare with on this straight");
        }
    }
}

/// The residuals R_j with their Table-23 percentages, and J.
fn comparison_grid(ui: &mut Ui, c: &crate::compare::Comparison) {
    let residual = "mean absolute difference between model and measurement, R_j \
                    (thesis 5.2.5)";
    let percent = "R_j as a share of what was measured, as in thesis Table 23: of the \
                   distance covered for the positions (the straight's length along, the \
                   strokes' width across), of the average value for the speeds and the force";
    egui::Grid::new("residuals")
        .num_columns(3)
        .striped(true)
        .show(ui, |ui| {
            ui.label("");
            ui.label("difference R_j").on_hover_text(residual);
            ui.label("% of measured").on_hover_text(percent);
            ui.end_row();
            let r = c.residuals;
            let p = c.percent;
            for (name, value, pct, unit, what) in [
                ("sideways position x_B", r.x_b, p.x_b, "m", "the upper body's position across the straight"),
                ("position along y_B", r.y_b, p.y_b, "m", "the upper body's position along the straight"),
                ("sideways speed vx_B", r.vx_b, p.vx_b, "m/s", "the upper body's speed across the straight"),
                ("forward speed vy_B", r.vy_b, p.vy_b, "m/s", "the upper body's speed along the straight"),
                ("skate force f_n", r.f_n, p.f_n, "N", "the force on the blade in the plane of the leaned skate, as the instrumented skates measure it"),
            ] {
                ui.label(name).on_hover_text(what);
                ui.label(finite(value, unit)).on_hover_text(residual);
                ui.label(finite(pct, "%")).on_hover_text(percent);
                ui.end_row();
            }
        });
    ui.label(format!("overall misfit J = {}", finite(c.j, "")))
        .on_hover_text(
            "J: the mean squared difference of all five, each divided by its measured RMS \
             (thesis 5.2.2; 0 = a perfect fit); what the fit makes smallest",
        );
}

/// A number with its unit, or a dash where there is none.
fn finite(value: f64, unit: &str) -> String {
    if value.is_finite() {
        format!("{value:.3} {unit}").trim_end().to_owned()
    } else {
        "–".into()
    }
}
