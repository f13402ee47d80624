//! The embedded three-point-mass skater model (thesis chapter 2, as `docs/model.md`
//! specifies it; "spec" in this crate's comments means that file): stroke plans in, body trajectory, ice forces, lean and powers out.
//!
//! Data flow: [`plan::StrokePlan`] → [`schedule::simulate`] → [`simulate::Run`] →
//! [`summary::Summary`].

pub mod double_stance;
pub mod dynamics;
pub mod example;
pub mod plan;
pub mod schedule;
pub mod sensitivity;
pub mod series;
pub mod simulate;
pub mod stance_plan;
pub mod summary;
pub mod upper_body;

pub use plan::{Params, PlanError, Side, StrokePlan};
pub use schedule::{Schedule, simulate};
pub use simulate::{Run, Sample, SimulationError};
pub use summary::Summary;
pub use upper_body::SimulatedUpperBody;
