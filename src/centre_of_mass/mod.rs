//! The athlete's centre of mass from what a recording has, where its body stream is a
//! marker that is not (a thigh's centre of gravity, a pelvis marker): the forces say how
//! the centre of mass accelerates within each stroke, the marker where it is on average
//! (docs/centre-of-mass.md).
//!
//! Per straight, the forces of both skates in the rink frame ([`forces`]), gravity and the
//! air drag give the acceleration of the centre of mass (`m a = Σ F`), integrated twice to a
//! path `d(t)` known up to its start and any slow error. The marker is the centre of mass
//! plus an offset `δ(t)` that its segment's swing makes, locked to the stroke cycle. Their
//! difference `e = marker − d` is fitted by least squares with a quadratic in time (the
//! integration's unknown start position and velocity and a constant force error) plus the
//! first harmonics of the stroke-cycle phase ([`phase`]): the harmonics are the marker's
//! swing `δ̂`, and the estimate is `marker − δ̂` at each marker sample.

mod body;
mod forces;
mod phase;

pub use body::{BodyChoice, BodyUsed, into_body, with_body};
pub use forces::{FORCE_BRIDGE, HEADING_BRIDGE};

use crate::model::Side;
use crate::model_input::{Segmentation, straights, stroke_starts};
use crate::recording::{CentreOfMassTrack, Recording, Track};
use forces::{Missing, SkateStreams};
use nalgebra::DMatrix;
use phase::CyclePhase;
use std::collections::BTreeMap;

/// How the estimate is made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Harmonics of the stroke cycle that the marker's swing is made of.
    pub harmonics: usize,
    /// Step of the forces' integration [s].
    pub dt: f64,
    /// Air friction coefficient k1 [N s²/m²] for the drag on the body (thesis (1.5.13)).
    pub k1: f64,
    /// Ice friction coefficient μ (thesis (1.5.17)).
    pub mu: f64,
    /// Added to both skates' measured lean [°]: 0, but for the estimate's sensitivity to a
    /// lean sensor's bias.
    pub lean_offset: f64,
}

impl Default for Settings {
    fn default() -> Self {
        let p = crate::model::Params::default();
        Self {
            harmonics: 4,
            dt: 0.01,
            k1: p.k1,
            mu: p.mu,
            lean_offset: 0.0,
        }
    }
}

/// Why no estimate can be made.
#[derive(Debug, thiserror::Error)]
pub enum CentreOfMassError {
    #[error("no centre-of-mass estimate: {0}")]
    Lacks(String),
}

/// What the estimate found on one straight.
#[derive(Clone, Debug, PartialEq)]
pub struct StraightEstimate {
    pub t0: f64,
    pub t1: f64,
    /// Strokes found by the forces' crossing.
    pub strokes: usize,
    /// Marker samples given an estimate.
    pub samples: usize,
    /// The marker's swing taken out (RMS of `δ̂`, x, y, z) [m].
    pub swing_rms: [f64; 3],
    /// What neither the quadratic nor the swing explains (RMS of the fit's residual: force
    /// noise, a swing not locked to the strokes) [m].
    pub residual_rms: [f64; 3],
}

/// The estimate and what it did.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    pub track: CentreOfMassTrack,
    pub straights: Vec<StraightEstimate>,
    /// Straights left without an estimate, with the reason.
    pub skipped: Vec<(f64, f64, String)>,
    /// Time over which missing force samples were bridged by interpolation [s].
    pub force_bridged: f64,
    /// Body samples within the straights that got no estimate (no force, lean or heading
    /// there, or a stretch too short to fit).
    pub without_estimate: usize,
    /// How far the estimate moves (RMS, x, y, z) when both lean sensors read 1° more [m]:
    /// a lean sensor's bias is locked to the strokes and no marker can correct it, so this
    /// times the sensor's bias is the estimate's error from it.
    pub lean_sensitivity: [f64; 3],
}

/// Estimates the centre of mass over every straight of `rec` from its body stream, both
/// force skates, both skates' lean and 3D tracks, and how much a lean bias of 1° moves it.
pub fn estimate(rec: &Recording, settings: &Settings) -> Result<Estimate, CentreOfMassError> {
    let lacks = |text: String| CentreOfMassError::Lacks(text);
    let (body_id, marker) = (rec.position(crate::recording::Location::Body)).ok_or_else(|| {
        lacks("the recording has no 3D body track (motion capture or iGPS)".into())
    })?;
    let skates = [Side::Left, Side::Right].map(|side| SkateStreams::of(rec, side));
    let [Ok(left), Ok(right)] = skates else {
        let [a, b] = skates;
        let reason: Vec<String> = [a.err(), b.err()]
            .into_iter()
            .flatten()
            .map(|e| e.to_string())
            .collect();
        return Err(lacks(reason.join("; ")));
    };
    let inputs = Inputs {
        rec,
        marker,
        skates: [left, right],
        spans: straights(rec),
    };
    if inputs.spans.is_empty() {
        return Err(lacks("the recording has no straight".into()));
    }
    let mut found = inputs.estimate(settings)?;
    let shifted = Settings {
        lean_offset: settings.lean_offset + 1.0,
        ..*settings
    };
    if let Ok(other) = inputs.estimate(&shifted) {
        found.lean_sensitivity = rms_difference(&found.track.positions, &other.track.positions);
    }
    found.track.method = method(rec, body_id.path(), settings, &found);
    Ok(found)
}

