//! Test clips: H.264 frames with their own index drawn in them as a row of black and white
//! blocks (bit k of the index is block k from the left), encoded by OpenH264's encoder.

#![allow(dead_code)]

use openh264::OpenH264API;
use openh264::encoder::{BitRate, Encoder, EncoderConfig, FrameRate, IntraFramePeriod};
use openh264::formats::YUVBuffer;
use skater::recording::video::{Video, VideoFrame, is_idr};
use skater::video::Picture;

/// Bits of the frame index drawn in each frame.
pub const BITS: usize = 12;

/// The block size of the index's bits [px].
fn block(width: usize) -> usize {
    (width / BITS).min(64) & !15
}

/// A clip of `n` frames at `fps` from `offset` [s], `width`×`height`, a keyframe every `gop`
/// frames, each frame showing its index (and a moving gradient below it, so that frames
/// differ beyond the index).
pub fn numbered_clip(offset: f64, fps: f64, n: usize, size: (usize, usize), gop: u32) -> Video {
    encode(offset, fps, n, size, gop, |_| 0)
}

/// A numbered clip of `n` frames at `fps` whose background turns bright (a flash, a light
/// switched on) from frame `flash` on.
pub fn flashed_clip(offset: f64, fps: f64, n: usize, size: (usize, usize), flash: usize) -> Video {
    encode(
        offset,
        fps,
        n,
        size,
        30,
        |k| if k >= flash { 90 } else { 0 },
    )
}

fn encode(
    offset: f64,
    fps: f64,
    n: usize,
    size: (usize, usize),
    gop: u32,
    light: impl Fn(usize) -> usize,
) -> Video {
    let b = block(size.0);
    painted_clip(offset, fps, n, size, gop, |k, x, y| {
        if y < b && x < BITS * b {
            if (k >> (x / b)) & 1 == 1 { 235 } else { 16 }
        } else {
            ((x + 3 * k + y / 2) % 100 + 28 + light(k) + grain(x, y, k)) as u8
        }
    })
}

/// A clip of `n` frames at `fps` from `offset` [s], `width`×`height`, a keyframe every `gop`
/// frames, the luma of pixel (x, y) of frame k `paint(k, x, y)` (grey chroma).
pub fn painted_clip(
    offset: f64,
    fps: f64,
    n: usize,
    size: (usize, usize),
    gop: u32,
    paint: impl Fn(usize, usize, usize) -> u8,
) -> Video {
    let (width, height) = size;
    let config = EncoderConfig::new()
        .max_frame_rate(FrameRate::from_hz(fps as f32))
        .intra_frame_period(IntraFramePeriod::from_num_frames(gop))
        // Keyframes every `gop` frames and nowhere else (the grain would look like cuts).
        .scene_change_detect(false)
        // Every frame encoded (the rate control would otherwise drop some at 1080p; OpenH264
        // warns that it then cannot hold the bit rate, which is fine for a test clip).
        .skip_frames(false)
        .bitrate(BitRate::from_bps((width * height * 4) as u32));
    let mut encoder =
        Encoder::with_api_config(OpenH264API::from_source(), config).expect("an encoder");
    let mut frames = Vec::with_capacity(n);
    for k in 0..n {
        let mut yuv = vec![128u8; width * height * 3 / 2];
        for y in 0..height {
            for x in 0..width {
                yuv[y * width + x] = paint(k, x, y);
            }
        }
        let source = YUVBuffer::from_vec(yuv, width, height);
        let data = encoder.encode(&source).expect("encodes").to_vec();
        frames.push(VideoFrame {
            t: offset + k as f64 / fps,
            keyframe: is_idr(&data),
            data: data.into(),
        });
    }
    Video {
        camera: "test".into(),
        format: "h264".into(),
        offset,
        sync: "manual".into(),
        source: "numbered".into(),
        width: width as u16,
        height: height as u16,
        frames,
    }
}

/// Film grain: a little noise of its own in every frame, so that the encoder spends bits
/// as on camera footage (about 6 Mbit/s at 1080p) and the decoder works as hard.
fn grain(x: usize, y: usize, k: usize) -> usize {
    let h = (x as u32).wrapping_mul(0x9e37_79b1)
        ^ (y as u32).wrapping_mul(0x85eb_ca6b)
        ^ (k as u32).wrapping_mul(0xc2b2_ae35);
    ((h ^ (h >> 15)).wrapping_mul(0x2c1b_3c6d) >> 28) as usize
}

/// The index drawn in a decoded frame.
pub fn frame_number(picture: &Picture) -> usize {
    let b = block(picture.width as usize);
    (0..BITS)
        .filter(|bit| {
            let (x, y) = (bit * b + b / 2, b / 2);
            picture.rgba[(y * picture.width as usize + x) * 4] > 128
        })
        .map(|bit| 1 << bit)
        .sum()
}
