//! `skater import`: lab files into an MCAP recording, from this project's CSV files (one per
//! sensor and location), a C3D file, or an import map of any mix of CSV, MATLAB and C3D.

use super::Failure;
use anyhow::anyhow;
use clap::Args;
use skater::model::Side;
use skater::recording::clean::CleanOptions;
use skater::recording::import::map::{Frame, ImportMap, Source, SourceKind, StreamMap, Value};
use skater::recording::import::{RawStream, add_streams, read_rows};
use skater::recording::placement;
use skater::recording::store::save;
use skater::recording::{Location, Recording, SessionMeta, StreamId};
use std::path::PathBuf;

/// Import lab files into an MCAP recording.
///
/// Sensor CSV files (header row, SI units, times in seconds): iGPS and mocap `t,x,y,z` [m];
/// LPM `t,x,y` [m]; Xsens `t,roll_deg` [deg, inward positive]; force skate `t,f_n,f_lat` [N]; a
/// name may carry its unit, `t [s],x [m]`, as `skater export` writes them.
/// Empty lines are skipped; a blank or NaN cell makes that row a gap. Rows repeating a
/// timestamp are dropped (counted). A clock reset (time jumping back, iGPS app. E) starts a
/// new segment that is stored apart, unless --reset-gap places it on the session clock.
/// Position outliers are removed by the iterated z-score rule (|z| > 3.29, 5 passes) where
/// they also deviate more than the sensor's accuracy (iGPS 6 mm, mocap 1 mm, LPM 300 mm).
/// A C3D file (--c3d) gives markers, analog channels and Foot Strike / Foot Off events; an
/// import map (--map, `skater-import-map/1`, see the README) any mix of CSV, .mat and C3D.
#[derive(Args)]
pub struct ImportArgs {
    /// Skater's mass [kg] (an import map gives its own).
    #[arg(long)]
    mass: Option<f64>,
    /// Output recording.
    #[arg(long)]
    out: PathBuf,
    /// An import map (`skater-import-map/1` JSON) naming the sources and their streams.
    #[arg(long, value_name = "JSON", conflicts_with_all = ["c3d", "igps_body", "igps_left", "igps_right", "lpm_body", "lpm_left", "lpm_right", "mocap_body", "mocap_left", "mocap_right", "lean_left", "lean_right", "force_left", "force_right"])]
    map: Option<PathBuf>,
    /// A C3D file: markers (--marker), analog force channels (--analog) and events.
    #[arg(long, value_name = "C3D")]
    c3d: Option<PathBuf>,
    /// With --c3d: LOCATION=LABEL for body, left_skate, right_skate (default: the labels
    /// `body`, `left_skate`, `right_skate`; compared trimmed and case-insensitively).
    #[arg(long, value_name = "LOCATION=LABEL", requires = "c3d")]
    marker: Vec<String>,
    /// With --c3d: what point of the athlete the body marker is (`centre of mass`, the
    /// default; `pelvis`, `sacrum`, `right thigh centre of gravity`, …), as `skater info`
    /// shows it and `--body` on the model commands reads it.
    #[arg(long, value_name = "WORDS", requires = "c3d")]
    body_point: Option<String>,
    /// With --c3d: SIDE.VALUE=LABEL for an instrumented skate's analog channels, e.g.
    /// left.f_n=LFZ, left.f_lat=LFY (scaled as the file's ANALOG parameters say).
    #[arg(long, value_name = "SIDE.VALUE=LABEL", requires = "c3d")]
    analog: Vec<String>,
    /// With --c3d: the rink axes in the lab's, e.g. `x=-y,y=x,z=z` (default: the same).
    #[arg(long, value_name = "AXES", requires = "c3d")]
    frame: Option<String>,
    /// With --frame: offset X,Y,Z [m] added after rotating.
    #[arg(long, value_name = "X,Y,Z", requires = "frame")]
    frame_offset: Option<String>,
    /// Keep a lab capture's positions in the lab's frame. Without it, motion capture from a
    /// lab file (C3D, MATLAB) that gives no frame is placed on the home straight (its
    /// direction of travel along the straight, centred on it), the transform stored in the
    /// recording and shown by `skater info`.
    #[arg(long)]
    lab_frame: bool,
    /// iGPS upper-body track, `t,x,y,z`.
    #[arg(long, value_name = "CSV")]
    igps_body: Option<PathBuf>,
    /// iGPS left-skate track, `t,x,y,z`.
    #[arg(long, value_name = "CSV")]
    igps_left: Option<PathBuf>,
    /// iGPS right-skate track, `t,x,y,z`.
    #[arg(long, value_name = "CSV")]
    igps_right: Option<PathBuf>,
    /// LPM upper-body track, `t,x,y`.
    #[arg(long, value_name = "CSV")]
    lpm_body: Option<PathBuf>,
    /// LPM left-skate track, `t,x,y`.
    #[arg(long, value_name = "CSV")]
    lpm_left: Option<PathBuf>,
    /// LPM right-skate track, `t,x,y`.
    #[arg(long, value_name = "CSV")]
    lpm_right: Option<PathBuf>,
    /// Motion-capture upper-body marker, `t,x,y,z`.
    #[arg(long, value_name = "CSV")]
    mocap_body: Option<PathBuf>,
    /// Motion-capture left-skate marker, `t,x,y,z`.
    #[arg(long, value_name = "CSV")]
    mocap_left: Option<PathBuf>,
    /// Motion-capture right-skate marker, `t,x,y,z`.
    #[arg(long, value_name = "CSV")]
    mocap_right: Option<PathBuf>,
    /// Xsens lean of the left skate, `t,roll_deg`.
    #[arg(long, value_name = "CSV")]
    lean_left: Option<PathBuf>,
    /// Xsens lean of the right skate, `t,roll_deg`.
    #[arg(long, value_name = "CSV")]
    lean_right: Option<PathBuf>,
    /// Instrumented left skate, `t,f_n,f_lat`.
    #[arg(long, value_name = "CSV")]
    force_left: Option<PathBuf>,
    /// Instrumented right skate, `t,f_n,f_lat`.
    #[arg(long, value_name = "CSV")]
    force_right: Option<PathBuf>,
    /// Seconds lost at each clock reset: re-bases the following samples onto the session clock.
    #[arg(long, value_name = "SECONDS")]
    reset_gap: Option<f64>,
    /// Keep position outliers (no z-score rule).
    #[arg(long)]
    keep_outliers: bool,
    /// Accuracy [m] below which no position sample is an outlier, instead of the sensor's.
    #[arg(long, value_name = "M")]
    accuracy: Option<f64>,
    /// Longest gap [s] that consumers may bridge by interpolation.
    #[arg(long, default_value_t = 0.1)]
    max_gap: f64,
    /// Skater's name.
    #[arg(long, default_value = "")]
    skater: String,
    /// Session date.
    #[arg(long, default_value = "")]
    date: String,
    /// Rink and how the coordinates lie on it.
    #[arg(long, default_value = "")]
    rink: String,
    /// Sensor set-up.
    #[arg(long, default_value = "")]
    setup: String,
    /// Free notes.
    #[arg(long, default_value = "")]
    notes: String,
}

