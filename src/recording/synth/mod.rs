//! Synthetic sessions: the model as ground truth, seen through sensor models with the
//! thesis' figures. Seeded (ChaCha8) and reproducible; labelled synthetic in the metadata.
//!
//! The session is a series of laps of which only the home straight is measured (the curves
//! are skipped: no data between straights, as with a measurement volume covering one
//! straight). Each straight is the steady-straight recipe ([`SteadyStraight`]) with the
//! requested constants.
//!
//! The model lumps the swing skate into B, so its path is made up here ([`swing`]: it
//! recovers under the hip and swings forward to its next touchdown, always within a leg's
//! reach of the body). Instrumented skates measure the local normal force `f_n` of the
//! active skate; its lateral force in the leaned blade's frame is zero in the model.
//!
//! Sensor models:
//! - iGPS, 30 Hz ± 1 ms jitter: noise σ 1.5 mm truncated at 6 mm (Table 9); clustered gaps of
//!   0.07–1.84 s (log-uniform), for ≈ 67 % coverage on the skates and ≈ 82 % on the body
//!   (app. M); ice-reflection outliers on skate z (1 % of samples, 5–30 cm low).
//! - LPM, 100 Hz, 2D: a constant 170 mm bias in a random direction and Kalman-smoothed noise
//!   (AR(1), 0.25 s correlation time) of σ 130 mm per axis (Table 8).
//! - Xsens lean, 100 Hz: bias ±3–6°, drift N(0, 0.05°/s) from each straight's start, white noise 1°
//!   (≈ 5° mean error, Table 12).
//! - Motion capture (in place of iGPS and LPM, where asked), 100 Hz: noise σ 0.3 mm
//!   truncated at 1 mm, no gaps (a lab volume around the straight); the skates' roll from
//!   their markers (a segment angle, as Visual3D gives it), white noise 1° without bias or
//!   drift, in place of Xsens.
//! - Force skates, 100 Hz: white noise 42 N on f_n, 27 N on f_lat (van der Kruk et al. 2016);
//!   dropouts of 0.05–0.3 s at 0.1 per second.

use super::{Location, Recording, SessionMeta, StreamId};
use crate::model::double_stance::{DoubleStance, Overlap, STIFFNESS, SecondSample, Variant};
use crate::model::example::SteadyStraight;
use crate::model::{Run, Side, SimulationError, simulate};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use swing::Relative;
pub use swing::SWING_LIFT;

mod marker;
mod sensors;
mod swing;

pub use marker::BodyMarker;

/// Ground-truth simulation step [s].
const TRUTH_DT: f64 = 0.001;
/// Lap length [m]: time between straights is one lap at the mean speed.
const LAP: f64 = 400.0;

/// What to generate.
#[derive(Clone, Copy, Debug)]
pub struct SynthOptions {
    pub seed: u64,
    /// Measured straights (laps).
    pub straights: usize,
    /// The stroke recipe and constants of each straight.
    pub recipe: SteadyStraight,
    /// Sensor models on; off gives exact samples on the sensors' clocks, without gaps.
    pub noise: bool,
    /// Relative spread of the straights' start speeds (uniform in ±spread): laps at
    /// different speeds separate air from ice friction.
    pub speed_spread: f64,
    /// Motion capture (markers on the body and both skates) in place of iGPS and LPM.
    pub mocap: bool,
    /// The synthetic athlete's leg length [m], written into the metadata (0: not said).
    pub leg_length: f64,
    /// Both skates on the ice this long before and after each stroke change [s]: the truth
    /// runs the compliant double stance (`docs/model-double-stance.md`); `None`: single stance.
    pub double_stance: Option<(f64, f64)>,
    /// What the stored body stream follows: the truth's centre of mass, or a marker that
    /// moves with the legs ([`BodyMarker`]).
    pub body_marker: BodyMarker,
}

impl Default for SynthOptions {
    fn default() -> Self {
        Self {
            seed: 1,
            straights: 3,
            recipe: SteadyStraight::default(),
            noise: true,
            speed_spread: 0.0,
            mocap: false,
            leg_length: super::DEFAULT_LEG_LENGTH,
            double_stance: None,
            body_marker: BodyMarker::CentreOfMass,
        }
    }
}

