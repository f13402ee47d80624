//! The swing skate of a synthetic session: where the skate that is off the ice goes.
//!
//! The model lumps the swing skate into B (spec "Frames, bodies, parameters"), so its path
//! is made up here, as a skater moves it. Everything is relative to B's horizontal position,
//! so the skate travels with the body instead of along its old blade:
//!
//! 1. **Recovery** (the first half of the swing): from lift-off, with the skate's own
//!    velocity relative to B, to a point under the hip ([`UNDER_HIP`]: a little to its own
//!    side and behind B), where it moves forward relative to B.
//! 2. **Forward swing** (the second half): from under the hip to the touchdown that the
//!    model's next stroke of this skate prescribes, arriving with that stroke's velocity.
//!
//! Each half is a cubic Hermite curve (positions and velocities matched at its ends, so the
//! path is smooth through lift-off, the point under the hip and touchdown); the lift is
//! `SWING_LIFT sin²(π s)` over the swing's phase `s`. The horizontal offset from B is held
//! within [`AIR_REACH`] by a smooth saturation, so no skate in the air is ever farther from
//! the body than a leg reaches. Before a skate's first touchdown of a straight and after its
//! last lift-off, the skate hangs under the hip (lifted, moving with B): nothing is
//! extrapolated past the straight's ends.

use crate::model::Side;
use std::f64::consts::PI;

/// Height the swing skate is lifted to [m].
pub const SWING_LIFT: f64 = 0.1;
/// The farthest the swing skate gets from B horizontally [m]: a 1.05 m leg from a hip 0.09 m
/// to the side of B and about 0.7 m above the ice reaches about 0.87 m out with the skate
/// lifted a little; an elite skater's swing skate on a measured straight stays within 0.80 m
/// of the body marker.
pub const AIR_REACH: f64 = 0.85;
/// The point under the hip, relative to B: outward to the skate's own side and behind
/// (along the direction of travel) [m].
const UNDER_HIP: [f64; 2] = [0.12, -0.15];
/// Where the saturation of the reach begins, as a share of it.
const SOFT_START: f64 = 0.8;
/// How fast the reach allowed at a lift-off or touchdown beyond [`AIR_REACH`] (a push-off
/// that ended wide) shrinks to it [s].
const REACH_EASE: f64 = 0.4;
/// A moment of the swing: time [s], position and velocity of the skate relative to B
/// (horizontal) [m, m/s].
#[derive(Clone, Copy, Debug)]
pub struct Relative {
    pub t: f64,
    pub offset: [f64; 2],
    pub velocity: [f64; 2],
}

/// B's horizontal direction of travel (unit vector) from its velocity.
fn forward(body_velocity: [f64; 2]) -> [f64; 2] {
    let speed = body_velocity[0].hypot(body_velocity[1]);
    if speed > 1e-9 {
        [body_velocity[0] / speed, body_velocity[1] / speed]
    } else {
        [0.0, 1.0]
    }
}

/// The point under the hip of `side`'s leg, relative to B moving along `body_velocity`.
pub fn under_hip(side: Side, body_velocity: [f64; 2]) -> [f64; 2] {
    let [fx, fy] = forward(body_velocity);
    // Outward: to the right of the direction of travel for the right skate.
    let right = [fy, -fx];
    let out = match side {
        Side::Left => -UNDER_HIP[0],
        Side::Right => UNDER_HIP[0],
    };
    [
        out * right[0] + UNDER_HIP[1] * fx,
        out * right[1] + UNDER_HIP[1] * fy,
    ]
}

/// The cubic Hermite curve from `a` to `b` at `t` (clamped to `[a.t, b.t]`).
fn hermite(a: &Relative, b: &Relative, t: f64) -> [f64; 2] {
    let d = b.t - a.t;
    let s = if d > 0.0 {
        ((t - a.t) / d).clamp(0.0, 1.0)
    } else {
        1.0
    };
    let (s2, s3) = (s * s, s * s * s);
    let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
    let h10 = s3 - 2.0 * s2 + s;
    let h01 = -2.0 * s3 + 3.0 * s2;
    let h11 = s3 - s2;
    std::array::from_fn(|k| {
        h00 * a.offset[k] + h10 * d * a.velocity[k] + h01 * b.offset[k] + h11 * d * b.velocity[k]
    })
}

/// `offset` with its length saturated smoothly at `reach` (unchanged below
/// `SOFT_START · reach`, never beyond `reach`).
fn saturate(offset: [f64; 2], reach: f64) -> [f64; 2] {
    let r = offset[0].hypot(offset[1]);
    let knee = SOFT_START * reach;
    if r <= knee {
        return offset;
    }
    let band = reach - knee;
    let limited = knee + band * ((r - knee) / band).tanh();
    [offset[0] * limited / r, offset[1] * limited / r]
}

/// The reach allowed at `t` of a swing from `off` to `on`: [`AIR_REACH`], or more just after
/// a lift-off or before a touchdown, where the saturation must leave the end where the ice
/// put it (its knee, `SOFT_START` of the reach, beyond the end's offset), easing to it.
fn reach_at(off: &Relative, on: &Relative, t: f64) -> f64 {
    let wide = |end: &Relative, dt: f64| {
        let needed = end.offset[0].hypot(end.offset[1]) / SOFT_START;
        (needed - AIR_REACH).max(0.0) * (-dt.abs() / REACH_EASE).exp()
    };
    AIR_REACH + wide(off, t - off.t).max(wide(on, on.t - t))
}

