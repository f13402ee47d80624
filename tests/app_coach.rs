//! The traps a coach at the keyboard found, driven through egui_kittest: Esc in a menu,
//! typing into a field, File ▸ Open path, the ghost after a drag, playback at a straight's
//! end, the whole timeline clicked from end to end, and a drag of the switch shift that
//! rebuilds the model input once, when let go.
#![cfg(feature = "app")]

mod common;

use egui::Key;
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use skater::app::timeline::PlayMode;
use skater::app::{Session, Viewer};

use common::harness;

fn bundled() -> Harness<'static, Viewer> {
    let mut h = harness(Session::open(&common::sample()).unwrap());
    h.run();
    h
}

/// The number after `label` in the panel, e.g. the end speed in m/s.
fn number_after(h: &Harness<'_, Viewer>, label: &str) -> f64 {
    let node = h.get_by_label_contains(label);
    let text = node.value().unwrap_or_default();
    text.trim_start_matches(|c: char| !c.is_ascii_digit() && c != '-' && c != '+')
        .split_whitespace()
        .next()
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no number in {text:?}"))
}

#[test]
fn esc_in_an_open_menu_closes_the_menu_and_keeps_the_loop() {
    let mut h = bundled();
    h.key_press(Key::OpenBracket);
    h.key_press(Key::ArrowRight);
    h.key_press(Key::ArrowRight);
    h.key_press(Key::CloseBracket);
    h.run();
    let looped = h.state().timeline().loop_range;
    assert!(looped.is_some());
    h.get_by_label("View").click();
    h.run();
    h.get_by_label("whole straight (no trail)");
    h.key_press(Key::Escape);
    h.run();
    assert!(
        h.query_by_label("whole straight (no trail)").is_none(),
        "the menu closed"
    );
    assert_eq!(h.state().timeline().loop_range, looped, "the loop stays");
    h.key_press(Key::Escape);
    h.run();
    assert_eq!(
        h.state().timeline().loop_range,
        None,
        "a second Esc clears it"
    );
}

#[test]
fn typing_into_a_field_fires_no_shortcut() {
    let mut h = bundled();
    let t = h.state().timeline().t;
    // Clicked into, as a person would, then typed.
    h.get_by_role(Role::TextInput).click();
    h.run();
    assert!(h.get_by_role(Role::TextInput).is_focused());
    h.get_by_role(Role::TextInput).type_text("back [b] to b");
    h.run();
    h.key_press(Key::Space);
    h.key_press(Key::ArrowRight);
    h.run();
    assert!(
        h.state().session().bookmarks().is_empty(),
        "no bookmark made"
    );
    assert_eq!(h.state().timeline().loop_range, None);
    assert!(!h.state().timeline().playing);
    assert_eq!(h.state().timeline().t, t);
    h.get_by_label("Add (B)").click();
    h.run();
    let labels: Vec<String> = (h.state().session().bookmarks())
        .into_iter()
        .map(|b| b.1)
        .collect();
    assert_eq!(labels, ["back [b] to b"]);
}

#[test]
fn open_path_takes_a_typed_path_and_opens_it() {
    let dir = tempfile::tempdir().unwrap();
    let other = common::sample_copy(dir.path());
    let mut h = bundled();
    h.get_by_label("File").click();
    h.run();
    h.get_by_label("Open path...").click();
    h.run();
    h.get_by_label("Open a recording");
    // The path field has the keyboard at once; what it holds is replaced.
    h.key_press_modifiers(egui::Modifiers::COMMAND, Key::A);
    h.event(egui::Event::Text(other.clone()));
    h.run();
    assert!(
        h.state().session().bookmarks().is_empty(),
        "typing was not shortcuts"
    );
    h.key_press(Key::Enter);
    h.run();
    assert_eq!(
        h.state().session().path.as_deref(),
        Some(std::path::Path::new(&other)),
        "{:?}",
        h.state().message()
    );
    assert!(h.query_by_label("Open a recording").is_none());
}

