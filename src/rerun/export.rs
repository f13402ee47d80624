//! Rerun out: a session with its model runs as Rerun entities (see the module index for the
//! paths), logged column-wise, with a default blueprint (the 3D view beside the plots).

use super::{RerunError, STROKE_TIMELINE, TIMELINE, WALL_CLOCK, entity_name};
use crate::compare::{Measurement, measured_velocity};
use crate::files::write_atomic;
use crate::model::{Run, Side};
use crate::numeric::unbroken_runs;
use crate::recording::{Location, Recording, StreamId, Track};
use crate::replay::Replay;
use crate::scene::palette;
use crate::scene::rink::{LANE_WIDTH, Rink};
use crate::strokes::Figures;
use re_sdk::blueprint::{
    Blueprint, BlueprintActivation, Horizontal, Spatial3DView, TimeSeriesView, Vertical,
};
use re_sdk::log::TimeColumn;
use re_sdk::{RecordingStream, RecordingStreamBuilder};
use re_sdk_types::archetypes::{Arrows3D, LineStrips3D, Points3D, Scalars, SeriesLines};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Arrow length per newton [m/N], as in the 3D view.
const FORCE_SCALE: f64 = 1.0 / 1000.0;

/// Where the log goes.
#[derive(Clone, Debug, PartialEq)]
pub enum Sink {
    /// An `.rrd` file, written atomically.
    Save(PathBuf),
    /// A running viewer or server, e.g. `rerun+http://127.0.0.1:9876/proxy`.
    Connect(String),
    /// A new `rerun` viewer process (from PATH).
    Spawn,
}

/// What was logged.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Logged {
    /// Entity paths, in the order they were logged.
    pub entities: Vec<String>,
    /// Rows (time points × entities) of temporal data.
    pub rows: usize,
    /// Whether the wall-clock timeline was logged (the session's date parsed as a start time).
    pub wall_clock: bool,
}

/// Logs `replay` to `sink`.
pub fn export(replay: &Replay, sink: &Sink) -> Result<Logged, RerunError> {
    let builder = RecordingStreamBuilder::new("skater");
    match sink {
        Sink::Save(path) => {
            // Logged into memory and written by this process, atomically: a failing disk is
            // an error here, not a background writer that waits for ever.
            let (stream, storage) = builder.memory()?;
            let logged = log_replay(&stream, replay)?;
            let bytes = storage
                .drain_as_bytes()
                .map_err(|e| RerunError::Other(e.to_string()))?;
            drop(stream);
            write_atomic(path, |w| w.write_all(&bytes))?;
            Ok(logged)
        }
        Sink::Connect(url) => {
            let stream = builder.connect_grpc_opts(url.clone())?;
            let logged = log_replay(&stream, replay)?;
            stream
                .flush_blocking()
                .map_err(|e| RerunError::Other(e.to_string()))?;
            Ok(logged)
        }
        Sink::Spawn => {
            if !viewer_on_path() {
                return Err(RerunError::NoViewer);
            }
            let stream = builder.spawn()?;
            let logged = log_replay(&stream, replay)?;
            stream
                .flush_blocking()
                .map_err(|e| RerunError::Other(e.to_string()))?;
            Ok(logged)
        }
    }
}

/// Whether a `rerun` executable is on PATH (what [`Sink::Spawn`] starts).
fn viewer_on_path() -> bool {
    let names: &[&str] = if cfg!(windows) {
        &["rerun.exe", "rerun"]
    } else {
        &["rerun"]
    };
    std::env::var_os("PATH").is_some_and(|path| {
        std::env::split_paths(&path).any(|dir| names.iter().any(|n| dir.join(n).is_file()))
    })
}

/// The session's start as seconds since the Unix epoch, from its `date`
/// ([`crate::recording::epoch_seconds`]).
pub fn session_start(recording: &Recording) -> Option<f64> {
    crate::recording::epoch_seconds(&recording.meta.date)
}

fn rgb(c: [f32; 4]) -> re_sdk_types::components::Color {
    re_sdk_types::components::Color::from_rgb(
        (c[0] * 255.0) as u8,
        (c[1] * 255.0) as u8,
        (c[2] * 255.0) as u8,
    )
}

