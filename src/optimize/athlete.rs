//! The athlete the optimiser works within: `skater-athlete/1`.

use crate::model::Params;
use serde::{Deserialize, Serialize};

/// The `format` tag of an athlete file.
pub const ATHLETE_FORMAT: &str = "skater-athlete/1";

/// An athlete's constants and limits.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Athlete {
    pub format: String,
    /// Total mass [kg].
    pub mass: f64,
    /// Mass at the skates α [-] (default 0).
    #[serde(default)]
    pub alpha: f64,
    /// Air friction k1 [N s²/m²] (default the model's).
    #[serde(default = "default_k1")]
    pub k1: f64,
    /// Ice friction μ [-] (default the model's).
    #[serde(default = "default_mu")]
    pub mu: f64,
    /// The largest distance from the body point to the skate [m].
    pub leg_max: f64,
    /// The mean leg power P_h the athlete holds over a straight [W].
    pub power_mean: f64,
    /// The largest leg power P_h at any instant [W].
    pub power_peak: f64,
    /// Bounds on the stroke time [s] (default 0.7–2.0).
    #[serde(default)]
    pub stroke_time: Option<(f64, f64)>,
}

fn default_k1() -> f64 {
    Params::default().k1
}

fn default_mu() -> f64 {
    Params::default().mu
}

/// Why an athlete file cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum AthleteError {
    #[error("{at}: {problem}")]
    Json {
        at: String,
        problem: serde_json::Error,
    },
    #[error("format: expected \"{ATHLETE_FORMAT}\", got \"{0}\"")]
    Format(String),
    #[error("{name}: must lie in [{lo}, {hi}], got {value}")]
    Range {
        name: &'static str,
        value: f64,
        lo: f64,
        hi: f64,
    },
}

impl Athlete {
    /// Reads and checks an athlete file's text.
    pub fn parse(text: &str) -> Result<Self, AthleteError> {
        let mut de = serde_json::Deserializer::from_str(text);
        let a: Athlete = serde_path_to_error::deserialize(&mut de).map_err(|e| {
            let at = e.path().to_string();
            AthleteError::Json {
                at,
                problem: e.into_inner(),
            }
        })?;
        if a.format != ATHLETE_FORMAT {
            return Err(AthleteError::Format(a.format));
        }
        let check = |name: &'static str, value: f64, lo: f64, hi: f64| {
            (value.is_finite() && (lo..=hi).contains(&value))
                .then_some(())
                .ok_or(AthleteError::Range {
                    name,
                    value,
                    lo,
                    hi,
                })
        };
        check("mass", a.mass, 20.0, 250.0)?;
        check("alpha", a.alpha, 0.0, 0.4)?;
        check("k1", a.k1, 0.01, 2.0)?;
        check("mu", a.mu, 0.0, 0.05)?;
        check("leg_max", a.leg_max, 0.5, 1.5)?;
        check("power_mean", a.power_mean, 10.0, 3000.0)?;
        check("power_peak", a.power_peak, a.power_mean, 10000.0)?;
        if let Some((lo, hi)) = a.stroke_time {
            check("stroke_time[0]", lo, 0.3, 4.0)?;
            check("stroke_time[1]", hi, lo, 4.0)?;
        }
        Ok(a)
    }

    /// The model's constants for this athlete.
    pub fn params(&self) -> Params {
        Params {
            mass: self.mass,
            alpha: self.alpha,
            k1: self.k1,
            mu: self.mu,
            ..Params::default()
        }
    }
}