impl super::paths::Files for ImportArgs {
    fn inputs(&self) -> Vec<&std::path::Path> {
        // The map's own sources are checked once it is read.
        let mut inputs: Vec<&std::path::Path> = self.map.iter().map(|p| p.as_path()).collect();
        inputs.extend(self.c3d.as_deref());
        inputs.extend(csv_files(self).into_iter().map(|(_, p)| p));
        inputs
    }

    fn outputs(&self) -> Vec<&std::path::Path> {
        vec![self.out.as_path()]
    }
}

fn positive(flag: &str, x: f64) -> Result<(), Failure> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(Failure::input(anyhow!(
            "{flag}: must be a positive number, got {x}"
        )))
    }
}

/// The sensor CSV files given, with the stream each is.
fn csv_files(args: &ImportArgs) -> Vec<(StreamId, &std::path::Path)> {
    let candidates = [
        (StreamId::Igps(Location::Body), &args.igps_body),
        (StreamId::Igps(Location::LeftSkate), &args.igps_left),
        (StreamId::Igps(Location::RightSkate), &args.igps_right),
        (StreamId::Lpm(Location::Body), &args.lpm_body),
        (StreamId::Lpm(Location::LeftSkate), &args.lpm_left),
        (StreamId::Lpm(Location::RightSkate), &args.lpm_right),
        (StreamId::Mocap(Location::Body), &args.mocap_body),
        (StreamId::Mocap(Location::LeftSkate), &args.mocap_left),
        (StreamId::Mocap(Location::RightSkate), &args.mocap_right),
        (StreamId::Lean(Side::Left), &args.lean_left),
        (StreamId::Lean(Side::Right), &args.lean_right),
        (StreamId::Force(Side::Left), &args.force_left),
        (StreamId::Force(Side::Right), &args.force_right),
    ];
    candidates
        .into_iter()
        .filter_map(|(id, p)| p.as_deref().map(|p| (id, p)))
        .collect()
}

