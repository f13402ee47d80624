//! What a coach reads in the app, through egui_kittest: plain words with units in the stroke
//! table, a legend of only what the recording has, windows that open beside the panels.
#![cfg(feature = "app")]

mod common;

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use skater::app::{Session, Viewer};
use skater::recording::Location;
use skater::recording::synth::{SynthOptions, synthesize};

fn harness(session: Session, size: [f32; 2]) -> Harness<'static, Viewer> {
    let mut h = common::harness_of_size(session, size);
    h.run();
    h
}

fn open_strokes(h: &mut Harness<'_, Viewer>) {
    h.get_by_label("View").click();
    h.run();
    h.get_by_label("Strokes: table and curves").click();
    h.run();
    h.key_press(egui::Key::Escape);
    h.run();
}

#[test]
fn the_stroke_tables_headers_are_words_with_units_not_names_or_radians() {
    let mut h = harness(Session::open(&common::sample()).unwrap(), [1600.0, 1000.0]);
    open_strokes(&mut h);
    for reading in skater::strokes::Figures::READINGS {
        let heading = reading.heading();
        assert!(
            !heading.contains('_') && !heading.contains("rad"),
            "{heading}"
        );
        h.get_by_label(&heading);
    }
    h.get_by_label("push-off angle [°]");
    assert!(h.query_by_label_contains("theta_takeoff").is_none());
    assert!(h.query_by_label_contains("f_n_mean").is_none());
}

/// The layers the View menu lists (the same list as the legend over the 3D view), by their
/// short names.
fn listed_layers(h: &mut Harness<'_, Viewer>) -> Vec<&'static str> {
    h.get_by_label("View").click();
    h.run();
    let listed = (skater::scene::legend::LEGEND.iter())
        .filter(|item| h.query_by_label(item.name).is_some())
        .map(|item| item.short)
        .collect();
    h.key_press(egui::Key::Escape);
    h.run();
    listed
}

#[test]
fn the_legend_lists_only_the_layers_the_recording_has() {
    // The bundled session: iGPS and LPM, no motion capture, no change made yet (no ghost).
    let mut h = harness(Session::open(&common::sample()).unwrap(), [1600.0, 1000.0]);
    let listed = listed_layers(&mut h);
    assert!(
        listed.contains(&"iGPS") && listed.contains(&"LPM"),
        "{listed:?}"
    );
    assert!(!listed.contains(&"mocap"), "{listed:?}");
    assert!(!listed.contains(&"ghost (before the change)"), "{listed:?}");
    assert!(!listed.contains(&"second straight"), "{listed:?}");
    // A lab capture: motion capture only.
    let rec = synthesize(&SynthOptions {
        mocap: true,
        straights: 1,
        ..SynthOptions::default()
    })
    .unwrap();
    assert!(rec.igps.is_empty() && rec.mocap.contains_key(&Location::Body));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("lab.mcap");
    skater::recording::store::save(&rec, &path).unwrap();
    let mut h = harness(Session::open(&path).unwrap(), [1600.0, 1000.0]);
    let listed = listed_layers(&mut h);
    assert!(listed.contains(&"mocap"), "{listed:?}");
    assert!(
        !listed.contains(&"iGPS") && !listed.contains(&"LPM"),
        "{listed:?}"
    );
}

#[test]
fn new_windows_and_dialogs_open_between_the_panels_not_over_the_model_panel() {
    for size in [[1280.0, 720.0], [1600.0, 1000.0]] {
        let mut h = harness(Session::open(&common::sample()).unwrap(), size);
        // Without a GPU the 3D view's place says so, over the whole space between the panels.
        let view = h.get_by_label_contains("3D view off").rect();
        open_strokes(&mut h);
        h.get_by_label("View").click();
        h.run();
        h.get_by_label("Compare two straights").click();
        h.run();
        h.key_press(egui::Key::Escape);
        h.run();
        for title in ["Strokes", "Compare two straights"] {
            let rect = h.get_by_label(title).rect();
            assert!(
                rect.min.x >= view.min.x - 0.5 && rect.max.x <= view.max.x + 0.5,
                "{size:?}: {title} at {rect:?}, the view at {view:?}"
            );
        }
        let panel = h.get_by_label_contains("End speed").rect();
        let strokes = h.get_by_label("Strokes").rect();
        assert!(
            strokes.min.x > panel.max.x,
            "{size:?}: over the model panel"
        );
        // The file picker and the help open there too.
        h.key_press(egui::Key::F1);
        h.run();
        h.get_by_label("File").click();
        h.run();
        h.get_by_label("Open path...").click();
        h.run();
        for title in ["Open a recording", "Help: the screen and the keys"] {
            let rect = h.get_by_label(title).rect();
            assert!(
                rect.min.x > panel.max.x && rect.max.x <= view.max.x + 0.5,
                "{size:?}: {title} at {rect:?}, the view at {view:?}, the model panel's text ends at {}",
                panel.max.x
            );
        }
    }
}
