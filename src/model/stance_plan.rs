//! The double stance part of a stroke plan (`docs/model-double-stance.md`): which law the
//! secondary skate follows and the overlaps around each stroke change. Data only; the
//! model's use of it is [`super::double_stance`].

use serde::{Deserialize, Serialize};

/// How the secondary skate acts on the body.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Variant {
    /// Its measured normal force, leaned by its measured lean: an input.
    MeasuredForce,
    /// A stiff, damped lateral-slip law `λ_lat2 = c s2 (n_out2 · v_S2)`, `s2` the skate's
    /// share of the weight, which moves linearly over the overlap: from kinematics alone.
    #[default]
    Compliant,
}

impl Variant {
    pub fn name(self) -> &'static str {
        match self {
            Variant::MeasuredForce => "measured_force",
            Variant::Compliant => "compliant",
        }
    }
}

/// The default lateral stiffness of the compliant law [N s/m].
pub const STIFFNESS: f64 = 2.0e4;

/// The part of a stroke plan that adds double stance.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DoubleStance {
    pub variant: Variant,
    /// The compliant law's lateral stiffness `c` [N s/m] (capped at `2.5 m / dt` for RK4's
    /// stability).
    #[serde(default = "default_stiffness")]
    pub stiffness: f64,
    /// One per stroke change, in order.
    pub overlaps: Vec<Overlap>,
}

fn default_stiffness() -> f64 {
    STIFFNESS
}

/// Both skates on the ice around one stroke change: from the new skate's touchdown to the
/// old skate's lift-off.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Overlap {
    pub touchdown: f64,
    pub lift_off: f64,
    /// The new skate's measured force from its touchdown to the change (`measured_force`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub new_force: Option<SecondForce>,
    /// The old skate's measured force from the change to its lift-off (`measured_force`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub old_force: Option<SecondForce>,
}

/// Samples of a skate's measured normal force and lean.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SecondForce {
    /// Times [s], increasing.
    pub t: Vec<f64>,
    /// Normal force in the plane of the leaned blade [N].
    pub f_n: Vec<f64>,
    /// Lean, inward positive [rad]; empty: upright.
    #[serde(default)]
    pub lean: Vec<f64>,
    /// The skate's heading from its measured velocity, positive outward [rad] (spec
    /// "Measured data → model input"); empty: its stroke's θ series.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub heading: Vec<f64>,
    /// The skate's horizontal velocity relative to B, measured [m/s] (the compliant law's
    /// `ṙ2`); empty: from its stroke's series.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub relative_velocity: Vec<[f64; 2]>,
}