/// The import map that `--c3d` with its `--marker`, `--analog` and `--frame` describes.
fn c3d_source(args: &ImportArgs, file: PathBuf) -> Result<Source, Failure> {
    let bad = |flag: &str, text: &str, expected: &str| {
        Failure::input(anyhow!("{flag}: expected {expected}, got `{text}`"))
    };
    // Each location's default label, which the file may lack.
    let mut markers: Vec<(Location, String, bool)> = Location::ALL
        .iter()
        .map(|l| (*l, l.name().to_owned(), true))
        .collect();
    for m in &args.marker {
        let (location, label) = m
            .split_once('=')
            .ok_or_else(|| bad("--marker", m, "LOCATION=LABEL"))?;
        let location = Location::ALL
            .into_iter()
            .find(|l| l.name() == location.trim())
            .ok_or_else(|| bad("--marker", m, "body, left_skate or right_skate before ="))?;
        markers.retain(|(l, _, _)| *l != location);
        markers.push((location, label.trim().to_owned(), false));
    }
    let mut streams: Vec<StreamMap> = markers
        .into_iter()
        .map(|(location, label, optional)| StreamMap {
            stream: StreamId::Mocap(location).path(),
            marker: Some(label),
            optional,
            point: (location == Location::Body)
                .then(|| args.body_point.clone())
                .flatten(),
            ..StreamMap::default()
        })
        .collect();
    for a in &args.analog {
        let parsed = a.split_once('=').and_then(|(key, label)| {
            let (side, value) = key.split_once('.')?;
            let side = [Side::Left, Side::Right]
                .into_iter()
                .find(|s| s.name() == side.trim())?;
            Some((side, value.trim(), label.trim()))
        });
        let Some((side, value, label)) = parsed else {
            return Err(bad("--analog", a, "SIDE.VALUE=LABEL, e.g. left.f_n=LFZ"));
        };
        let stream = StreamId::Force(side).path();
        let at = match streams.iter().position(|s| s.stream == stream) {
            Some(at) => at,
            None => {
                streams.push(StreamMap {
                    stream,
                    ..StreamMap::default()
                });
                streams.len() - 1
            }
        };
        let slot = match value {
            "f_n" => &mut streams[at].f_n,
            "f_lat" => &mut streams[at].f_lat,
            _ => return Err(bad("--analog", a, "VALUE f_n or f_lat")),
        };
        *slot = Some(Value::Name(label.to_owned()));
    }
    if let Some(s) = streams
        .iter()
        .find(|s| s.stream.starts_with("force/") && s.f_n.is_none())
    {
        return Err(Failure::input(anyhow!(
            "--analog: {} has f_lat but no f_n",
            s.stream
        )));
    }
    let frame = match &args.frame {
        None => None,
        Some(axes) => {
            let rotation = Frame::parse_axes(axes)
                .map_err(|e| Failure::input(anyhow!("--frame: {e}")))?
                .rotation;
            let offset = match &args.frame_offset {
                None => [0.0; 3],
                Some(text) => {
                    let v: Option<Vec<f64>> =
                        text.split(',').map(|x| x.trim().parse().ok()).collect();
                    match v.as_deref() {
                        Some(&[x, y, z]) => [x, y, z],
                        _ => return Err(bad("--frame-offset", text, "X,Y,Z in metres")),
                    }
                }
            };
            Some(
                Frame::new(rotation, offset)
                    .map_err(|e| Failure::input(anyhow!("--frame: {e}")))?,
            )
        }
    };
    Ok(Source {
        file,
        kind: SourceKind::C3d,
        rate: None,
        start: 0.0,
        time: None,
        frame,
        streams,
    })
}