/// Column-wise logging on the session's timelines.
pub(super) struct Logger<'a> {
    pub(super) stream: &'a RecordingStream,
    start: Option<f64>,
    logged: Logged,
}

impl Logger<'_> {
    fn times(&self, t: &[f64]) -> Vec<TimeColumn> {
        let mut columns = vec![TimeColumn::new_duration_secs(TIMELINE, t.iter().copied())];
        if let Some(start) = self.start {
            columns.push(TimeColumn::new_timestamp_secs_since_epoch(
                WALL_CLOCK,
                t.iter().map(|x| start + x),
            ));
        }
        columns
    }

    fn note(&mut self, path: &str) {
        if !self.logged.entities.iter().any(|e| e == path) {
            self.logged.entities.push(path.to_owned());
        }
    }

    pub(super) fn send(
        &mut self,
        path: &str,
        t: &[f64],
        columns: impl IntoIterator<Item = re_sdk::SerializedComponentColumn>,
    ) -> Result<(), RerunError> {
        self.send_with(path, t, None, columns)
    }

    /// [`Logger::send`] with one more timeline's column for the same rows.
    fn send_with(
        &mut self,
        path: &str,
        t: &[f64],
        also: Option<TimeColumn>,
        columns: impl IntoIterator<Item = re_sdk::SerializedComponentColumn>,
    ) -> Result<(), RerunError> {
        if t.is_empty() {
            return Ok(());
        }
        let mut times = self.times(t);
        times.extend(also);
        self.stream.send_columns(path, times, columns)?;
        self.logged.rows += t.len();
        self.note(path);
        Ok(())
    }

    /// The static line style of the time series at `path`.
    fn series_style(&self, path: &str, name: &str, color: [f32; 4]) -> Result<(), RerunError> {
        self.stream.log_static(
            path,
            &SeriesLines::new()
                .with_colors([rgb(color)])
                .with_names([name])
                .with_widths([1.5]),
        )?;
        Ok(())
    }

    fn scalars(
        &mut self,
        path: &str,
        name: &str,
        color: [f32; 4],
        t: &[f64],
        values: impl IntoIterator<Item = f64>,
    ) -> Result<(), RerunError> {
        if t.is_empty() {
            return Ok(());
        }
        self.series_style(path, name, color)?;
        let columns = Scalars::new(values).columns_of_unit_batches()?;
        self.send(path, t, columns)
    }

    /// Scalars at the starts `t` of strokes numbered `strokes` (the stroke timeline beside
    /// the session's).
    fn stroke_scalars(
        &mut self,
        path: &str,
        (name, color): (&str, [f32; 4]),
        (t, strokes): (&[f64], &[i64]),
        values: &[f64],
    ) -> Result<(), RerunError> {
        if t.is_empty() {
            return Ok(());
        }
        self.series_style(path, name, color)?;
        let numbers = TimeColumn::new_sequence(STROKE_TIMELINE, strokes.iter().copied());
        let columns = Scalars::new(values.iter().copied()).columns_of_unit_batches()?;
        self.send_with(path, t, Some(numbers), columns)
    }

    fn points(
        &mut self,
        path: &str,
        t: &[f64],
        p: &[[f64; 3]],
        radius: f32,
        color: [f32; 4],
    ) -> Result<(), RerunError> {
        if t.is_empty() {
            return Ok(());
        }
        self.stream.log_static(
            path,
            &Points3D::update_fields()
                .with_radii([radius])
                .with_colors([rgb(color)]),
        )?;
        let positions = p.iter().map(|v| [v[0] as f32, v[1] as f32, v[2] as f32]);
        let columns = Points3D::update_fields()
            .with_positions(positions)
            .columns_of_unit_batches()?;
        self.send(path, t, columns)
    }

    fn strips(
        &mut self,
        path: &str,
        strips: Vec<Vec<[f32; 3]>>,
        color: [f32; 4],
        radius: f32,
    ) -> Result<(), RerunError> {
        if strips.is_empty() {
            return Ok(());
        }
        self.stream.log_static(
            path,
            &LineStrips3D::new(strips)
                .with_colors([rgb(color)])
                .with_radii([radius]),
        )?;
        self.note(path);
        Ok(())
    }
}

