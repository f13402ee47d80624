//! Double stance (`docs/model-double-stance.md`): around each stroke change both skates on the
//! ice. The primary skate (the stroke whose interval holds `t`) keeps the spec's exact
//! constraints; the secondary skate's ice force `F2` acts on B, either the measured force of
//! that skate (`measured_force`) or a compliant lateral constraint with a linear load transfer
//! (`compliant`). Without overlaps the model is the spec's, bit for bit.

use super::dynamics::Blade;
pub use super::dynamics::{Law, Secondary};
use super::plan::{PlanError, Side, Stroke};
pub use super::stance_plan::{DoubleStance, Overlap, STIFFNESS, SecondForce, Variant};
use crate::numeric::{Ends, bracket_with};
use glam::{DVec2, DVec3};
use serde::Serialize;

/// What a skate's samples say at one time.
#[derive(Clone, Copy, Debug)]
struct SampledSkate {
    f_n: f64,
    lean: f64,
    heading: Option<f64>,
    relative_velocity: Option<DVec2>,
}

impl SecondForce {
    /// The samples at `t`, linear between them, held at the ends.
    fn at(&self, t: f64) -> SampledSkate {
        let Some(b) = bracket_with(self.t.len(), |i| self.t[i], t, Ends::Hold, 0.0) else {
            return SampledSkate {
                f_n: 0.0,
                lean: 0.0,
                heading: None,
                relative_velocity: None,
            };
        };
        let series = |v: &[f64]| (!v.is_empty()).then(|| b.lerp(|i| v[i]));
        let relative_velocity = (!self.relative_velocity.is_empty()).then(|| {
            let [x, y] = b.lerp_each(|i| self.relative_velocity[i]);
            DVec2::new(x, y)
        });
        SampledSkate {
            f_n: series(&self.f_n).unwrap_or(0.0),
            lean: series(&self.lean).unwrap_or(0.0),
            heading: series(&self.heading),
            relative_velocity,
        }
    }
}

/// The secondary skate's outputs at one sample.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct SecondSample {
    pub side: Side,
    /// Its position on the ice, `p_B + r2` (horizontal) [m].
    pub position: [f64; 2],
    /// Its velocity, `v_B + ṙ2` (horizontal) [m/s].
    pub velocity: [f64; 2],
    /// Its ice force `F2` [N] in the rink frame.
    pub force: [f64; 3],
    /// Its local normal force `|F2|` [N].
    pub f_n: f64,
    /// Its lean, `atan2(F2 · n_in2, F2z)`, inward positive [deg].
    pub lean_deg: f64,
    /// Power of `F2` on the body, `F2 · v_B` [W].
    pub p_ext: f64,
    /// The second leg's power `-F2 · ṙ2` [W].
    pub p_h2: f64,
    /// Power lost to its lateral slip, `-F2 · v_S2` [W].
    pub p_slip: f64,
    /// Its lateral slip velocity `n_out2 · v_S2` [m/s].
    pub slip: f64,
}

impl SecondSample {
    pub fn new(
        secondary: &Secondary,
        force: DVec3,
        (p_b, v_b): (DVec2, DVec2),
        w_rate: f64,
    ) -> Self {
        let blade = &secondary.blade;
        let v_b3 = v_b.extend(w_rate);
        let v_s2 = blade.skate_velocity(v_b).extend(0.0);
        let inward = force.truncate().dot(-blade.n_out);
        Self {
            side: blade.side,
            position: (p_b + blade.r.truncate()).to_array(),
            velocity: v_s2.truncate().to_array(),
            force: force.to_array(),
            f_n: force.length(),
            lean_deg: inward.atan2(force.z).to_degrees(),
            p_ext: force.dot(v_b3),
            p_h2: -force.dot(blade.r_dot),
            p_slip: -force.dot(v_s2),
            slip: secondary.slip(v_b),
        }
    }
}

