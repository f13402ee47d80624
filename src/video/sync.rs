//! Automatic sync of a clip to the session clock: from a flash (or a light switched on, a
//! clapperboard against a bright card), the frame whose brightness rises most over the frame
//! before it being the first frame that saw the event; or from the stroke rhythm, the
//! clip's motion energy matched to how fast the skate forces change.

use crate::model::Side;
use crate::recording::Recording;
use crate::recording::video::Video;

/// The flash found in a clip's brightness curve.
#[derive(Clone, Debug, PartialEq)]
pub struct Flash {
    /// The first frame that shows the flash.
    pub frame: usize,
    /// Its rise in mean brightness over the frame before [grey levels of 255].
    pub step: f64,
    /// The rise in units of the clip's frame-to-frame brightness noise (the median absolute
    /// step, scaled to a standard deviation): how far the flash stands out.
    pub contrast: f64,
    /// The second largest rise, in the same units: a contrast well above it is unambiguous.
    pub runner_up: f64,
}

impl Flash {
    /// Whether the flash stands out clearly: at least 8 noise units, and at least twice
    /// any other rise.
    pub fn is_clear(&self) -> bool {
        self.contrast >= 8.0 && self.contrast >= 2.0 * self.runner_up
    }

    /// The finding in words, with the sync's uncertainty (the flash happened between the
    /// frame before and this one: within one frame period).
    pub fn words(&self, frame_period: f64) -> String {
        format!(
            "flash at frame {} (+{:.1} grey levels, {:.0}× the frame-to-frame noise, next rise {:.0}×; ±{:.0} ms)",
            self.frame,
            self.step,
            self.contrast,
            self.runner_up,
            frame_period * 1000.0
        )
    }
}

/// The largest brightness rise of `luma` (one mean per frame), or `None` for a clip of fewer
/// than three frames or one that never brightens.
pub fn find_flash(luma: &[f64]) -> Option<Flash> {
    if luma.len() < 3 {
        return None;
    }
    let steps: Vec<f64> = luma.windows(2).map(|w| w[1] - w[0]).collect();
    let (k, &step) = (steps.iter().enumerate()).max_by(|a, b| a.1.total_cmp(b.1))?;
    if step.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let mut sizes: Vec<f64> = steps.iter().map(|s| s.abs()).collect();
    sizes.sort_by(f64::total_cmp);
    // 1.4826 × the median absolute step estimates a standard deviation; a floor of 0.05 grey
    // levels keeps a perfectly still synthetic clip finite.
    let noise = (1.4826 * sizes[sizes.len() / 2]).max(0.05);
    let runner_up = (steps.iter().enumerate())
        .filter(|(j, _)| *j != k)
        .map(|(_, s)| *s)
        .fold(0.0f64, f64::max);
    Some(Flash {
        frame: k + 1,
        step,
        contrast: step / noise,
        runner_up: runner_up / noise,
    })
}

/// The stroke rhythm matched: where the clip's motion energy (its frame-to-frame change,
/// [`crate::video::decode::motion_energy`]) correlates best with how fast the skate forces
/// change ([`force_change`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Rhythm {
    /// Session time of the clip's first frame [s].
    pub offset: f64,
    /// Pearson's correlation of the two curves there.
    pub correlation: f64,
    /// The best correlation at offsets half a second or more away (0.2 s near a given
    /// start): a stroke later or earlier matches nearly as well where the strokes are alike.
    pub runner_up: f64,
    /// The frames compared.
    pub frames: usize,
}

/// Least correlation, and least lead over any offset half a second or more away, of a clear
/// match.
const CLEAR_CORRELATION: f64 = 0.3;
const CLEAR_LEAD: f64 = 0.1;
/// Offsets this far [s] or more from the best are another match (a stroke is about 1 s).
const ANOTHER_MATCH: f64 = 0.5;

impl Rhythm {
    /// Whether the match stands out: a correlation of at least 0.3, at least 0.1 above any
    /// offset half a second or more away.
    pub fn is_clear(&self) -> bool {
        self.correlation >= CLEAR_CORRELATION && self.correlation - self.runner_up >= CLEAR_LEAD
    }

    /// The finding in words, with its uncertainty (the offsets tried are one frame apart).
    pub fn words(&self, frame_period: f64) -> String {
        format!(
            "stroke rhythm: correlation {:.2} over {} frames, next best {:.2} farther off; ±{:.0} ms",
            self.correlation,
            self.frames,
            self.runner_up,
            frame_period * 1000.0
        )
    }
}

