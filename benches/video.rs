//! Decoding stored clips at 1080p: frames per second decoding in order (goal ≥ 120 fps on
//! 2 cores; `SKATER_BENCH_CLIP=clip.mp4` measures a clip of your own) and a seek to a random
//! frame of a 10 s clip with a 1 s group of pictures (goal p95 ≤ 100 ms; the p95 is
//! printed, criterion measures the mean).

#[path = "../tests/common/clip.rs"]
mod clip;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use skater::video::{ClipDecoder, DecodeWorker};
use std::time::Instant;

const HD: (usize, usize) = (1920, 1080);

/// The clip to decode: `SKATER_BENCH_CLIP` (an MP4 with H.264, e.g. camera footage or
/// ffmpeg's libx264 High profile, whose CABAC decodes slower than OpenH264's own baseline
/// stream), else 60 synthetic 1080p frames from OpenH264's encoder.
fn bench_clip() -> skater::recording::video::Video {
    if let Some(path) = std::env::var_os("SKATER_BENCH_CLIP") {
        let mut video = skater::recording::import::mp4::read_clip(path.as_ref(), "bench", 0.0)
            .expect("SKATER_BENCH_CLIP: an MP4 with H.264");
        video.frames.truncate(300);
        return video;
    }
    clip::numbered_clip(0.0, 30.0, 60, HD, 30)
}

fn decode_1080p(c: &mut Criterion) {
    let video = bench_clip();
    let bytes: usize = video.frames.iter().map(|f| f.data.len()).sum();
    eprintln!(
        "video/decode_1080p: the clip is {:.1} Mbit/s",
        bytes as f64 * 8.0 / (video.duration() + 1.0 / 30.0) / 1e6
    );
    let mut group = c.benchmark_group("video");
    group.sample_size(10);
    group.throughput(Throughput::Elements(video.frames.len() as u64));
    group.bench_function("decode_1080p", |b| {
        b.iter(|| {
            // No cache: every frame decoded and converted to RGBA once.
            let mut decoder = ClipDecoder::new(0).expect("a decoder");
            for k in 0..video.frames.len() {
                decoder.picture(&video, k).expect("decodes");
            }
            decoder.decoded
        })
    });
    // The same frames decoded to YUV only (the brightness curve of the flash sync).
    group.bench_function("decode_1080p_yuv", |b| {
        b.iter(|| {
            skater::video::decode::mean_luma(&video)
                .expect("decodes")
                .len()
        })
    });
    group.finish();
}

/// A fixed pseudo-random sequence of frame indices below `n`.
fn random_frames(n: usize, count: usize) -> Vec<usize> {
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    (0..count)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state % n as u64) as usize
        })
        .collect()
}

fn seek_random(c: &mut Criterion) {
    let video = clip::numbered_clip(0.0, 30.0, 300, HD, 30);
    let frames = random_frames(video.frames.len(), 40);
    // The app's bound (256 MB); each seek lands far from the last, so it decodes from a
    // keyframe.
    let mut decoder = ClipDecoder::new(256 << 20).expect("a decoder");
    let mut times: Vec<f64> = (frames.iter())
        .map(|&k| {
            let start = Instant::now();
            decoder.picture(&video, k).expect("decodes");
            start.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    eprintln!(
        "video/seek_random: p50 {:.1} ms, p95 {:.1} ms over {} seeks",
        times[times.len() / 2] * 1e3,
        times[times.len() * 95 / 100] * 1e3,
        times.len()
    );
    let mut group = c.benchmark_group("video");
    group.sample_size(10);
    let mut next = 0;
    group.bench_function("seek_random", |b| {
        b.iter(|| {
            let mut decoder = ClipDecoder::new(256 << 20).expect("a decoder");
            next = (next + 1) % frames.len();
            decoder
                .picture(&video, frames[next])
                .expect("decodes")
                .width
        })
    });
    group.finish();
}

/// CPU work standing in for drawing one window frame (the app's window took 30 ms a frame
/// on llvmpipe): spins, so that it holds a core as drawing does.
fn draw_a_window_frame() {
    let until = Instant::now() + std::time::Duration::from_millis(15);
    while Instant::now() < until {
        std::hint::spin_loop();
    }
}

/// Playing a 1080p clip forward as the video pane does, a window frame drawn per clip frame:
/// decoding on the window's thread (`play_1080p_on_the_window_thread`) against the decoding
/// thread, which decodes the next frames while the window draws.
fn play_1080p(c: &mut Criterion) {
    let video = bench_clip();
    let mut group = c.benchmark_group("video");
    group.sample_size(10);
    group.throughput(Throughput::Elements(video.frames.len() as u64));
    group.bench_function("play_1080p_on_the_window_thread", |b| {
        b.iter(|| {
            let mut decoder = ClipDecoder::new(128 << 20).expect("a decoder");
            for k in 0..video.frames.len() {
                decoder.picture(&video, k).expect("decodes");
                draw_a_window_frame();
            }
        })
    });
    group.bench_function("play_1080p_decoding_thread", |b| {
        b.iter(|| {
            let worker = DecodeWorker::new(&video, 128 << 20).expect("a decoder");
            for k in 0..video.frames.len() {
                let wait = std::time::Duration::from_secs(10);
                worker.picture(k, wait).expect("in time").expect("decodes");
                draw_a_window_frame();
            }
        })
    });
    group.finish();
}

criterion_group!(benches, decode_1080p, seek_random, play_1080p);
criterion_main!(benches);
