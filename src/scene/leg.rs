//! A leg of fixed segment lengths from the hip to the skate: two-segment inverse kinematics.
//!
//! The model knows only the upper-body point B and the skates (spec "Frames, bodies,
//! parameters"); the figure around them must never draw a leg that a body cannot have. The
//! thigh and the shank (knee to the ice, boot and blade included) have fixed lengths from the
//! athlete's leg length ([`Proportions`]); the knee is placed where both reach, bent forward
//! along the direction of travel. Where the skate is farther from the hip than the leg
//! reaches, the leg is drawn straight at full length towards it and the rest is a gap that
//! the figure shows as such (a dashed line and a warning), never a longer leg.

use glam::Vec3;

/// The thigh's share of the leg length (hip joint to knee; the shank, knee to the ice with
/// boot and blade, is the rest): Winter's segment lengths, thigh 0.245 H against shank
/// 0.246 H, ankle height 0.039 H and 0.10 m of boot and blade for H = 1.80 m.
pub const THIGH_SHARE: f32 = 0.42;
/// How far the hip joints lie below B [m] (B, the centre of mass of all but the skates, is
/// a little above the hips in the crouched skating posture).
pub const HIP_DROP: f32 = 0.08;
/// Half the distance between the hip joints [m].
pub const HIP_HALF_WIDTH: f32 = 0.09;

/// The segment lengths of one leg [m].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Proportions {
    pub thigh: f32,
    pub shank: f32,
}

impl Proportions {
    /// Thigh and shank of a leg `leg_length` long (hip joint to the ice).
    pub fn of_leg(leg_length: f64) -> Self {
        let leg = leg_length as f32;
        Self {
            thigh: THIGH_SHARE * leg,
            shank: (1.0 - THIGH_SHARE) * leg,
        }
    }

    /// The farthest the leg reaches from the hip [m].
    pub fn reach(&self) -> f32 {
        self.thigh + self.shank
    }
}

/// A leg as drawn: hip, knee and the end of the shank, with the skate it reaches for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Leg {
    pub hip: Vec3,
    pub knee: Vec3,
    /// The end of the shank: the skate's point, or where the straight leg ends short of it.
    pub foot: Vec3,
    /// The skate's point on the ice (or in the air) that the leg reaches for.
    pub skate: Vec3,
    pub proportions: Proportions,
    /// The knee's inner angle [°]: 180 straight.
    pub knee_deg: f32,
    /// How far the skate is beyond the leg's reach [m] (0 where the leg reaches it).
    pub beyond: f32,
}

impl Leg {
    /// The leg from `hip` to `skate`, its knee bent towards `forward` (horizontal unit
    /// vector, the direction of travel).
    pub fn solve(hip: Vec3, skate: Vec3, forward: Vec3, proportions: Proportions) -> Self {
        let Proportions { thigh, shank } = proportions;
        let to_skate = skate - hip;
        let distance = to_skate.length();
        let down = if distance > 1e-6 {
            to_skate / distance
        } else {
            -Vec3::Z
        };
        // The knee bends in the plane of the leg and the direction of travel.
        let bend = (forward - down * forward.dot(down)).normalize_or(down.any_orthonormal_vector());
        let reach = thigh + shank;
        let folded = (thigh - shank).abs();
        let d = distance.clamp(folded, reach);
        // The triangle hip–knee–foot with sides thigh, shank, d.
        let along = (thigh * thigh - shank * shank + d * d) / (2.0 * d.max(1e-6));
        let out = (thigh * thigh - along * along).max(0.0).sqrt();
        let knee = hip + down * along + bend * out;
        let foot = hip + down * d;
        let cos_knee =
            ((thigh * thigh + shank * shank - d * d) / (2.0 * thigh * shank)).clamp(-1.0, 1.0);
        Leg {
            hip,
            knee,
            foot,
            skate,
            proportions,
            knee_deg: cos_knee.acos().to_degrees(),
            beyond: (distance - reach).max(0.0),
        }
    }

    /// The hip's angle between the trunk (towards `shoulders`) and the thigh [°]: 180 where
    /// they lie in one line.
    pub fn hip_deg(&self, shoulders: Vec3) -> f32 {
        (shoulders - self.hip)
            .angle_between(self.knee - self.hip)
            .to_degrees()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: Proportions = Proportions {
        thigh: 0.44,
        shank: 0.61,
    };

    #[test]
    fn a_reachable_skate_gets_a_knee_with_both_segments_at_their_length() {
        let hip = Vec3::new(0.0, 0.0, 0.8);
        let skate = Vec3::new(0.5, -0.1, 0.0);
        let leg = Leg::solve(hip, skate, Vec3::Y, P);
        assert!(((leg.knee - hip).length() - P.thigh).abs() < 1e-5);
        assert!(((leg.foot - leg.knee).length() - P.shank).abs() < 1e-5);
        assert!((leg.foot - skate).length() < 1e-5 && leg.beyond == 0.0);
        // Bent forward, between 0° and 180°.
        assert!(leg.knee.y > 0.0 && leg.knee_deg > 60.0 && leg.knee_deg < 180.0);
    }

    #[test]
    fn a_skate_out_of_reach_gets_a_straight_leg_of_full_length_and_a_gap() {
        let hip = Vec3::new(0.0, 0.0, 1.0);
        let skate = Vec3::new(3.0, 0.0, 0.0);
        let leg = Leg::solve(hip, skate, Vec3::Y, P);
        assert!(((leg.knee - hip).length() - P.thigh).abs() < 1e-5);
        assert!(((leg.foot - leg.knee).length() - P.shank).abs() < 1e-5);
        let gap = (skate - hip).length() - P.reach();
        assert!((leg.beyond - gap).abs() < 1e-5 && (leg.knee_deg - 180.0).abs() < 0.1);
    }

    #[test]
    fn a_skate_at_the_hip_folds_the_leg_without_stretching_it() {
        let hip = Vec3::new(0.0, 0.0, 0.5);
        let leg = Leg::solve(hip, hip, Vec3::Y, P);
        assert!(((leg.knee - hip).length() - P.thigh).abs() < 1e-5);
        assert!(((leg.foot - leg.knee).length() - P.shank).abs() < 1e-5);
        assert!(leg.knee.is_finite() && leg.foot.is_finite());
    }
}
