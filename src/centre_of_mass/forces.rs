//! The external forces on the athlete in the rink frame, from the force skates, the lean
//! sensors and the skates' paths (docs/centre-of-mass.md, "The forces").

use crate::compare::measured_velocity;
use crate::model::Side;
use crate::model_input::F_ON;
use crate::recording::{Location, Recording, Track};

/// Longest stretch of missing force samples bridged by linear interpolation [s] (a force
/// skate's dropouts last 0.05–0.3 s); longer ones break the estimate.
pub const FORCE_BRIDGE: f64 = 0.3;

/// Longest stretch of missing skate positions over which the blade's heading is taken from
/// the chord [s] (iGPS gaps reach 1.8 s on a skate).
pub const HEADING_BRIDGE: f64 = 2.0;

/// One skate's measured streams, prepared once.
pub(super) struct SkateStreams<'a> {
    side: Side,
    force: &'a Track<2>,
    lean: &'a Track<1>,
    /// The skate's horizontal velocity (a local quadratic through its positions).
    velocity: Track<2>,
}

/// Why a sample of the forces is missing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Missing {
    Force,
    Lean,
    Heading,
}

/// A skate's stream the estimate needs and the recording lacks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub(super) enum MissingStream {
    #[error("no force skate on the {} skate", .0.name())]
    Force(Side),
    #[error("no lean (roll) of the {} skate", .0.name())]
    Lean(Side),
    #[error("no 3D track of the {} skate (its blade's heading)", .0.name())]
    Track(Side),
}

impl<'a> SkateStreams<'a> {
    /// The streams of `side`'s skate, or the one it lacks.
    pub(super) fn of(rec: &'a Recording, side: Side) -> Result<Self, MissingStream> {
        let force =
            (rec.force.get(&side).filter(|t| !t.is_empty())).ok_or(MissingStream::Force(side))?;
        let lean =
            (rec.lean.get(&side).filter(|t| !t.is_empty())).ok_or(MissingStream::Lean(side))?;
        let positions = (rec.positions(Location::skate(side))).ok_or(MissingStream::Track(side))?;
        Ok(Self {
            side,
            force,
            lean,
            velocity: measured_velocity(positions).0,
        })
    }

    /// The ice's force on this skate at `t` in the rink frame [N]: the normal force `f_n`
    /// along the leaned blade's normal `sin φ n_in + cos φ ẑ`, the lateral force `f_lat`
    /// along the sole's lateral axis `cos φ n_out + sin φ ẑ` (positive outward), and the
    /// ice friction `μ` times the vertical load against the blade's heading (thesis
    /// (1.5.17), with the measured load). `n_out` is the blade's outward normal of
    /// docs/model.md (left of the heading for the left skate, right for the right).
    /// `lean_offset` [°] is added to the measured lean (the estimate's sensitivity to a
    /// lean sensor's bias).
    pub(super) fn force_at(&self, t: f64, mu: f64, lean_offset: f64) -> Result<[f64; 3], Missing> {
        let [f_n, f_lat] = self
            .force
            .interpolate(t, FORCE_BRIDGE)
            .ok_or(Missing::Force)?;
        if f_n.abs() < F_ON && f_lat.abs() < F_ON {
            // An unloaded skate (in the air): no force, whatever its lean and heading.
            return Ok([0.0; 3]);
        }
        let [lean_deg] = self
            .lean
            .interpolate(t, FORCE_BRIDGE)
            .ok_or(Missing::Lean)?;
        let [vx, vy] = (self.velocity)
            .interpolate(t, HEADING_BRIDGE)
            .ok_or(Missing::Heading)?;
        let speed = vx.hypot(vy);
        if speed < 1e-6 {
            return Err(Missing::Heading);
        }
        let h = [vx / speed, vy / speed];
        let n_out = match self.side {
            Side::Left => [-h[1], h[0]],
            Side::Right => [h[1], -h[0]],
        };
        let (sin, cos) = (lean_deg + lean_offset).to_radians().sin_cos();
        let vertical = f_n * cos + f_lat * sin;
        let across = -f_n * sin + f_lat * cos;
        let along = -mu * vertical.max(0.0);
        Ok([
            across * n_out[0] + along * h[0],
            across * n_out[1] + along * h[1],
            vertical,
        ])
    }

    /// The times in [t0, t1] over which this skate's force was bridged (gaps in its samples
    /// longer than 1.5 periods and at most [`FORCE_BRIDGE`]) [s].
    pub(super) fn bridged(&self, t0: f64, t1: f64) -> f64 {
        (self.force.gaps_in(t0, t1).iter())
            .map(|g| g.duration())
            .filter(|d| *d <= FORCE_BRIDGE)
            .sum()
    }
}
