//! Exports a coach can find: the screenshot, the GIF, the report and the stroke table go where the user says,
//! through the desktop's save dialog or the app's own picker, proposed under a name after the
//! straight and the loop (`sample-straight-2-strokes-3-4.gif`) in the recording's folder.

use super::{Picking, Viewer, file_picker, jobs};
use crate::render::export;
use std::path::{Path, PathBuf};

/// What is exported.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Export {
    Screenshot,
    Gif,
    Report,
    /// The current straight's stroke table as CSV (as `skater strokes --csv`).
    StrokeTable,
    /// The session as a Rerun `.rrd` file.
    #[cfg(feature = "rerun")]
    Rerun,
}

impl Export {
    /// The file's extension.
    pub fn extension(self) -> &'static str {
        match self {
            Export::Screenshot => "png",
            Export::Gif => "gif",
            Export::Report => "html",
            Export::StrokeTable => "csv",
            #[cfg(feature = "rerun")]
            Export::Rerun => "rrd",
        }
    }

    /// The name proposed after the session's stem and what the export shows.
    fn suffix(self) -> &'static str {
        match self {
            Export::Report => "-report",
            Export::StrokeTable => "-strokes",
            _ => "",
        }
    }

    fn what(self) -> &'static str {
        match self {
            Export::Screenshot => "PNG picture",
            Export::Gif => "GIF animation",
            Export::Report => "HTML report",
            Export::StrokeTable => "stroke table (CSV)",
            #[cfg(feature = "rerun")]
            Export::Rerun => "Rerun recording",
        }
    }
}

/// The screenshot to take on the next frame and the one on its way, with where they go.
#[derive(Debug, Default)]
pub struct ScreenshotTo {
    due: Option<PathBuf>,
    taking: Option<PathBuf>,
}

impl Viewer {
    /// Asks where `export` goes (the desktop's save dialog, else the app's picker), proposing
    /// [`Viewer::output_path`]; the export starts once a place is chosen.
    pub(super) fn ask_export(&mut self, export: Export) {
        let proposed = self.output_path(export);
        let folder = self.folder();
        let name =
            (proposed.file_name()).map_or(String::new(), |n| n.to_string_lossy().into_owned());
        if file_picker::desktop_dialog_available() {
            let asked = std::time::Instant::now();
            let dialog = rfd::FileDialog::new()
                .add_filter(export.what(), &[export.extension()])
                .set_directory(&folder)
                .set_file_name(&name);
            match dialog.save_file() {
                Some(path) => return self.export_to(export, path),
                None if asked.elapsed() > std::time::Duration::from_millis(300) => {
                    return self.info("nothing exported: no file chosen".into());
                }
                // Nobody answers a dialog this fast: the portal is not there after all.
                None => {}
            }
        }
        self.picking = Picking::Export(export);
        self.picker.show_save(&folder, &name, export.extension());
    }

    /// Starts `export` into `path`, unless `path` is the recording itself.
    pub(super) fn export_to(&mut self, export: Export, path: PathBuf) {
        if self.is_the_recording(&path) {
            return self.error(format!(
                "{} is the recording itself: choose another name for the {}",
                path.display(),
                export.what()
            ));
        }
        match export {
            Export::Screenshot => self.screenshot_to.due = Some(path),
            Export::Gif => self.export_gif(path),
            Export::Report => self.export_report(path),
            Export::StrokeTable => self.export_stroke_table(&path),
            #[cfg(feature = "rerun")]
            Export::Rerun => self.send_to_rerun(crate::rerun::export::Sink::Save(path)),
        }
    }

    /// Writes the current straight's stroke table (measured beside the model, units in the
    /// header) as CSV to `path`.
    fn export_stroke_table(&mut self, path: &Path) {
        let written = match self.session.strokes(self.straight) {
            Some(Ok(table)) => {
                // For a coach: the table's own words and units.
                let text = table.csv_with(crate::strokes::Headings::Words);
                crate::files::write_atomic(path, |w| w.write_all(text.as_bytes()))
                    .map_err(|e| e.to_string())
            }
            Some(Err(e)) => Err(e.clone()),
            None => Err("the recording has no straight".into()),
        };
        match written {
            Ok(()) => self.info(format!("stroke table saved to {}", path.display())),
            Err(e) => self.error(format!("could not save the stroke table: {e}")),
        }
    }

    /// Whether `path` is the recording's file (through links, `..` or hard links).
    fn is_the_recording(&self, path: &Path) -> bool {
        (self.session.path.as_deref()).is_some_and(|p| crate::files::same_file(p, path))
    }

    /// Asks the window for the screenshot due (on the frame after its place was chosen) and
    /// saves those that arrived.
    pub(super) fn screenshots(&mut self, ctx: &egui::Context) {
        if let Some(path) = self.screenshot_to.due.take() {
            self.screenshot_to.taking = Some(path);
            let (tx, repaint) = (self.screenshot_tx.clone(), ctx.clone());
            ctx.request_screenshot(move |image| {
                let _ = tx.send(image);
                repaint.request_repaint();
            });
        }
        while let Ok(shot) = self.screenshot_rx.try_recv() {
            let [w, h] = shot.size;
            let pixels = (shot.pixels.iter())
                .flat_map(|c| c.to_srgba_unmultiplied())
                .collect();
            let path = (self.screenshot_to.taking.take())
                .unwrap_or_else(|| self.output_path(Export::Screenshot));
            let saved = image::RgbaImage::from_raw(w as u32, h as u32, pixels)
                .ok_or_else(|| "the screenshot has the wrong size".to_owned())
                .and_then(|img| export::save_png(&img, &path).map_err(|e| e.to_string()));
            match saved {
                Ok(()) => self.info(format!("screenshot saved to {}", path.display())),
                Err(e) => self.error(format!("could not save the screenshot: {e}")),
            }
        }
    }

    /// The place proposed for `export`: `<recording>-straight-<n>-strokes-<a>-<b>.<ext>` for
    /// the loop (its first and last stroke, counted from 1 in the straight, as the app shows
    /// them), else `<recording>-straight-<n>-at-<t>s.<ext>` (the report:
    /// `<recording>-straight-<n>-report.html`), in the recording's folder (else the working
    /// directory).
    pub(super) fn output_path(&self, export: Export) -> PathBuf {
        let stem = (self.session.path.as_ref())
            .and_then(|p| p.file_stem())
            .map_or("session".into(), |s| s.to_string_lossy().into_owned());
        let name = match export {
            Export::Report | Export::StrokeTable => format!(
                "{stem}-straight-{}",
                crate::numbering::number(self.straight)
            ),
            _ => jobs::export_name(&stem, &self.session, self.straight, &self.timeline),
        };
        (self.folder()).join(format!("{name}{}.{}", export.suffix(), export.extension()))
    }
}
