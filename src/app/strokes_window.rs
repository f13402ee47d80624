//! The strokes window: the current straight's stroke table (`skater strokes`: each measured
//! stroke with the model's beside it, the per-side mean ± SD; click a column's name to sort
//! by it, a row to jump to its stroke) and its strokes' curves over 0–100 % of each stroke
//! (left and right in their colours, mean ± SD, measured and model; hovering a curve names
//! its stroke).

use super::command::Request;
use super::session::Session;
use super::stroke_curves::{self, side_color};
use crate::model::{Params, Side};
use crate::model_input::Stance;
use crate::strokes::audit::{Account, StraightAudit, audit_straight};
use crate::strokes::normalised::{self, Quantity};
use crate::strokes::{Figures, SideStatistics, StraightStrokes};
use egui::{RichText, Ui};

/// What the window shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Tab {
    #[default]
    Table,
    Curves,
    Audit,
}

/// A column of the table: the side, the start, or one of the [`Figures`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Column {
    Side,
    Start,
    Figure(usize),
}

/// The window's state.
#[derive(Debug)]
pub struct StrokesWindow {
    pub open: bool,
    pub tab: Tab,
    /// The column the rows are sorted by and whether descending; `None`: in time order.
    pub sort: Option<(Column, bool)>,
    pub quantity: Quantity,
    pub model: bool,
    /// The last audit shown, with what it was made for.
    audit: Option<(AuditKey, Result<StraightAudit, String>)>,
}

/// What an audit depends on: the straight, the input's stance, the constants.
type AuditKey = (usize, Option<Stance>, Params);

impl Default for StrokesWindow {
    fn default() -> Self {
        Self {
            open: false,
            tab: Tab::Table,
            sort: None,
            quantity: Quantity::Speed,
            model: true,
            audit: None,
        }
    }
}

impl StrokesWindow {
    /// The propulsion audit of straight `k` (`skater audit`) at the constants it runs with
    /// and the model panel's stroke change; made again when either changes.
    fn audit(&mut self, ui: &mut Ui, session: &Session, k: usize) {
        let params = (session.overrides.params).unwrap_or_else(|| session.recorded_params(k));
        let key = (k, session.stance, params);
        if self.audit.as_ref().is_none_or(|(made, _)| *made != key) {
            let stance = session.stance.unwrap_or_default();
            let made = audit_straight(session.recording(), k, stance, &params);
            self.audit = Some((key, made.map_err(|e| e.to_string())));
        }
        let Some((_, audit)) = &self.audit else {
            return;
        };
        let a = match audit {
            Ok(a) => a,
            Err(why) => {
                ui.label(format!("no audit: {why}"));
                return;
            }
        };
        ui.label(format!(
            "measured energy taken (Δ(E_kin + E_pot) + air + ice at k1 {}, mu {}) against the model's leg work, on input built from the measurement; J",
            params.k1, params.mu
        ));
        egui::ScrollArea::both().show(ui, |ui| {
            egui::Grid::new("audit").striped(true).show(ui, |ui| {
                for h in ["#", "side", "phase", "span [s]"] {
                    ui.strong(h);
                }
                for (h, _) in Account::default().columns() {
                    ui.strong(h);
                }
                ui.end_row();
                for s in &a.strokes {
                    for p in &s.phases {
                        ui.label(format!("{}", s.index + 1));
                        ui.label(RichText::new(s.side.name()).color(side_color(s.side)));
                        ui.label(p.phase.name());
                        ui.label(format!("{:.2}-{:.2}", p.t0, p.t1));
                        match &p.account {
                            Some(x) => {
                                for (_, v) in x.columns() {
                                    ui.label(format!("{v:.0}"));
                                }
                            }
                            None => {
                                ui.weak("gap");
                            }
                        }
                        ui.end_row();
                    }
                }
            });
            for (name, x) in [("single stance", &a.single), ("double stance", &a.double)] {
                ui.label(format!(
                    "{name}: {:.2} s, required {:.0} J, model {:.0} J, deficit {:.0} J",
                    x.duration, x.required, x.model_leg, x.deficit
                ));
            }
            if let Some(words) = a.missing_force_words() {
                ui.strong(words);
            }
        });
    }
}

