//! Templates: each skate's strokes pooled over the session's straights in stroke-normalised
//! time, held to by each stroke's fit where its own samples are sparse, with v mapped onto
//! them per straight by a gain and an offset.

use super::InputError;
use super::prepared::Prepared;
use super::rows::{Coordinate, Fitted, Rows, fit_series, harmonics_for};
use super::samples::{StrokeSamples, too_few};
use crate::model::Side;
use crate::model::series::{HARMONICS, Series};

/// The (T.1.1) series of one coordinate for `stroke`: a least-squares fit to its own rows and
/// to the template for that skate (all its strokes' rows over the straights built together,
/// in stroke-normalised time, fitted together and stretched to this stroke), the template
/// weighted by how much the strokes are seen to differ from it. Strokes repeat closely, so
/// where the sensor missed part of a stroke (iGPS skate coverage is about 67 %) its shape
/// comes from the others, and where it saw the stroke, from its own samples. Also returns the RMS of the
/// value rows' residuals, the harmonics and whether the stroke's own rows were too sparse for
/// the full series (the template filled in).
pub(super) fn coordinate(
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
    Some(Fitted {
        series: stroke.explicit(s),
        rms,
        harmonics: h,
        pooled: template.is_some() && own < HARMONICS,
    })
}

/// A coordinate's shape over the straight's strokes of one skate, in stroke-normalised time,
/// and the spread of the strokes about it.
pub(super) struct Template {
    pub(super) series: Series,
    /// Between-stroke standard deviations of values and rates (per unit normalised time).
    pub(super) spread: [f64; 2],
}

/// Points per stroke at which the template enters a stroke's fit.
pub(super) const TEMPLATE_POINTS: usize = 29;
/// Least between-stroke spread assumed: values [m or rad], rates per normalised time.
pub(super) const SPREAD_FLOOR: [f64; 2] = [1e-3, 1e-2];

/// The template of `which` for `side`'s strokes: their rows pooled, or both skates'
/// where one skate's leave it short of harmonics (u, v, θ are mirror-symmetric by definition:
/// outward positive). `None` with fewer than two value rows.
pub(super) fn template(side: Side, all: &[&StrokeSamples], which: Coordinate) -> Option<Template> {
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
    pub(super) fn prior(&self, nominal: f64, (gain, offset): (f64, f64)) -> Rows {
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

/// Rounds of fitting each straight's v to its skates' templates over the session.
pub(super) const MAP_ROUNDS: usize = 3;

/// Finds for every straight the gain and offsets that map the skates' session templates of v
/// onto its strokes' rows ([`straight_map`]), the templates pooled anew from the rows so
/// mapped back each round. The gain
/// comes mostly from the middle of the strokes, which the sensors see best, and carries the
/// template's shape, pooled over the whole session, to the stroke ends.
pub(super) fn map_onto_template(straights: &mut [Result<Prepared, InputError>]) {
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
pub(super) fn straight_map(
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
pub(super) fn session_templates(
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
pub(super) fn session_fitted(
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
