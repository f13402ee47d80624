//! The legend of the 3D view: what each colour and shape means, and which view option
//! shows it. The off-screen frames list the items shown; the app draws the same list as
//! toggles (one place to show and hide each layer).

use super::palette::{self, Color};
use super::{Frame, Label, ViewOptions};
use glam::{Vec2, Vec3};

/// One item of the legend.
pub struct LegendItem {
    /// What it is, in full (the app's toggles).
    pub name: &'static str,
    /// A word or two (in frames).
    pub short: &'static str,
    pub color: Color,
    /// The view option that shows it.
    pub toggle: fn(&mut ViewOptions) -> &mut bool,
    /// Listed in frames only where a second straight is drawn.
    pub needs_second: bool,
}

/// Every item, in the order listed.
pub const LEGEND: [LegendItem; 10] = [
    LegendItem {
        name: "model: body track (line), skate tracks (band)",
        short: "model tracks",
        color: palette::MODEL_TRACK,
        toggle: |v| &mut v.model_track,
        needs_second: false,
    },
    LegendItem {
        name: "iGPS samples (diamonds) and track",
        short: "iGPS",
        color: palette::IGPS,
        toggle: |v| &mut v.igps,
        needs_second: false,
    },
    LegendItem {
        name: "motion-capture markers and tracks",
        short: "mocap",
        color: palette::MOCAP,
        toggle: |v| &mut v.mocap,
        needs_second: false,
    },
    LegendItem {
        name: "LPM lines",
        short: "LPM",
        color: palette::LPM,
        toggle: |v| &mut v.lpm,
        needs_second: false,
    },
    LegendItem {
        name: "ice force (arrow) and lean arcs: model green, Xsens magenta",
        short: "ice force, lean",
        color: palette::ICE_FORCE,
        toggle: |v| &mut v.glyphs,
        needs_second: false,
    },
    LegendItem {
        name: "leg force (arrow)",
        short: "leg force",
        color: palette::LEG_FORCE,
        toggle: |v| &mut v.leg_force,
        needs_second: false,
    },
    LegendItem {
        name: "skater: body, skate on the ice (yellow), swing skate (grey)",
        short: "skater",
        color: palette::BODY,
        toggle: |v| &mut v.skater,
        needs_second: false,
    },
    LegendItem {
        name: "ghost: the run before the last change",
        short: "ghost (before the change)",
        color: palette::GHOST,
        toggle: |v| &mut v.ghost,
        needs_second: false,
    },
    LegendItem {
        name: "second straight: its skater beside this one, synced (Compare window)",
        short: "second straight",
        color: palette::SECOND_SUIT,
        toggle: |v| &mut v.second,
        needs_second: true,
    },
    LegendItem {
        name: "rink: lanes, lane line, finish and 500 m start",
        short: "rink",
        color: palette::LANE_LINE,
        toggle: |v| &mut v.rink_markings,
        needs_second: false,
    },
];

/// Line height of the legend in frames [px].
const LINE: f32 = 24.0;

impl Frame<'_> {
    /// The legend's shown items as screen labels in the bottom left corner.
    /// `second`: whether a second straight's skater is drawn.
    pub(super) fn legend(&mut self, second: bool) {
        if !self.view.legend {
            return;
        }
        let mut view = *self.view;
        let shown: Vec<&LegendItem> = LEGEND
            .iter()
            .filter(|item| *(item.toggle)(&mut view) && (second || !item.needs_second))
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
