//! The measured leg extension of one stroke: skate headings from chords, body–skate offsets,
//! body heights and the body's velocity, each with its noise.

use super::InputError;
use crate::model::plan::LegExtension;
use crate::model::series::Series;
use crate::model::{Side, dynamics::Blade};
use crate::numeric::{LocalPolynomial, noise_level};
use crate::recording::{Location, Recording, Track};

/// The measured leg extension of one stroke: the skate heading θ from the chords between
/// consecutive skate samples, per skate sample its offset from the body (u and v once θ is
/// fitted, [`StrokeSamples::project`]), per body sample the height.
pub(super) struct StrokeSamples {
    pub(super) side: Side,
    pub(super) t0: f64,
    pub(super) duration: f64,
    /// The stroke's full length: its duration, except for a last stroke that the data cut
    /// short, which takes the median of the others (its series then keep their shape).
    pub(super) nominal: f64,
    pub(super) tau: Vec<f64>,
    /// Horizontal skate-minus-body offsets at `tau`.
    pub(super) offset: Vec<glam::DVec2>,
    pub(super) u: Vec<f64>,
    pub(super) v: Vec<f64>,
    /// Chord midpoints and headings.
    pub(super) theta_tau: Vec<f64>,
    pub(super) theta_sigma: Vec<f64>,
    pub(super) theta: Vec<f64>,
    pub(super) body_tau: Vec<f64>,
    pub(super) z: Vec<f64>,
    pub(super) noise: Noise,
    /// Body velocities inside the stroke (local cubics that stay inside it) and their
    /// standard deviations.
    pub(super) rate_tau: Vec<f64>,
    pub(super) body_velocity: Vec<glam::DVec2>,
    pub(super) rate_sigma: Vec<f64>,
    /// One over the body samples each rate's cubic uses.
    pub(super) rate_share: Vec<f64>,
    /// The rate of v at `rate_tau` that the no-slip constraint gives
    /// ([`StrokeSamples::constrain_rates`]).
    pub(super) v_rate: Vec<f64>,
    /// v in this stroke as `gain · template + offset` ([`map_onto_template`]).
    pub(super) v_map: (f64, f64),
}

/// Position noise of the iGPS sensors [m], estimated from the data.
#[derive(Clone, Copy, Debug)]
pub(super) struct Noise {
    pub(super) body: f64,
    pub(super) skate: f64,
    /// Of a skate-minus-body offset.
    pub(super) offset: f64,
}

impl Noise {
    pub(super) fn of(rec: &Recording, body: &Track<3>) -> Self {
        let horizontal = |track: &Track<3>| {
            let level = |axis: usize| noise_level(&track.t, |i| track.v[i][axis]);
            (0.5 * (level(0).powi(2) + level(1).powi(2))).sqrt()
        };
        let skates: Vec<f64> = [Location::LeftSkate, Location::RightSkate]
            .iter()
            .filter_map(|l| rec.positions(*l))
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
pub(super) const NOISE_FLOOR: f64 = 1e-4;
/// Reach of the local cubics that give the body velocity for the rate of v [s].
pub(super) const RATE_REACH: f64 = 0.15;
/// Fewest body samples for such a cubic.
pub(super) const RATE_SAMPLES: usize = 6;
/// Least standard deviation of a rate of v so found [m/s]: what a cubic misses of the motion
/// over its reach, and the heading's error times the speed.
pub(super) const RATE_FLOOR: f64 = 0.03;

/// Longest time between two skate samples whose chord gives a heading [s]: two iGPS periods.
pub(super) const CHORD_SPAN: f64 = 0.07;

impl StrokeSamples {
    pub(super) fn new(
        rec: &Recording,
        body: &Track<3>,
        (t0, t1): (f64, f64),
        side: Side,
        max_gap: f64,
        noise: Noise,
    ) -> Self {
        let own = (rec.positions(Location::skate(side)))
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
    pub(super) fn constrain_rates(&mut self, theta: &Series, u: &Series) {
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
    pub(super) fn project(&mut self, theta: &Series) {
        (self.u, self.v) = (self.tau.iter().zip(&self.offset))
            .map(|(&tau, d)| {
                let blade = self.blade(theta, tau);
                (-d.dot(blade.h), d.dot(blade.n_out))
            })
            .unzip();
    }

    /// The blade frame at `tau` into the stroke under the fitted heading `theta`.
    pub(super) fn blade(&self, theta: &Series, tau: f64) -> Blade {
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
    pub(super) fn explicit(&self, mut s: Series) -> Series {
        if self.nominal != self.duration {
            s.period = Some(s.period.unwrap_or(self.nominal));
        }
        s
    }
}

pub(super) fn too_few(s: &StrokeSamples, what: &str) -> InputError {
    InputError::Stroke {
        t0: s.t0,
        side: s.side.name(),
        problem: format!(
            "too few {what} samples in the stroke and in the other strokes of this skate"
        ),
    }
}

/// Longest body-sensor gap bridged to pair a skate sample with a body position [s]. The upper
/// body moves smoothly (a sway of one stroke pair), so a local cubic through the samples on
/// both sides holds it to a few millimetres over such a gap; the skate, which lands and lifts,
/// is never bridged.
pub const BODY_BRIDGE: f64 = 0.6;

/// Body position at `t` inside a gap of at most `BODY_BRIDGE`, from a local cubic through the
/// samples on both sides.
pub(super) fn bridge(body: &Track<3>, t: f64) -> Option<[f64; 3]> {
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
pub(super) fn cubic_at(track: &Track<3>, near: &[usize], t: f64) -> Option<([[f64; 2]; 3], f64)> {
    let times: Vec<f64> = near.iter().map(|&j| track.t[j]).collect();
    let fit = LocalPolynomial::new(&times, t, 3)?;
    let mut out = [[0.0; 2]; 3];
    for (axis, value) in out.iter_mut().enumerate() {
        let c = fit.coefficients(near.iter().map(|&j| track.v[j][axis]))?;
        *value = [c[0], c[1]];
    }
    Some((out, fit.coefficient_sd(1)))
}
