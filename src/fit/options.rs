//! How to fit: what is minimised, how the intervals are found, where each segment starts.

use serde::{Deserialize, Serialize};

/// What the fit minimises.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Weighting {
    /// J with unit weights, as the thesis (5.2.2): each variable scaled by its RMS, so the
    /// distance covered (y_B, RMS tens of metres) hardly counts.
    Equal,
    /// J with `w_j = ȳ_j²/σ_j²`: each variable scaled by its measurement noise σ_j (estimated
    /// from the data), so every variable counts as far as it is precise.
    Precision,
}

/// How the intervals are found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Intervals {
    /// From the curvature of J at the optimum (Gauss–Newton: `2 JᵀJ` of the residuals, with
    /// the segments' start offsets profiled out): the quadratic approximation of the profiles.
    Curvature,
    /// From profiles: J along each constant's range with the others (and the start offsets)
    /// re-fitted at every point; exact where J is not quadratic, and a lower point found on
    /// the way restarts the fit from there.
    Profile,
}

/// Where each segment's simulation starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Start {
    /// At the plan's initial state, measured at the segment's first body sample.
    Measured,
    /// At the plan's initial position and speed plus offsets fitted with the constants. The
    /// measured start speed comes from a one-sided local fit at the segment's first sample
    /// (iGPS-grade data: errors of 0.1 m/s and more), and an error there grows linearly in
    /// the position over the whole segment, which the fit would otherwise put on the friction.
    Fitted,
}

/// How to fit.
#[derive(Clone, Copy, Debug)]
pub struct FitOptions {
    /// Starting points of the minimisation: the given start, then points spread over the
    /// bounds (default 3).
    pub starts: usize,
    /// What is minimised (default [`Weighting::Precision`]).
    pub weighting: Weighting,
    /// How the intervals are found (default [`Intervals::Curvature`]: a few dozen runs where
    /// profiles take thousands, and the same intervals where J is near quadratic).
    pub intervals: Intervals,
    /// Where each segment's run starts (default [`Start::Fitted`]).
    pub start: Start,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            starts: 3,
            weighting: Weighting::Precision,
            intervals: Intervals::Curvature,
            start: Start::Fitted,
        }
    }
}

impl FitOptions {
    /// The same options with a single starting point (the refits from an optimum).
    pub(super) fn single(&self) -> Self {
        Self { starts: 1, ..*self }
    }
}