/// A figure as the table shows it, by its unit.
impl StrokesWindow {
    /// Shows the window for straight `k` with the cursor at `t`; asks to go to a stroke
    /// clicked.
    /// `area` is the 3D view's, between the panels: the window opens there.
    pub fn ui(
        &mut self,
        ctx: &egui::Context,
        area: egui::Rect,
        session: &Session,
        k: usize,
        t: f64,
    ) -> Option<Request> {
        if !self.open {
            return None;
        }
        let mut open = self.open;
        let mut seek = None;
        egui::Window::new("Strokes")
            .open(&mut open)
            .default_rect(super::dialogs::opening_rect(area, [820.0, 440.0]))
            .show(ctx, |ui| {
                ui.horizontal(|ui| {
                    ui.selectable_value(&mut self.tab, Tab::Table, "Table");
                    ui.selectable_value(&mut self.tab, Tab::Curves, "Curves over the stroke");
                    ui.selectable_value(&mut self.tab, Tab::Audit, "Energy audit");
                });
                ui.separator();
                let table = match session.strokes(k) {
                    None => {
                        ui.label("no straight under the cursor");
                        return;
                    }
                    Some(Err(why)) => {
                        ui.label(format!("no stroke table: {why}"));
                        return;
                    }
                    Some(Ok(table)) => table,
                };
                match self.tab {
                    Tab::Table => seek = self.table(ui, table, t),
                    Tab::Curves => self.curves(ui, session, k, table),
                    Tab::Audit => self.audit(ui, session, k),
                }
            });
        self.open = open;
        seek.map(Request::Seek)
    }

    /// The rows of `table` in the chosen order (indices into its strokes).
    pub fn order(&self, table: &StraightStrokes) -> Vec<usize> {
        let mut rows: Vec<usize> = (0..table.strokes.len()).collect();
        let Some((column, descending)) = self.sort else {
            return rows;
        };
        let key = |i: usize| -> Option<f64> {
            let s = &table.strokes[i].measured;
            match column {
                Column::Side => Some(s.side.index() as f64),
                Column::Start => Some(s.start),
                Column::Figure(f) => s.figures.values()[f],
            }
        };
        // Missing values last whichever way; ties in time order.
        rows.sort_by(|&a, &b| match (key(a), key(b)) {
            (Some(x), Some(y)) => {
                let o = x.total_cmp(&y);
                if descending { o.reverse() } else { o }
            }
            (Some(_), None) => std::cmp::Ordering::Less,
            (None, Some(_)) => std::cmp::Ordering::Greater,
            (None, None) => std::cmp::Ordering::Equal,
        });
        rows
    }

    /// A column's header: its name, clicked to sort by it (again: the other way).
    fn header(&mut self, ui: &mut Ui, column: Column, name: &str, help: &str) {
        let arrow = match self.sort {
            Some((c, true)) if c == column => " (desc)",
            Some((c, false)) if c == column => " (asc)",
            _ => "",
        };
        let button =
            egui::Button::new(RichText::new(format!("{name}{arrow}")).strong()).frame(false);
        if ui
            .add(button)
            .on_hover_text(format!("{help}\nclick to sort by this column"))
            .clicked()
        {
            self.sort = match self.sort {
                Some((c, descending)) if c == column => Some((column, !descending)),
                _ => Some((column, false)),
            };
        }
    }

