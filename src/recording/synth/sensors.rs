//! The sensor models of a synthetic session (listed in the module's documentation): their
//! figures, named, and the truth sampled through them, then cleaned as measured data is.

use super::{SynthOptions, Truth};
use crate::model::Side;
use crate::recording::clean::{CleanOptions, clean};
use crate::recording::{Location, Recording, StreamId};
use rand::RngExt;
use rand::rngs::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use std::f64::consts::PI;
use std::ops::Range;

/// iGPS sample rate [Hz] and clock jitter [s].
const IGPS_RATE: f64 = 30.0;
const IGPS_JITTER: f64 = 0.001;
/// iGPS position noise [m], truncated at [`IGPS_LIMIT`] (Table 9).
const IGPS_SD: f64 = 0.0015;
const IGPS_LIMIT: f64 = 0.006;
/// Share of the time iGPS sees the body's and the skates' sensors (app. M).
const IGPS_COVERAGE_BODY: f64 = 0.82;
const IGPS_COVERAGE_SKATE: f64 = 0.67;
/// Shortest and longest iGPS gap [s] (log-uniform between).
const IGPS_GAPS: (f64, f64) = (0.07, 1.84);
/// Share of skate samples reflected off the ice, and how far too low they are [m].
const REFLECTION_SHARE: f64 = 0.01;
const REFLECTION_DEPTH: Range<f64> = 0.05..0.3;

/// LPM sample rate [Hz], constant bias [m], smoothed noise [m] and its correlation time [s]
/// (Table 8).
const LPM_RATE: f64 = 100.0;
const LPM_BIAS: f64 = 0.17;
const LPM_SD: f64 = 0.13;
const LPM_CORRELATION: f64 = 0.25;

/// Motion capture sample rate [Hz] and marker noise [m], truncated at [`MOCAP_LIMIT`].
const MOCAP_RATE: f64 = 100.0;
const MOCAP_SD: f64 = 0.0003;
const MOCAP_LIMIT: f64 = 0.001;

/// Xsens' bias [°] (either sign), drift [°/s] and white noise [°] (Table 12; the white
/// noise also for roll from markers).
const LEAN_BIAS: Range<f64> = 3.0..6.0;
const LEAN_DRIFT_SD: f64 = 0.05;
const LEAN_NOISE: f64 = 1.0;

/// Sample rate of the skates' lean and force [Hz].
const SKATE_RATE: f64 = 100.0;
/// Force skates' white noise on f_n and f_lat [N] (van der Kruk et al. 2016), dropouts per
/// second and their length [s].
const F_N_SD: f64 = 42.0;
const F_LAT_SD: f64 = 27.0;
const DROPOUT_RATE: f64 = 0.1;
const DROPOUT_LENGTH: Range<f64> = 0.05..0.3;

/// A sensor's samples before cleaning (`None`: a sample it lost).
type Samples<const N: usize> = Vec<(f64, Option<[f64; N]>)>;

/// Every sensor's samples before cleaning, by location (body, left, right) or side.
#[derive(Default)]
pub(super) struct Raw {
    igps: [Samples<3>; 3],
    mocap: [Samples<3>; 3],
    lpm: [Samples<2>; 3],
    lean: [Samples<1>; 2],
    force: [Samples<2>; 2],
}

/// The errors a session's sensors keep from straight to straight: each LPM tag's bias and
/// the state of its smoothed noise, each Xsens' bias and drift.
pub(super) struct Lasting {
    lpm_bias: [[f64; 2]; 3],
    lpm_noise: [[f64; 2]; 3],
    lean_error: [(f64, f64); 2],
}

impl Lasting {
    pub(super) fn draw(rng: &mut ChaCha8Rng) -> Self {
        let lpm_bias = std::array::from_fn(|_| {
            let a = rng.random_range(0.0..2.0 * PI);
            [LPM_BIAS * a.cos(), LPM_BIAS * a.sin()]
        });
        let lean_error = std::array::from_fn(|_| {
            let sign = if rng.random::<bool>() { 1.0 } else { -1.0 };
            (
                sign * rng.random_range(LEAN_BIAS),
                Normal::new(0.0, LEAN_DRIFT_SD).expect("sd").sample(rng),
            )
        });
        Self {
            lpm_bias,
            lpm_noise: [[0.0; 2]; 3],
            lean_error,
        }
    }
}

