//! Measurement → model input (thesis appendix T and 5.2.3): stroke segmentation, straights,
//! skate heading from skate velocity (as the chords between consecutive samples, then fitted),
//! u and v from the body–skate offset along and across that heading, the rate of v also from
//! the body's velocity (no-slip constraint), w measured or simulated, and a per-stroke
//! weighted least-squares fit of the (T.1.1) series, held to the template of that skate over
//! the session's straights where the stroke's own samples are sparse, giving a stroke plan.

use crate::model::plan::{FORMAT, Initial, Params, Stroke, StrokePlan};
use crate::model::series::{HARMONICS, Series};
use crate::model::{Side, dynamics::Blade, plan::LegExtension};
use crate::numeric::noise_level;
use crate::recording::{Location, Recording, Track};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;
use std::f64::consts::TAU;

/// Where the vertical input `w` comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Vertical {
    /// `w = z_B` from the iGPS body sensor.
    Measured,
    /// `w(τ) = z_ave + a z_ave sin(2π (τ - t_d)/T)` per stroke (5.2.3), τ the time into the stroke.
    Simulated {
        /// Amplitude `a` as a fraction of `z_ave` (default 0.07).
        amplitude: f64,
        /// Mean height [m]; `None` takes the measured mean, else 1.2 m (Fintelman).
        z_ave: Option<f64>,
        /// Period T [s]; `None` is each stroke's duration.
        period: Option<f64>,
        /// Delay t_d [s]; `None` is a quarter period, which puts the lowest point at the change.
        t_d: Option<f64>,
    },
}