/// Pieces of `track` without a gap (as the 3D view joins them).
fn unbroken(track: &Track<3>) -> Vec<Vec<[f32; 3]>> {
    unbroken_runs(&track.t, track.nominal_period())
        .into_iter()
        .map(|run| track.v[run].iter().map(|p| p.map(|x| x as f32)).collect())
        .collect()
}

/// Logs the rink, the measurement, the model runs, the plots and the blueprint.
pub fn log_replay(stream: &RecordingStream, replay: &Replay) -> Result<Logged, RerunError> {
    let rec = &replay.recording;
    let start = session_start(rec);
    let mut log = Logger {
        stream,
        start,
        logged: Logged {
            wall_clock: start.is_some(),
            ..Default::default()
        },
    };
    stream.log_static(
        "/",
        &re_sdk_types::archetypes::ViewCoordinates::RIGHT_HAND_Z_UP(),
    )?;
    log_rink(&mut log)?;
    log_measurement(&mut log, rec)?;
    let runs: Vec<(&Run, f64, f64)> = replay
        .straights
        .iter()
        .filter_map(|s| s.run.as_ref().ok().map(|r| (r, s.t0, s.t1)))
        .collect();
    log_model(&mut log, rec, &runs)?;
    log_fit_quality(&mut log, rec, &runs)?;
    log_strokes(&mut log, replay)?;
    log.videos(&rec.videos)?;
    send_blueprint(&log, rec)?;
    Ok(log.logged)
}

/// The rink's lane lines, finish and 500 m start lines, in the rink frame.
fn log_rink(log: &mut Logger) -> Result<(), RerunError> {
    let rink = Rink::default();
    let flat = |pts: Vec<glam::Vec2>| pts.iter().map(|p| [p.x, p.y, 0.0]).collect::<Vec<_>>();
    let lanes = [0.0, LANE_WIDTH, 2.0 * LANE_WIDTH]
        .map(|offset| {
            let mut contour = flat(rink.contour(offset, 48));
            contour.push(contour[0]);
            contour
        })
        .to_vec();
    log.strips("rink/lanes", lanes, palette::LANE_LINE, 0.04)?;
    let lines = vec![
        flat(rink.finish_line().to_vec()),
        flat(rink.start_line_500m().to_vec()),
    ];
    log.strips("rink/lines", lines, palette::FINISH, 0.05)?;
    Ok(())
}

/// The measured tracks (iGPS, motion capture, LPM on the ice) and the measured speed,
/// normal force and lean as plots.
fn log_measurement(log: &mut Logger, rec: &Recording) -> Result<(), RerunError> {
    for (sensor, tracks, color) in [
        ("igps", &rec.igps, palette::IGPS),
        ("mocap", &rec.mocap, palette::MOCAP),
    ] {
        for (loc, track) in tracks {
            let path = format!("skater/{sensor}/{}", entity_name(*loc));
            log.points(&path, &track.t, &track.v, 0.04, color)?;
            log.strips(&format!("{path}/track"), unbroken(track), color, 0.01)?;
        }
    }
    for (loc, track) in &rec.lpm {
        let path = format!("skater/lpm/{}", entity_name(*loc));
        let flat: Track<3> = Track {
            t: track.t.clone(),
            v: track.v.iter().map(|p| [p[0], p[1], 0.0]).collect(),
        };
        log.points(&path, &flat.t, &flat.v, 0.04, palette::LPM)?;
        log.strips(
            &format!("{path}/track"),
            unbroken(&flat),
            palette::LPM,
            0.01,
        )?;
    }
    if let Some((id, body)) = rec.position(Location::Body) {
        let (velocity, _) = measured_velocity(body);
        let speed = velocity.v.iter().map(|v| v[0].hypot(v[1]));
        let (path, color) = match id {
            StreamId::Mocap(_) => ("plots/speed/mocap", palette::MOCAP),
            _ => ("plots/speed/igps", palette::IGPS),
        };
        log.scalars(path, id.sensor(), color, &velocity.t, speed)?;
    }
    for (side, color) in [(Side::Left, palette::IGPS), (Side::Right, palette::LPM)] {
        if let Some(f) = rec.force.get(&side) {
            let path = format!("plots/f_n/{}", side.name());
            let name = format!("{} (measured)", side.name());
            log.scalars(&path, &name, color, &f.t, f.v.iter().map(|v| v[0]))?;
        }
        if let Some(l) = rec.lean.get(&side) {
            let path = format!("plots/lean/{}", side.name());
            let name = format!("{} (Xsens)", side.name());
            log.scalars(&path, &name, color, &l.t, l.v.iter().map(|v| v[0]))?;
        }
    }
    Ok(())
}

