//! Cleaning of raw sensor rows: duplicated timestamps, clock resets (thesis app. E) and the
//! iterated z-score outlier rule (app. J.1).
//!
//! App. J.1 applies the rule to the distance between two sensors, which should be constant.
//! A moving sensor's position is not, so here the z-scores are taken of each sample's residual
//! from leave-one-out local quadratics through its nearest neighbours in time (both sides, and
//! each side alone): smooth motion leaves residuals at noise level, a spike stands out from
//! all of them, and a sample next to a kink of the motion fits the side that does not cross it.

use super::{CleaningReport, Removed, Track, clock};
use crate::numeric::{LocalPolynomial, robust_centre_spread};

/// |z| above which a sample is an outlier (p < 0.001, Field 2005).
pub const Z_LIMIT: f64 = 3.29;
/// Passes of the outlier rule.
pub const PASSES: usize = 5;
/// Spread below which residuals are taken to be exact (1 µm): perfect data have no outliers.
const RESOLUTION: f64 = 1e-6;
/// Most neighbours on each side used to predict a sample.
const NEIGHBOURS: usize = 3;

/// How to clean one stream.
#[derive(Clone, Copy, Debug, Default)]
pub struct CleanOptions {
    /// Duration [s] assumed lost at each clock reset. With it, the pieces after a reset are
    /// re-based onto the session clock; without it they are kept apart as unaligned segments.
    pub reset_gap: Option<f64>,
    /// Apply the z-score rule.
    pub remove_outliers: bool,
    /// The sensor's accuracy [m]: a sample that deviates less from its neighbours'
    /// predictions is no outlier, whatever its z-score (0: no floor).
    pub accuracy: f64,
}

/// A cleaned stream: the samples on the session clock, the pieces after unplaced resets, and
/// what was done.
#[derive(Clone, Debug, Default)]
pub struct Cleaned<const N: usize> {
    pub track: Track<N>,
    pub unaligned: Vec<Track<N>>,
    pub report: CleaningReport,
}

/// Cleans rows in file order: `None` values are missing (blank or NaN cells).
pub fn clean<const N: usize>(
    rows: impl IntoIterator<Item = (f64, Option<[f64; N]>)>,
    options: &CleanOptions,
) -> Cleaned<N> {
    let mut report = CleaningReport::default();
    let mut segments: Vec<Track<N>> = vec![Track::default()];
    for (t, values) in rows {
        report.rows += 1;
        let Some(v) = values else {
            report.missing += 1;
            continue;
        };
        if !clock::representable(t) {
            report.bad_times += 1;
            continue;
        }
        if !v.iter().all(|x| x.is_finite()) {
            report.missing += 1;
            continue;
        }
        // On the recording's clock from here: two times within a nanosecond are one time,
        // counted as a duplicate, not merged unseen when stored.
        let t = clock::on_clock(t);
        let current = segments.last_mut().expect("one segment at least");
        match current.t.last() {
            Some(&last) if t < last => {
                report.resets.push(last);
                segments.push(Track {
                    t: vec![t],
                    v: vec![v],
                });
            }
            Some(&last) if t == last => {
                if current.v.last() == Some(&v) {
                    report.duplicates += 1;
                } else {
                    report.conflicting_duplicates += 1;
                }
            }
            _ => current.push(t, v),
        }
    }
    if options.remove_outliers {
        for s in &mut segments {
            report.removed.extend(remove_outliers(s, options.accuracy));
        }
        report.outliers = report.removed.len();
    }
    let mut segments = segments.into_iter();
    let mut track = segments.next().unwrap_or_default();
    let mut unaligned = Vec::new();
    for mut s in segments {
        match (options.reset_gap, track.t.last(), s.t.first()) {
            (Some(gap), Some(&end), Some(&start)) => {
                let offset = end + gap - start;
                track.t.extend(s.t.iter().map(|t| t + offset));
                track.v.append(&mut s.v);
            }
            _ => unaligned.push(s),
        }
    }
    Cleaned {
        track,
        unaligned,
        report,
    }
}

