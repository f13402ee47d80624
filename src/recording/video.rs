//! Video clips stored in a recording beside the measurement: one camera's frames as H.264
//! access units in Annex B form (parameter sets with every keyframe), each at its session
//! time, `offset` + the frame's presentation time in the clip.

/// One camera's clip on the session clock.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Video {
    /// The camera's name (the topic is `/video/<camera>`).
    pub camera: String,
    /// `h264` (the Foxglove `CompressedVideo` format name).
    pub format: String,
    /// Session time of the clip's first frame [s].
    pub offset: f64,
    /// How the offset was set (`manual`, or the automatic method and its confidence).
    pub sync: String,
    /// The clip the frames came from (its file name), for `skater video --list`.
    pub source: String,
    pub width: u16,
    pub height: u16,
    /// Frames in presentation order.
    pub frames: Vec<VideoFrame>,
}

/// One frame: its session time [s], whether it decodes alone, and its access unit.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VideoFrame {
    pub t: f64,
    pub keyframe: bool,
    /// Shared: a clip handed to the decoding thread is not copied.
    pub data: std::sync::Arc<[u8]>,
}

impl Video {
    /// Moves every frame so that the clip starts at `offset` [s].
    pub fn set_offset(&mut self, offset: f64) {
        let shift = offset - self.offset;
        for frame in &mut self.frames {
            frame.t += shift;
        }
        self.offset = offset;
    }

    /// The clip's length [s]: first to last frame.
    pub fn duration(&self) -> f64 {
        match (self.frames.first(), self.frames.last()) {
            (Some(a), Some(b)) => b.t - a.t,
            _ => 0.0,
        }
    }

    /// Only the frames with `t0 ≤ t < t1`.
    pub fn keep_window(&mut self, t0: f64, t1: f64) {
        self.frames.retain(|f| (t0..t1).contains(&f.t));
    }
}

/// Whether `name` can name a camera: 1 to 64 letters, digits, `-` and `_` (it is a topic's
/// and an entity path's last part).
pub fn is_camera_name(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= 64
        && (name.chars()).all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}

/// Whether an H.264 Annex B access unit holds an IDR slice (NAL type 5).
pub fn is_idr(annex_b: &[u8]) -> bool {
    nal_units(annex_b).any(|nal| nal.first().is_some_and(|h| h & 0x1f == 5))
}

/// The NAL units of an Annex B byte stream (start codes `00 00 01` or `00 00 00 01`).
pub fn nal_units(annex_b: &[u8]) -> impl Iterator<Item = &[u8]> {
    let mut starts = Vec::new();
    let mut i = 0;
    while i + 3 <= annex_b.len() {
        if annex_b[i..i + 3] == [0, 0, 1] {
            starts.push(i + 3);
            i += 3;
        } else {
            i += 1;
        }
    }
    let ends: Vec<usize> = (starts.iter().skip(1))
        .map(|&s| {
            let mut e = s - 3;
            while e > 0 && annex_b[e - 1] == 0 {
                e -= 1;
            }
            e
        })
        .chain(std::iter::once(annex_b.len()))
        .collect();
    starts
        .into_iter()
        .zip(ends)
        .filter(|(s, e)| s < e)
        .map(move |(s, e)| &annex_b[s..e])
}
