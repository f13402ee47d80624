//! Where in the stroke cycle (a left and a right stroke) a moment is: the clock that the
//! legs' swing keeps.

use crate::model::Side;
use crate::numeric::Ends;

/// The stroke-cycle phase as a piecewise-linear function of time: 0 (mod 1) at each left
/// stroke's start, 0.5 at each right one's, straight lines between, the first and last
/// strokes' rates beyond.
pub(super) struct CyclePhase {
    anchors: Vec<(f64, f64)>,
}

impl CyclePhase {
    /// From stroke starts in time order; `None` with fewer than two.
    pub(super) fn new(starts: &[(f64, Side)]) -> Option<Self> {
        let mut anchors: Vec<(f64, f64)> = Vec::with_capacity(starts.len());
        for &(t, side) in starts {
            let base = match side {
                Side::Left => 0.0,
                Side::Right => 0.5,
            };
            let phase = match anchors.last() {
                // The next value of the side's phase past the last one (a missed stroke of
                // the other side adds a whole cycle, not half).
                Some(&(_, last)) => base + ((last - base) + 1e-9).floor() + 1.0,
                None => base,
            };
            anchors.push((t, phase));
        }
        (anchors.len() >= 2).then_some(Self { anchors })
    }

    /// The phase at `t` (cycles, unwrapped).
    pub(super) fn at(&self, t: f64) -> f64 {
        let a = &self.anchors;
        crate::numeric::bracket_with(a.len(), |i| a[i].0, t, Ends::Extend, 0.0)
            .map_or(a[0].1, |b| b.lerp(|i| a[i].1))
    }

    /// The mean duration of a stroke [s] (half a cycle).
    pub(super) fn stroke_time(&self) -> f64 {
        let (first, last) = (self.anchors[0], self.anchors[self.anchors.len() - 1]);
        0.5 * (last.0 - first.0) / (last.1 - first.1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn left_starts_at_whole_cycles_and_right_at_halves() {
        let starts = [
            (0.0, Side::Left),
            (1.0, Side::Right),
            (2.2, Side::Left),
            // the right stroke between was missed
            (4.4, Side::Left),
        ];
        let phase = CyclePhase::new(&starts).expect("phase");
        assert_eq!(phase.at(0.0), 0.0);
        assert_eq!(phase.at(1.0), 0.5);
        assert!((phase.at(1.6) - 0.75).abs() < 1e-12);
        assert!((phase.at(2.2) - 1.0).abs() < 1e-12);
        assert!((phase.at(4.4) - 2.0).abs() < 1e-12);
        assert!((phase.at(-1.0) + 0.5).abs() < 1e-12);
        assert!((phase.stroke_time() - 1.1).abs() < 1e-12);
    }
}
