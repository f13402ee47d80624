//! The fastest technique within an athlete's limits (thesis 7.2.3; after Allinger & van
//! den Bogert 1997, for this 3D model): a steady straight of identical strokes whose knobs
//! (start speed, stroke time, blade heading θ, push-off strength, lateral offset at the
//! stroke start, mean height of B and its vertical amplitude) are chosen for the highest
//! mean speed, or the least mean leg power at a given speed, subject at every sample to the
//! leg's reach `|B − S| ≤ leg_max`, the leg power `P_h ≤ power_peak` and a pushing ice
//! (`λ_n ≥ 0`), over the straight to `mean P_h ≤ power_mean`, and to a steady straight (the
//! last stroke ends at the first one's speed, to 1 %).
//!
//! Solved by COBYLA (the `cobyla` crate: Powell's derivative-free method with inequality
//! constraints), from several starts in parallel; the knobs scaled to [0, 1] within their
//! bounds.

pub mod athlete;
pub mod feedback;
mod problem;

pub use athlete::{ATHLETE_FORMAT, Athlete};
pub use problem::{
    Evaluation, Hold, Knobs, Objective, OptimizeOptions, Optimum, StartReport, optimize,
};