#[test]
fn the_ghost_after_a_drag_is_the_run_before_it() {
    let end_of = |run: &skater::model::Run| {
        let s = run.samples.last().unwrap();
        s.vx_b.hypot(s.vy_b)
    };
    let mut h = bundled();
    let start = number_after(&h, "End speed");
    let start_run = end_of(
        h.state().session().replay.straights[0]
            .run
            .as_ref()
            .unwrap(),
    );
    let rect = h
        .get_by_role_and_label(Role::Slider, "ice friction μ")
        .rect();
    let at = |f: f32| rect.left_center() + egui::vec2(f * rect.width(), 0.0);
    h.drag_at(at(0.2));
    h.run();
    for f in [0.3, 0.45, 0.6, 0.7] {
        h.hover_at(at(f));
        h.run();
    }
    h.drop_at(at(0.7));
    h.run();
    let end = number_after(&h, "End speed");
    let change = number_after(&h, "change from the ghost");
    assert!(end < start - 0.05, "{start} → {end}");
    let ghost = end_of(h.state().session().ghost_of(0).expect("a ghost"));
    assert_eq!(ghost, start_run, "the ghost is the run before the drag");
    // Shown to 3 decimals, the end speeds to 2.
    assert!(
        (change - (end - start)).abs() < 0.0101,
        "change from the ghost {change} is the whole drag's {}",
        end - start
    );
    // The next change keeps this run as its ghost.
    h.drag_at(at(0.7));
    h.run();
    h.hover_at(at(0.5));
    h.run();
    h.drop_at(at(0.5));
    h.run();
    let again = number_after(&h, "End speed");
    let change = number_after(&h, "change from the ghost");
    assert!(
        (change - (again - end)).abs() < 0.0101,
        "{change} vs {}",
        again - end
    );
}

#[test]
fn on_a_straight_playback_stays_on_it() {
    let mut h = bundled();
    let (t0, t1) = {
        let s = &h.state().session().replay.straights[0];
        (s.t0, s.t1)
    };
    assert_eq!(h.state().timeline().mode, PlayMode::Straight);
    let (a, b) = h.state().visible_time();
    assert!(
        a <= t0 && a > t0 - 1.0 && b > t1 && b < t1 + 1.0,
        "the timeline shows straight 0: {a}–{b}"
    );
    h.state_mut().timeline_mut().seek(t1 - 0.3);
    h.key_press(Key::Space);
    let mut looped = false;
    for _ in 0..12 {
        h.step();
        let t = h.state().timeline().t;
        assert!(
            t >= t0 - 1e-9 && t <= t1 + 1e-9,
            "{t} left the straight {t0}–{t1}"
        );
        looped |= t < t1 - 0.5;
    }
    assert!(looped, "playback starts the straight over");
    h.state_mut().timeline_mut().repeat = false;
    h.state_mut().timeline_mut().seek(t1 - 0.3);
    for _ in 0..6 {
        h.step();
    }
    assert_eq!(h.state().timeline().t, t1);
    assert!(
        !h.state().timeline().playing,
        "stopped at the straight's end"
    );
}

#[test]
fn the_whole_timeline_can_be_clicked_and_played_through() {
    let mut h = bundled();
    let range = h.state().timeline().range;
    h.get_by_label("playback").click();
    h.run();
    h.get_by_label("whole session").click();
    h.run();
    assert_eq!(h.state().timeline().mode, PlayMode::Session);
    assert_eq!(h.state().visible_time(), range);
    // The scrub bar is the widget that says so on hover; click it from end to end.
    let bar = h
        .get_all_by_role(Role::Unknown)
        .filter(|n| {
            n.rect().height() > 35.0 && n.rect().height() < 45.0 && n.rect().width() > 1000.0
        })
        .map(|n| n.rect())
        .next_back()
        .expect("the scrub bar");
    for i in 0..=40 {
        let x = bar.left() + bar.width() * i as f32 / 40.0;
        h.drag_at(egui::pos2(x, bar.center().y));
        h.drop_at(egui::pos2(x, bar.center().y));
        h.run();
        let t = h.state().timeline().t;
        assert!(t >= range.0 && t <= range.1, "{t}");
    }
    // From a curve, play goes on at the next straight and skips the next curve.
    let straights: Vec<(f64, f64)> = (h.state().session().replay.straights.iter())
        .map(|s| (s.t0, s.t1))
        .collect();
    h.state_mut().timeline_mut().seek(straights[0].1 - 0.2);
    h.key_press(Key::Space);
    for _ in 0..4 {
        h.step();
        let t = h.state().timeline().t;
        assert!(
            straights
                .iter()
                .any(|(a, b)| t >= *a - 1e-9 && t <= *b + 1e-9),
            "{t} is in a curve"
        );
    }
    assert!(
        h.state().timeline().t >= straights[1].0,
        "went on to straight 1"
    );
}

