//! Automatic sync of a clip to the session clock from a flash (or a light switched on, a
//! clapperboard against a bright card): the frame whose brightness rises most over the frame
//! before it is the first frame that saw the event.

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