impl Raw {
    /// One straight's truth over [t0, t1] through the position sensors and the skates'.
    pub(super) fn sample(
        &mut self,
        truth: &Truth,
        (t0, t1): (f64, f64),
        options: &SynthOptions,
        lasting: &mut Lasting,
        rng: &mut ChaCha8Rng,
    ) {
        for (li, loc) in Location::ALL.into_iter().enumerate() {
            let position = |i: usize| truth.position(loc, i);
            if options.mocap {
                for t in clock(t0, t1, MOCAP_RATE, 0.0, rng) {
                    let mut p = truth.at(position, t);
                    if options.noise {
                        for x in &mut p {
                            *x += truncated_normal(MOCAP_SD, MOCAP_LIMIT, rng);
                        }
                    }
                    self.mocap[li].push((t, Some(p)));
                }
                continue;
            }
            self.sample_igps(li, loc, truth, (t0, t1), options.noise, rng);
            let phi = (-(1.0 / LPM_RATE) / LPM_CORRELATION).exp();
            let innovation = Normal::new(0.0, LPM_SD * (1.0 - phi * phi).sqrt()).expect("sd");
            for t in clock(t0, t1, LPM_RATE, 0.0, rng) {
                let p = truth.at(position, t);
                let mut xy = [p[0], p[1]];
                if options.noise {
                    for (a, e) in lasting.lpm_noise[li].iter_mut().enumerate() {
                        *e = phi * *e + innovation.sample(rng);
                        xy[a] += lasting.lpm_bias[li][a] + *e;
                    }
                }
                self.lpm[li].push((t, Some(xy)));
            }
        }
        for side in [Side::Left, Side::Right] {
            self.sample_skate(side, truth, (t0, t1), options, lasting, rng);
        }
    }

    /// iGPS at `loc` (index `li`): jittered clock, gaps, noise, reflections off the ice.
    fn sample_igps(
        &mut self,
        li: usize,
        loc: Location,
        truth: &Truth,
        (t0, t1): (f64, f64),
        noise: bool,
        rng: &mut ChaCha8Rng,
    ) {
        let jitter = if noise { IGPS_JITTER } else { 0.0 };
        let mut times = clock(t0, t1, IGPS_RATE, jitter, rng);
        if noise {
            let coverage = match loc {
                Location::Body => IGPS_COVERAGE_BODY,
                _ => IGPS_COVERAGE_SKATE,
            };
            times = with_gaps(times, coverage, rng);
        }
        for t in times {
            let mut p = truth.at(|i| truth.position(loc, i), t);
            if noise {
                for x in &mut p {
                    *x += truncated_normal(IGPS_SD, IGPS_LIMIT, rng);
                }
                if loc != Location::Body && rng.random::<f64>() < REFLECTION_SHARE {
                    p[2] -= rng.random_range(REFLECTION_DEPTH);
                }
            }
            self.igps[li].push((t, Some(p)));
        }
    }

    /// The lean and the force of `side`'s skate.
    fn sample_skate(
        &mut self,
        side: Side,
        truth: &Truth,
        (t0, t1): (f64, f64),
        options: &SynthOptions,
        lasting: &Lasting,
        rng: &mut ChaCha8Rng,
    ) {
        let si = side.index();
        let mut dropout_until = f64::NEG_INFINITY;
        for t in clock(t0, t1, SKATE_RATE, 0.0, rng) {
            let [mut lean] = truth.at(|i| [truth.lean[si][i]], t);
            let [mut f_n] = truth.at(|i| [truth.f_n[si][i]], t);
            let mut f_lat = 0.0;
            if options.noise {
                // In a lab the roll comes from the skate's markers (a segment angle, as
                // the public lab straight's): no bias or drift; in the field from Xsens.
                let (bias, drift) = if options.mocap {
                    (0.0, 0.0)
                } else {
                    lasting.lean_error[si]
                };
                lean +=
                    bias + drift * (t - t0) + Normal::new(0.0, LEAN_NOISE).expect("sd").sample(rng);
                f_n += Normal::new(0.0, F_N_SD).expect("sd").sample(rng);
                f_lat += Normal::new(0.0, F_LAT_SD).expect("sd").sample(rng);
                if rng.random::<f64>() < DROPOUT_RATE * (1.0 / SKATE_RATE) {
                    dropout_until = t + rng.random_range(DROPOUT_LENGTH);
                }
            }
            self.lean[si].push((t, Some([lean])));
            self.force[si].push((t, (t >= dropout_until).then_some([f_n, f_lat])));
        }
    }

