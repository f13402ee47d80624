//! Frames to files: PNG stills and animated GIFs, written atomically.

use crate::files::write_atomic;
use image::codecs::gif::{GifEncoder, Repeat};
use image::codecs::png::PngEncoder;
use image::{Delay, Frame, ImageEncoder, RgbaImage};
use std::io;
use std::path::Path;

fn image_error(e: image::ImageError) -> io::Error {
    io::Error::other(e)
}

/// Writes `frame` as a PNG.
pub fn save_png(frame: &RgbaImage, path: &Path) -> io::Result<()> {
    write_atomic(path, |w| write_png(frame, w))
}

/// `frame` as PNG bytes (a picture inline in a page).
pub fn png_bytes(frame: &RgbaImage) -> io::Result<Vec<u8>> {
    let mut out = Vec::new();
    write_png(frame, &mut out)?;
    Ok(out)
}

fn write_png(frame: &RgbaImage, w: impl io::Write) -> io::Result<()> {
    PngEncoder::new(w)
        .write_image(
            frame.as_raw(),
            frame.width(),
            frame.height(),
            image::ExtendedColorType::Rgba8,
        )
        .map_err(image_error)
}

/// Writes `frames` as a looping GIF at `fps` frames per second.
pub fn save_gif(
    frames: impl IntoIterator<Item = RgbaImage>,
    fps: u32,
    path: &Path,
) -> io::Result<()> {
    write_atomic(path, |w| {
        let mut encoder = GifEncoder::new_with_speed(w, 10);
        encoder.set_repeat(Repeat::Infinite).map_err(image_error)?;
        let delay = Delay::from_numer_denom_ms(1000, fps.max(1));
        for frame in frames {
            encoder
                .encode_frame(Frame::from_parts(frame, 0, 0, delay))
                .map_err(image_error)?;
        }
        Ok(())
    })
}
