//! The app in a window: eframe with its wgpu device behind the 3D view.

use super::Viewer;
use egui::Ui;

/// Why the window could not be shown.
#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    #[error(
        "no display available (DISPLAY is not set): `skater view` needs a window; `skater render` draws images off-screen"
    )]
    NoDisplay,
    #[error("the window could not be opened: {0}")]
    Window(String),
}

/// What the window's pass is cleared to (display values): the scene's sky, since the 3D
/// view is drawn straight into that pass, over it.
pub const CLEAR_COLOR: [f32; 4] = crate::scene::palette::SKY;

/// The eframe application: the viewer with eframe's wgpu device.
struct App {
    viewer: Viewer,
}

impl eframe::App for App {
    fn ui(&mut self, ui: &mut Ui, frame: &mut eframe::Frame) {
        self.viewer.ui(ui, frame.wgpu_render_state());
    }

    fn clear_color(&self, _visuals: &egui::Visuals) -> [f32; 4] {
        CLEAR_COLOR
    }
}

/// Whether a window can be opened at all (on X11 systems: `DISPLAY` is set and not empty).
pub fn check_display() -> Result<(), ViewError> {
    let unset = std::env::var_os("DISPLAY").is_none_or(|d| d.is_empty());
    if cfg!(all(unix, not(target_os = "macos"))) && unset {
        return Err(ViewError::NoDisplay);
    }
    Ok(())
}

/// Opens the app window on `viewer` and runs until it is closed.
pub fn run(viewer: Viewer) -> Result<(), ViewError> {
    check_display()?;
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("skater")
            .with_inner_size([1440.0, 880.0])
            .with_drag_and_drop(true),
        renderer: eframe::Renderer::Wgpu,
        // The UI has no gradients to band; dithering costs every pixel of every frame on
        // a software rasteriser.
        dithering: false,
        // The 3D view draws into the window's pass (`viewport`): it needs the renderer's
        // depth buffer there, 24 bits (`render::DEPTH_FORMAT`).
        depth_buffer: 24,
        ..Default::default()
    };
    eframe::run_native(
        "skater",
        options,
        Box::new(move |_| Ok(Box::new(App { viewer }))),
    )
    .map_err(|e| ViewError::Window(e.to_string()))
}
