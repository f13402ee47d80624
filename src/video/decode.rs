//! H.264 frames of a stored clip decoded to pictures (OpenH264, built from its bundled
//! source), frame-exact: a frame is decoded from the keyframe before it, continuing from the
//! decoder's last frame where that is on the way.

use super::cache::FrameCache;
use super::{Picture, VideoError};
use crate::recording::video::Video;
use openh264::decoder::{DecodedYUV, Decoder};
use openh264::formats::YUVSource;
use std::sync::Arc;

/// Frames before the one asked for that a decode on the way to it keeps in the cache.
const KEPT_ON_THE_WAY: usize = 8;

/// Buffers of earlier pictures kept for reuse.
const SPARE_BUFFERS: usize = 4;

/// Decodes the frames of one clip by index, with a bounded cache of decoded pictures.
pub struct ClipDecoder {
    decoder: Decoder,
    /// Where the decoder stands: the index of the frame it decoded last.
    last_decoded: Option<usize>,
    cache: FrameCache,
    /// The buffers of pictures the cache let go (or never kept), written again once nobody
    /// else holds them: a fresh 8 MB buffer per 1080p frame costs more in page faults than
    /// the conversion.
    buffers: Vec<Arc<Vec<u8>>>,
    /// The frames decoded since this decoder was made (for tests and benchmarks).
    pub decoded: usize,
}

impl ClipDecoder {
    /// A decoder whose cache holds at most `cache_bytes` of pictures.
    pub fn new(cache_bytes: usize) -> Result<Self, VideoError> {
        Ok(Self {
            decoder: new_decoder()?,
            last_decoded: None,
            cache: FrameCache::new(cache_bytes),
            buffers: Vec::new(),
            decoded: 0,
        })
    }

    /// The picture of frame `index` of `video`.
    pub fn picture(&mut self, video: &Video, index: usize) -> Result<Picture, VideoError> {
        if index >= video.frames.len() {
            return Err(VideoError::NoFrame(index, video.frames.len()));
        }
        if let Some(picture) = self.cache.get(index) {
            return Ok(picture);
        }
        let keyframe = (0..=index)
            .rev()
            .find(|&k| video.frames[k].keyframe)
            .ok_or(VideoError::NoKeyframe(index))?;
        // Continue from the decoder's position where it lies between the keyframe and the
        // frame asked for; otherwise start again at the keyframe.
        let start = match self.last_decoded {
            Some(last) if (keyframe..index).contains(&last) => last + 1,
            _ => {
                self.decoder = new_decoder()?;
                keyframe
            }
        };
        let mut picture = None;
        for k in start..=index {
            self.last_decoded = None;
            let decoded = decode(&mut self.decoder, k, &video.frames[k].data)?;
            self.decoded += 1;
            let Some(yuv) = decoded else {
                if k == index {
                    return Err(no_picture(k));
                }
                // A frame on the way without a picture of its own (SEI only, say).
                self.last_decoded = Some(k);
                continue;
            };
            // The last few frames on the way are kept too, where the cache has room to spare
            // for them: stepping back through a group of pictures then costs one decoding
            // every few steps, and a seek converts only a few more pictures than it shows.
            // Played forwards (the decoder continuing), frames on the way are passed over.
            let on_the_way = start == keyframe && index - k <= KEPT_ON_THE_WAY;
            if k == index || (on_the_way && self.cache.has_room()) {
                let p = to_picture(&mut self.buffers, &yuv);
                let dropped = self.cache.put(k, p.clone());
                // The buffers of pictures the cache let go are written again.
                self.buffers.extend(dropped.into_iter().map(|d| d.rgba));
                let surplus = self.buffers.len().saturating_sub(SPARE_BUFFERS);
                self.buffers.drain(..surplus);
                picture = Some(p);
            }
            self.last_decoded = Some(k);
        }
        picture.ok_or(VideoError::NoFrame(index, video.frames.len()))
    }

    /// The cache's pictures and bytes now (for the app's memory figure).
    pub fn cached(&self) -> (usize, usize) {
        self.cache.usage()
    }
}