    fn table(&mut self, ui: &mut Ui, table: &StraightStrokes, t: f64) -> Option<f64> {
        let mut seek = None;
        ui.label(format!(
            "straight {} ({:.2}–{:.2} s), strokes from {}; each stroke's model figures under it; * cut by the straight's ends (left out of the means)",
            crate::numbering::number(table.index), table.t0, table.t1, table.segmentation.description()
        ));
        egui::ScrollArea::both().show(ui, |ui| {
            egui::Grid::new("stroke table")
                .striped(true)
                .spacing([10.0, 2.0])
                .show(ui, |ui| {
                    ui.label("");
                    self.header(ui, Column::Side, "side", "the skate on the ice");
                    self.header(ui, Column::Start, "start [s]", "the stroke's first moment");
                    for (f, reading) in Figures::READINGS.iter().enumerate() {
                        self.header(ui, Column::Figure(f), &reading.heading(), reading.help);
                    }
                    ui.end_row();
                    for i in self.order(table) {
                        let row = &table.strokes[i];
                        let s = &row.measured;
                        let end = s.start + s.figures.duration;
                        let here = s.start <= t && t < end;
                        let mark = if s.complete { "" } else { "*" };
                        let mut cells = vec![
                            RichText::new(format!("{}{mark}", i + 1)),
                            RichText::new(s.side.name()).color(side_color(s.side)),
                            RichText::new(format!("{:.2}", s.start)),
                        ];
                        for (reading, v) in Figures::READINGS.iter().zip(s.figures.values()) {
                            cells.push(RichText::new(reading.format(v)));
                        }
                        let mut clicked = false;
                        for cell in cells {
                            clicked |= ui
                                .selectable_label(here, cell)
                                .on_hover_text("jump to this stroke")
                                .clicked();
                        }
                        ui.end_row();
                        if let Some(m) = &row.model {
                            ui.label("");
                            ui.weak("model");
                            ui.weak(format!("{:.2}", m.start));
                            for (reading, v) in Figures::READINGS.iter().zip(m.figures.values()) {
                                ui.weak(reading.format(v));
                            }
                            ui.end_row();
                        }
                        if clicked {
                            seek = Some(s.start);
                        }
                    }
                    let sides = [("left", Side::Left), ("right", Side::Right)];
                    let mut statistics = vec![("measured", &table.measured)];
                    statistics.extend(table.model.as_ref().map(|m| ("model", m)));
                    for (source, stats) in statistics {
                        for (name, side) in sides {
                            let side_stats: &SideStatistics = match side {
                                Side::Left => &stats.left,
                                Side::Right => &stats.right,
                            };
                            ui.strong(format!("{source} {name}"));
                            ui.label(RichText::new("mean ± SD").color(side_color(side)));
                            ui.label(format!("n = {}", side_stats.count));
                            let (mean, sd) = (side_stats.mean.values(), side_stats.sd.values());
                            for ((f, m), s) in Figures::READINGS.iter().zip(mean).zip(sd) {
                                let text = match (m, s) {
                                    (Some(_), Some(_)) if side_stats.count > 0 => {
                                        format!("{} ± {}", f.format(m), f.format(s))
                                    }
                                    _ => "–".into(),
                                };
                                ui.label(text);
                            }
                            ui.end_row();
                        }
                    }
                });
        });
        seek
    }

    fn curves(&mut self, ui: &mut Ui, session: &Session, k: usize, table: &StraightStrokes) {
        ui.horizontal(|ui| {
            egui::ComboBox::from_label("quantity")
                .selected_text(self.quantity.label())
                .show_ui(ui, |ui| {
                    for q in Quantity::ALL {
                        ui.selectable_value(&mut self.quantity, q, q.label());
                    }
                });
            ui.checkbox(&mut self.model, "model (dashed)");
        });
        let straight = session.replay.straights.get(k);
        let plan = straight.and_then(|s| s.plan.as_ref().ok());
        let run = straight.and_then(|s| s.run.as_ref().ok());
        let overlay = normalised::overlay(
            self.quantity,
            table,
            session.measured_kinematics(),
            run.filter(|_| self.model),
            plan,
        );
        stroke_curves::plot(ui, &overlay);
    }
}