#[test]
fn scrolling_on_the_timeline_zooms_it() {
    let mut h = bundled();
    let before = h.state().visible_time();
    let bar = h
        .get_all_by_role(Role::Unknown)
        .filter(|n| {
            n.rect().height() > 35.0 && n.rect().height() < 45.0 && n.rect().width() > 1000.0
        })
        .map(|n| n.rect())
        .next_back()
        .expect("the scrub bar");
    h.hover_at(bar.center());
    h.run_steps(3);
    h.event(egui::Event::MouseWheel {
        unit: egui::MouseWheelUnit::Point,
        delta: egui::vec2(0.0, 120.0),
        modifiers: egui::Modifiers::NONE,
        phase: egui::TouchPhase::Move,
        source: egui::MouseWheelSource::Wheel,
    });
    h.run_steps(10);
    let after = h.state().visible_time();
    assert!(
        after.1 - after.0 < 0.9 * (before.1 - before.0),
        "{before:?} → {after:?}"
    );
    assert!(after.0 >= before.0 - 1e-9 && after.1 <= before.1 + 1e-9);
}

#[test]
fn the_stroke_table_sorts_by_a_column_and_a_row_jumps_to_its_stroke() {
    let mut h = bundled();
    h.get_by_label("View").click();
    h.run();
    h.get_by_label("Strokes: table and curves").click();
    h.run();
    h.key_press(Key::Escape);
    h.run();
    assert!(
        h.state().strokes_window.open,
        "View ▸ Strokes opens the window"
    );
    // Twice on a column's name: sorted by it, then the other way round.
    h.get_by_label("push-off angle [°]").click();
    h.run();
    h.get_by_label("push-off angle [°] (asc)").click();
    h.run();
    let table = (h.state().session().replay.stroke_table(0, None))
        .expect("straight 0")
        .expect("its strokes");
    let order = h.state().strokes_window.order(&table);
    let thetas: Vec<f64> = (order.iter())
        .filter_map(|&i| table.strokes[i].measured.figures.theta_takeoff)
        .collect();
    assert_eq!(order.len(), table.strokes.len(), "every stroke listed once");
    assert!(
        thetas.windows(2).all(|w| w[0] >= w[1]),
        "descending θ at take-off: {thetas:?}"
    );
    h.get_by_label("push-off angle [°] (desc)");
    // A row's cell: the cursor jumps to that stroke's start (the model's figures under it are
    // plain labels, so the first cell reading its start is the measured row's).
    let fourth = table.strokes[3].measured.start;
    h.get_all_by_label(&format!("{fourth:.2}"))
        .next()
        .expect("the fourth stroke's start in the table")
        .click();
    h.run();
    let t = h.state().timeline().t;
    assert!((t - fourth).abs() < 1e-9, "jumped to {t}, not {fourth}");
    // Its curves over the stroke draw without a panic for every quantity.
    h.get_by_label("Curves over the stroke").click();
    h.run();
    h.get_by_label("model (dashed)");
    for quantity in skater::strokes::normalised::Quantity::ALL {
        h.state_mut().strokes_window.quantity = quantity;
        h.run();
    }
}

/// A one-straight synthetic session at `mu`, without noise.
fn steady_session(mu: f64) -> skater::recording::Recording {
    use skater::model::example::SteadyStraight;
    use skater::recording::synth::{SynthOptions, synthesize};
    let base = skater::model::Params::default();
    synthesize(&SynthOptions {
        noise: false,
        straights: 1,
        recipe: SteadyStraight {
            params: skater::model::Params { mu, ..base },
            ..SteadyStraight::default()
        },
        ..SynthOptions::default()
    })
    .expect("synthesizes")
}

