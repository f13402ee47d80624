//! Measurement → model input (thesis appendix T and 5.2.3): stroke segmentation, straights,
//! skate heading from skate velocity (as the chords between consecutive samples, then fitted),
//! u and v from the body–skate offset along and across that heading, the rate of v also from
//! the body's velocity (no-slip constraint), w measured or simulated, and a per-stroke
//! weighted least-squares fit of the (T.1.1) series, held to the template of that skate over
//! the session's straights where the stroke's own samples are sparse, giving a stroke plan.

mod prepared;
mod replicates;
mod rows;
mod samples;
mod segmentation;
mod stroke_plans;
mod switching;
mod template;

pub use replicates::noise_again;
pub use samples::BODY_BRIDGE;
pub use segmentation::{CONTACT_HEIGHT, MIN_STROKE, ice_level, straights, stroke_starts};
pub use stroke_plans::stroke_plans;
pub use switching::{Change, F_ON, Stance, SwitchRule, changes};

use crate::model::{Params, Side, SimulatedUpperBody, StrokePlan};
use crate::recording::{Location, Recording, Track};
use prepared::Prepared;
use rows::Coordinate;
use rows::Fitted;
use samples::StrokeSamples;
use serde::Serialize;
use template::{map_onto_template, session_fitted};

/// Where the vertical input `w` comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Vertical {
    /// `w = z_B` from the iGPS body sensor.
    Measured,
    /// The simulated motion of 5.2.3 per stroke; without a mean height of its own, around the
    /// measured mean height, else 1.2 m (Fintelman).
    Simulated(SimulatedUpperBody),
}

/// Which evidence separates the strokes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Segmentation {
    /// Stroke events stored in the recording.
    Events,
    /// Where the two skates' normal forces cross (fig. 33).
    Forces,
    /// Take-off where the active skate's iGPS sensor lifts (fig. 26).
    Kinematics,
}

impl Segmentation {
    /// What separated the strokes, in words.
    pub fn description(self) -> &'static str {
        match self {
            Segmentation::Events => "stored stroke events",
            Segmentation::Forces => "the normal forces' crossing",
            Segmentation::Kinematics => "the skates' take-off",
        }
    }

    /// The best evidence `rec` offers: stored stroke events, else the normal forces where
    /// both skates have them, else the skates' kinematics.
    pub fn best(rec: &Recording) -> Self {
        if !rec.strokes().is_empty() {
            Segmentation::Events
        } else if rec.force.len() == 2 {
            Segmentation::Forces
        } else {
            Segmentation::Kinematics
        }
    }
}

/// How to build the model input.
#[derive(Clone, Copy, Debug)]
pub struct InputOptions {
    /// Where `w` comes from (default [`Vertical::Measured`]).
    pub vertical: Vertical,
    /// Which evidence separates the strokes; `None` (default): stored events if present,
    /// else the normal forces if both skates have them, else the skates' kinematics.
    pub segmentation: Option<Segmentation>,
    /// The constants the plan carries (the model input does not depend on them).
    pub params: Params,
    /// The plan's integration step and sample interval [s] (default 0.01).
    pub dt: f64,
    /// Where the strokes switch and whether both skates act over the overlaps (default:
    /// the crossover, single stance).
    pub stance: Stance,
}

impl InputOptions {
    /// The defaults with constants `params`.
    pub fn new(params: Params) -> Self {
        Self {
            vertical: Vertical::Measured,
            segmentation: None,
            params,
            dt: 0.01,
            stance: Stance::default(),
        }
    }

    /// These options with `stance`.
    pub fn with_stance(self, stance: Stance) -> Self {
        Self { stance, ..self }
    }
}

/// The longest gap [s] the model input interpolates a sensor across: the recording's own,
/// at least 0.05 s.
fn interpolation_gap(rec: &Recording) -> f64 {
    rec.meta.max_gap.max(0.05)
}

/// What went into one stroke's fit.
#[derive(Clone, Debug, Serialize)]
pub struct StrokeFit {
    pub side: Side,
    pub t0: f64,
    pub duration: f64,
    /// Skate samples used for u, v and θ; body samples for w.
    pub skate_samples: usize,
    pub body_samples: usize,
    /// Harmonics of u's series (as many as the shape needs, at most 5).
    pub harmonics: usize,
    /// RMS fit residuals of u, v, w [m] and θ [rad].
    pub rms: [f64; 4],
    /// The stroke's own samples were too sparse for the full series: where they are missing,
    /// the leg extension is the template for this skate.
    pub pooled: bool,
}

