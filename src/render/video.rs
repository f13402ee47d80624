//! Video frames as images: the decoded picture at its own resolution, or beside the 3D view
//! at the view's height (the layout a coach compares in: the athlete left, the model right).

use crate::video::Picture;
use image::imageops::{FilterType, resize};
use image::{Rgba, RgbaImage};

/// The background where no frame is shown (the clip has none at that time).
const NO_FRAME: Rgba<u8> = Rgba([24, 24, 28, 255]);

/// The picture as an image at its own resolution.
pub fn picture_image(picture: &Picture) -> RgbaImage {
    RgbaImage::from_raw(picture.width, picture.height, picture.rgba.to_vec())
        .unwrap_or_else(|| RgbaImage::from_pixel(picture.width, picture.height, NO_FRAME))
}

/// The width a picture of `picture_size` takes at `height`, its aspect kept (a 4:3 panel
/// where there is no picture).
fn panel_width(picture_size: Option<(u32, u32)>, height: u32) -> u32 {
    let (w, h) = picture_size.unwrap_or((4, 3));
    ((u64::from(w) * u64::from(height)) / u64::from(h.max(1))).max(1) as u32
}

/// The video panel (scaled to the view's height, or dark where there is no frame) to the
/// left of the 3D view `view`; `clip_size` fixes the panel's width so that every frame of a
/// sequence has the same size.
pub fn side_by_side(
    picture: Option<&Picture>,
    clip_size: (u32, u32),
    view: &RgbaImage,
) -> RgbaImage {
    let height = view.height();
    let panel = panel_width(Some(clip_size), height);
    let mut out = RgbaImage::from_pixel(panel + view.width(), height, NO_FRAME);
    if let Some(picture) = picture {
        let scaled = resize(&picture_image(picture), panel, height, FilterType::Triangle);
        image::imageops::replace(&mut out, &scaled, 0, 0);
    }
    image::imageops::replace(&mut out, view, i64::from(panel), 0);
    out
}

/// `view` with the frame of `video` shown at `t` to its left (a dark panel where the clip has
/// no frame then); an error where that frame does not decode.
pub fn beside_view(
    video: &crate::recording::video::Video,
    decoder: &mut crate::video::ClipDecoder,
    t: f64,
    view: &RgbaImage,
) -> Result<RgbaImage, crate::video::VideoError> {
    let picture = match crate::video::frame_shown_at(video, t) {
        Some(k) => Some(decoder.picture(video, k)?),
        None => None,
    };
    let size = (u32::from(video.width), u32::from(video.height));
    Ok(side_by_side(picture.as_ref(), size, view))
}

/// A report's pictures: the 3D view at a time, with the frame of one of the recording's
/// cameras beside it where the recording has video (what the CLI's and the app's reports
/// draw).
pub struct ReportPictures<'a> {
    offscreen: crate::render::Offscreen,
    replay: &'a crate::replay::Replay,
    view: crate::scene::ViewOptions,
    clip: Option<(
        &'a crate::recording::video::Video,
        crate::video::ClipDecoder,
    )>,
}

impl<'a> ReportPictures<'a> {
    /// Pictures of `replay` with a 3D view of `width`×`height` pixels, beside it the frame
    /// of `camera` (the recording's first camera where `None` or not found).
    pub fn new(
        replay: &'a crate::replay::Replay,
        [width, height]: [u32; 2],
        camera: Option<&str>,
    ) -> Result<Self, crate::render::RenderError> {
        let videos = &replay.recording.videos;
        let clip = (camera.and_then(|c| videos.iter().find(|v| v.camera == c)))
            .or(videos.first())
            .and_then(|v| Some((v, crate::video::ClipDecoder::new(64 << 20).ok()?)));
        Ok(Self {
            offscreen: crate::render::Offscreen::new(width, height)?,
            replay,
            view: crate::scene::ViewOptions::default(),
            clip,
        })
    }

    /// The picture at `t` as PNG bytes; `None` where the view cannot be drawn.
    pub fn png_at(&mut self, t: f64) -> Option<Vec<u8>> {
        let scene = crate::scene::Scene::build(self.replay, t, &self.view);
        let view = self.offscreen.render(&scene).ok()?;
        let frame = match &mut self.clip {
            // A frame that does not decode leaves its panel dark; the report says nothing
            // false about it (its caption is the 3D view's time).
            Some((video, decoder)) => beside_view(video, decoder, t, &view).unwrap_or_else(|_| {
                side_by_side(None, (video.width.into(), video.height.into()), &view)
            }),
            None => view,
        };
        crate::render::export::png_bytes(&frame).ok()
    }
}