/// The swing skate's horizontal offset from B at `t` between lift-off `off` and touchdown
/// `on` of the same skate, and its lift above the ice.
pub fn swing(
    side: Side,
    off: &Relative,
    on: &Relative,
    body_velocity: [f64; 2],
    t: f64,
) -> [f64; 3] {
    let duration = on.t - off.t;
    let middle = Relative {
        t: off.t + 0.5 * duration,
        offset: under_hip(side, body_velocity),
        velocity: if duration > 0.0 {
            std::array::from_fn(|k| (on.offset[k] - off.offset[k]) / duration)
        } else {
            [0.0; 2]
        },
    };
    let offset = if t < middle.t {
        hermite(off, &middle, t)
    } else {
        hermite(&middle, on, t)
    };
    let [x, y] = saturate(offset, reach_at(off, on, t));
    let s = if duration > 0.0 {
        ((t - off.t) / duration).clamp(0.0, 1.0)
    } else {
        0.5
    };
    [x, y, SWING_LIFT * (PI * s).sin().powi(2)]
}

/// The skate hanging under the hip, lifted, where the straight has no lift-off before it or
/// no touchdown after it; `end` is the touchdown after or the lift-off before, which the
/// skate reaches over `swing_time` (a half swing on each side of the hanging).
pub fn hanging(
    side: Side,
    end: Option<&Relative>,
    body_velocity: [f64; 2],
    swing_time: f64,
    t: f64,
) -> [f64; 3] {
    let hip = under_hip(side, body_velocity);
    let held = |t: f64| Relative {
        t,
        offset: hip,
        velocity: [0.0; 2],
    };
    let Some(end) = end else {
        return [hip[0], hip[1], SWING_LIFT];
    };
    let half = 0.5 * swing_time;
    // The skate leaves the hanging point half a swing before its touchdown, or reaches it
    // half a swing after its lift-off.
    let (a, b, s) = if end.t > t {
        let a = held(end.t - half);
        let s = 0.5 + 0.5 * ((t - a.t) / half).clamp(0.0, 1.0);
        (a, *end, s)
    } else {
        let b = held(end.t + half);
        let s = 0.5 * ((t - end.t) / half).clamp(0.0, 1.0);
        (*end, b, s)
    };
    let (off, on) = if end.t > t { (&a, end) } else { (end, &b) };
    let [x, y] = saturate(hermite(&a, &b, t), reach_at(off, on, t));
    [x, y, SWING_LIFT * (PI * s).sin().powi(2)]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(t: f64, offset: [f64; 2], velocity: [f64; 2]) -> Relative {
        Relative {
            t,
            offset,
            velocity,
        }
    }

    #[test]
    fn a_swing_starts_and_ends_where_the_ice_says_and_stays_within_reach() {
        // A right push that ends 0.9 m out (beyond the reach in the air), moving outward at
        // 2 m/s; the touchdown 1.2 s later beside B.
        let off = at(0.0, [0.9, -0.05], [2.0, -0.3]);
        let on = at(1.2, [0.0, 0.0], [-1.2, 0.0]);
        let v_b = [0.0, 9.0];
        let start = swing(Side::Right, &off, &on, v_b, 0.0);
        let end = swing(Side::Right, &off, &on, v_b, 1.2);
        assert!(
            (start[0] - 0.9).abs() < 1e-9 && start[2].abs() < 1e-12,
            "{start:?}"
        );
        assert!(end[0].abs() < 1e-9 && end[1].abs() < 1e-9 && end[2].abs() < 1e-12);
        let mut farthest: f64 = 0.0;
        for k in 0..=1200 {
            let p = swing(Side::Right, &off, &on, v_b, k as f64 * 1e-3);
            farthest = farthest.max(p[0].hypot(p[1]));
        }
        // Within the reach a push-off that ended wide allows, and within the reach in the
        // air after the first part.
        assert!(farthest <= 0.9 / SOFT_START + 1e-9, "{farthest}");
        for k in 400..=1200 {
            let p = swing(Side::Right, &off, &on, v_b, k as f64 * 1e-3);
            assert!(p[0].hypot(p[1]) <= AIR_REACH + 0.01, "{p:?} at {k} ms");
        }
        // Halfway it is under the hip, lifted.
        let mid = swing(Side::Right, &off, &on, v_b, 0.6);
        assert!((mid[0] - 0.12).abs() < 1e-9 && (mid[1] + 0.15).abs() < 1e-9);
        assert!((mid[2] - SWING_LIFT).abs() < 1e-12);
    }

    #[test]
    fn a_skate_before_its_first_touchdown_hangs_under_the_hip_then_swings_in() {
        let on = at(1.0, [-0.05, 0.0], [0.0, 0.0]);
        let v_b = [0.0, 9.0];
        let early = hanging(Side::Left, Some(&on), v_b, 1.2, -3.0);
        assert!((early[0] + 0.12).abs() < 1e-9 && (early[1] + 0.15).abs() < 1e-9);
        let touch = hanging(Side::Left, Some(&on), v_b, 1.2, 1.0);
        assert!(
            (touch[0] + 0.05).abs() < 1e-9 && touch[2].abs() < 1e-12,
            "{touch:?}"
        );
        let none = hanging(Side::Left, None, v_b, 1.2, 0.0);
        assert!((none[2] - SWING_LIFT).abs() < 1e-12);
    }
}