impl SynthOptions {
    /// The bundled session, `recordings/sample.mcap` (`skater synth --bundled`): seed 1,
    /// three laps with iGPS, LPM, Xsens and force skates, the spec's constants, eleven
    /// strokes over each home straight (about 105 m), and a technique a body can do: 1.1 s strokes
    /// with the blade 0.14 rad outward, B 0.85 m above
    /// the ice on average, each skate set down under the body (`v = 0` at touchdown), so
    /// that the skate stays within a 1.05 m leg's reach of the hips; the laps' speeds spread
    /// by ±8 % so that a joint fit separates air from ice friction.
    pub fn bundled() -> Self {
        let recipe = SteadyStraight {
            strokes: 11,
            duration: 1.1,
            theta: 0.14,
            z_ave: 0.85,
            v_start: 0.0,
            ..SteadyStraight::default()
        };
        Self {
            recipe,
            speed_spread: 0.08,
            ..Self::default()
        }
    }
}

/// Ground truth on a fine grid over one straight.
struct Truth {
    t0: f64,
    body: Vec<[f64; 3]>,
    /// What the body stream measures: B, or a marker moving with the legs.
    marker: Vec<[f64; 3]>,
    skates: [Vec<[f64; 3]>; 2],
    lean: [Vec<f64>; 2],
    f_n: [Vec<f64>; 2],
}

impl Truth {
    fn new(run: &Run) -> Self {
        let s = &run.samples;
        let n = s.len();
        let mut truth = Truth {
            t0: s[0].t,
            body: s.iter().map(|x| [x.x_b, x.y_b, x.z_b]).collect(),
            marker: Vec::new(),
            skates: [vec![[0.0; 3]; n], vec![[0.0; 3]; n]],
            lean: [vec![0.0; n], vec![0.0; n]],
            f_n: [vec![0.0; n], vec![0.0; n]],
        };
        for (i, x) in s.iter().enumerate() {
            let k = x.side.index();
            truth.skates[k][i] = [x.x_s, x.y_s, 0.0];
            truth.lean[k][i] = x.lean_deg;
            truth.f_n[k][i] = x.f_n;
        }
        // The secondary skate in double stance: on the ice where the model has it.
        let second = |i: usize| run.second.get(i).copied().flatten();
        // Swing phases: from each lift-off to the same skate's next touchdown ([`swing`]).
        let body_at = |t: f64| {
            let i = (((t - s[0].t) / TRUTH_DT).round().max(0.0) as usize).min(n - 1);
            ([s[i].x_b, s[i].y_b], [s[i].vx_b, s[i].vy_b])
        };
        let relative = |(t, p, v): (f64, [f64; 2], [f64; 2])| {
            let (b, vb) = body_at(t);
            Relative {
                t,
                offset: [p[0] - b[0], p[1] - b[1]],
                velocity: [v[0] - vb[0], v[1] - vb[1]],
            }
        };
        let stroke_time = run.strokes[0].t1 - run.strokes[0].t0;
        for side in [Side::Left, Side::Right] {
            let k = side.index();
            let contacts: Vec<usize> = (0..run.strokes.len())
                .filter(|&j| run.strokes[j].side == side)
                .collect();
            // Where this skate is the secondary one (double stance), and its state there.
            let on_ice: Vec<(usize, SecondSample)> = (0..n)
                .filter_map(|i| Some((i, second(i).filter(|x| x.side == side)?)))
                .collect();
            for (i, x) in &on_ice {
                truth.skates[k][*i] = [x.position[0], x.position[1], 0.0];
                truth.lean[k][*i] = x.lean_deg;
                truth.f_n[k][*i] = x.f_n;
            }
            // A swing's end there: time, position, velocity.
            let state = |(i, x): &(usize, SecondSample)| (s[*i].t, x.position, x.velocity);
            let secondary = |i: usize| on_ice.binary_search_by_key(&i, |e| e.0).is_ok();
            for (i, x) in (s.iter().enumerate()).filter(|(i, x)| x.side != side && !secondary(*i)) {
                let before = contacts
                    .iter()
                    .rev()
                    .find(|&&j| run.strokes[j].t1 <= x.t + 1e-12);
                let after = contacts.iter().find(|&&j| run.strokes[j].t0 > x.t);
                // The swing runs from the skate's lift-off (the end of its stroke, or of its
                // double stance after it) to its touchdown (the start of its next stroke, or
                // of the double stance before it).
                let off = before.map(|&j| {
                    let e = &run.strokes[j].end;
                    let last = (on_ice.iter().map(state))
                        .rev()
                        .find(|o| o.0 >= e.t && o.0 <= x.t);
                    relative(last.unwrap_or((e.t, [e.x_s, e.y_s], [e.vx_s, e.vy_s])))
                });
                let on = after.map(|&j| {
                    let f = &s[run.strokes[j].first_sample];
                    let first = (on_ice.iter().map(state)).find(|o| o.0 > x.t && o.0 <= f.t);
                    relative(first.unwrap_or((f.t, [f.x_s, f.y_s], [f.vx_s, f.vy_s])))
                });
                let v_b = [x.vx_b, x.vy_b];
                let [dx, dy, lift] = match (&off, &on) {
                    (Some(a), Some(b)) => swing::swing(side, a, b, v_b, x.t),
                    (None, end) | (end, None) => {
                        swing::hanging(side, end.as_ref(), v_b, stroke_time, x.t)
                    }
                };
                truth.skates[k][i] = [x.x_b + dx, x.y_b + dy, lift];
            }
        }
        truth
    }

