//! Rerun out for the recording's camera clips: each as a `VideoStream` (H.264, Annex B
//! samples, one per frame at its session time) under `video/<camera>`, shown in a 2D view
//! of its own beside the 3D view.

use super::RerunError;
use super::export::Logger;
use crate::recording::video::Video;
use re_sdk::blueprint::{ContainerLike, Spatial2DView};
use re_sdk_types::archetypes::VideoStream;
use re_sdk_types::components::VideoCodec;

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
                .with_many_sample(video.frames.iter().map(|f| f.data.clone()))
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