pub fn import(args: ImportArgs) -> Result<(), Failure> {
    if let Some(gap) = args.reset_gap {
        positive("--reset-gap", gap)?;
    }
    if let Some(accuracy) = args.accuracy
        && !(accuracy.is_finite() && accuracy >= 0.0)
    {
        return Err(Failure::input(anyhow!(
            "--accuracy: must be a non-negative number of metres"
        )));
    }
    if !(args.max_gap.is_finite() && args.max_gap >= 0.0) {
        return Err(Failure::input(anyhow!(
            "--max-gap: must be a non-negative number of seconds"
        )));
    }
    let map = match (&args.map, &args.c3d) {
        (Some(path), _) => Some(ImportMap::load(path).map_err(Failure::input)?),
        (None, Some(file)) => Some(ImportMap {
            format: skater::recording::import::MAP_FORMAT.into(),
            mass: 0.0,
            skater: String::new(),
            date: String::new(),
            rink: String::new(),
            setup: String::new(),
            notes: String::new(),
            leg_length: 0.0,
            sources: vec![c3d_source(&args, file.clone())?],
        }),
        (None, None) => None,
    };
    let mass = match (&map, args.mass) {
        (_, Some(mass)) => mass,
        (Some(map), None) if args.map.is_some() => map.mass,
        _ => {
            return Err(Failure::input(anyhow!(
                "--mass: the skater's mass [kg] is needed"
            )));
        }
    };
    positive("--mass", mass)?;
    let mut meta = map
        .as_ref()
        .filter(|_| args.map.is_some())
        .map_or_else(SessionMeta::default, ImportMap::meta);
    for (field, value) in [
        (&mut meta.skater, &args.skater),
        (&mut meta.date, &args.date),
        (&mut meta.rink, &args.rink),
        (&mut meta.setup, &args.setup),
        (&mut meta.notes, &args.notes),
    ] {
        if !value.is_empty() {
            *field = value.clone();
        }
    }
    meta.mass = mass;
    meta.max_gap = args.max_gap;
    // The files named on the command line were checked before; a map's sources now.
    let sources: Vec<&std::path::Path> = (map.iter())
        .flat_map(|m| m.sources.iter().map(|s| s.file.as_path()))
        .collect();
    skater::files::not_an_input(&args.out, &sources).map_err(|e| Failure::input(anyhow!(e)))?;
    let files = csv_files(&args);
    let (streams, events) = match &map {
        Some(map) => {
            let (streams, extras) = map.read().map_err(Failure::input)?;
            for w in &extras.warnings {
                eprintln!("warning: {w}; left out");
            }
            for note in &extras.notes {
                eprintln!("note: {note}");
            }
            if streams.is_empty() {
                return Err(Failure::input(anyhow!(
                    "nothing to import: no stream was found in the sources"
                )));
            }
            (streams, extras.events)
        }
        None => {
            if files.is_empty() {
                return Err(Failure::input(anyhow!(
                    "no input: give at least one sensor file (--igps-body, --mocap-body, --force-left, …), --c3d or --map"
                )));
            }
            let streams = files
                .iter()
                .map(|(id, path)| {
                    let rows = read_rows(path, *id)?;
                    Ok(RawStream { id: *id, rows })
                })
                .collect::<Result<Vec<_>, skater::recording::import::ImportError>>()
                .map_err(Failure::input)?;
            (streams, Vec::new())
        }
    };
    let mut rec = Recording {
        meta,
        events,
        ..Recording::default()
    };
    let options = CleanOptions {
        reset_gap: args.reset_gap,
        remove_outliers: !args.keep_outliers,
        accuracy: 0.0,
    };
    add_streams(&mut rec, streams, &options, args.accuracy);
    rec.events.sort_by(|a, b| a.t().total_cmp(&b.t()));
    if rec.streams().all(|(_, track)| track.times().is_empty()) {
        let rows: usize = rec.reports.values().map(|r| r.rows).sum();
        return Err(Failure::input(anyhow!(
            "no sample to import: every one of the {rows} rows read is missing (blank, NaN or invalid), out of the time range, or removed; nothing written"
        )));
    }
    let unplaced_lab_file = map.as_ref().is_some_and(|m| {
        (m.sources.iter()).any(|s| s.kind != SourceKind::Csv)
            && m.sources.iter().all(|s| s.frame.is_none())
    });
    if unplaced_lab_file && !args.lab_frame && placement::is_lab_capture(&rec) {
        let straight = f64::from(skater::scene::rink::Rink::default().straight);
        if let Some(frame) = placement::home_straight_placement(&rec, straight) {
            placement::place(&mut rec, frame);
            say!("{}", placement::describe(&frame));
        }
    }
    save(&rec, &args.out).map_err(Failure::other)?;
    for (name, r) in &rec.reports {
        say!("{name}: {r}");
    }
    for seg in &rec.unaligned {
        say!(
            "{}: {} samples after reset {} kept apart (own clock); re-import with --reset-gap to place them",
            seg.stream,
            seg.positions.len(),
            seg.index
        );
    }
    let strokes = rec.strokes().len();
    if strokes > 0 {
        say!("{strokes} stroke events");
    }
    say!("wrote {}", args.out.display());
    Ok(())
}