    /// Where the sensor at `loc` is at fine step `i`: the body's marker or a skate.
    fn position(&self, loc: Location, i: usize) -> [f64; 3] {
        match loc {
            Location::Body => self.marker[i],
            Location::LeftSkate => self.skates[0][i],
            Location::RightSkate => self.skates[1][i],
        }
    }

    fn end(&self) -> f64 {
        self.t0 + (self.body.len() - 1) as f64 * TRUTH_DT
    }

    /// Linear interpolation on the fine grid.
    fn at<const N: usize>(&self, series: impl Fn(usize) -> [f64; N], t: f64) -> [f64; N] {
        let x = ((t - self.t0) / TRUTH_DT).max(0.0);
        let i = (x.floor() as usize).min(self.body.len() - 2);
        let f = (x - i as f64).min(1.0);
        let (a, b) = (series(i), series(i + 1));
        std::array::from_fn(|k| a[k] + f * (b[k] - a[k]))
    }
}

/// Generates a synthetic session.
pub fn synthesize(options: &SynthOptions) -> Result<Recording, SimulationError> {
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    let recipe = options.recipe;
    let lap_time = LAP / recipe.speed;
    let mut rec = Recording {
        meta: SessionMeta {
            skater: "synthetic skater".into(),
            mass: recipe.params.mass,
            date: String::new(),
            rink: "ISU 400 m long track; home straight: x lateral (right positive), y along the straight, origin where the measured straight starts".into(),
            setup: if options.mocap {
                "motion capture 100 Hz (body, both skates; the skates' roll from their markers), instrumented skates 100 Hz (both skates); synthetic sensor models"
            } else {
                "iGPS 30 Hz (body, both skates), LPM 100 Hz (body, both skates), Xsens 100 Hz and instrumented skates 100 Hz (both skates); synthetic sensor models"
            }
            .into(),
            notes: format!(
                "SYNTHETIC session (seed {}, {} straights, sensor models {}): ground truth from the skater model with m = {} kg, alpha = {}, k1 = {}, mu = {}; the truth stroke plans are attached",
                options.seed, options.straights, if options.noise { "on" } else { "off" },
                recipe.params.mass, recipe.params.alpha, recipe.params.k1, recipe.params.mu
            ),
            synthetic: true,
            max_gap: 0.1,
            leg_length: options.leg_length,
            placement: None,
            body_points: (options.body_marker != BodyMarker::CentreOfMass)
                .then(|| {
                    let stream = if options.mocap { StreamId::Mocap(Location::Body) } else { StreamId::Igps(Location::Body) };
                    (stream.path(), options.body_marker.to_string())
                })
                .into_iter()
                .collect(),
        },
        ..Recording::default()
    };
    let mut raw = sensors::Raw::default();
    let mut lasting = sensors::Lasting::draw(&mut rng);

    for k in 0..options.straights {
        let lap_recipe = if options.speed_spread > 0.0 {
            let f = 1.0 + options.speed_spread * rng.random_range(-1.0..1.0);
            SteadyStraight {
                speed: recipe.speed * f,
                ..recipe
            }
        } else {
            recipe
        };
        // Straights start on whole milliseconds, so sensor clocks hit them exactly.
        let mut plan = lap_recipe
            .plan()
            .shifted((k as f64 * lap_time * 1e3).round() / 1e3);
        if let Some((before, after)) = options.double_stance {
            plan.double_stance = Some(DoubleStance {
                variant: Variant::Compliant,
                stiffness: STIFFNESS,
                overlaps: (plan.strokes.iter().skip(1))
                    .map(|s| Overlap {
                        touchdown: s.t0 - before,
                        lift_off: s.t0 + after,
                        new_force: None,
                        old_force: None,
                    })
                    .collect(),
            });
            plan.validate()?;
        }
        let mut fine = plan.clone();
        fine.dt = TRUTH_DT;
        let run = simulate(&fine)?;
        let mut truth = Truth::new(&run);
        truth.marker = (options.body_marker).positions(&truth.body, &truth.skates);
        let (t0, t1) = (truth.t0, truth.end());
        rec.add_planned_straight(plan, t0, t1);

        raw.sample(&truth, (t0, t1), options, &mut lasting, &mut rng);
    }
    raw.clean_into(&mut rec, options);
    Ok(rec)
}