/// RMS per axis of `a − b` over the times both have.
fn rms_difference(a: &Track<3>, b: &Track<3>) -> [f64; 3] {
    let mut sum = [0.0; 3];
    let mut n = 0.0;
    let mut j = 0;
    for (t, p) in a.t.iter().zip(&a.v) {
        while j < b.t.len() && b.t[j] < *t {
            j += 1;
        }
        if j < b.t.len() && b.t[j] == *t {
            (0..3).for_each(|k| sum[k] += (p[k] - b.v[j][k]).powi(2));
            n += 1.0;
        }
    }
    sum.map(|s| if n > 0.0 { (s / n).sqrt() } else { 0.0 })
}

/// What an estimate is made from, gathered once for the estimate and its lean sensitivity.
struct Inputs<'a> {
    rec: &'a Recording,
    marker: &'a Track<3>,
    skates: [SkateStreams<'a>; 2],
    spans: Vec<(f64, f64)>,
}

impl Inputs<'_> {
    /// The estimate over every straight with `settings`.
    fn estimate(&self, settings: &Settings) -> Result<Estimate, CentreOfMassError> {
        let (rec, marker, skates) = (self.rec, self.marker, &self.skates);
        let params = rec.meta.params();
        let mut out = Estimate {
            track: CentreOfMassTrack::default(),
            straights: Vec::new(),
            skipped: Vec::new(),
            force_bridged: 0.0,
            without_estimate: 0,
            lean_sensitivity: [0.0; 3],
        };
        for &(t0, t1) in &self.spans {
            let inside = marker.window(t0, t1 + 1e-9);
            let straight = Straight {
                t0,
                t1,
                marker: &inside,
                skates,
                mass: params.mass,
                gravity: params.g,
                settings,
            };
            match straight.estimate(rec) {
                Ok((found, figures)) => {
                    out.without_estimate += inside.len() - found.len();
                    out.track.positions.t.extend(found.t);
                    out.track.positions.v.extend(found.v);
                    out.straights.push(figures);
                }
                Err(reason) => {
                    out.without_estimate += inside.len();
                    out.skipped.push((t0, t1, reason));
                }
            }
            out.force_bridged += skates.iter().map(|s| s.bridged(t0, t1)).sum::<f64>();
        }
        if out.straights.is_empty() {
            let reasons: Vec<String> = (out.skipped.iter())
                .map(|(t0, t1, r)| format!("{t0:.2}–{t1:.2} s: {r}"))
                .collect();
            return Err(CentreOfMassError::Lacks(format!(
                "no straight allows one ({})",
                reasons.join("; ")
            )));
        }
        Ok(out)
    }
}

/// How the estimate was made, in the words stored with it.
fn method(
    rec: &Recording,
    body: String,
    settings: &Settings,
    estimate: &Estimate,
) -> BTreeMap<String, String> {
    let point = rec.meta.body_point(&body).to_owned();
    [
        ("method", "forces and marker: the skates' forces integrated twice, held to the body marker by a quadratic in time, the marker's swing fitted as harmonics of the stroke cycle and taken out (docs/centre-of-mass.md)".to_owned()),
        ("body_stream", body),
        ("body_point", point),
        ("harmonics", settings.harmonics.to_string()),
        ("k1", settings.k1.to_string()),
        ("mu", settings.mu.to_string()),
        ("mass", rec.meta.params().mass.to_string()),
        ("force_bridged_s", format!("{:.3}", estimate.force_bridged)),
        ("without_estimate", estimate.without_estimate.to_string()),
        (
            "lean_1deg_moves_m",
            format!(
                "{:.4} {:.4} {:.4}",
                estimate.lean_sensitivity[0], estimate.lean_sensitivity[1], estimate.lean_sensitivity[2]
            ),
        ),
        ("straights", estimate.straights.len().to_string()),
        ("unit", "m".to_owned()),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_owned(), v))
    .collect()
}

/// One straight's inputs.
struct Straight<'a> {
    t0: f64,
    t1: f64,
    marker: &'a Track<3>,
    skates: &'a [SkateStreams<'a>; 2],
    mass: f64,
    gravity: f64,
    settings: &'a Settings,
}