impl DoubleStance {
    /// The secondary skate at time `t` within stroke `k` of `strokes`: the next stroke's skate
    /// after its touchdown, the previous stroke's before its lift-off; `None` in single
    /// stance. `dt` and the total mass `mass` cap the compliant stiffness.
    pub fn secondary(
        &self,
        strokes: &[Stroke],
        k: usize,
        t: f64,
        (dt, mass): (f64, f64),
    ) -> Option<Secondary> {
        // Open intervals: an overlap of zero length is single stance.
        let (other, overlap) = if let Some(o) = k.checked_sub(1).and_then(|j| self.overlaps.get(j))
            && t < o.lift_off
            && o.touchdown < o.lift_off
        {
            (k - 1, o)
        } else {
            let o =
                (self.overlaps.get(k)).filter(|o| t > o.touchdown && o.touchdown < o.lift_off)?;
            (k + 1, o)
        };
        let stroke = strokes.get(other)?;
        let mut blade = Blade::new(stroke.side, stroke.leg_at(t));
        let samples = match other > k {
            true => &overlap.new_force,
            false => &overlap.old_force,
        };
        let sampled = samples.as_ref().map(|f| f.at(t));
        let measured_frame = (sampled.and_then(|s| s.heading))
            .map(|theta| super::dynamics::BladeFrame::new(stroke.side, theta));
        let law = match self.variant {
            Variant::MeasuredForce => {
                let n_out = measured_frame.map_or(blade.n_out, |f| f.n_out);
                Law::Measured {
                    f_n: sampled.map_or(0.0, |s| s.f_n),
                    lean: sampled.map_or(0.0, |s| s.lean),
                    n_in: -n_out,
                }
            }
            Variant::Compliant => {
                // Where the skate's heading and velocity relative to B were measured, its
                // blade is the measured one, not its stroke's series extrapolated.
                if let (Some(frame), Some(relative)) =
                    (measured_frame, sampled.and_then(|s| s.relative_velocity))
                {
                    blade.h = frame.h;
                    blade.n_out = frame.n_out;
                    blade.r_dot = relative.extend(blade.r_dot.z);
                }
                let span = overlap.lift_off - overlap.touchdown;
                let new_share = ((t - overlap.touchdown) / span).clamp(0.0, 1.0);
                // The secondary is the new skate before the change, the old one after it.
                let share = if other > k {
                    new_share
                } else {
                    1.0 - new_share
                };
                Law::Compliant {
                    c: self.stiffness_at(mass, dt),
                    share,
                }
            }
        };
        Some(Secondary { blade, law })
    }

    /// The stiffness used at step `dt`: the stated one, at most `2.5 m / dt` for a body of
    /// mass `m` (RK4 is stable for `c h / m` up to about 2.78).
    pub fn stiffness_at(&self, m: f64, dt: f64) -> f64 {
        self.stiffness.min(2.5 * m / dt)
    }

    /// Checks the overlaps against the strokes: one per change, each containing its change and
    /// within the neighbouring strokes; forces where the variant needs them.
    pub fn validate(&self, strokes: &[Stroke]) -> Result<(), PlanError> {
        let invalid = |field: String, problem: String| PlanError::Invalid { field, problem };
        if !(self.stiffness.is_finite() && self.stiffness > 0.0) {
            return Err(invalid(
                "double_stance.stiffness".into(),
                format!("must be positive, got {}", self.stiffness),
            ));
        }
        let changes = strokes.len().saturating_sub(1);
        if self.overlaps.len() != changes {
            return Err(invalid(
                "double_stance.overlaps".into(),
                format!(
                    "needs one overlap per stroke change ({changes}), got {}",
                    self.overlaps.len()
                ),
            ));
        }
        for (k, o) in self.overlaps.iter().enumerate() {
            let at = |f: &str| format!("double_stance.overlaps[{k}].{f}");
            let (old, new) = (&strokes[k], &strokes[k + 1]);
            let change = old.t1();
            let inside = o.touchdown.is_finite()
                && o.lift_off.is_finite()
                && o.touchdown >= old.t0
                && o.touchdown <= change
                && o.lift_off >= change
                && o.lift_off <= new.t1();
            if !inside {
                return Err(invalid(
                    at("touchdown"),
                    format!(
                        "needs {} ≤ touchdown ≤ {change} ≤ lift_off ≤ {}, got {} and {}",
                        old.t0,
                        new.t1(),
                        o.touchdown,
                        o.lift_off
                    ),
                ));
            }
            for (name, force, needed) in [
                ("new_force", &o.new_force, o.touchdown < change),
                ("old_force", &o.old_force, change < o.lift_off),
            ] {
                match force {
                    Some(f) => {
                        let lengths_match = (f.lean.is_empty() || f.lean.len() == f.t.len())
                            && (f.heading.is_empty() || f.heading.len() == f.t.len())
                            && (f.relative_velocity.is_empty()
                                || f.relative_velocity.len() == f.t.len());
                        let ordered = f.t.windows(2).all(|w| w[0] < w[1]);
                        let finite = (f.t.iter().chain(&f.f_n).chain(&f.lean).chain(&f.heading))
                            .chain(f.relative_velocity.iter().flatten())
                            .all(|x| x.is_finite());
                        if f.t.is_empty()
                            || f.f_n.len() != f.t.len()
                            || !lengths_match
                            || !ordered
                            || !finite
                        {
                            return Err(invalid(
                                at(name),
                                "needs increasing finite times with one f_n (and lean, if any) each"
                                    .into(),
                            ));
                        }
                    }
                    None if needed && self.variant == Variant::MeasuredForce => {
                        return Err(invalid(
                            at(name),
                            "the measured_force variant needs the secondary skate's force".into(),
                        ));
                    }
                    None => {}
                }
            }
        }
        Ok(())
    }
}