/// A straight turned into model input.
#[derive(Clone, Debug)]
pub struct StraightInput {
    pub plan: StrokePlan,
    pub segmentation: Segmentation,
    pub strokes: Vec<StrokeFit>,
}

/// Why no model input could be built.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    #[error("the recording has no {0} data")]
    Missing(&'static str),
    #[error("no strokes found between {t0:.2} and {t1:.2} s")]
    NoStrokes { t0: f64, t1: f64 },
    #[error("stroke at {t0:.2} s ({side}): {problem}")]
    Stroke {
        t0: f64,
        side: &'static str,
        problem: String,
    },
    #[error(transparent)]
    Plan(#[from] crate::model::PlanError),
}

/// Builds the model input of straight [t0, t1], its strokes held to templates of this
/// straight's strokes ([`session_input`] of the one straight).
pub fn straight_input(
    rec: &Recording,
    t0: f64,
    t1: f64,
    options: &InputOptions,
) -> Result<StraightInput, InputError> {
    session_input(rec, &[(t0, t1)], options)
        .pop()
        .expect("one result per span")
}

/// Builds the model input of the straights `spans` of one session, each stroke held to the
/// template of its skate over the strokes of all of them. The rate of v at the stroke ends,
/// which a stroke change turns into speed, is where the sensors see least; a template pooled
/// over the session has less error there, and the same on every straight: a resistance error
/// alike at all speeds, which μ absorbs, where errors differing from straight to straight
/// mimic a speed dependence and bias k1 (measured: v̇ at the ends 0.010 m/s RMS against
/// 0.035 with each straight's own templates). A straight's v enters the template through a
/// gain and an offset of its own ([`map_onto_template`]): a faster straight pushes off faster
/// (the rate of v at take-off moves the body onto the next blade, `v̇ ≈ 2 v_y sin θ`).
/// One result per span.
pub fn session_input(
    rec: &Recording,
    spans: &[(f64, f64)],
    options: &InputOptions,
) -> Vec<Result<StraightInput, InputError>> {
    let mut straights: Vec<Result<Prepared, InputError>> = spans
        .iter()
        .map(|&(t0, t1)| Prepared::new(rec, t0, t1, options))
        .collect();
    // The heading first; then u and v along and across it, v also from its rate, which the
    // no-slip constraint ties to the body's velocity.
    let headings = session_fitted(&straights, Coordinate::Theta, "skate");
    for (p, headings) in straights.iter_mut().flatten().zip(&headings) {
        for (s, heading) in p.samples.iter_mut().zip(headings.iter().flatten()) {
            s.project(&heading.series);
        }
    }
    let us = session_fitted(&straights, Coordinate::U, "skate");
    for ((p, headings), us) in straights.iter_mut().flatten().zip(&headings).zip(&us) {
        let fitted = headings.iter().flatten().zip(us.iter().flatten());
        for (s, (heading, u)) in p.samples.iter_mut().zip(fitted) {
            s.constrain_rates(&heading.series, &u.series);
        }
    }
    map_onto_template(&mut straights);
    let vs = session_fitted(&straights, Coordinate::V, "skate");
    let ws = match options.vertical {
        Vertical::Measured => session_fitted(&straights, Coordinate::Height, "body"),
        Vertical::Simulated(motion) => {
            let mean = || {
                let body = body_track(rec).ok()?;
                Some(body.v.iter().map(|p| p[2]).sum::<f64>() / body.len() as f64)
            };
            let z_ave = motion.z_ave.or_else(mean).unwrap_or(1.2);
            let stroke_w = |s: &StrokeSamples| Fitted {
                series: motion.series(z_ave, s.duration),
                rms: 0.0,
                harmonics: 1,
                pooled: false,
            };
            (straights.iter().flatten())
                .map(|p| Ok(p.samples.iter().map(stroke_w).collect()))
                .collect()
        }
    };
    let mut fitted = headings.into_iter().zip(us).zip(vs).zip(ws);
    (straights.into_iter())
        .map(|p| {
            let p = p?;
            let (((theta, u), v), w) = fitted.next().expect("one fit per prepared straight");
            p.finish(rec, options, [theta, u, v, w])
        })
        .collect()
}

/// The recording's 3D body track (motion capture, else iGPS), which every model input needs.
pub(crate) fn body_track(rec: &Recording) -> Result<&Track<3>, InputError> {
    rec.positions(Location::Body)
        .ok_or(InputError::Missing("iGPS or mocap body"))
}
