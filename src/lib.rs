//! skater: van der Kruk's 3D speed-skater model, measured sessions and their replay.
//!
//! The model and data layers here depend on no renderer or UI.

#[cfg(feature = "app")]
pub mod app;
pub mod batch;
pub mod centre_of_mass;
pub mod compare;
pub mod files;
pub mod fit;
pub mod model;
pub mod model_input;
pub mod numbering;
pub mod numeric;
pub mod optimize;
pub mod provenance;
pub mod recording;
#[cfg(feature = "render")]
pub mod render;
pub mod replay;
pub mod report;
#[cfg(feature = "rerun")]
pub mod rerun;
pub mod scene;
pub mod strokes;
pub mod video;
