//! Synthetic sessions and the fit tests' constants, as the tests share them.

#![allow(dead_code)]

use skater::fit::{Bounded, Constant};
use skater::model::Params;
use skater::model::example::SteadyStraight;
use skater::recording::Recording;
use skater::recording::synth::{SynthOptions, synthesize};

/// `straights` straights of the steady recipe at `params` from `seed`, with the sensors'
/// noise, gaps and outliers where `noise`, else exact.
pub fn session(seed: u64, straights: usize, noise: bool, params: Params) -> Recording {
    synthesize(&SynthOptions {
        seed,
        straights,
        noise,
        recipe: SteadyStraight {
            params,
            ..SteadyStraight::default()
        },
        ..SynthOptions::default()
    })
    .expect("synthesizes")
}

/// `straights` exact straights at the spec's constants.
pub fn exact(straights: usize) -> Recording {
    session(1, straights, false, Params::default())
}

/// The model's constants α, k1 and μ with their default bounds: what a fit varies unless
/// told otherwise.
pub fn model_constants() -> Vec<Bounded> {
    Constant::MODEL
        .iter()
        .map(|c| (*c, c.default_bounds()))
        .collect()
}

/// The true value of a fitted constant in `truth` and the tolerance the fit tests give it
/// (α 0.05, k1 5 %, μ 0.001).
pub fn truth_and_tolerance(c: Constant, truth: &Params) -> (f64, f64) {
    match c {
        Constant::Alpha => (truth.alpha, 0.05),
        Constant::K1 => (truth.k1, 0.05 * truth.k1),
        _ => (truth.mu, 0.001),
    }
}