#[test]
fn a_second_straight_beside_this_one_shows_its_skater_its_curves_and_the_time_it_loses() {
    use skater::app::side_by_side::SideBySide;
    use skater::scene::{Beside, Scene, ViewOptions, palette};
    use skater::strokes::side_by_side::SyncBy;
    let mu = skater::model::Params::default().mu;
    let dir = tempfile::tempdir().unwrap();
    let slower = dir.path().join("slower.mcap");
    skater::recording::store::save(&steady_session(2.0 * mu), &slower).unwrap();
    let mut h = harness(Session::new(steady_session(mu), None));
    h.run();
    h.get_by_label("View").click();
    h.run();
    h.get_by_label("Compare two straights").click();
    h.run();
    h.key_press(Key::Escape);
    h.run();
    assert!(
        h.state().side_by_side.open,
        "View ▸ Compare opens the window"
    );
    h.get_by_label("synced by");
    h.state_mut().side_by_side.load(&slower).unwrap();
    h.run();
    // The table: B (μ doubled) needs longer for A's distance.
    let time = {
        let viewer = h.state_mut();
        let session = Session::new(steady_session(mu), None);
        let prepared = viewer.side_by_side.prepared(&session, 0).unwrap();
        prepared.as_ref().unwrap().differences.time.unwrap()
    };
    assert!(time > 0.05, "B loses time: {time}");
    h.get_by_label(&format!("{time:+.3}"));
    // The plots carry B's curves.
    h.get_by_label("B measured");
    h.get_by_label("stroke number").click();
    h.run();
    assert_eq!(h.state().side_by_side.sync, SyncBy::Stroke);
    // Opening B's file as the session: A is now B, and the comparison is made again.
    h.state_mut().open(&slower);
    h.run();
    let time = {
        let viewer = h.state_mut();
        let session = Session::open(&slower).unwrap();
        let prepared = viewer.side_by_side.prepared(&session, 0).unwrap();
        prepared.as_ref().unwrap().differences.time.unwrap()
    };
    assert_eq!(time, 0.0, "the same straight against itself");
    // The 3D view: B's skater in its colour beside A's, labelled with how far behind it is.
    let session = Session::new(steady_session(mu), None);
    let mut side_by_side = SideBySide::default();
    side_by_side.load(&slower).unwrap();
    assert!(side_by_side.open && side_by_side.sync == SyncBy::Distance);
    let t = session.replay.straights[0].t1 - 0.5;
    let second = side_by_side.second_skater(&session, 0, t).expect("B shown");
    let t_b = second.t.expect("B has the distance A covered by then");
    assert!(
        t_b > t,
        "B reaches A's distance later: {t_b} s against {t} s"
    );
    assert!(second.label.contains("s behind"), "{}", second.label);
    let view = ViewOptions::default();
    let with = |second| {
        let beside = Beside {
            ghost: None,
            second,
        };
        Scene::build_beside(&session.replay, t, &view, beside)
    };
    let (alone, both) = (with(None), with(Some(&second)));
    let gold = |s: &Scene| {
        (s.mesh.vertices.iter())
            .filter(|v| v.color == palette::SECOND_SUIT)
            .count()
    };
    assert_eq!(gold(&alone), 0);
    assert!(gold(&both) > 100, "B's figure is drawn");
    assert!(both.labels.iter().any(|l| l.text == second.label));
    let hidden = ViewOptions {
        second: false,
        ..view
    };
    let beside = Beside {
        ghost: None,
        second: Some(&second),
    };
    assert_eq!(
        gold(&Scene::build_beside(&session.replay, t, &hidden, beside)),
        0
    );
}

/// The app on a synthetic straight whose skates overlap 0.22 s at every stroke change, its
/// model input built from the measurement (the stroke change can move within the overlap).
fn overlapping_from_measurement() -> Harness<'static, Viewer> {
    use skater::recording::synth::{SynthOptions, synthesize};
    let rec = synthesize(&SynthOptions {
        straights: 1,
        double_stance: Some((0.1, 0.12)),
        ..SynthOptions::default()
    })
    .unwrap();
    let mut h = harness(Session::new(rec, None));
    h.run();
    h.get_by_label("from measurement").click();
    h.run();
    h
}

