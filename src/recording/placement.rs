//! A lab capture put on the rink: a motion-capture recording arrives in its lab's frame
//! (the lab's origin and axes), where the rink frame has `y` along the home straight from its
//! start and `x` across it (`docs/model.md`, "Frames"). Such a recording is turned about the
//! vertical so that its direction of travel runs along `+y`, and moved so that the body's
//! path lies on the middle of the inner lane (`x = 0`), centred on the home straight. The
//! transform is stored in the recording (`SessionMeta::placement`) and shown by `skater info`.

use super::import::Frame;
use super::{Location, Recording, StreamId};

/// The shortest path of the body [m] whose direction says where the skater went: a capture
/// that moves less is left where it is.
const MIN_TRAVEL: f64 = 2.0;

/// Whether `rec` is a lab capture in its lab's frame: motion capture, and no rink-based
/// system (iGPS, LPM) whose frame is the rink's.
pub fn is_lab_capture(rec: &Recording) -> bool {
    !rec.mocap.is_empty() && rec.igps.is_empty() && rec.lpm.is_empty()
}

/// The rigid transform that puts `rec`'s body path on the home straight of length
/// `straight` [m]: its direction of travel (first to last body sample) along `+y`, its mean
/// lateral position on `x = 0`, the middle of its extent along the straight at `straight / 2`;
/// heights unchanged. `None` without a body track that travels [`MIN_TRAVEL`].
pub fn home_straight_placement(rec: &Recording, straight: f64) -> Option<Frame> {
    let body = rec.positions(Location::Body)?;
    let (first, last) = (body.v.first()?, body.v.last()?);
    let (dx, dy) = (last[0] - first[0], last[1] - first[1]);
    if dx.hypot(dy) < MIN_TRAVEL {
        return None;
    }
    // The rotation about z that turns (dx, dy) onto +y.
    let angle = dx.atan2(dy);
    let (s, c) = angle.sin_cos();
    let rotation = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]];
    let turned = Frame::new(rotation, [0.0; 3]).ok()?;
    let points: Vec<[f64; 3]> = body.v.iter().map(|p| turned.apply(*p)).collect();
    let mean_x = points.iter().map(|p| p[0]).sum::<f64>() / points.len() as f64;
    let lo = points.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min);
    let hi = points
        .iter()
        .map(|p| p[1])
        .fold(f64::NEG_INFINITY, f64::max);
    Frame::new(rotation, [-mean_x, 0.5 * straight - 0.5 * (lo + hi), 0.0]).ok()
}

/// Moves every position of `rec` (motion capture, and their unplaced pieces) by `frame`
/// and records it as the recording's placement.
pub fn place(rec: &mut Recording, frame: Frame) {
    for track in rec.mocap.values_mut() {
        for p in &mut track.v {
            *p = frame.apply(*p);
        }
    }
    let moved = (rec.unaligned.iter_mut()).filter(|s| matches!(s.stream, StreamId::Mocap(_)));
    for segment in moved {
        for p in &mut segment.positions.v {
            *p = frame.apply(*p);
        }
    }
    rec.meta.placement = Some(frame);
}

/// The placement in words: how far it turned and moved the lab's positions.
pub fn describe(frame: &Frame) -> String {
    let r = &frame.rotation;
    let angle = r[1][0].atan2(r[0][0]).to_degrees();
    let [x, y, z] = frame.offset;
    format!(
        "lab capture placed on the home straight: turned {angle:.1}° about the vertical, then moved by ({x:.2}, {y:.2}, {z:.2}) m"
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recording::Track;

    #[test]
    fn a_capture_travelling_along_the_labs_x_is_turned_onto_the_straight_and_centred() {
        let mut rec = Recording::default();
        let mut body = Track::default();
        for k in 0..=40 {
            // Along the lab's -x from x = 20 m, 3 m to the lab's side.
            body.push(k as f64 * 0.1, [20.0 - k as f64, 3.0, 1.0]);
        }
        rec.mocap.insert(Location::Body, body);
        assert!(is_lab_capture(&rec));
        let frame = home_straight_placement(&rec, 110.0).unwrap();
        place(&mut rec, frame);
        let body = &rec.mocap[&Location::Body];
        let (first, last) = (body.v[0], *body.v.last().unwrap());
        assert!(
            last[1] > first[1] + 39.9,
            "travel along +y: {first:?} → {last:?}"
        );
        for p in &body.v {
            assert!(p[0].abs() < 1e-9 && (p[2] - 1.0).abs() < 1e-12, "{p:?}");
        }
        assert!((0.5 * (first[1] + last[1]) - 55.0).abs() < 1e-9);
        assert!(rec.meta.placement.is_some());
        assert!(describe(&frame).contains("90.0°"), "{}", describe(&frame));
    }
}
