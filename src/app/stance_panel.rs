//! The model input's stroke change in the model panel: the recorded input (each straight's
//! attached plan), or the input built from the measurement with a switch rule (touchdown,
//! crossover, lift-off, a shift) and, where wanted, double stance (`skater fit --switch …
//! --double-stance …` in the app).

use super::session::Session;
use crate::model::double_stance::{STIFFNESS, Variant};
use crate::model_input::{Stance, SwitchRule};
use egui::Ui;

/// The rules offered, by name.
const RULES: [(&str, SwitchRule); 4] = [
    ("crossover (thesis)", SwitchRule::Crossover),
    ("touchdown", SwitchRule::Touchdown),
    ("lift-off", SwitchRule::LiftOff),
    ("shift", SwitchRule::Shift(0.06)),
];

/// The stroke-change controls; changes rebuild every straight's input and re-run it. A drag
/// of the shift rebuilds once, when it is let go: each rebuild reads the whole session's
/// measurement again (about 30 ms on the bundled one, `bench model_input/session`), which a
/// rebuild per frame of the drag would turn into a stutter.
pub fn stance_ui(ui: &mut Ui, session: &mut Session) {
    let pending = egui::Id::unique("stance while the shift is dragged");
    let mut stance = (ui.data(|d| d.get_temp::<Option<Stance>>(pending))).unwrap_or(session.stance);
    let mut dragging = false;
    let mut measured = stance.is_some();
    ui.horizontal(|ui| {
        ui.label("model input").on_hover_text(
            "the recording's own plan where it has one, or the input built from the \
             measurement (appendix T) with the stroke change below",
        );
        ui.selectable_value(&mut measured, false, "recorded");
        ui.selectable_value(&mut measured, true, "from measurement");
    });
    if !measured {
        stance = None;
    } else {
        let s = stance.get_or_insert_with(Stance::default);
        let name = |rule: SwitchRule| match rule {
            SwitchRule::Shift(_) => "shift",
            r => RULES.iter().find(|(_, x)| *x == r).map_or("?", |(n, _)| n),
        };
        egui::ComboBox::from_label("stroke switch")
            .selected_text(name(s.switch))
            .show_ui(ui, |ui| {
                for (n, rule) in RULES {
                    let same = std::mem::discriminant(&s.switch) == std::mem::discriminant(&rule);
                    if ui.selectable_label(same, n).clicked() && !same {
                        s.switch = rule;
                    }
                }
            })
            .response
            .on_hover_text("where a stroke ends: the new skate lands, the forces cross, the old one lifts, or the crossover moved");
        if let SwitchRule::Shift(shift) = &mut s.switch {
            let slider = egui::Slider::new(shift, -0.2..=0.2)
                .suffix(" s")
                .text("shift");
            dragging = ui.add(slider).dragged();
        }
        let mut variant = s.double.map(|(v, _)| v);
        egui::ComboBox::from_label("double stance")
            .selected_text(variant.map_or("off", Variant::name))
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut variant, None, "off");
                for v in [Variant::Compliant, Variant::MeasuredForce] {
                    ui.selectable_value(&mut variant, Some(v), v.name());
                }
            })
            .response
            .on_hover_text(
                "both skates on the ice from touchdown to lift-off (docs/model-double-stance.md)",
            );
        s.double = variant.map(|v| (v, s.double.map_or(STIFFNESS, |(_, c)| c)));
    }
    if dragging {
        ui.data_mut(|d| d.insert_temp(pending, stance));
    } else {
        ui.data_mut(|d| d.remove::<Option<Stance>>(pending));
        session.set_stance(stance);
    }
}
