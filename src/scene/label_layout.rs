//! Where labels go on screen: each at the first of a few places beside its anchor that
//! covers no earlier label and no keep-out region (the skater's body), else the first place
//! that stays on screen; a label moved away from its anchor gets a leader line.

use glam::Vec2;

/// A rectangle on screen [px]: top left and size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScreenRect {
    pub min: Vec2,
    pub size: Vec2,
}

impl ScreenRect {
    pub fn overlaps(&self, other: &ScreenRect) -> bool {
        let (a1, b1) = (self.min + self.size, other.min + other.size);
        self.min.x < b1.x && other.min.x < a1.x && self.min.y < b1.y && other.min.y < a1.y
    }

    fn inside(&self, screen: Vec2) -> bool {
        self.min.x >= 0.0
            && self.min.y >= 0.0
            && self.min.x + self.size.x <= screen.x
            && self.min.y + self.size.y <= screen.y
    }
}

/// A label to place: its anchor on screen (or a fixed place) and its size [px].
#[derive(Clone, Copy, Debug)]
pub struct ToPlace {
    pub anchor: Vec2,
    pub size: Vec2,
    /// Placed exactly at `anchor` (screen labels: the time, the scale).
    pub fixed: bool,
}

/// A placed label: its rectangle and, where it moved away from its anchor, the anchor to
/// draw a leader line to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placed {
    pub rect: ScreenRect,
    pub leader: Option<Vec2>,
}

/// Gap between a label and its anchor, and between stacked labels [px].
const GAP: f32 = 4.0;

/// Places `labels` in order on a screen of `screen` pixels, keeping off `keep_out`.
pub fn place(labels: &[ToPlace], keep_out: &[ScreenRect], screen: Vec2) -> Vec<Placed> {
    // Fixed labels first, wherever they come in the list: the others make way for them.
    let fixed = |label: &ToPlace| ScreenRect {
        min: label.anchor,
        size: label.size,
    };
    let mut taken: Vec<ScreenRect> = keep_out.to_vec();
    taken.extend(labels.iter().filter(|l| l.fixed).map(fixed));
    let mut out = Vec::with_capacity(labels.len());
    for label in labels {
        if label.fixed {
            out.push(Placed {
                rect: fixed(label),
                leader: None,
            });
            continue;
        }
        let (w, h) = (label.size.x, label.size.y);
        let right = label.anchor.x + 2.0 * GAP;
        let left = label.anchor.x - 2.0 * GAP - w;
        let up = label.anchor.y - GAP - h;
        let down = label.anchor.y + GAP;
        // Beside the anchor first, then stacked further up and down on either side.
        let mut candidates = vec![
            Vec2::new(right, up),
            Vec2::new(right, down),
            Vec2::new(left, up),
            Vec2::new(left, down),
        ];
        for k in 1..=8 {
            let step = k as f32 * (h + GAP);
            for x in [right, left] {
                candidates.push(Vec2::new(x, up - step));
                candidates.push(Vec2::new(x, down + step));
            }
        }
        let rect_at = |min: Vec2| ScreenRect {
            min,
            size: label.size,
        };
        let free = candidates.iter().position(|&c| {
            let r = rect_at(c);
            r.inside(screen) && !taken.iter().any(|t| t.overlaps(&r))
        });
        let chosen = free
            .or_else(|| candidates.iter().position(|&c| rect_at(c).inside(screen)))
            .unwrap_or(0);
        let rect = rect_at(candidates[chosen]);
        taken.push(rect);
        out.push(Placed {
            rect,
            leader: (chosen >= 4).then_some(label.anchor),
        });
    }
    out
}

/// A whole number of degrees for a label, without a "-0".
pub fn degrees(x: f32) -> String {
    format!("{}°", x.round() + 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_at_one_anchor_are_stacked_without_overlap_and_off_the_body() {
        let screen = Vec2::new(640.0, 360.0);
        let body = ScreenRect {
            min: Vec2::new(300.0, 120.0),
            size: Vec2::new(80.0, 80.0),
        };
        let labels: Vec<ToPlace> = (0..5)
            .map(|_| ToPlace {
                anchor: Vec2::new(320.0, 160.0),
                size: Vec2::new(90.0, 20.0),
                fixed: false,
            })
            .collect();
        let placed = place(&labels, &[body], screen);
        for (i, a) in placed.iter().enumerate() {
            assert!(!a.rect.overlaps(&body), "label {i} covers the body");
            for b in &placed[i + 1..] {
                assert!(!a.rect.overlaps(&b.rect), "{a:?} and {b:?} overlap");
            }
        }
        assert!(placed.iter().any(|p| p.leader.is_some()));
    }

    #[test]
    fn no_minus_zero() {
        assert_eq!(degrees(-0.3), "0°");
        assert_eq!(degrees(-0.6), "-1°");
        assert_eq!(degrees(18.4), "18°");
    }
}