/// Removes outliers by the iterated z-score rule: samples whose |z| exceeds [`Z_LIMIT`] and
/// whose deviation from their neighbours' best prediction exceeds `accuracy`; returns what
/// was removed.
pub fn remove_outliers<const N: usize>(track: &mut Track<N>, accuracy: f64) -> Vec<Removed> {
    let mut removed = Vec::new();
    for _ in 0..PASSES {
        let Some(period) = track.nominal_period() else {
            break;
        };
        let residuals: Vec<Option<Residual<N>>> = (0..track.len())
            .map(|i| residual(track, i, period))
            .collect();
        // Centre and spread come from the interpolated residuals (the first prediction);
        // extrapolated ones (next to a gap) are judged against them but do not widen them.
        let pooled: Vec<&[f64; N]> = residuals
            .iter()
            .flatten()
            .filter(|r| r.interpolated)
            .map(|r| &r.predictions[0])
            .collect();
        if pooled.len() < 3 {
            break;
        }
        // Robustly (median, and 1.4826 × the median absolute deviation): the few large
        // residuals at kinks of the motion would otherwise widen the spread until a
        // reflection, judged by a one-sided prediction, passes.
        let mut mean = [0.0; N];
        let mut sd = [0.0; N];
        for k in 0..N {
            let mut values: Vec<f64> = pooled.iter().map(|r| r[k]).collect();
            let (centre, spread) = robust_centre_spread(&mut values);
            mean[k] = centre;
            sd[k] = spread.max(RESOLUTION);
        }
        // A sample's |z|: the largest over its coordinates, for the prediction that fits it
        // best, and how far off it is there; an outlier stands out from the noise and from
        // the sensor's accuracy.
        let judged: Vec<(f64, (f64, f64))> = residuals
            .iter()
            .map(|r| {
                r.as_ref().map_or((0.0, (0.0, 1.0)), |r| {
                    (r.predictions.iter().zip(&r.deviations).take(r.count))
                        .map(|(p, deviation)| {
                            let z = (0..N)
                                .map(|k| ((p[k] - mean[k]) / sd[k]).abs())
                                .fold(0.0, f64::max);
                            (z, *deviation)
                        })
                        .fold(
                            (f64::INFINITY, (0.0, 1.0)),
                            |a, b| if b.0 < a.0 { b } else { a },
                        )
                })
            })
            .collect();
        let z: Vec<f64> = (judged.iter())
            .map(|&(z, (deviation, spread))| {
                if z > Z_LIMIT && deviation > accuracy * spread {
                    z
                } else {
                    0.0
                }
            })
            .collect();
        // A spike also disturbs its neighbours' predictions: remove only the worst sample of
        // each neighbourhood per pass; the next pass judges the rest again.
        let keep: Vec<bool> = (0..track.len())
            .map(|i| {
                let around = i.saturating_sub(NEIGHBOURS)..(i + NEIGHBOURS + 1).min(track.len());
                !(z[i] > 0.0 && around.into_iter().all(|j| z[j] <= z[i]))
            })
            .collect();
        if keep.iter().all(|&k| k) {
            break;
        }
        for (i, _) in keep.iter().enumerate().filter(|(_, k)| !**k) {
            removed.push(Removed {
                t: track.t[i],
                size: judged[i].1.0,
            });
        }
        let mut flags = keep.iter();
        track.v.retain(|_| *flags.next().unwrap());
        let mut flags = keep.iter();
        track.t.retain(|_| *flags.next().unwrap());
    }
    removed.sort_by(|a, b| a.t.total_cmp(&b.t));
    removed
}

/// A sample's deviations from its neighbours' predictions.
struct Residual<const N: usize> {
    /// Per prediction (at most three: both sides, each side alone; the first `count` are
    /// set): the sample minus the prediction, divided by the standard deviation of that
    /// difference in units of the noise (`sqrt(1 + var(prediction))`), so that predictions
    /// from few or far neighbours count as what they are. In place, not on the heap: a long
    /// track has millions of these.
    predictions: [[f64; N]; 3],
    /// Per prediction: the largest |sample - prediction| over the coordinates, in the
    /// sample's unit, and the factor `sqrt(1 + Σ w_j²)` by which errors of the sample and of
    /// its neighbours (weights `w_j` in the prediction) add up in that difference.
    deviations: [(f64, f64); 3],
    /// How many predictions there are.
    count: usize,
    /// Neighbours on both sides (else extrapolated from one side).
    interpolated: bool,
}