/// The model runs of the straights (`(run, t0, t1)`): B and the skate, B's trajectory, the
/// ice's force on each skate, and the model's speed, force, lean and powers as plots.
fn log_model(
    log: &mut Logger,
    rec: &Recording,
    runs: &[(&Run, f64, f64)],
) -> Result<(), RerunError> {
    let samples: Vec<&crate::model::Sample> =
        runs.iter().flat_map(|(r, _, _)| &r.samples).collect();
    let t: Vec<f64> = samples.iter().map(|s| s.t).collect();
    let body: Vec<[f64; 3]> = samples.iter().map(|s| [s.x_b, s.y_b, s.z_b]).collect();
    let skate: Vec<[f64; 3]> = samples.iter().map(|s| [s.x_s, s.y_s, 0.0]).collect();
    let radius = crate::scene::body_radius(rec.meta.params().mass);
    log.points("skater/model/upper_body", &t, &body, radius, palette::BODY)?;
    log.points(
        "skater/model/skate",
        &t,
        &skate,
        0.06,
        palette::ACTIVE_SKATE,
    )?;
    let trajectories = runs
        .iter()
        .map(|(r, _, _)| {
            r.samples
                .iter()
                .map(|s| [s.x_b as f32, s.y_b as f32, s.z_b as f32])
                .collect()
        })
        .collect();
    log.strips(
        "skater/model/trajectory",
        trajectories,
        palette::MODEL_TRACK,
        0.02,
    )?;
    for side in [Side::Left, Side::Right] {
        let active: Vec<&&crate::model::Sample> =
            samples.iter().filter(|s| s.side == side).collect();
        let lengths: Vec<usize> = samples
            .iter()
            .map(|s| usize::from(s.side == side))
            .collect();
        let vectors = active
            .iter()
            .map(|s| (s.ice_force() * FORCE_SCALE).as_vec3().to_array());
        let origins = active.iter().map(|s| [s.x_s as f32, s.y_s as f32, 0.0]);
        let path = format!("skater/forces/{}", side.name());
        log.stream.log_static(
            path.as_str(),
            &Arrows3D::update_fields().with_colors([rgb(palette::ICE_FORCE)]),
        )?;
        let columns = Arrows3D::update_fields()
            .with_vectors(vectors)
            .with_origins(origins)
            .columns(lengths)?;
        log.send(&path, &t, columns)?;
    }
    let values = |f: fn(&crate::model::Sample) -> f64| samples.iter().map(move |s| f(s));
    log.scalars(
        "plots/speed/model",
        "model",
        palette::MODEL_TRACK,
        &t,
        values(|s| s.vx_b.hypot(s.vy_b)),
    )?;
    log.scalars(
        "plots/f_n/model",
        "model",
        palette::MODEL_TRACK,
        &t,
        values(|s| s.f_n),
    )?;
    log.scalars(
        "plots/lean/model",
        "model",
        palette::MODEL_TRACK,
        &t,
        values(|s| s.lean_deg),
    )?;
    log.scalars(
        "plots/power/p_h",
        "P_h",
        palette::MODEL_TRACK,
        &t,
        values(|s| s.p_h),
    )?;
    log.scalars(
        "plots/power/p_w",
        "P_w",
        palette::ICE_FORCE,
        &t,
        values(|s| s.p_w),
    )?;
    Ok(())
}

