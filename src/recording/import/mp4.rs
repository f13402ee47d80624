//! Video clips from MP4 and MOV files (phones, lab cameras) through `re_mp4`: the first
//! video track's H.264 samples as Annex B access units, the sequence and picture parameter
//! sets put before every keyframe (what Foxglove's `CompressedVideo` asks for). H.265, AV1
//! and VP8/9 are refused by name (no decoder in this build), and so are clips with B-frames,
//! whose frames would have to be decoded out of the order they are shown in.

use super::{ImportError, error};
use crate::recording::video::{Video, VideoFrame};
use re_mp4::{Mp4, StsdBoxContent, TrackKind};
use std::path::Path;

const START_CODE: [u8; 4] = [0, 0, 0, 1];

/// The clip at `path` as a [`Video`] of camera `camera` starting at `offset` [s].
pub fn read_clip(path: &Path, camera: &str, offset: f64) -> Result<Video, ImportError> {
    let bytes = super::read_input(path)?;
    let mp4 = std::panic::catch_unwind(|| Mp4::read_bytes(&bytes))
        .map_err(|_| error(path, "damaged MP4/MOV file"))?
        .map_err(|e| error(path, format!("not a readable MP4/MOV file ({e})")))?;
    let track = (mp4.tracks().values())
        .find(|t| t.kind == Some(TrackKind::Video))
        .ok_or_else(|| error(path, "no video track"))?;
    let stsd = &track.trak(&mp4).mdia.minf.stbl.stsd.contents;
    let avc = match stsd {
        StsdBoxContent::Avc1(avc1) => &avc1.avcc.contents,
        other => {
            let codec = other
                .codec_string()
                .unwrap_or_else(|| "an unknown codec".into());
            return Err(error(
                path,
                format!(
                    "video in {codec}: this build stores H.264 (avc1) only; re-encode with `ffmpeg -i IN -c:v libx264 -bf 0 OUT.mp4`"
                ),
            ));
        }
    };
    let matrix = &track.trak(&mp4).tkhd.matrix;
    let rotation = rotation_degrees((matrix.a, matrix.b));
    if rotation != 0 {
        return Err(error(
            path,
            format!(
                "the clip is shown turned {rotation}° counterclockwise (its track's display matrix, as phones write it); this build stores upright frames only: `ffmpeg -i IN -c:v libx264 -bf 0 OUT.mp4` turns them upright"
            ),
        ));
    }
    let length_size = usize::from(avc.length_size_minus_one & 3) + 1;
    let parameter_sets: Vec<u8> = (avc.sequence_parameter_sets.iter())
        .chain(&avc.picture_parameter_sets)
        .flat_map(|nal| START_CODE.iter().chain(&nal.bytes).copied())
        .collect();
    let mut frames = Vec::with_capacity(track.samples.len());
    let mut last_shown = i64::MIN;
    for sample in &track.samples {
        if sample.composition_timestamp < last_shown {
            return Err(error(
                path,
                "the clip has B-frames (frames decoded out of the order they are shown); re-encode with `ffmpeg -i IN -c:v libx264 -bf 0 OUT.mp4`",
            ));
        }
        last_shown = sample.composition_timestamp;
        let data = bytes
            .get(sample.byte_range())
            .ok_or_else(|| error(path, "a video sample lies outside the file (truncated?)"))?;
        let mut unit = Vec::with_capacity(data.len() + parameter_sets.len() + 16);
        if sample.is_sync {
            unit.extend(&parameter_sets);
        }
        append_annex_b(data, length_size, &mut unit).ok_or_else(|| {
            error(
                path,
                "a video sample's NAL lengths do not add up (damaged?)",
            )
        })?;
        let t = offset + sample.composition_timestamp as f64 / sample.timescale.max(1) as f64;
        frames.push(VideoFrame {
            t,
            keyframe: sample.is_sync,
            data: unit.into(),
        });
    }
    if frames.is_empty() {
        return Err(error(path, "the video track has no frames"));
    }
    Ok(Video {
        camera: camera.to_owned(),
        format: "h264".into(),
        offset,
        sync: "manual".into(),
        source: (path.file_name()).map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
        width: track.width,
        height: track.height,
        frames,
    })
}

/// Appends the length-prefixed NAL units of an MP4 sample as Annex B; `None` where the
/// lengths run past the sample.
fn append_annex_b(mut data: &[u8], length_size: usize, out: &mut Vec<u8>) -> Option<()> {
    while !data.is_empty() {
        let head = data.get(..length_size)?;
        let length = head.iter().fold(0usize, |n, b| (n << 8) | usize::from(*b));
        let nal = data.get(length_size..length_size.checked_add(length)?)?;
        out.extend(START_CODE);
        out.extend(nal);
        data = &data[length_size + length..];
    }
    Some(())
}

/// The turn a track's display matrix asks for, counterclockwise in whole degrees (0, 90,
/// 180 or 270, as ffmpeg reports it; a mirrored or sheared matrix reads as its nearest
/// turn).
fn rotation_degrees((a, b): (i32, i32)) -> i32 {
    // a = cos, b = sin in 16.16 fixed point (ISO/IEC 14496-12, 8.3.2).
    let degrees = -f64::from(b).atan2(f64::from(a)).to_degrees();
    (((degrees / 90.0).round() as i32 * 90) + 360) % 360
}