#[test]
fn the_stroke_change_is_chosen_in_the_panel_and_the_audit_shows_where_propulsion_goes() {
    use skater::model::double_stance::Variant;
    use skater::model_input::SwitchRule;
    let mut h = overlapping_from_measurement();
    assert_eq!(
        h.state().session().stance.map(|s| s.switch),
        Some(SwitchRule::Crossover),
        "the input built from the measurement, switching at the crossover"
    );
    h.get_by_label("stroke switch").click();
    h.run();
    h.get_by_label("lift-off").click();
    h.run();
    h.get_by_label("double stance").click();
    h.run();
    h.get_by_label("measured_force").click();
    h.run();
    let stance = h.state().session().stance.expect("a stance");
    assert_eq!(stance.switch, SwitchRule::LiftOff);
    assert_eq!(stance.double.map(|d| d.0), Some(Variant::MeasuredForce));
    let run = h.state().session().replay.straights[0]
        .run
        .as_ref()
        .unwrap();
    assert!(
        run.second.iter().flatten().count() > 50,
        "the run has double stance"
    );
    h.state_mut().strokes_window.open = true;
    h.run();
    h.get_by_label("Energy audit").click();
    h.run();
    h.get_by_label_contains("of mean propulsion");
    h.state_mut().strokes_window.open = false;
    h.run();
    h.get_by_label("recorded").click();
    h.run();
    assert_eq!(
        h.state().session().stance,
        None,
        "back to the recorded plans"
    );
}

#[test]
fn a_drag_of_the_switch_shift_rebuilds_the_input_once_when_let_go() {
    use skater::model_input::SwitchRule;
    let mut h = overlapping_from_measurement();
    h.get_by_label("stroke switch").click();
    h.run();
    h.get_by_label("shift").click();
    h.run();
    let shift = |h: &Harness<'static, Viewer>| match h.state().session().stance.map(|s| s.switch) {
        Some(SwitchRule::Shift(s)) => s,
        other => panic!("not a shift: {other:?}"),
    };
    let before = shift(&h);
    let first_run = |h: &Harness<'static, Viewer>| {
        let run = h.state().session().replay.straights[0]
            .run
            .as_ref()
            .unwrap();
        run.samples.last().unwrap().vy_b
    };
    let run_before = first_run(&h);
    let rect = h.get_by_role_and_label(Role::Slider, "shift").rect();
    let at = |f: f32| rect.left_center() + egui::vec2(f * rect.width(), 0.0);
    // From the default +0.06 s (0.65 of the way) to about -0.08 s.
    h.drag_at(at(0.65));
    h.run();
    for f in [0.55, 0.45, 0.3] {
        h.hover_at(at(f));
        h.run();
        assert_eq!(shift(&h), before, "the input is not rebuilt while dragged");
        assert_eq!(
            first_run(&h),
            run_before,
            "the strokes stay where they were"
        );
    }
    h.drop_at(at(0.3));
    h.run();
    let after = shift(&h);
    assert!(after < before - 0.1, "{before} → {after} after the drag");
    let moved = first_run(&h) - run_before;
    // Earlier with the shift, by at most as much (the switch stays between touchdown and
    // lift-off).
    assert!(
        moved < -0.02 && moved > after - before - 0.011,
        "the second stroke moved by {moved} s for a shift of {} s",
        after - before
    );
}

#[test]
fn the_second_straights_curves_follow_a_change_of_the_model() {
    use skater::app::side_by_side::SideBySide;
    use skater::replay::Overrides;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("recordings/sample.mcap");
    let mut session = Session::open(&path).unwrap();
    // B: straight 1 of this recording beside A = straight 0.
    let mut side_by_side = SideBySide::default();
    side_by_side.open = true;
    side_by_side.straight = 1;
    let b_power = |side_by_side: &mut SideBySide, session: &Session| -> f64 {
        let prepared = side_by_side.prepared(session, 0).unwrap().as_ref().unwrap();
        let power = prepared.series.iter().find(|s| s.plot == "power").unwrap();
        let values: Vec<f64> = power.runs.iter().flatten().map(|p| p[1]).collect();
        values.iter().sum::<f64>() / values.len() as f64
    };
    let before = b_power(&mut side_by_side, &session);
    // μ doubled: the session re-runs A's straight at once, B's when it is shown.
    let mut params = session.recorded_params(0);
    params.mu *= 2.0;
    session.set_overrides(
        0,
        Overrides {
            params: Some(params),
            upper_body: None,
        },
    );
    side_by_side.refresh(&mut session);
    let after = b_power(&mut side_by_side, &session);
    let b_run = session.replay.straights[1].run.as_ref().unwrap();
    let b_mean = b_run.samples.iter().map(|s| s.p_h).sum::<f64>() / b_run.samples.len() as f64;
    assert_ne!(after, before, "B's leg power is the run before the change");
    // The curve is B's current run (its synced stretches: within 5 % of the run's mean).
    assert!(
        (after - b_mean).abs() < 0.05 * b_mean.abs(),
        "B's curve mean {after} W against its run's {b_mean} W"
    );
}