/// Sample `i` against quadratics through up to `NEIGHBOURS` samples on each side within
/// `NEIGHBOURS + 2.5` nominal periods: from both sides (where there are neighbours on both sides), and from each
/// side alone (where it has three). A spike misses all of them; a sample next to a kink of the
/// motion (a skate landing or lifting, the body's push switching sides) is predicted well from
/// the side that does not cross the kink, so it is kept. `None` (not judged) without any.
fn residual<const N: usize>(track: &Track<N>, i: usize, period: f64) -> Option<Residual<N>> {
    let t0 = track.t[i];
    // The nearest `NEIGHBOURS` samples that exist on each side, across a missing row or
    // two (and a hair more, for times that are not exact multiples of the period): a gap
    // beside a spike must not leave a good sample with the spike as its only neighbour.
    let reach = (NEIGHBOURS as f64 + 2.5) * period;
    let lo = i.saturating_sub(NEIGHBOURS);
    let hi = (i + NEIGHBOURS).min(track.len() - 1);
    let near = |j: &usize| *j != i && (track.t[*j] - t0).abs() <= reach;
    let left: Vec<usize> = (lo..i).filter(near).collect();
    let right: Vec<usize> = (i + 1..=hi).filter(near).collect();
    let interpolated = !left.is_empty() && !right.is_empty() && left.len() + right.len() >= 4;
    let mut sets: Vec<Vec<usize>> = Vec::new();
    if interpolated {
        sets.push(left.iter().chain(&right).copied().collect());
    }
    for side in [&left, &right] {
        if side.len() >= NEIGHBOURS {
            sets.push(side.clone());
        }
    }
    let mut predictions = [[0.0; N]; 3];
    let mut deviations = [(0.0, 1.0); 3];
    let mut count = 0;
    for set in &sets {
        let times: Vec<f64> = set.iter().map(|&j| track.t[j]).collect();
        let Some(fit) = LocalPolynomial::new(&times, t0, 2) else {
            continue;
        };
        // The prediction at t0 is the constant coefficient: its variance is (AᵀA)⁻¹₀₀.
        let spread = (1.0 + fit.coefficient_sd(0).powi(2)).sqrt();
        let mut out = [0.0; N];
        let mut deviation = 0.0f64;
        let mut fitted = true;
        for (k, value) in out.iter_mut().enumerate() {
            let Some(c) = fit.coefficients(set.iter().map(|&j| track.v[j][k])) else {
                fitted = false;
                break;
            };
            deviation = deviation.max((track.v[i][k] - c[0]).abs());
            *value = (track.v[i][k] - c[0]) / spread;
        }
        if fitted && spread.is_finite() {
            predictions[count] = out;
            deviations[count] = (deviation, spread);
            count += 1;
        }
    }
    (count > 0).then_some(Residual {
        predictions,
        deviations,
        count,
        interpolated,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn duplicates_resets_and_missing_rows_are_counted() {
        let rows = vec![
            (0.0, Some([1.0])),
            (0.1, Some([2.0])),
            (0.1, Some([2.0])),
            (0.1, Some([9.0])),
            (0.2, None),
            (0.3, Some([3.0])),
            (0.0, Some([4.0])),
            (0.1, Some([5.0])),
        ];
        let split = clean(rows.clone(), &CleanOptions::default());
        assert_eq!(split.track.t, vec![0.0, 0.1, 0.3]);
        assert_eq!(split.unaligned.len(), 1);
        assert_eq!(split.unaligned[0].v, vec![[4.0], [5.0]]);
        let r = &split.report;
        assert_eq!(
            (r.rows, r.missing, r.duplicates, r.conflicting_duplicates),
            (8, 1, 1, 1)
        );
        assert_eq!(r.resets, vec![0.3]);

        let rebased = clean(
            rows,
            &CleanOptions {
                reset_gap: Some(0.5),
                ..CleanOptions::default()
            },
        );
        assert_eq!(rebased.track.t, vec![0.0, 0.1, 0.3, 0.8, 0.9]);
        assert!(rebased.unaligned.is_empty());
    }

    #[test]
    fn a_spike_on_a_smooth_path_is_removed_with_few_false_alarms() {
        let mut track = Track::<2>::default();
        for i in 0..300 {
            let t = i as f64 / 30.0;
            let wobble = 1e-3 * ((i * 7919) % 13) as f64 / 13.0;
            track.push(t, [8.7 * t, 1.1 + 0.08 * (2.0 * t).sin() + wobble]);
        }
        track.v[150][1] += 0.2;
        let removed = remove_outliers(&mut track, 0.0).len();
        assert!(!track.t.contains(&(150.0 / 30.0)));
        // The rule itself flags ~0.1 % of clean samples per pass and coordinate.
        assert!(removed <= 1 + 3, "removed {removed} of 300");
    }

    #[test]
    fn samples_at_a_kink_of_the_motion_are_kept() {
        // A skate landing: its lateral velocity jumps by 1 m/s at t = 5 s. The samples next to
        // the kink miss a quadratic through both sides by ~1 cm, but each fits its own side.
        let mut track = Track::<2>::default();
        for i in 0..300 {
            let t = i as f64 / 30.0;
            let wobble = 1e-3 * ((i * 7919) % 13) as f64 / 13.0;
            track.push(t, [8.7 * t, (t - 5.0).max(0.0) + wobble]);
        }
        track.v[200][1] += 0.05;
        let removed = remove_outliers(&mut track, 0.0).len();
        assert!(!track.t.contains(&(200.0 / 30.0)), "the spike goes");
        assert_eq!(removed, 1, "only the spike: {:?}", &track.t[145..155]);
    }

    #[test]
    fn a_gap_beside_a_spike_takes_no_good_sample_with_it() {
        // A 41-row line with one 0.5 m spike and, for each distance from it, one blank row.
        for gap in [-4i32, -3, -2, -1, 1, 2, 3, 4] {
            let mut track = Track::<2>::default();
            for i in 0..41 {
                if i == 20 + gap {
                    continue;
                }
                let t = f64::from(i) / 30.0;
                let wobble = 1e-3 * f64::from((i * 7919) % 13) / 13.0;
                let spike = if i == 20 { 0.5 } else { 0.0 };
                track.push(t, [8.7 * t, 1.1 + wobble + spike]);
            }
            let removed = remove_outliers(&mut track, 0.006);
            let times: Vec<f64> = removed.iter().map(|r| r.t * 30.0).collect();
            assert_eq!(removed.len(), 1, "gap at {gap}: removed rows {times:?}");
            assert!((removed[0].t * 30.0 - 20.0).abs() < 1e-9);
        }
    }
}
