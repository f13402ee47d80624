//! The legend of the 3D view: what each colour and shape means, and which view option
//! shows it. The off-screen frames list the items shown; the app draws the same list as
//! toggles (one place to show and hide each layer).

use super::palette::{self, Color};
use super::{Frame, Label, ViewOptions};
use crate::recording::Location;
use crate::replay::Replay;
use glam::{Vec2, Vec3};

/// The layers a view can have at all: what the recording holds and what is drawn beside
/// it. The legend lists only these (a recording without LPM has no LPM line to explain).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Present {
    /// A model run of some straight.
    pub model: bool,
    pub igps: bool,
    pub mocap: bool,
    pub lpm: bool,
    /// The run before the last change, drawn as the ghost.
    pub ghost: bool,
    /// A second straight's skater.
    pub second: bool,
}

impl Present {
    /// What `replay` has, with or without a ghost and a second straight.
    pub fn of(replay: &Replay, ghost: bool, second: bool) -> Self {
        let rec = &replay.recording;
        Self {
            model: replay.straights.iter().any(|s| s.run.is_ok()),
            igps: !rec.igps.is_empty(),
            mocap: !rec.mocap.is_empty(),
            lpm: Location::ALL.iter().any(|l| rec.lpm.contains_key(l)),
            ghost,
            second,
        }
    }
}

/// One item of the legend.
pub struct LegendItem {
    /// What it is, in full (the app's toggles).
    pub name: &'static str,
    /// A word or two (in frames).
    pub short: &'static str,
    pub color: Color,
    /// The view option that shows it.
    pub toggle: fn(&mut ViewOptions) -> &mut bool,
    /// Whether a view with these layers has it to show (else it is not listed).
    pub present: fn(&Present) -> bool,
}

/// Every item, in the order listed.
pub const LEGEND: [LegendItem; 10] = [
    LegendItem {
        name: "model: body track (line), skate tracks (band)",
        short: "model tracks",
        color: palette::MODEL_TRACK,
        toggle: |v| &mut v.model_track,
        present: |p| p.model,
    },
    LegendItem {
        name: "iGPS samples (diamonds) and track",
        short: "iGPS",
        color: palette::IGPS,
        toggle: |v| &mut v.igps,
        present: |p| p.igps,
    },
    LegendItem {
        name: "motion-capture markers and tracks",
        short: "mocap",
        color: palette::MOCAP,
        toggle: |v| &mut v.mocap,
        present: |p| p.mocap,
    },
    LegendItem {
        name: "LPM lines",
        short: "LPM",
        color: palette::LPM,
        toggle: |v| &mut v.lpm,
        present: |p| p.lpm,
    },
    LegendItem {
        name: "ice force (arrow) and lean arcs: model green, Xsens magenta",
        short: "ice force, lean",
        color: palette::ICE_FORCE,
        toggle: |v| &mut v.glyphs,
        present: |p| p.model,
    },
    LegendItem {
        name: "leg force (arrow)",
        short: "leg force",
        color: palette::LEG_FORCE,
        toggle: |v| &mut v.leg_force,
        present: |p| p.model,
    },
    LegendItem {
        name: "skater: body, skate on the ice (yellow), swing skate (grey)",
        short: "skater",
        color: palette::BODY,
        toggle: |v| &mut v.skater,
        present: |_| true,
    },
    LegendItem {
        name: "ghost: the run before the last change",
        short: "ghost (before the change)",
        color: palette::GHOST,
        toggle: |v| &mut v.ghost,
        present: |p| p.ghost,
    },
    LegendItem {
        name: "second straight: its skater beside this one, synced (Compare window)",
        short: "second straight",
        color: palette::SECOND_SUIT,
        toggle: |v| &mut v.second,
        present: |p| p.second,
    },
    LegendItem {
        name: "rink: lanes, lane line, finish and 500 m start",
        short: "rink",
        color: palette::LANE_LINE,
        toggle: |v| &mut v.rink_markings,
        present: |_| true,
    },
];

/// Line height of the legend in frames [px].
const LINE: f32 = 24.0;

impl Frame<'_> {
    /// The legend's shown items as screen labels in the bottom left corner: those that are
    /// both `present` and ticked.
    pub(super) fn legend(&mut self, present: &Present) {
        if !self.view.legend {
            return;
        }
        let mut view = *self.view;
        let shown: Vec<&LegendItem> = LEGEND
            .iter()
            .filter(|item| (item.present)(present) && *(item.toggle)(&mut view))
            .collect();
        let n = shown.len();
        for (k, item) in shown.into_iter().enumerate() {
            self.labels.push(Label {
                anchor: Vec3::ZERO,
                // Negative: from the bottom.
                screen: Some(Vec2::new(12.0, -(12.0 + LINE * (n - k) as f32))),
                text: item.short.into(),
                color: opaque(item.color),
            });
        }
    }
}

/// Length of the top view's scale bar [m].
const SCALE_BAR: f32 = 5.0;

impl Frame<'_> {
    /// In the top view, a bar of [`SCALE_BAR`] metres on the ice beside the skater, labelled:
    /// the view's scale.
    pub(super) fn scale_bar(&mut self) {
        if self.view.camera != super::camera::CameraMode::Top || !self.view.legend {
            return;
        }
        let start = Vec3::new(self.body.x + 2.5, self.body.y - 0.5 * SCALE_BAR, 0.01);
        let end = start + Vec3::Y * SCALE_BAR;
        let tick = Vec3::X * 0.3;
        self.lines
            .polyline(&[start - tick, start + tick], 2.0, palette::TEXT);
        self.lines.polyline(&[start, end], 3.0, palette::TEXT);
        self.lines
            .polyline(&[end - tick, end + tick], 2.0, palette::TEXT);
        self.labels.push(Label {
            anchor: (start + end) * 0.5,
            screen: None,
            text: format!("{SCALE_BAR:.0} m"),
            color: palette::TEXT,
        });
    }
}

/// `c` without its transparency (text must be readable).
fn opaque(c: Color) -> Color {
    [c[0], c[1], c[2], 1.0]
}