#[test]
fn file_report_asks_where_and_proposes_the_straights_name_beside_the_recording() {
    let dir = tempfile::tempdir().unwrap();
    let copy = common::sample_copy(dir.path());
    let mut h = harness(Session::open(std::path::Path::new(&copy)).unwrap());
    h.get_by_label("File").click();
    h.run();
    h.get_by_label("Report of this straight (HTML)").click();
    h.run();
    let stem = std::path::Path::new(&copy)
        .file_stem()
        .unwrap()
        .to_string_lossy()
        .into_owned();
    let page = dir.path().join(format!("{stem}-straight-1-report.html"));
    // No desktop dialog here: the app's own picker, in its save mode, with the name proposed.
    h.get_by_label("Save as .html");
    let proposed = page.display().to_string();
    assert!(
        h.query_all_by_value(&proposed).next().is_some(),
        "{proposed} proposed"
    );
    h.get_by_label("Save").click();
    let message = common::step_until_message(&mut h, "report saved", 600);
    assert!(
        message
            .as_deref()
            .is_some_and(|m| m.contains("report saved")),
        "{message:?}"
    );
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.contains("Straight 1 (") && html.contains("<tr class=\"stroke\">"));
}

#[test]
fn file_stroke_table_asks_where_and_writes_the_straights_strokes_as_csv() {
    let dir = tempfile::tempdir().unwrap();
    let copy = common::sample_copy(dir.path());
    let mut h = harness(Session::open(std::path::Path::new(&copy)).unwrap());
    h.get_by_label("File").click();
    h.run();
    h.get_by_label("Stroke table of this straight (CSV)")
        .click();
    h.run();
    let stem = (std::path::Path::new(&copy).file_stem().unwrap())
        .to_string_lossy()
        .into_owned();
    let table = dir.path().join(format!("{stem}-straight-1-strokes.csv"));
    h.get_by_label("Save as .csv");
    let proposed = table.display().to_string();
    assert!(
        h.query_all_by_value(&proposed).next().is_some(),
        "{proposed} proposed"
    );
    h.get_by_label("Save").click();
    h.run();
    let message = h.state().message().map(|m| m.text.clone());
    assert!(
        message
            .as_deref()
            .is_some_and(|m| m.contains("stroke table saved")),
        "{message:?}"
    );
    // The table the app shows: a row per stroke of straight 1, numbered from 1, with units.
    let mut reader = csv::Reader::from_path(&table).unwrap();
    let header = common::csv_header(&mut reader);
    assert!(header.contains(&"duration [s]".to_string()), "{header:?}");
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    let shown = h
        .state()
        .session()
        .strokes(0)
        .unwrap()
        .as_ref()
        .unwrap()
        .strokes
        .len();
    assert_eq!(rows.len(), shown);
    let numbers: Vec<(&str, &str)> = rows.iter().map(|r| (&r[0], &r[1])).collect();
    assert_eq!(numbers[0], ("1", "1"));
    assert_eq!(numbers[shown - 1].1, shown.to_string());
    // For a coach: the app's words and units, no machine names, the angle in degrees.
    assert!(
        header
            .iter()
            .all(|h| !h.contains('_') && !h.contains("rad")),
        "{header:?}"
    );
    let angle = header
        .iter()
        .position(|h| h == "push-off angle [°]")
        .unwrap();
    let table = h.state().session().strokes(0).unwrap().as_ref().unwrap();
    let first = table.strokes[0].measured.figures.theta_takeoff.unwrap();
    let written: f64 = rows[0][angle].parse().unwrap();
    assert!(
        (written - first.to_degrees()).abs() < 1e-5,
        "{written} against {first} rad"
    );
}

