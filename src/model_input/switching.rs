//! Where a stroke change is (`docs/model-double-stance.md`, "Where the switch is"): around
//! each change the new skate's touchdown, the crossover of the normal forces (the thesis'
//! rule, fig. 33) and the old skate's lift-off, from forces (over `F_ON`) or skate heights;
//! the switch rule picks one of them, and the span between touchdown and lift-off is the
//! double stance.

use super::interpolation_gap;
use super::segmentation::{CONTACT_HEIGHT, ice_level};
use crate::model::Side;
use crate::model::double_stance::{DoubleStance, Overlap, SecondForce, Variant};
use crate::model::plan::Stroke;
use crate::recording::{Location, Recording};
use serde::Serialize;

/// A skate carries load above this normal force [N] (double stance: both loaded; the stroke
/// table's double-stance time and the switch rules' touchdown and lift-off): well above the
/// force skates' noise (42 N RMS, van der Kruk et al. 2016) after a 0.1 s median, well below
/// a gliding skate's load.
pub const F_ON: f64 = 50.0;
/// Half the span of the central difference that gives a skate's heading [s].
const HEADING_SPAN: f64 = 0.02;
/// The farthest a touchdown or lift-off is looked for from its change [s].
const REACH: f64 = 0.5;

/// Which moment of a stroke change ends the old stroke in the plan.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SwitchRule {
    /// When the new skate comes onto the ice.
    Touchdown,
    /// When the new skate's normal force passes the old one's (the thesis' rule).
    #[default]
    Crossover,
    /// When the old skate leaves the ice.
    LiftOff,
    /// The crossover moved by this many seconds, within touchdown and lift-off.
    Shift(f64),
}

/// A switch rule's text that names none.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("`{0}`: expected touchdown, crossover, lift-off or shift=SECONDS")]
pub struct UnknownSwitchRule(pub String);

impl SwitchRule {
    /// `touchdown`, `crossover`, `lift-off` or `shift=SECONDS`.
    pub fn parse(text: &str) -> Result<Self, UnknownSwitchRule> {
        match text.trim() {
            "touchdown" => Ok(Self::Touchdown),
            "crossover" => Ok(Self::Crossover),
            "lift-off" | "liftoff" => Ok(Self::LiftOff),
            other => match other.strip_prefix("shift=").map(str::parse::<f64>) {
                Some(Ok(s)) if s.is_finite() => Ok(Self::Shift(s)),
                _ => Err(UnknownSwitchRule(other.into())),
            },
        }
    }

    pub fn name(self) -> String {
        match self {
            Self::Touchdown => "touchdown".into(),
            Self::Crossover => "crossover".into(),
            Self::LiftOff => "lift-off".into(),
            Self::Shift(s) => format!("shift={s}"),
        }
    }
}

/// How the model input treats the stroke changes: where it switches, and whether both skates
/// act over the overlaps (default: the crossover, single stance: the thesis' model).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Stance {
    pub switch: SwitchRule,
    /// The double-stance variant and its stiffness [N s/m]; `None`: single stance.
    pub double: Option<(Variant, f64)>,
}

/// One stroke change as measured.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Change {
    /// The skate of the new stroke.
    pub side: Side,
    /// The new skate's touchdown [s].
    pub touchdown: f64,
    /// Where the segmentation put the change (the forces' crossover, a stored event, a
    /// take-off) [s].
    pub crossover: f64,
    /// The old skate's lift-off [s].
    pub lift_off: f64,
}

impl Change {
    /// The switch time under `rule`.
    pub fn at(&self, rule: SwitchRule) -> f64 {
        match rule {
            SwitchRule::Touchdown => self.touchdown,
            SwitchRule::Crossover => self.crossover,
            SwitchRule::LiftOff => self.lift_off,
            SwitchRule::Shift(s) => (self.crossover + s).clamp(self.touchdown, self.lift_off),
        }
    }
}

/// Whether a skate is on the ice at a time: from its force, else from its sensor's height.
struct Contact<'a> {
    rec: &'a Recording,
    ice: [Option<f64>; 2],
    max_gap: f64,
}

impl<'a> Contact<'a> {
    fn new(rec: &'a Recording) -> Self {
        let ice = [Side::Left, Side::Right]
            .map(|s| rec.positions(Location::skate(s)).and_then(ice_level));
        Self {
            rec,
            ice,
            max_gap: interpolation_gap(rec),
        }
    }

    /// `Some(on the ice)` where the data say, `None` where they do not.
    fn on(&self, side: Side, t: f64) -> Option<bool> {
        if let Some(force) = self.rec.force.get(&side) {
            return Some(force.interpolate(t, self.max_gap)?[0] >= F_ON);
        }
        let track = self.rec.positions(Location::skate(side))?;
        let p = track.interpolate(t, self.max_gap)?;
        Some(p[2] - self.ice[side.index()]? <= CONTACT_HEIGHT)
    }

