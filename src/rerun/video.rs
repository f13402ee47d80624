//! Rerun and the recording's camera clips. Out: each as a `VideoStream` (H.264, Annex B
//! samples, one per frame at its session time) under `video/<camera>`, shown in a 2D view
//! of its own beside the 3D view. In: a `VideoStream` on `skater/video/<camera>` becomes
//! that camera's frames.

use super::RerunError;
use super::export::Logger;
use super::ingest::{Decoder, component};
use crate::recording::clock;
use crate::recording::video::{Video, is_camera_name, is_idr, nal_units};
use re_sdk::blueprint::{ContainerLike, Spatial2DView};
use re_sdk::log::Chunk;
use re_sdk_types::archetypes::VideoStream;
use re_sdk_types::components::{VideoCodec, VideoSample};

/// The entity path of a camera's clip.
pub fn video_path(camera: &str) -> String {
    format!("video/{camera}")
}

impl Logger<'_> {
    /// Logs every clip: its codec once (static), its frames as samples on the session's
    /// timelines, their keyframe flags beside them.
    pub(super) fn videos(&mut self, videos: &[Video]) -> Result<(), RerunError> {
        for video in videos.iter().filter(|v| v.format == "h264") {
            let path = video_path(&video.camera);
            self.stream
                .log_static(path.as_str(), &VideoStream::new(VideoCodec::H264))?;
            let t: Vec<f64> = video.frames.iter().map(|f| f.t).collect();
            let columns = VideoStream::update_fields()
                .with_many_sample(video.frames.iter().map(|f| f.data.to_vec()))
                .with_many_is_keyframe(video.frames.iter().map(|f| f.keyframe))
                .columns_of_unit_batches()?;
            self.send(&path, &t, columns)?;
        }
        Ok(())
    }
}

/// A 2D view of each clip, for the blueprint.
pub fn video_views(videos: &[Video]) -> Vec<ContainerLike> {
    (videos.iter())
        .filter(|v| v.format == "h264")
        .map(|v| {
            let path = video_path(&v.camera);
            Spatial2DView::new(&v.camera).with_origin(path).into()
        })
        .collect()
}

/// A frame received on `skater/video/<camera>`: its session time, its H.264 access unit
/// (Annex B) and whether it decodes alone.
#[derive(Clone, Debug, PartialEq)]
pub struct StreamedFrame {
    pub camera: String,
    pub t: f64,
    pub data: Vec<u8>,
    pub keyframe: bool,
}

/// The camera an input path carries: `skater/video/<camera>` (letters, digits, `-`, `_`).
pub fn camera_of(path: &str) -> Option<&str> {
    let camera = path.trim_start_matches('/').strip_prefix("skater/video/")?;
    is_camera_name(camera).then_some(camera)
}

impl Decoder {
    /// Takes a chunk of a camera's `VideoStream`: its static codec, or its samples (one per
    /// row, H.264 in Annex B) into [`Decoder::frames`]; anything else is counted as ignored.
    pub(super) fn video_chunk(&mut self, chunk: &Chunk, path: &str, camera: &str) {
        let codecs = chunk.iter_component::<VideoCodec>(component("VideoStream:codec"));
        if let Some(codec) = codecs.into_iter().flat_map(|c| c.to_vec()).last() {
            self.codecs.insert(path.to_owned(), codec);
        }
        if chunk.is_static() {
            return;
        }
        let rows = chunk.num_rows();
        match self.codecs.get(path) {
            Some(VideoCodec::H264) | None => {}
            Some(other) => {
                let why = format!("of a {other} VideoStream (H.264 only is recorded)");
                return self.ignore(path, &why, rows);
            }
        }
        let Some(seconds) = self.seconds_of(chunk, path) else {
            return;
        };
        let samples = chunk.iter_component::<VideoSample>(component("VideoStream:sample"));
        let (mut taken, mut not_h264, mut crowded) = (0, 0, 0);
        for (t, batch) in seconds.iter().zip(samples) {
            match batch.as_slice() {
                [] => continue,
                [sample] => {
                    let data: Vec<u8> = sample.0.0.to_vec();
                    if nal_units(&data).next().is_none() {
                        not_h264 += 1;
                    } else if !clock::representable(*t) {
                        self.invalid += 1;
                    } else {
                        let keyframe = is_idr(&data);
                        let camera = camera.to_owned();
                        (self.frames).push(StreamedFrame {
                            camera,
                            t: *t,
                            data,
                            keyframe,
                        });
                    }
                }
                _ => crowded += 1,
            }
            taken += 1;
        }
        if not_h264 > 0 {
            self.ignore(path, "whose sample is not H.264 in Annex B", not_h264);
        }
        if crowded > 0 {
            self.ignore(path, "with several video samples", crowded);
        }
        if rows > taken {
            self.ignore(path, "without a VideoStream sample", rows - taken);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_skater_video_paths_with_plain_camera_names_are_cameras() {
        assert_eq!(camera_of("/skater/video/side"), Some("side"));
        assert_eq!(camera_of("skater/video/lane-3_cam"), Some("lane-3_cam"));
        for path in [
            "skater/video/",
            "skater/video/a/b",
            "video/side",
            "skater/video/a b",
        ] {
            assert_eq!(camera_of(path), None, "{path}");
        }
    }
}