/// How fast the skate forces change at `t` [N/s]: `|Δf_n| / 2h` of each skate over `t ± h`,
/// summed; `None` where a skate has no samples there.
pub fn force_change(rec: &Recording, t: f64, h: f64) -> Option<f64> {
    let mut sum = 0.0;
    for side in [Side::Left, Side::Right] {
        let track = rec.force.get(&side)?;
        let gap = track.nominal_period().unwrap_or(0.01) * 3.0 + 2.0 * h;
        let [a, _] = track.interpolate(t - h, gap)?;
        let [b, _] = track.interpolate(t + h, gap)?;
        sum += (b - a).abs() / (2.0 * h);
    }
    Some(sum)
}

/// With a start given, the offsets searched lie this close to it [s] (under half a stroke),
/// and another match is this far from the best.
const NEAR: f64 = 0.45;
const ANOTHER_NEAR: f64 = 0.2;

/// The clip's offset where its `motion` (one value per frame) best matches the change of the
/// recording's skate forces, among offsets one frame period apart that keep at least half
/// of the clip over the forces, within [`NEAR`] of `near` where given; `None` without force
/// skates on both sides or where no offset has 30 frames to compare. Strokes alike make a
/// stroke early or late match nearly as well: over the whole recording the runner-up (half
/// a second away or more) says so; near a given start, it is the best 0.2 s away or more.
pub fn find_rhythm(
    video: &Video,
    motion: &[f64],
    rec: &Recording,
    near: Option<f64>,
) -> Option<Rhythm> {
    let period = super::frame_period(video);
    let (left, right) = (rec.force.get(&Side::Left)?, rec.force.get(&Side::Right)?);
    let t0 = left.t.first()?.max(*right.t.first()?);
    let t1 = left.t.last()?.min(*right.t.last()?);
    let since: Vec<f64> = video.frames.iter().map(|f| f.t - video.offset).collect();
    let duration = since.last().copied().unwrap_or(0.0) + period;
    let least = 30.max(motion.len() / 2);
    let offsets = ((t1 - t0) / period).ceil() as usize + 1;
    let scores: Vec<(f64, f64, usize)> = (0..offsets)
        .map(|i| t0 - 0.5 * duration + i as f64 * period)
        .filter(|o| near.is_none_or(|n| (o - n).abs() <= NEAR))
        .filter_map(|offset| {
            // The first frame's motion is no change: left out.
            let pairs: Vec<(f64, f64)> = (since.iter().zip(motion).skip(1))
                .filter_map(|(s, m)| Some((*m, force_change(rec, offset + s, period)?)))
                .collect();
            (pairs.len() >= least).then(|| (offset, correlation(&pairs), pairs.len()))
        })
        .collect();
    let &(offset, best, frames) = scores.iter().max_by(|a, b| a.1.total_cmp(&b.1))?;
    let apart = if near.is_some() {
        ANOTHER_NEAR
    } else {
        ANOTHER_MATCH
    };
    let runner_up = (scores.iter())
        .filter(|(o, _, _)| (o - offset).abs() >= apart)
        .map(|(_, r, _)| *r)
        .fold(f64::NEG_INFINITY, f64::max);
    Some(Rhythm {
        offset,
        correlation: best,
        runner_up: runner_up.max(-1.0),
        frames,
    })
}

/// Pearson's correlation of the pairs (0 where either has no spread).
fn correlation(pairs: &[(f64, f64)]) -> f64 {
    let n = pairs.len() as f64;
    let (mx, my) = pairs
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (x, y) in pairs {
        sxy += (x - mx) * (y - my);
        sxx += (x - mx).powi(2);
        syy += (y - my).powi(2);
    }
    if sxx <= 0.0 || syy <= 0.0 {
        return 0.0;
    }
    sxy / (sxx * syy).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_first_bright_frame_and_says_how_clear_it_is() {
        let mut luma: Vec<f64> = (0..90).map(|k| 60.0 + (k as f64 * 0.7).sin()).collect();
        for v in &mut luma[41..46] {
            *v += 120.0;
        }
        let flash = find_flash(&luma).unwrap();
        assert_eq!(flash.frame, 41);
        assert!(flash.is_clear(), "{flash:?}");
        let dull: Vec<f64> = (0..90).map(|k| 60.0 + (k as f64 * 0.7).sin()).collect();
        assert!(!find_flash(&dull).unwrap().is_clear());
        assert!(find_flash(&[1.0, 1.0]).is_none());
    }
}