impl Vertical {
    /// The thesis' simulated vertical motion with amplitude `a`: period one stroke, lowest at
    /// the stroke change.
    pub fn simulated(amplitude: f64) -> Self {
        Vertical::Simulated {
            amplitude,
            z_ave: None,
            period: None,
            t_d: None,
        }
    }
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

/// How to build the model input.
#[derive(Clone, Copy, Debug)]
pub struct InputOptions {
    pub vertical: Vertical,
    /// `None`: events if present, else forces if present, else kinematics.
    pub segmentation: Option<Segmentation>,
    pub params: Params,
    pub dt: f64,
}

impl InputOptions {
    pub fn new(params: Params) -> Self {
        Self {
            vertical: Vertical::Measured,
            segmentation: None,
            params,
            dt: 0.01,
        }
    }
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

/// Straights: the straight events if any, else stretches where the body moves within 30° of
/// the y axis with no gap over 2 s, at least 3 s long.
pub fn straights(rec: &Recording) -> Vec<(f64, f64)> {
    let stored = rec.straights();
    if !stored.is_empty() {
        return stored;
    }
    match (rec.igps.get(&Location::Body), rec.lpm.get(&Location::Body)) {
        (Some(b), _) => straights_of(&b.t, |i| [b.v[i][0], b.v[i][1]]),
        (None, Some(b)) => straights_of(&b.t, |i| b.v[i]),
        (None, None) => Vec::new(),
    }
}

fn straights_of(t: &[f64], xy: impl Fn(usize) -> [f64; 2]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut start: Option<usize> = None;
    for i in 1..t.len() {
        let (a, b) = (xy(i - 1), xy(i));
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let along =
            dy.abs() > dx.abs() * 30f64.to_radians().tan().recip() && t[i] - t[i - 1] <= 2.0;
        match (along, start) {
            (true, None) => start = Some(i - 1),
            (false, Some(s)) => {
                out.push((t[s], t[i - 1]));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((t[s], t[t.len() - 1]));
    }
    out.retain(|(a, b)| b - a >= 3.0);
    out
}

/// Stroke starts in [t0, t1] from the given evidence.
pub fn stroke_starts(
    rec: &Recording,
    t0: f64,
    t1: f64,
    how: Segmentation,
) -> Result<Vec<(f64, Side)>, InputError> {
    match how {
        Segmentation::Events => Ok(rec
            .strokes()
            .into_iter()
            .filter(|(t, _)| (t0 - TIME_TOLERANCE..t1).contains(t))
            .collect()),
        Segmentation::Forces => {
            let (Some(left), Some(right)) =
                (rec.force.get(&Side::Left), rec.force.get(&Side::Right))
            else {
                return Err(InputError::Missing("force"));
            };
            let grid: Vec<f64> = left.window(t0 - TIME_TOLERANCE, t1 + TIME_TOLERANCE).t;
            let max_gap = rec.meta.max_gap.max(0.02);
            let active = grid.iter().map(|&t| {
                let (l, r) = (
                    left.interpolate(t, max_gap)?,
                    right.interpolate(t, max_gap)?,
                );
                Some(if l[0] >= r[0] {
                    Side::Left
                } else {
                    Side::Right
                })
            });
            Ok(changes(&grid, active))
        }
        Segmentation::Kinematics => {
            let (Some(left), Some(right)) = (
                rec.igps.get(&Location::LeftSkate),
                rec.igps.get(&Location::RightSkate),
            ) else {
                return Err(InputError::Missing("iGPS skate"));
            };
            let mut lifts: Vec<(f64, Side)> = take_offs(&left.window(t0, t1))
                .into_iter()
                .map(|t| (t, Side::Left))
                .chain(
                    take_offs(&right.window(t0, t1))
                        .into_iter()
                        .map(|t| (t, Side::Right)),
                )
                .collect();
            lifts.sort_by(|a, b| a.0.total_cmp(&b.0));
            // After a skate lifts, the other one's stroke runs; a skate seen lifting twice
            // in a row (the other's take-off fell in a gap) starts nothing new.
            let mut runs: Vec<(f64, Side)> = Vec::new();
            for (t, lifted) in lifts {
                if runs.last().is_none_or(|(_, s)| *s == lifted) {
                    runs.push((t, lifted.other()));
                }
            }
            if let Some(&(_, second)) = runs.first() {
                runs.insert(0, (t0, second.other()));
            }
            Ok(merge_short(runs))
        }
    }
}

/// Take-off times in a skate's track: where its sensor rises `CONTACT_HEIGHT` above the ice
/// level (the 25th percentile of its height) for two samples in a row; the time is the
/// midpoint between the last sample on the ice and the first one lifted when they are close.
fn take_offs(track: &Track<3>) -> Vec<f64> {
    let mut z: Vec<f64> = track.v.iter().map(|p| p[2]).collect();
    if z.len() < 3 {
        return Vec::new();
    }
    z.sort_by(f64::total_cmp);
    let ice = z[z.len() / 4];
    let lifted = |i: usize| track.v[i][2] - ice > CONTACT_HEIGHT;
    (1..track.len() - 1)
        .filter(|&i| !lifted(i - 1) && lifted(i) && lifted(i + 1))
        .map(|i| {
            let (before, at) = (track.t[i - 1], track.t[i]);
            if at - before <= 0.1 {
                0.5 * (before + at)
            } else {
                at
            }
        })
        .collect()
}

/// Sample times this close to a window's edge count as inside [s].
const TIME_TOLERANCE: f64 = 1e-6;

/// Height above the ice level over which a skate sensor counts as lifted [m]: 3σ of iGPS noise.
pub const CONTACT_HEIGHT: f64 = 0.005;
/// Shortest stroke kept by the segmentation [s]; shorter flickers merge into their neighbours.
pub const MIN_STROKE: f64 = 0.3;

/// Start times of runs of the same side.
fn changes(t: &[f64], active: impl Iterator<Item = Option<Side>>) -> Vec<(f64, Side)> {
    let mut runs: Vec<(f64, Side)> = Vec::new();
    for (&time, side) in t.iter().zip(active) {
        let Some(side) = side else { continue };
        if runs.last().is_none_or(|(_, s)| *s != side) {
            runs.push((time, side));
        }
    }
    merge_short(runs)
}

/// Drops runs shorter than `MIN_STROKE` (flicker at a crossing), merging their neighbours.
fn merge_short(mut runs: Vec<(f64, Side)>) -> Vec<(f64, Side)> {
    loop {
        let short =
            (0..runs.len().saturating_sub(1)).find(|&k| runs[k + 1].0 - runs[k].0 < MIN_STROKE);
        let Some(k) = short else { break };
        runs.remove(k);
        runs.dedup_by(|b, a| a.1 == b.1);
    }
    runs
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
            s.project(&heading.0);
        }
    }
    let us = session_fitted(&straights, Coordinate::U, "skate");
    for ((p, headings), us) in straights.iter_mut().flatten().zip(&headings).zip(&us) {
        let fitted = headings.iter().flatten().zip(us.iter().flatten());
        for (s, (heading, u)) in p.samples.iter_mut().zip(fitted) {
            s.constrain_rates(&heading.0, &u.0);
        }
    }
    map_onto_template(&mut straights);
    let vs = session_fitted(&straights, Coordinate::V, "skate");
    let ws = match options.vertical {
        Vertical::Measured => session_fitted(&straights, Coordinate::Height, "body"),
        Vertical::Simulated {
            amplitude,
            z_ave,
            period,
            t_d,
        } => {
            let mean = || {
                let body = body_track(rec).ok()?;
                Some(body.v.iter().map(|p| p[2]).sum::<f64>() / body.len() as f64)
            };
            let z_ave = z_ave.or_else(mean).unwrap_or(1.2);
            let stroke_w = |s: &StrokeSamples| {
                let t = period.unwrap_or(s.duration);
                let mut w = simulated_w(amplitude, z_ave, t, t_d.unwrap_or(t / 4.0));
                w.period = period;
                (w, 0.0, 1, false)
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

/// A straight's strokes with their samples, before their series are fitted.
struct Prepared {
    how: Segmentation,
    samples: Vec<StrokeSamples>,
    /// Time from the first stroke's start to the first body sample, where the plan starts.
    trim: f64,
}

impl Prepared {
    fn new(rec: &Recording, t0: f64, t1: f64, options: &InputOptions) -> Result<Self, InputError> {
        let body = body_track(rec)?;
        let how = options
            .segmentation
            .unwrap_or(if !rec.strokes().is_empty() {
                Segmentation::Events
            } else if rec.force.len() == 2 {
                Segmentation::Forces
            } else {
                Segmentation::Kinematics
            });
        let starts = stroke_starts(rec, t0, t1, how)?;
        let end = body
            .window(t0, t1 + TIME_TOLERANCE)
            .t
            .last()
            .copied()
            .unwrap_or(t1);
        let mut bounds: Vec<(f64, f64, Side)> = starts
            .iter()
            .enumerate()
            .map(|(k, (t, side))| (*t, starts.get(k + 1).map_or(end, |n| n.0), *side))
            .filter(|(a, b, _)| b - a > 1e-9)
            .collect();
        // The simulation starts from the measured body state: where the body sensor missed
        // the first stroke's start, the plan starts at its first body sample.
        let Some(first) = bounds.first_mut() else {
            return Err(InputError::NoStrokes { t0, t1 });
        };
        let start = body.t[body
            .t
            .partition_point(|&t| t < first.0 - TIME_TOLERANCE)
            .min(body.len() - 1)];
        if start >= first.1 {
            return Err(InputError::Stroke {
                t0: first.0,
                side: first.2.name(),
                problem: "no body samples in the first stroke for the initial state".into(),
            });
        }
        let trim = (start - first.0).max(0.0);
        let max_gap = rec.meta.max_gap.max(0.05);
        let noise = Noise::of(rec, body);
        let mut samples: Vec<StrokeSamples> = bounds
            .iter()
            .map(|&(s0, s1, side)| StrokeSamples::new(rec, body, (s0, s1), side, max_gap, noise))
            .collect();
        if samples.len() > 2 {
            let mut others: Vec<f64> = samples[..samples.len() - 1]
                .iter()
                .map(|s| s.duration)
                .collect();
            others.sort_by(f64::total_cmp);
            let median = others[others.len() / 2];
            let last = samples.last_mut().expect("more than two strokes");
            last.nominal = last.duration.max(median);
        }
        Ok(Self { how, samples, trim })
    }

    /// The plan from the fitted series of every stroke.
    fn finish(
        self,
        rec: &Recording,
        options: &InputOptions,
        [theta, u, v, w]: [Result<Vec<Fitted>, InputError>; 4],
    ) -> Result<StraightInput, InputError> {
        let (theta, u, v, w) = (theta?, u?, v?, w?);
        let (mut strokes, fits): (Vec<Stroke>, Vec<StrokeFit>) = (self.samples.iter())
            .zip(theta.into_iter().zip(u).zip(v).zip(w))
            .map(|(s, (((theta, u), v), w))| fit_stroke(s, [theta, u, v, w]))
            .unzip();
        // The first stroke's series keep their shape; the plan starts at the first body sample.
        if self.trim > 0.0 {
            let s = &mut strokes[0];
            for series in [&mut s.u, &mut s.v, &mut s.w, &mut s.theta] {
                *series = series.shifted(self.trim, s.duration);
            }
            s.t0 += self.trim;
            s.duration -= self.trim;
        }
        // Contiguity: each stroke starts exactly where the previous ends.
        for k in 1..strokes.len() {
            strokes[k].t0 = strokes[k - 1].t0 + strokes[k - 1].duration;
        }
        let first = &strokes[0];
        let (p, v) = local_fit(body_track(rec)?, first.t0, VELOCITY_REACH).ok_or_else(|| {
            InputError::Stroke {
                t0: first.t0,
                side: first.side.name(),
                problem: "no body samples around the stroke start for the initial state".into(),
            }
        })?;
        let plan = StrokePlan {
            format: FORMAT.into(),
            params: options.params,
            initial: Initial {
                x: p[0],
                y: p[1],
                vx: v[0],
                vy: v[1],
            },
            dt: options.dt,
            strokes,
        };
        plan.validate()?;
        Ok(StraightInput {
            plan,
            segmentation: self.how,
            strokes: fits,
        })
    }
}

/// The recording's iGPS body track, which every model input needs.
fn body_track(rec: &Recording) -> Result<&Track<3>, InputError> {
    rec.igps
        .get(&Location::Body)
        .filter(|b| !b.is_empty())
        .ok_or(InputError::Missing("iGPS body"))
}

/// The measured leg extension of one stroke: the skate heading θ from the chords between
/// consecutive skate samples, per skate sample its offset from the body (u and v once θ is
/// fitted, [`StrokeSamples::project`]), per body sample the height.
struct StrokeSamples {
    side: Side,
    t0: f64,
    duration: f64,
    /// The stroke's full length: its duration, except for a last stroke that the data cut
    /// short, which takes the median of the others (its series then keep their shape).
    nominal: f64,
    tau: Vec<f64>,
    /// Horizontal skate-minus-body offsets at `tau`.
    offset: Vec<glam::DVec2>,
    u: Vec<f64>,
    v: Vec<f64>,
    /// Chord midpoints and headings.
    theta_tau: Vec<f64>,
    theta_sigma: Vec<f64>,
    theta: Vec<f64>,
    body_tau: Vec<f64>,
    z: Vec<f64>,
    noise: Noise,
    /// Body velocities inside the stroke (local cubics that stay inside it) and their
    /// standard deviations.
    rate_tau: Vec<f64>,
    body_velocity: Vec<glam::DVec2>,
    rate_sigma: Vec<f64>,
    /// One over the body samples each rate's cubic uses.
    rate_share: Vec<f64>,
    /// The rate of v at `rate_tau` that the no-slip constraint gives
    /// ([`StrokeSamples::constrain_rates`]).
    v_rate: Vec<f64>,
    /// v in this stroke as `gain · template + offset` ([`map_onto_template`]).
    v_map: (f64, f64),
}

/// Position noise of the iGPS sensors [m], estimated from the data.
#[derive(Clone, Copy, Debug)]
struct Noise {
    body: f64,
    skate: f64,
    /// Of a skate-minus-body offset.
    offset: f64,
}

impl Noise {
    fn of(rec: &Recording, body: &Track<3>) -> Self {
        let horizontal = |track: &Track<3>| {
            let level = |axis: usize| noise_level(&track.t, |i| track.v[i][axis]);
            (0.5 * (level(0).powi(2) + level(1).powi(2))).sqrt()
        };
        let skates: Vec<f64> = [Location::LeftSkate, Location::RightSkate]
            .iter()
            .filter_map(|l| rec.igps.get(l))
            .map(horizontal)
            .collect();
        let skate = (skates.iter().map(|s| s * s).sum::<f64>() / skates.len().max(1) as f64)
            .sqrt()
            .max(NOISE_FLOOR);
        let body = horizontal(body).max(NOISE_FLOOR);
        Self {
            body,
            skate,
            offset: body.hypot(skate),
        }
    }
}

/// Least position noise assumed [m], so that exact (synthetic) data keep finite weights.
const NOISE_FLOOR: f64 = 1e-4;
/// Reach of the local cubics that give the body velocity for the rate of v [s].
const RATE_REACH: f64 = 0.15;
/// Fewest body samples for such a cubic.
const RATE_SAMPLES: usize = 6;
/// Least standard deviation of a rate of v so found [m/s]: what a cubic misses of the motion
/// over its reach, and the heading's error times the speed.
const RATE_FLOOR: f64 = 0.03;

/// Longest time between two skate samples whose chord gives a heading [s]: two iGPS periods.
const CHORD_SPAN: f64 = 0.07;

impl StrokeSamples {
    fn new(
        rec: &Recording,
        body: &Track<3>,
        (t0, t1): (f64, f64),
        side: Side,
        max_gap: f64,
        noise: Noise,
    ) -> Self {
        let own = rec
            .igps
            .get(&Location::skate(side))
            .map(|s| s.window(t0, t1))
            .unwrap_or_default();
        let mut out = Self {
            side,
            t0,
            duration: t1 - t0,
            nominal: t1 - t0,
            tau: Vec::new(),
            offset: Vec::new(),
            u: Vec::new(),
            v: Vec::new(),
            theta_tau: Vec::new(),
            theta_sigma: Vec::new(),
            theta: Vec::new(),
            body_tau: Vec::new(),
            z: Vec::new(),
            noise,
            rate_tau: Vec::new(),
            body_velocity: Vec::new(),
            rate_sigma: Vec::new(),
            rate_share: Vec::new(),
            v_rate: Vec::new(),
            v_map: (1.0, 0.0),
        };
        // The blade cannot slip sideways, so the skate moves along its heading: the chord
        // between two close samples points along the mean heading between them. Unlike a
        // local derivative it needs no samples beyond the stroke's ends, where the skate lifts
        // (a one-sided fit there turned 1.5 mm of noise into heading errors of 0.01–0.05 rad).
        for (t, p) in own.t.windows(2).zip(own.v.windows(2)) {
            let ((ta, tb), (pa, pb)) = ((t[0], t[1]), (p[0], p[1]));
            if tb - ta > CHORD_SPAN {
                continue;
            }
            let (dx, dy) = (pb[0] - pa[0], pb[1] - pa[1]);
            out.theta_tau.push(0.5 * (ta + tb) - t0);
            out.theta.push(match side {
                Side::Left => (-dx).atan2(dy),
                Side::Right => dx.atan2(dy),
            });
            // Both ends' noise across a chord of length |Δp|.
            out.theta_sigma
                .push(std::f64::consts::SQRT_2 * noise.skate / dx.hypot(dy).max(1e-9));
        }
        for (t, p) in own.t.iter().zip(&own.v) {
            let Some(b) = body.interpolate(*t, max_gap).or_else(|| bridge(body, *t)) else {
                continue;
            };
            out.tau.push(t - t0);
            out.offset.push(glam::DVec2::new(p[0] - b[0], p[1] - b[1]));
        }
        let body_in = body.window(t0, t1);
        out.body_tau = body_in.t.iter().map(|t| t - t0).collect();
        out.z = body_in.v.iter().map(|p| p[2]).collect();
        // The body accelerates smoothly within a stroke but not across a change, so its
        // velocity comes from cubics through this stroke's samples only. Neighbouring
        // estimates share samples: each one's noise variance counts once per sample it uses.
        for &t in &body_in.t {
            let (lo, hi) = (
                body_in.t.partition_point(|&s| s < t - RATE_REACH),
                body_in.t.partition_point(|&s| s <= t + RATE_REACH),
            );
            let near: Vec<usize> = (lo..hi).collect();
            if near.len() < RATE_SAMPLES {
                continue;
            }
            let Some(([x, y, _], gain)) = cubic_at(&body_in, &near, t) else {
                continue;
            };
            out.rate_tau.push(t - t0);
            out.body_velocity.push(glam::DVec2::new(x[1], y[1]));
            let sigma = noise.body * gain * (near.len() as f64).sqrt();
            out.rate_sigma.push(sigma.hypot(RATE_FLOOR));
            out.rate_share.push(1.0 / near.len() as f64);
        }
        out
    }

    /// The rate of v at the body-velocity samples from the no-slip constraint
    /// `n_out·(v_B + ṙ) = 0`, that is `v̇ = u θ̇ - n_out·v_B` (spec, Constraints), with the
    /// fitted heading and u.
    fn constrain_rates(&mut self, theta: &Series, u: &Series) {
        let duration = self.duration;
        self.v_rate = self
            .rate_tau
            .iter()
            .zip(&self.body_velocity)
            .map(|(&tau, velocity)| {
                let (blade, u) = (self.blade(theta, tau), u.eval(tau, duration));
                u.value * blade.leg.theta.rate - blade.n_out.dot(*velocity)
            })
            .collect();
    }

    /// u and v of every skate sample: its offset from the body behind and outside the blade
    /// of the fitted heading `theta` (smooth; a per-sample heading's noise would leak into u
    /// as v δθ, and through the skate mass into the body's motion).
    fn project(&mut self, theta: &Series) {
        (self.u, self.v) = (self.tau.iter().zip(&self.offset))
            .map(|(&tau, d)| {
                let blade = self.blade(theta, tau);
                (-d.dot(blade.h), d.dot(blade.n_out))
            })
            .unzip();
    }

    /// The blade frame at `tau` into the stroke under the fitted heading `theta`.
    fn blade(&self, theta: &Series, tau: f64) -> Blade {
        let theta = theta.eval(tau, self.duration);
        Blade::new(
            self.side,
            LegExtension {
                theta,
                ..LegExtension::default()
            },
        )
    }

    /// A series fitted over the nominal length, its period made explicit where the stroke
    /// is shorter.
    fn explicit(&self, mut s: Series) -> Series {
        if self.nominal != self.duration {
            s.period = Some(s.period.unwrap_or(self.nominal));
        }
        s
    }
}

/// The (T.1.1) series of one coordinate for `stroke`: a least-squares fit to its own rows and
/// to the template for that skate (all its strokes' rows over the straights built together,
/// in stroke-normalised time, fitted together and stretched to this stroke), the template
/// weighted by how much the strokes are seen to differ from it. Strokes repeat closely, so
/// where the sensor missed part of a stroke (iGPS skate coverage is about 67 %) its shape
/// comes from the others, and where it saw the stroke, from its own samples. Also returns the RMS of the
/// value rows' residuals, the harmonics and whether the stroke's own rows were too sparse for
/// the full series (the template filled in).
fn coordinate(
    stroke: &StrokeSamples,
    template: Option<&Template>,
    which: Coordinate,
) -> Option<Fitted> {
    let rows = which.rows(stroke);
    let own = harmonics_for(&rows, stroke.duration);
    let (s, h) = match template {
        None if rows.values.len() < 2 => return None,
        None => fit_series(&rows, stroke.nominal, own),
        Some(template) => {
            let mut combined = template.prior(stroke.nominal, which.map(stroke));
            combined.extend(&rows);
            fit_series(&combined, stroke.nominal, HARMONICS)
        }
    };
    let rms = rows.value_rms(&s, stroke.nominal);
    Some((
        stroke.explicit(s),
        rms,
        h,
        template.is_some() && own < HARMONICS,
    ))
}

/// A coordinate's shape over the straight's strokes of one skate, in stroke-normalised time,
/// and the spread of the strokes about it.
struct Template {
    series: Series,
    /// Between-stroke standard deviations of values and rates (per unit normalised time).
    spread: [f64; 2],
}

/// Points per stroke at which the template enters a stroke's fit.
const TEMPLATE_POINTS: usize = 29;
/// Least between-stroke spread assumed: values [m or rad], rates per normalised time.
const SPREAD_FLOOR: [f64; 2] = [1e-3, 1e-2];

/// The template of `which` for `side`'s strokes: their rows pooled, or both skates'
/// where one skate's leave it short of harmonics (u, v, θ are mirror-symmetric by definition:
/// outward positive). `None` with fewer than two value rows.
fn template(side: Side, all: &[&StrokeSamples], which: Coordinate) -> Option<Template> {
    let pool = |same_side_only: bool| {
        let mut pooled = Rows::default();
        for o in all.iter().filter(|o| !same_side_only || o.side == side) {
            let rows = which.rows(o).unmapped(which.map(o));
            pooled.extend(&rows.normalised(o.nominal));
        }
        pooled
    };
    let mut pooled = pool(true);
    if harmonics_for(&pooled, 1.0) < HARMONICS {
        pooled = pool(false);
    }
    if pooled.values.len() < 2 {
        return None;
    }
    let (series, _) = fit_series(&pooled, 1.0, harmonics_for(&pooled, 1.0));
    // Random-effects spread: what the rows scatter about the template beyond their noise.
    let spread = |rows: &[[f64; 3]], rate: bool, floor: f64| {
        let (mut excess, mut n) = (0.0, 0usize);
        for [t, y, sigma] in rows {
            let jet = series.eval(*t, 1.0);
            let fitted = if rate { jet.rate } else { jet.value };
            excess += (y - fitted).powi(2) - sigma * sigma;
            n += 1;
        }
        (excess / n.max(1) as f64).max(floor * floor).sqrt()
    };
    Some(Template {
        spread: [
            spread(&pooled.values, false, SPREAD_FLOOR[0]),
            spread(&pooled.rates, true, SPREAD_FLOOR[1]),
        ],
        series,
    })
}

impl Template {
    /// The template as prior rows for a stroke of length `nominal`, mapped by `(gain,
    /// offset)`: values and rates at evenly spaced points, with the between-stroke spread as
    /// their standard deviations.
    fn prior(&self, nominal: f64, (gain, offset): (f64, f64)) -> Rows {
        let mut rows = Rows::default();
        for k in 0..TEMPLATE_POINTS {
            let s = k as f64 / (TEMPLATE_POINTS - 1) as f64;
            let jet = self.series.eval(s, 1.0);
            rows.values.push([
                s * nominal,
                gain * jet.value + offset,
                gain * self.spread[0],
            ]);
            rows.rates.push([
                s * nominal,
                gain * jet.rate / nominal,
                gain * self.spread[1] / nominal,
            ]);
        }
        rows
    }
}

/// Least-squares rows of one coordinate's series: values and rates, each `[τ, y, σ]`.
#[derive(Default)]
struct Rows {
    values: Vec<[f64; 3]>,
    rates: Vec<[f64; 3]>,
    /// How many independent observations the rows hold: a rate from a local fit shares its
    /// samples with its neighbours' and counts as one over the samples it uses; a template's
    /// prior rows restate other strokes' rows and count nothing.
    independent: f64,
}

impl Rows {
    fn extend(&mut self, other: &Rows) {
        self.values.extend(&other.values);
        self.rates.extend(&other.rates);
        self.independent += other.independent;
    }

    /// RMS residual of the value rows about `series` over a stroke of `duration`.
    fn value_rms(&self, series: &Series, duration: f64) -> f64 {
        let rss: f64 = (self.values.iter())
            .map(|[t, y, _]| (series.eval(*t, duration).value - y).powi(2))
            .sum();
        (rss / self.values.len().max(1) as f64).sqrt()
    }

    /// The rows of `y` where these are of `gain · y + offset`.
    fn unmapped(mut self, (gain, offset): (f64, f64)) -> Self {
        for [_, y, sigma] in &mut self.values {
            (*y, *sigma) = ((*y - offset) / gain, *sigma / gain);
        }
        for [_, y, sigma] in &mut self.rates {
            (*y, *sigma) = (*y / gain, *sigma / gain);
        }
        self
    }

    /// The same rows in stroke-normalised time `τ / nominal`.
    fn normalised(mut self, nominal: f64) -> Self {
        for [tau, _, _] in &mut self.values {
            *tau /= nominal;
        }
        for [tau, rate, sigma] in &mut self.rates {
            *tau /= nominal;
            *rate *= nominal;
            *sigma *= nominal;
        }
        self
    }
}

/// Rounds of fitting each straight's v to its skates' templates over the session.
const MAP_ROUNDS: usize = 3;

/// Finds for every straight the gain and offsets that map the skates' session templates of v
/// onto its strokes' rows ([`straight_map`]), the templates pooled anew from the rows so
/// mapped back each round. The gain
/// comes mostly from the middle of the strokes, which the sensors see best, and carries the
/// template's shape, pooled over the whole session, to the stroke ends.
fn map_onto_template(straights: &mut [Result<Prepared, InputError>]) {
    for _ in 0..MAP_ROUNDS {
        let templates = session_templates(straights, Coordinate::V);
        for p in straights.iter_mut().flatten() {
            let Some((gain, offsets)) = straight_map(&templates, &p.samples) else {
                continue;
            };
            for s in &mut p.samples {
                s.v_map = (gain, offsets[usize::from(s.side == Side::Right)]);
            }
        }
    }
}

/// The gain (one for both skates: the straight's speed sets both push-offs) and the offsets
/// (one per skate) that best map the skates' `templates` of v onto the rows of `strokes`, in
/// weighted least squares: `v = gain · g + offset`, `v̇ = gain · ġ`. `None` where the rows do
/// not determine them or the gain is not positive.
fn straight_map(
    templates: &[Option<Template>; 2],
    strokes: &[StrokeSamples],
) -> Option<(f64, [f64; 2])> {
    use nalgebra::{Matrix3, Vector3};
    let (mut n, mut r) = (Matrix3::<f64>::zeros(), Vector3::<f64>::zeros());
    for stroke in strokes {
        let right = usize::from(stroke.side == Side::Right);
        let Some(template) = &templates[right] else {
            continue;
        };
        let rows = Coordinate::V.rows(stroke);
        let at = |t: f64| template.series.eval(t / stroke.nominal, 1.0);
        let mut add = |x: Vector3<f64>, y: f64, sigma: f64| {
            let w = 1.0 / (sigma * sigma);
            n += w * x * x.transpose();
            r += w * y * x;
        };
        for [t, y, sigma] in rows.values {
            let mut x = Vector3::new(at(t).value, 0.0, 0.0);
            x[1 + right] = 1.0;
            add(x, y, sigma);
        }
        for [t, y, sigma] in rows.rates {
            add(
                Vector3::new(at(t).rate / stroke.nominal, 0.0, 0.0),
                y,
                sigma,
            );
        }
    }
    // A skate without rows leaves its offset undetermined: pin it at zero.
    for k in 1..3 {
        if n[(k, k)] == 0.0 {
            n[(k, k)] = 1.0;
        }
    }
    let map = n.try_inverse()? * r;
    (map[0] > 0.0 && map.iter().all(|x| x.is_finite())).then_some((map[0], [map[1], map[2]]))
}

/// The left and right skates' templates of `which` over every prepared straight's strokes.
fn session_templates(
    straights: &[Result<Prepared, InputError>],
    which: Coordinate,
) -> [Option<Template>; 2] {
    let all: Vec<&StrokeSamples> = (straights.iter().flatten())
        .flat_map(|p| &p.samples)
        .collect();
    [Side::Left, Side::Right].map(|side| template(side, &all, which))
}

/// Coordinate `which` of every stroke of every prepared straight, each with its skate's
/// template over all of them; `sensor` names the samples a stroke lacks when it cannot be
/// fitted. A straight with such a stroke gets the error (and later fails with it).
fn session_fitted(
    straights: &[Result<Prepared, InputError>],
    which: Coordinate,
    sensor: &str,
) -> Vec<Result<Vec<Fitted>, InputError>> {
    let templates = session_templates(straights, which);
    (straights.iter().flatten())
        .map(|p| {
            (p.samples.iter())
                .map(|s| {
                    let template = templates[usize::from(s.side == Side::Right)].as_ref();
                    coordinate(s, template, which).ok_or_else(|| too_few(s, sensor))
                })
                .collect()
        })
        .collect()
}

/// The measured coordinates of a stroke.
#[derive(Clone, Copy)]
enum Coordinate {
    U,
    V,
    Theta,
    Height,
}

impl Coordinate {
    /// This coordinate in `stroke` as `gain · template + offset`: the straight's own for v
    /// ([`map_onto_template`]), else the template itself.
    fn map(self, stroke: &StrokeSamples) -> (f64, f64) {
        match self {
            Coordinate::V => stroke.v_map,
            _ => (1.0, 0.0),
        }
    }

    /// The stroke's rows for this coordinate, times into the stroke.
    fn rows(self, x: &StrokeSamples) -> Rows {
        let values = |tau: &[f64], y: &[f64], sigma: &dyn Fn(usize) -> f64| -> Vec<[f64; 3]> {
            (tau.iter().zip(y).enumerate())
                .map(|(i, (&t, &y))| [t, y, sigma(i)])
                .collect()
        };
        let (values, rates, shares) = match self {
            Coordinate::U => (values(&x.tau, &x.u, &|_| x.noise.offset), Vec::new(), 0.0),
            Coordinate::V => (
                values(&x.tau, &x.v, &|_| x.noise.offset),
                values(&x.rate_tau, &x.v_rate, &|i| x.rate_sigma[i]),
                x.rate_share.iter().sum(),
            ),
            Coordinate::Theta => (
                values(&x.theta_tau, &x.theta, &|i| x.theta_sigma[i]),
                Vec::new(),
                0.0,
            ),
            Coordinate::Height => (
                values(&x.body_tau, &x.z, &|_| x.noise.body),
                Vec::new(),
                0.0,
            ),
        };
        Rows {
            independent: values.len() as f64 + shares,
            values,
            rates,
        }
    }
}

fn too_few(s: &StrokeSamples, what: &str) -> InputError {
    InputError::Stroke {
        t0: s.t0,
        side: s.side.name(),
        problem: format!(
            "too few {what} samples in the stroke and in the other strokes of this skate"
        ),
    }
}

/// A fitted coordinate: its series, the RMS residual of its values, its harmonics and whether
/// the template filled in for sparse samples ([`coordinate`]).
type Fitted = (Series, f64, usize, bool);

/// One stroke's input from its fitted θ, u, v and w.
fn fit_stroke(
    s: &StrokeSamples,
    [
        (theta, theta_rms, _, _),
        (u, u_rms, harmonics, pooled_u),
        (v, v_rms, _, _),
        (w, w_rms, _, pooled_w),
    ]: [Fitted; 4],
) -> (Stroke, StrokeFit) {
    let stroke = Stroke {
        side: s.side,
        t0: s.t0,
        duration: s.duration,
        u,
        v,
        w,
        theta,
    };
    let fit = StrokeFit {
        side: s.side,
        t0: s.t0,
        duration: s.duration,
        skate_samples: s.tau.len(),
        body_samples: s.body_tau.len(),
        harmonics,
        rms: [u_rms, v_rms, w_rms, theta_rms],
        pooled: pooled_u || pooled_w,
    };
    (stroke, fit)
}

/// The simulated vertical motion (5.2.3) as a (T.1.1) series with period `period`:
/// `z_ave + a z_ave sin(2π (τ - t_d)/T)`, expanded as
/// `sin(2πτ/T) cos φ - cos(2πτ/T) sin φ` with `φ = 2π t_d / T`.
pub fn simulated_w(amplitude: f64, z_ave: f64, period: f64, t_d: f64) -> Series {
    let phi = TAU * t_d / period;
    let mut w = Series::constant(z_ave);
    w.a[0] = amplitude * z_ave * phi.cos();
    w.b[0] = -amplitude * z_ave * phi.sin();
    w.period = Some(period);
    w
}

/// Harmonics that `rows` over a stroke of `duration` support: at most 5, with 1.5 rows per
/// parameter, and no harmonic whose half period fits inside the largest stretch without rows
/// (which would let the fit swing freely there).
fn harmonics_for(rows: &Rows, duration: f64) -> usize {
    let count = rows.values.len() + rows.rates.len();
    let by_count = (count * 2 / 3).saturating_sub(2) / 2;
    let mut edges: Vec<f64> = [0.0, duration]
        .into_iter()
        .chain(rows.values.iter().chain(&rows.rates).map(|r| r[0]))
        .collect();
    edges.sort_by(f64::total_cmp);
    let stretch = edges.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
    let by_gap = (duration / (2.0 * stretch.max(1e-9))).floor() as usize;
    by_count.min(by_gap).min(HARMONICS)
}

/// Weighted least-squares fit of (T.1.1) to `rows` with period T or 2T and up to `harmonics`
/// harmonics, the combination chosen by the Bayesian information criterion
/// `m ln(χ²/n) + p ln m` over the `n` rows, `m` of them independent: noise does not buy
/// harmonics, real shape does (a coordinate that stays constant keeps two parameters, the late
/// push its four). Returns the series and its harmonics.
fn fit_series(rows: &Rows, duration: f64, harmonics: usize) -> (Series, usize) {
    let n = (rows.values.len() + rows.rates.len()).max(1) as f64;
    let m = rows.independent.max(1.0);
    // Exact fits (noise-free data) tie instead of racing on rounding.
    let scale = rows
        .values
        .iter()
        .map(|[_, y, s]| (y / s).powi(2))
        .sum::<f64>()
        / n;
    let bic = |chi2: f64, h: usize| {
        m * (chi2 / n + 1e-24 * (1.0 + scale)).ln() + (2 + 2 * h) as f64 * m.ln()
    };
    (0..=harmonics)
        .flat_map(|h| {
            [duration, 2.0 * duration].map(|period| (h, fit_with_period(rows, duration, period, h)))
        })
        .min_by(|(ha, a), (hb, b)| bic(a.1, *ha).total_cmp(&bic(b.1, *hb)))
        .map(|(h, (series, _))| (series, h))
        .expect("candidates")
}

/// The fit with one period and number of harmonics: the series and its weighted residual sum
/// of squares χ².
fn fit_with_period(rows: &Rows, duration: f64, period: f64, harmonics: usize) -> (Series, f64) {
    let cols = 2 + 2 * harmonics;
    // Basis functions of (T.1.1) and their time derivatives.
    let basis = |t: f64, j: usize, rate: bool| -> f64 {
        match (j, rate) {
            (0, false) => 1.0,
            (0, true) => 0.0,
            (1, false) => t,
            (1, true) => 1.0,
            _ => {
                let w = TAU * ((j - 2) / 2 + 1) as f64 / period;
                let (sin, cos) = (w * t).sin_cos();
                match ((j - 2).is_multiple_of(2), rate) {
                    (true, false) => sin,
                    (true, true) => w * cos,
                    (false, false) => cos,
                    (false, true) => -w * sin,
                }
            }
        }
    };
    let all: Vec<([f64; 3], bool)> = (rows.values.iter().map(|r| (*r, false)))
        .chain(rows.rates.iter().map(|r| (*r, true)))
        .collect();
    let a = DMatrix::from_fn(all.len(), cols, |i, j| {
        let ([t, _, sigma], rate) = all[i];
        basis(t, j, rate) / sigma
    });
    let b = DVector::from_iterator(all.len(), all.iter().map(|([_, y, s], _)| y / s));
    let coef = a
        .clone()
        .svd(true, true)
        .solve(&b, 1e-12)
        .unwrap_or_else(|_| DVector::zeros(cols));
    let mut s = Series::constant(coef[0]);
    s.c1 = coef[1];
    for k in 0..harmonics {
        s.a[k] = coef[2 + 2 * k];
        s.b[k] = coef[3 + 2 * k];
    }
    s.period = (period != duration).then_some(period);
    (s, (&a * &coef - b).norm_squared())
}

/// The recording with white noise of each iGPS track's own level (per axis, estimated from
/// the data) added once more, seeded: a replicate of the measurement for seeing how far the
/// model input, and what is fitted with it, moves with the noise (see
/// [`crate::fit::widen_to_input_spread`]).
pub fn noise_again(rec: &Recording, seed: u64) -> Recording {
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
    let mut out = rec.clone();
    for track in out.igps.values_mut() {
        for axis in 0..3 {
            let sigma = noise_level(&track.t, |i| track.v[i][axis]);
            let Ok(noise) = Normal::new(0.0, sigma) else {
                continue;
            };
            for p in &mut track.v {
                p[axis] += noise.sample(&mut rng);
            }
        }
    }
    out
}

/// Reach of the local fits that differentiate positions [s].
const VELOCITY_REACH: f64 = 0.15;

/// Longest body-sensor gap bridged to pair a skate sample with a body position [s]. The upper
/// body moves smoothly (a sway of one stroke pair), so a local cubic through the samples on
/// both sides holds it to a few millimetres over such a gap; the skate, which lands and lifts,
/// is never bridged.
pub const BODY_BRIDGE: f64 = 0.6;

/// Body position at `t` inside a gap of at most `BODY_BRIDGE`, from a local cubic through the
/// samples on both sides.
fn bridge(body: &Track<3>, t: f64) -> Option<[f64; 3]> {
    let i = body.t.partition_point(|&s| s < t);
    let (before, after) = (body.t.get(i.checked_sub(1)?)?, body.t.get(i)?);
    if after - before > BODY_BRIDGE {
        return None;
    }
    let near: Vec<usize> = (i.saturating_sub(4)..(i + 4).min(body.len())).collect();
    cubic_at(body, &near, t).map(|(fit, _)| fit.map(|[value, _]| value))
}

/// Value and rate of each coordinate at `t` from a least-squares cubic in time through the
/// samples `near` (at least four), and the rate's standard deviation per unit position noise.
fn cubic_at(track: &Track<3>, near: &[usize], t: f64) -> Option<([[f64; 2]; 3], f64)> {
    if near.len() < 4 {
        return None;
    }
    let a = DMatrix::from_fn(near.len(), 4, |r, c| (track.t[near[r]] - t).powi(c as i32));
    let svd = a.svd(true, true);
    let mut out = [[0.0; 2]; 3];
    for (axis, fit) in out.iter_mut().enumerate() {
        let b = DVector::from_iterator(near.len(), near.iter().map(|&j| track.v[j][axis]));
        let c = svd.solve(&b, 1e-12).ok()?;
        *fit = [c[0], c[1]];
    }
    // var(rate) / σ² = [(AᵀA)⁻¹]₁₁ = Σ_k V₁ₖ² / s_k².
    let v_t = svd.v_t.as_ref()?;
    let gain = (0..4)
        .map(|k| (v_t[(k, 1)] / svd.singular_values[k]).powi(2))
        .sum::<f64>()
        .sqrt();
    Some((out, gain))
}

/// Horizontal position and velocity at `t` from a local cubic through up to four samples on
/// each side within `reach` seconds (at least four samples).
fn local_fit(track: &Track<3>, t: f64, reach: f64) -> Option<([f64; 2], [f64; 2])> {
    let i = track.t.partition_point(|&s| s < t);
    let near: Vec<usize> = (i.saturating_sub(4)..(i + 5).min(track.len()))
        .filter(|&j| (track.t[j] - t).abs() <= reach)
        .collect();
    // Fewer than four samples differentiate noise rather than motion.
    let ([x, y, _], _) = cubic_at(track, &near, t)?;
    Some(([x[0], y[0]], [x[1], y[1]]))
}

/// A straight's strokes as separate plans, each starting from the measured body state at its
/// start (appendix U's per-stroke analysis), so that an error in one stroke's input does not
/// carry into the next. Strokes without body samples around their start are left out.
pub fn stroke_plans(rec: &Recording, plan: &StrokePlan) -> Vec<StrokePlan> {
    let Some(body) = rec.igps.get(&Location::Body) else {
        return Vec::new();
    };
    plan.strokes
        .iter()
        .filter_map(|s| {
            let (p, v) = local_fit(body, s.t0, VELOCITY_REACH)?;
            Some(StrokePlan {
                initial: Initial {
                    x: p[0],
                    y: p[1],
                    vx: v[0],
                    vy: v[1],
                },
                strokes: vec![s.clone()],
                ..plan.clone()
            })
        })
        .collect()
}