/// Frame `k`'s access unit through `decoder`: its picture, or `None` where it makes none.
fn decode<'a>(
    decoder: &'a mut Decoder,
    k: usize,
    annex_b: &[u8],
) -> Result<Option<DecodedYUV<'a>>, VideoError> {
    (decoder.decode(annex_b)).map_err(|e| VideoError::Decode(k, e.to_string()))
}

fn no_picture(k: usize) -> VideoError {
    VideoError::Decode(k, "the decoder gave no picture".into())
}

fn new_decoder() -> Result<Decoder, VideoError> {
    Decoder::new().map_err(|e| VideoError::Decode(0, e.to_string()))
}

/// A decoded YUV 4:2:0 picture as RGBA (BT.601, OpenH264's converter), into one of
/// `buffers` where one is free (nobody else holds it).
fn to_picture(buffers: &mut Vec<Arc<Vec<u8>>>, yuv: &DecodedYUV<'_>) -> Picture {
    let (width, height) = yuv.dimensions();
    let len = width * height * 4;
    let free = (buffers.iter()).position(|b| b.len() == len && Arc::strong_count(b) == 1);
    let mut buffer = free
        .and_then(|k| Arc::try_unwrap(buffers.swap_remove(k)).ok())
        .unwrap_or_else(|| vec![0u8; len]);
    yuv.write_rgba8(&mut buffer);
    let rgba = Arc::new(buffer);
    Picture {
        width: width as u32,
        height: height as u32,
        rgba,
    }
}

/// The picture size of a keyframe's access unit (decoded once).
pub fn frame_size(annex_b: &[u8]) -> Result<(u32, u32), VideoError> {
    let mut decoder = new_decoder()?;
    let yuv = decode(&mut decoder, 0, annex_b)?.ok_or_else(|| no_picture(0))?;
    let (width, height) = yuv.dimensions();
    Ok((width as u32, height as u32))
}

/// The mean brightness (luma, 0–255) of every frame of `video`, decoded in order.
pub fn mean_luma(video: &Video) -> Result<Vec<f64>, VideoError> {
    Ok(luma_curves(video, false)?.0)
}

/// How much each frame of `video` differs from the one before: the mean absolute change of
/// luma (0–255) over every 4th pixel of every 4th row, 0 for the first frame. A skater's
/// motion energy, for the stroke-rhythm sync.
pub fn motion_energy(video: &Video) -> Result<Vec<f64>, VideoError> {
    Ok(luma_curves(video, true)?.1)
}

/// Every 4th pixel of every 4th row: a frame's motion read at a sixteenth of its pixels.
const MOTION_STEP: usize = 4;

/// The mean luma and, where `with_motion`, the motion energy of every frame of `video`,
/// decoded in order (the motion empty otherwise).
fn luma_curves(video: &Video, with_motion: bool) -> Result<(Vec<f64>, Vec<f64>), VideoError> {
    let mut decoder = new_decoder()?;
    let n = video.frames.len();
    let (mut means, mut motion) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let mut before: Vec<u8> = Vec::new();
    for (k, frame) in video.frames.iter().enumerate() {
        if k == 0 && !frame.keyframe {
            return Err(VideoError::NoKeyframe(0));
        }
        let yuv = decode(&mut decoder, k, &frame.data)?.ok_or_else(|| no_picture(k))?;
        let (width, height) = yuv.dimensions();
        let stride = yuv.strides().0;
        let y = yuv.y();
        let sum: u64 = (0..height)
            .filter_map(|row| y.get(row * stride..row * stride + width))
            .map(|line| line.iter().map(|&v| u64::from(v)).sum::<u64>())
            .sum();
        means.push(sum as f64 / (width * height).max(1) as f64);
        if !with_motion {
            continue;
        }
        let sampled: Vec<u8> = (0..height)
            .step_by(MOTION_STEP)
            .filter_map(|row| y.get(row * stride..row * stride + width))
            .flat_map(|line| line.iter().step_by(MOTION_STEP).copied())
            .collect();
        let change = if before.len() == sampled.len() && !sampled.is_empty() {
            let total: u64 = (before.iter().zip(&sampled))
                .map(|(a, b)| u64::from(a.abs_diff(*b)))
                .sum();
            total as f64 / sampled.len() as f64
        } else {
            0.0
        };
        motion.push(change);
        before = sampled;
    }
    Ok((means, motion))
}