#[test]
fn an_exported_gif_has_the_plots_beside_the_view_with_the_cursor_moving() {
    use image::AnimationDecoder;
    let dir = tempfile::tempdir().unwrap();
    let copy = common::sample_copy(dir.path());
    let mut h = harness(Session::open(std::path::Path::new(&copy)).unwrap());
    h.run();
    let t0 = h.state().session().replay.straights[0].t0;
    h.state_mut().timeline_mut().loop_range = Some((t0 + 2.0, t0 + 2.8));
    assert!(h.state().gif_with_plots, "the plots are in by default");
    h.get_by_label("File").click();
    h.run();
    h.get_by_label("Export loop as GIF").click();
    h.run();
    h.get_by_label("Save").click();
    let message = common::step_until_message(&mut h, "GIF saved", 1500);
    assert!(
        message.as_deref().is_some_and(|m| m.contains("GIF saved")),
        "{message:?}"
    );
    let gif = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|e| e == "gif"))
        .expect("a GIF beside the recording");
    if let Ok(keep) = std::env::var("SKATER_KEEP_GIF") {
        std::fs::copy(&gif, keep).unwrap();
    }
    let file = std::io::BufReader::new(std::fs::File::open(&gif).unwrap());
    let frames: Vec<image::RgbaImage> = image::codecs::gif::GifDecoder::new(file)
        .unwrap()
        .into_frames()
        .map(|f| f.unwrap().into_buffer())
        .collect();
    assert_eq!(frames.len(), 21, "0.8 s at 25 frames per second, both ends");
    let (first, last) = (&frames[0], &frames[frames.len() - 1]);
    assert_eq!((first.width(), first.height()), (640 + 400, 360));
    // Right of the 3D view: the plots, whose curves are drawn in many colours and whose
    // cursor moves with the time.
    let plots = |img: &image::RgbaImage| -> Vec<[u8; 4]> {
        (0..img.height())
            .flat_map(|y| (640..img.width()).map(move |x| (x, y)))
            .map(|(x, y)| img.get_pixel(x, y).0)
            .collect()
    };
    let (a, b) = (plots(first), plots(last));
    let colours: std::collections::BTreeSet<[u8; 4]> = a.iter().copied().collect();
    assert!(colours.len() > 20, "{} colours in the plots", colours.len());
    let moved = a.iter().zip(&b).filter(|(p, q)| p != q).count();
    assert!(
        moved > 200,
        "{moved} pixels of the plots change as the cursor moves"
    );
}

#[test]
fn between_straights_the_view_and_the_plots_say_nothing_is_measured() {
    let mut h = bundled();
    let (end, next) = {
        let s = &h.state().session().replay.straights;
        (s[0].t1, s[1].t0)
    };
    h.state_mut().timeline_mut().seek(0.5 * (end + next));
    h.run();
    let plots = h.query_all_by_label("curve: not measured here").count();
    assert_eq!(
        plots, 3,
        "speed, force and lean say it (the power is the model's)"
    );
    // Back on the straight the words go.
    h.state_mut().timeline_mut().seek(end - 1.0);
    h.run();
    assert_eq!(h.query_all_by_label("curve: not measured here").count(), 0);
}

#[test]
fn optimise_runs_the_fastest_technique_at_the_straights_power_beside_it() {
    let mut h = bundled();
    h.get_by_label("View").click();
    h.run();
    h.get_by_label("Optimise this straight's technique").click();
    let message = common::step_until_message(&mut h, "the optimum", 1500).unwrap_or_default();
    assert!(message.contains("shown as B"), "{message}");
    assert!(
        h.state().side_by_side.active(),
        "the optimum beside the straight"
    );
    let b = h.state().side_by_side.replay(h.state().session());
    let run = b.straights[0].run.as_ref().expect("the optimum runs");
    assert!(run.strokes.len() >= 6);
    h.run();
    // Compare finds B's strokes (the run is its own, labelled, measurement).
    assert!(
        h.query_by_label_contains("B has no").is_none(),
        "B's strokes are found"
    );
}