impl Straight<'_> {
    /// The estimate at the straight's marker samples where the forces allow one.
    fn estimate(&self, rec: &Recording) -> Result<(Track<3>, StraightEstimate), String> {
        // The stroke starts: stored events, else the forces' crossings (whose first is
        // where the straight's data begin, not a stroke's start).
        let stored = stroke_starts(rec, self.t0, self.t1, Segmentation::Events)
            .map_err(|e| e.to_string())?;
        let anchors: Vec<(f64, Side)> = if stored.len() >= 3 {
            stored
        } else {
            let found = stroke_starts(rec, self.t0, self.t1, Segmentation::Forces)
                .map_err(|e| e.to_string())?;
            (found.into_iter())
                .filter(|(t, _)| *t > self.t0 + 2.0 * self.settings.dt)
                .collect()
        };
        let phase = CyclePhase::new(&anchors)
            .filter(|_| anchors.len() >= 3)
            .ok_or("fewer than three strokes in the forces")?;
        let acceleration = self.accelerations();
        let mut found = Track::default();
        let mut swing = [0.0; 3];
        let mut residual = [0.0; 3];
        let shortest = 2.0 * phase.stroke_time();
        for run in runs(&acceleration) {
            let ta = self.t0 + run.start as f64 * self.settings.dt;
            if (run.len() - 1) as f64 * self.settings.dt < shortest {
                continue;
            }
            let path = integrate(&acceleration[run.clone()], self.settings.dt);
            let fit = SwingFit::new(self, ta, &path, &phase);
            if let Some(fit) = fit {
                fit.apply(&mut found, &mut swing, &mut residual);
            }
        }
        if found.is_empty() {
            return Err("no stretch of a whole stroke cycle with force, lean and heading".into());
        }
        let n = found.len() as f64;
        let rms = |s: [f64; 3]| s.map(|x| (x / n).sqrt());
        Ok((
            found.clone(),
            StraightEstimate {
                t0: self.t0,
                t1: self.t1,
                strokes: anchors.len(),
                samples: found.len(),
                swing_rms: rms(swing),
                residual_rms: rms(residual),
            },
        ))
    }

    /// The centre of mass's acceleration on the grid `t0 + n dt` [m/s²]; `None` where a
    /// force, lean or heading is missing.
    fn accelerations(&self) -> Vec<Option<[f64; 3]>> {
        let dt = self.settings.dt;
        let n = ((self.t1 - self.t0) / dt + 1e-9).floor() as usize + 1;
        let drag = self.drag();
        (0..n)
            .map(|i| {
                let t = self.t0 + i as f64 * dt;
                let mut total = drag;
                for skate in self.skates {
                    let f = skate
                        .force_at(t, self.settings.mu, self.settings.lean_offset)
                        .map_err(|_: Missing| ())?;
                    (0..3).for_each(|a| total[a] += f[a]);
                }
                Ok::<_, ()>([
                    total[0] / self.mass,
                    total[1] / self.mass,
                    total[2] / self.mass - self.gravity,
                ])
            })
            .map(Result::ok)
            .collect()
    }

    /// The air drag at the straight's mean velocity, `−k1 |v̄| v̄` (thesis (1.5.13)) [N]: its
    /// change within a stroke is a few per cent of a force that the quadratic takes up whole.
    fn drag(&self) -> [f64; 3] {
        let m = self.marker;
        let (Some(first), Some(last)) = (m.t.first(), m.t.last()) else {
            return [0.0; 3];
        };
        let duration = last - first;
        if duration <= 0.0 {
            return [0.0; 3];
        }
        let (a, b) = (m.v[0], m.v[m.len() - 1]);
        let v = [(b[0] - a[0]) / duration, (b[1] - a[1]) / duration];
        let speed = v[0].hypot(v[1]);
        let k = -self.settings.k1 * speed;
        [k * v[0], k * v[1], 0.0]
    }
}

/// Index ranges of consecutive known samples.
fn runs(values: &[Option<[f64; 3]>]) -> Vec<std::ops::Range<usize>> {
    let mut out: Vec<std::ops::Range<usize>> = Vec::new();
    for (i, v) in values.iter().enumerate() {
        if v.is_none() {
            continue;
        }
        match out.last_mut() {
            Some(r) if r.end == i => r.end = i + 1,
            _ => out.push(i..i + 1),
        }
    }
    out
}

/// The path from accelerations on a grid of step `dt`, starting at rest at the origin
/// (trapezoidal rule, twice) [m].
fn integrate(acceleration: &[Option<[f64; 3]>], dt: f64) -> Vec<[f64; 3]> {
    let mut velocity = [0.0; 3];
    let mut position = [0.0; 3];
    let mut out = Vec::with_capacity(acceleration.len());
    out.push(position);
    for w in acceleration.windows(2) {
        let (a0, a1) = (w[0].unwrap_or_default(), w[1].unwrap_or_default());
        for k in 0..3 {
            let v1 = velocity[k] + 0.5 * dt * (a0[k] + a1[k]);
            position[k] += 0.5 * dt * (velocity[k] + v1);
            velocity[k] = v1;
        }
        out.push(position);
    }
    out
}