/// Residuals and J of each straight's model run against the measurement, at its end.
fn log_fit_quality(
    log: &mut Logger,
    rec: &Recording,
    runs: &[(&Run, f64, f64)],
) -> Result<(), RerunError> {
    let comparisons: Vec<(f64, crate::compare::Comparison)> = runs
        .iter()
        .map(|(r, t0, t1)| (*t1, Measurement::new(rec, *t0, *t1).compare(r, 0.0)))
        .filter(|(_, c)| c.samples.iter().any(|&n| n > 0))
        .collect();
    let ends: Vec<f64> = comparisons.iter().map(|(t, _)| *t).collect();
    for variable in crate::compare::Variable::ALL {
        let name = variable.name();
        let path = format!("plots/residuals/{name}");
        let r = (comparisons.iter()).map(|(_, c)| c.residuals.to_array()[variable.index()]);
        log.scalars(&path, name, palette::TEXT, &ends, r)?;
    }
    log.scalars(
        "plots/J",
        "J",
        palette::TEXT,
        &ends,
        comparisons.iter().map(|(_, c)| c.j),
    )?;
    Ok(())
}

/// The blueprint: the 3D view (with the clips beside each other under it) beside the plots.
fn send_blueprint(log: &Logger, rec: &Recording) -> Result<(), RerunError> {
    let plots = ["speed", "f_n", "lean", "power"].map(|p| {
        TimeSeriesView::new(p)
            .with_origin(format!("plots/{p}"))
            .into()
    });
    let rink = Spatial3DView::new("rink")
        .with_origin("/")
        .with_contents(["rink/**", "skater/**"])
        .into();
    // The clips, where the recording has any, beside each other under the 3D view.
    let videos = super::video::video_views(&rec.videos);
    let left = match videos.is_empty() {
        true => rink,
        false => Vertical::new([rink, Horizontal::new(videos).into()]).into(),
    };
    let blueprint = Blueprint::new(
        Horizontal::new([left, Vertical::new(plots).into()]).with_column_shares([3.0, 2.0]),
    );
    blueprint.send(
        log.stream,
        BlueprintActivation {
            make_active: true,
            make_default: true,
        },
    )?;
    Ok(())
}

/// The stroke tables (`skater strokes`) of every straight: `strokes/{measured,model}/{left,
/// right}/{figure}` (duration, theta_takeoff, glide, …; labelled in words with the unit a
/// person reads, angles in degrees), one value per stroke at its start
/// on the session's timeline and at its number on the `stroke` timeline; figures a stroke
/// has no value for are left out.
fn log_strokes(log: &mut Logger, replay: &Replay) -> Result<(), RerunError> {
    // (source, side, figure) → (start times, stroke numbers, values).
    type Column = (Vec<f64>, Vec<i64>, Vec<f64>);
    let mut series: BTreeMap<(&str, Side, usize), Column> = BTreeMap::new();
    let tables = (0..replay.straights.len()).filter_map(|k| replay.stroke_table(k, None)?.ok());
    let rows = tables.flat_map(|table| table.strokes);
    for (number, row) in (1i64..).zip(rows) {
        let strokes = [
            ("measured", Some(&row.measured)),
            ("model", row.model.as_ref()),
        ];
        for (source, stroke) in strokes {
            let Some(stroke) = stroke else { continue };
            for (f, value) in stroke.figures.values().into_iter().enumerate() {
                if let Some(v) = value.filter(|v| v.is_finite()) {
                    let (ts, ns, vs) = series.entry((source, stroke.side, f)).or_default();
                    ts.push(row.measured.start);
                    ns.push(number);
                    // In the unit its label names (degrees for angles).
                    vs.push(v * Figures::READINGS[f].scale);
                }
            }
        }
    }
    for ((source, side, f), (t, n, v)) in &series {
        let name = Figures::NAMES[*f];
        let bare = name.split(' ').next().unwrap_or(name);
        let path = format!("strokes/{source}/{}/{bare}", side.name());
        let label = format!(
            "{source} {} {}",
            side.name(),
            Figures::READINGS[*f].heading()
        );
        log.stroke_scalars(&path, (&label, palette::of_side(*side)), (t, n), v)?;
    }
    Ok(())
}