    /// From `t` in steps of `step` (negative: backwards) while `side` stays on the ice, at
    /// most `REACH`: the last time it was seen on the ice.
    fn last_on(&self, side: Side, t: f64, step: f64, limit: f64) -> f64 {
        let mut last = t;
        let mut s = t + step;
        while (s - t).abs() <= REACH && (if step > 0.0 { s <= limit } else { s >= limit }) {
            match self.on(side, s) {
                Some(true) => last = s,
                Some(false) => break,
                None => {}
            }
            s += step;
        }
        last
    }
}

/// The changes between the strokes starting at `starts` (the segmentation's, in order, the
/// first at the straight's start), each with its touchdown and lift-off; a change's
/// touchdown lies after the previous change and its lift-off before the next.
pub fn changes(rec: &Recording, starts: &[(f64, Side)], end: f64) -> Vec<Change> {
    let contact = Contact::new(rec);
    let step = 0.002;
    (1..starts.len())
        .map(|k| {
            let (t, side) = starts[k];
            let before = 0.5 * (starts[k - 1].0 + t);
            let after = 0.5 * (t + starts.get(k + 1).map_or(end, |n| n.0));
            Change {
                side,
                touchdown: contact.last_on(side, t, -step, before),
                crossover: t,
                lift_off: contact.last_on(side.other(), t, step, after),
            }
        })
        .collect()
}

/// The double stance of a plan's `strokes` over `changes` (one per stroke change, each
/// clamped into its neighbouring strokes), for `variant`; the measured variant takes each
/// secondary skate's force and lean from `rec`.
pub fn double_stance(
    rec: &Recording,
    strokes: &[Stroke],
    changes: &[Change],
    (variant, stiffness): (Variant, f64),
    dt: f64,
) -> DoubleStance {
    let overlaps = (strokes.windows(2).zip(changes))
        .map(|(pair, c)| {
            let at = pair[0].t1();
            let touchdown = c.touchdown.clamp(pair[0].t0, at);
            let lift_off = c.lift_off.clamp(at, pair[1].t1());
            // Both variants take the skate's measured heading (and the compliant one its
            // velocity relative to B); the measured force is the measured variant's input.
            let measured = |side: Side, a: f64, b: f64| Some(measured_force(rec, side, a, b, dt));
            Overlap {
                touchdown,
                lift_off,
                new_force: measured(pair[1].side, touchdown, at),
                old_force: measured(pair[0].side, at, lift_off),
            }
        })
        .collect();
    DoubleStance {
        variant,
        stiffness,
        overlaps,
    }
}

/// `side`'s measured normal force and lean (radians) over [a, b] every `dt`; zero where it
/// has no force sample near, upright without a lean sensor.
fn measured_force(rec: &Recording, side: Side, a: f64, b: f64, dt: f64) -> SecondForce {
    let max_gap = interpolation_gap(rec);
    let t: Vec<f64> = match ((b - a) / dt).ceil() {
        n if n >= 1.0 => (0..=n as usize)
            .map(|i| a + (b - a) * i as f64 / n)
            .collect(),
        _ => vec![a],
    };
    let force = rec.force.get(&side);
    let f_n = (t.iter())
        .map(|&t| {
            force
                .and_then(|f| f.interpolate(t, max_gap))
                .map_or(0.0, |f| f[0])
        })
        .collect();
    let lean = match rec.lean.get(&side) {
        Some(lean) => (t.iter())
            .map(|&t| {
                lean.interpolate(t, max_gap)
                    .map_or(0.0, |v| v[0].to_radians())
            })
            .collect(),
        None => Vec::new(),
    };
    // Velocities as central differences over ±HEADING_SPAN: the skate's heading, and its
    // velocity relative to the body.
    let velocity = |location: Location, t: f64| {
        let track = rec.positions(location)?;
        let a = track.interpolate(t - HEADING_SPAN, max_gap)?;
        let b = track.interpolate(t + HEADING_SPAN, max_gap)?;
        let h = 2.0 * HEADING_SPAN;
        Some([(b[0] - a[0]) / h, (b[1] - a[1]) / h])
    };
    // Each time's skate velocity once, for its heading and its velocity relative to B.
    let skate: Option<Vec<[f64; 2]>> = (t.iter())
        .map(|&t| velocity(Location::skate(side), t))
        .collect();
    let heading: Option<Vec<f64>> = skate.as_ref().map(|v| {
        (v.iter())
            .map(|&[vx, vy]| match side {
                Side::Left => (-vx).atan2(vy),
                Side::Right => vx.atan2(vy),
            })
            .collect()
    });
    let relative_velocity: Option<Vec<[f64; 2]>> = skate.as_ref().and_then(|v| {
        (v.iter().zip(&t))
            .map(|(s, &t)| {
                let b = velocity(Location::Body, t)?;
                Some([s[0] - b[0], s[1] - b[1]])
            })
            .collect()
    });
    SecondForce {
        t,
        f_n,
        lean,
        heading: heading.unwrap_or_default(),
        relative_velocity: relative_velocity.unwrap_or_default(),
    }
}