/// The `intervals + 3` uniform cubic B-splines at `x` (in knot spacings from the first
/// knot, within `[0, intervals]`).
fn cubic_b_splines(x: f64, intervals: usize) -> Vec<f64> {
    let x = x.clamp(0.0, intervals as f64);
    let i = (x.floor() as usize).min(intervals - 1);
    let u = x - i as f64;
    let mut out = vec![0.0; intervals + 3];
    let w = [
        (1.0 - u).powi(3) / 6.0,
        (3.0 * u.powi(3) - 6.0 * u * u + 4.0) / 6.0,
        (-3.0 * u.powi(3) + 3.0 * u * u + 3.0 * u + 1.0) / 6.0,
        u.powi(3) / 6.0,
    ];
    out[i..i + 4].copy_from_slice(&w);
    out
}

/// The least-squares fit of `marker − d` over one stretch with known forces: a quadratic in
/// time and the marker's swing as harmonics of the stroke cycle.
struct SwingFit {
    times: Vec<f64>,
    markers: Vec<[f64; 3]>,
    /// Per axis: the swing δ̂ at each marker sample, and the fit's residual.
    swing: Vec<[f64; 3]>,
    residual: Vec<[f64; 3]>,
}

impl SwingFit {
    fn new(
        straight: &Straight<'_>,
        ta: f64,
        path: &[[f64; 3]],
        phase: &CyclePhase,
    ) -> Option<Self> {
        let dt = straight.settings.dt;
        let tb = ta + (path.len() - 1) as f64 * dt;
        let inside = straight.marker.window(ta, tb + 1e-9);
        let harmonics = straight.settings.harmonics;
        let d_at = |t: f64| -> [f64; 3] {
            let x = ((t - ta) / dt).clamp(0.0, (path.len() - 1) as f64);
            let i = (x.floor() as usize).min(path.len().saturating_sub(2));
            let f = x - i as f64;
            let (a, b) = (path[i], path[(i + 1).min(path.len() - 1)]);
            std::array::from_fn(|k| a[k] + f * (b[k] - a[k]))
        };
        // The slow part: cubic B-splines with knots a stroke cycle apart, whose spectrum
        // vanishes at the cycle's harmonics, so that it follows the forces' slow error
        // and leaves the swing to the harmonics.
        let cycle = 2.0 * phase.stroke_time();
        let intervals = (((tb - ta) / cycle).round() as usize).max(1);
        let slow = intervals + 3;
        let columns = slow + 2 * harmonics;
        if inside.len() < 2 * columns {
            return None;
        }
        let knot = (tb - ta).max(dt) / intervals as f64;
        let row = |t: f64| -> Vec<f64> {
            let mut r = cubic_b_splines((t - ta) / knot, intervals);
            let p = phase.at(t) * std::f64::consts::TAU;
            for k in 1..=harmonics {
                let (s, c) = (k as f64 * p).sin_cos();
                r.extend([c, s]);
            }
            r
        };
        let design = DMatrix::from_fn(inside.len(), columns, |i, c| row(inside.t[i])[c]);
        let svd = design.clone().svd(true, true);
        let mut swing = vec![[0.0; 3]; inside.len()];
        let mut residual = vec![[0.0; 3]; inside.len()];
        for axis in 0..3 {
            let e = nalgebra::DVector::from_iterator(
                inside.len(),
                (0..inside.len()).map(|i| inside.v[i][axis] - d_at(inside.t[i])[axis]),
            );
            let c = svd.solve(&e, 1e-12).ok()?;
            let fitted = &design * &c;
            let periodic = design.columns(slow, columns - slow) * c.rows(slow, columns - slow);
            for i in 0..inside.len() {
                swing[i][axis] = periodic[i];
                residual[i][axis] = e[i] - fitted[i];
            }
        }
        Some(Self {
            times: inside.t,
            markers: inside.v,
            swing,
            residual,
        })
    }

    /// Adds the estimate `marker − δ̂` to `out` and the squares of the swing and residual to
    /// the sums.
    fn apply(self, out: &mut Track<3>, swing: &mut [f64; 3], residual: &mut [f64; 3]) {
        for i in 0..self.times.len() {
            let p = std::array::from_fn(|a| self.markers[i][a] - self.swing[i][a]);
            out.push(self.times[i], p);
            for a in 0..3 {
                swing[a] += self.swing[i][a].powi(2);
                residual[a] += self.residual[i][a].powi(2);
            }
        }
    }
}