    /// Cleans every stream as measured data is (outliers removed where the sensors are
    /// noisy) into `rec`, with the cleaning reports.
    pub(super) fn clean_into(mut self, rec: &mut Recording, options: &SynthOptions) {
        let cleaning = |id: StreamId| CleanOptions {
            reset_gap: None,
            remove_outliers: options.noise,
            accuracy: id.accuracy().unwrap_or(0.0),
        };
        for (li, loc) in Location::ALL.into_iter().enumerate() {
            if options.mocap {
                let id = StreamId::Mocap(loc);
                let mocap = clean(std::mem::take(&mut self.mocap[li]), &cleaning(id));
                rec.reports.insert(id.path(), mocap.report);
                rec.mocap.insert(loc, mocap.track);
                continue;
            }
            let igps = clean(
                std::mem::take(&mut self.igps[li]),
                &cleaning(StreamId::Igps(loc)),
            );
            rec.reports.insert(StreamId::Igps(loc).path(), igps.report);
            rec.igps.insert(loc, igps.track);
            let lpm = clean(
                std::mem::take(&mut self.lpm[li]),
                &cleaning(StreamId::Lpm(loc)),
            );
            rec.reports.insert(StreamId::Lpm(loc).path(), lpm.report);
            rec.lpm.insert(loc, lpm.track);
        }
        let plain = CleanOptions::default();
        for side in [Side::Left, Side::Right] {
            let si = side.index();
            let lean = clean(std::mem::take(&mut self.lean[si]), &plain);
            rec.reports.insert(StreamId::Lean(side).path(), lean.report);
            rec.lean.insert(side, lean.track);
            let force = clean(std::mem::take(&mut self.force[si]), &plain);
            rec.reports
                .insert(StreamId::Force(side).path(), force.report);
            rec.force.insert(side, force.track);
        }
    }
}

/// Times of a sensor running at `rate` over [t0, t1], rounded to nanoseconds.
fn clock(t0: f64, t1: f64, rate: f64, jitter: f64, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let n = ((t1 - t0) * rate + 1e-6).floor() as usize;
    (0..=n)
        .map(|k| {
            let j = if jitter > 0.0 {
                rng.random_range(-jitter..jitter)
            } else {
                0.0
            };
            ((t0 + k as f64 / rate + j).max(t0) * 1e9).round() / 1e9
        })
        .collect()
}

/// Keeps the times outside clustered gaps (of [`IGPS_GAPS`]) so that the share kept is
/// about `coverage`.
fn with_gaps(times: Vec<f64>, coverage: f64, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let (lo, hi) = IGPS_GAPS;
    let mean_gap = (hi - lo) / (hi / lo).ln();
    let mean_on = mean_gap * coverage / (1.0 - coverage);
    let (Some(&start), Some(&end)) = (times.first(), times.last()) else {
        return times;
    };
    let mut gaps = Vec::new();
    let mut t = start + -mean_on * (1.0 - rng.random::<f64>()).ln();
    while t < end {
        let gap = lo * (hi / lo).powf(rng.random::<f64>());
        gaps.push((t, t + gap));
        t += gap - mean_on * (1.0 - rng.random::<f64>()).ln();
    }
    times
        .into_iter()
        .filter(|t| !gaps.iter().any(|(a, b)| (*a..*b).contains(t)))
        .collect()
}

/// A normal sample of `sd` within ±`limit` (drawn again until it is).
fn truncated_normal(sd: f64, limit: f64, rng: &mut ChaCha8Rng) -> f64 {
    let normal = Normal::new(0.0, sd).expect("finite sd");
    loop {
        let x: f64 = normal.sample(rng);
        if x.abs() <= limit {
            return x;
        }
    }
}
