//! A body marker that is not the centre of mass: what lab exports often give (a segment's
//! centre of gravity, a pelvis or sacrum marker), made from the truth so that tests know the
//! centre of mass it departs from.
//!
//! The marker is the truth's B plus an offset that moves with the legs' swing: a share of
//! each leg's skate position relative to B, less that relative position's mean over the
//! straight. Like the right-thigh centre of gravity of the public lab straight, it runs
//! ahead of B while that leg swings forward and behind while it pushes, and on average over
//! the straight it is B (a constant offset is one that no force can tell from B; the
//! centre-of-mass estimate says so).

use crate::model::Side;
use std::fmt;

/// What the stored body stream of a synthetic session follows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BodyMarker {
    /// The truth's B: the centre of mass (what the model's B is).
    #[default]
    CentreOfMass,
    /// The right thigh's centre of gravity (Visual3D's `RTH`): a quarter of the right
    /// skate's swing relative to B.
    RightThigh,
    /// A pelvis (sacrum) marker: a tenth of each skate's swing relative to B.
    Pelvis,
}

impl BodyMarker {
    /// `thigh`, `pelvis` (command line), or `com`.
    pub fn parse(text: &str) -> Option<Self> {
        match text.trim() {
            "com" | "centre-of-mass" => Some(BodyMarker::CentreOfMass),
            "thigh" | "right-thigh" => Some(BodyMarker::RightThigh),
            "pelvis" | "sacrum" => Some(BodyMarker::Pelvis),
            _ => None,
        }
    }

    /// The share of each skate's (left, right) position relative to B that the marker
    /// follows.
    fn shares(self) -> [f64; 2] {
        match self {
            BodyMarker::CentreOfMass => [0.0, 0.0],
            BodyMarker::RightThigh => [0.0, 0.25],
            BodyMarker::Pelvis => [0.1, 0.1],
        }
    }

    /// The marker's positions on the truth's grid from B's and the skates'.
    pub(super) fn positions(self, body: &[[f64; 3]], skates: &[Vec<[f64; 3]>; 2]) -> Vec<[f64; 3]> {
        let shares = self.shares();
        let n = body.len().max(1) as f64;
        let relative = |k: usize, i: usize| -> [f64; 3] {
            std::array::from_fn(|a| skates[k][i][a] - body[i][a])
        };
        let means: [[f64; 3]; 2] = std::array::from_fn(|k| {
            std::array::from_fn(|a| (0..body.len()).map(|i| relative(k, i)[a]).sum::<f64>() / n)
        });
        (0..body.len())
            .map(|i| {
                std::array::from_fn(|a| {
                    body[i][a]
                        + [Side::Left, Side::Right]
                            .iter()
                            .map(|s| {
                                let k = s.index();
                                shares[k] * (relative(k, i)[a] - means[k][a])
                            })
                            .sum::<f64>()
                })
            })
            .collect()
    }
}

impl fmt::Display for BodyMarker {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            BodyMarker::CentreOfMass => crate::recording::CENTRE_OF_MASS,
            BodyMarker::RightThigh => "right thigh centre of gravity",
            BodyMarker::Pelvis => "pelvis",
        })
    }
}
