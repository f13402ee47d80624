//! The import map (`skater-import-map/1`): which file, column, variable or label each stream
//! of a session comes from, for any mix of CSV, MATLAB and C3D sources.
//!
//! ```json
//! {"format": "skater-import-map/1", "mass": 81.0,
//!  "sources": [{"file": "Qualysis_data_P4.mat", "kind": "mat", "rate": 99.9,
//!               "streams": [{"stream": "mocap/body", "x": "XB", "y": "YB", "z": "ZB"},
//!                           {"stream": "xsens/left_skate", "roll": "LSroll", "unit": "rad"}]},
//!              {"file": "lab.c3d", "kind": "c3d", "frame": {"axes": "x=-y,y=x,z=z"},
//!               "streams": [{"stream": "mocap/left_skate", "marker": "L_SKATE"},
//!                           {"stream": "force/left_skate", "f_n": "LFn", "f_lat": "LFl"}]}]}
//! ```
//! Paths are relative to the map file. `rate` [Hz] (and `start` [s]) where a source has no
//! time vector, else `time` names it (CSV default `t`); C3D files carry their own clock.
//! Names are CSV columns, MATLAB variables (vectors; a 2-D array takes `"column": k`, per
//! stream or as `{"name": …, "column": k}` per value) or C3D analog labels; C3D positions
//! come from a `marker` label. `scale` multiplies the values (e.g. 0.001 for mm); Xsens roll
//! is in degrees unless `"unit": "rad"`. `frame` turns a source's positions into the rink
//! frame ([`Frame`]). Stream ids are `<sensor>/<location>` as stored.

use super::c3d::C3dData;
use super::csv::Table;
use super::mat::MatData;
use super::{Extras, ImportError, RawStream, Row, error};
use crate::recording::{Location, MAX_WIDTH, SessionMeta, StreamId};
use serde::Deserialize;
use std::path::{Path, PathBuf};

pub use super::frame::Frame;

/// The `format` tag of an import map.
pub const MAP_FORMAT: &str = "skater-import-map/1";

/// A session's sources and what each gives.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImportMap {
    pub format: String,
    /// Skater's mass [kg].
    pub mass: f64,
    #[serde(default)]
    pub skater: String,
    #[serde(default)]
    pub date: String,
    #[serde(default)]
    pub rink: String,
    #[serde(default)]
    pub setup: String,
    #[serde(default)]
    pub notes: String,
    /// The athlete's leg length [m] (hip joint to the ice, leg straight, with boot and
    /// blade); 0 or absent: not known.
    #[serde(default)]
    pub leg_length: f64,
    pub sources: Vec<Source>,
}

/// What kind of file a source is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SourceKind {
    Csv,
    Mat,
    C3d,
}

/// One file and the streams it gives.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Source {
    /// The file, relative to the map (absolute after [`ImportMap::load`]).
    pub file: PathBuf,
    pub kind: SourceKind,
    /// Samples per second, where the source has no time vector [Hz].
    #[serde(default)]
    pub rate: Option<f64>,
    /// Time of the first sample with `rate` [s] (default 0).
    #[serde(default)]
    pub start: f64,
    /// The time column or variable [s] (CSV default `t`).
    #[serde(default)]
    pub time: Option<String>,
    /// From the source's frame into the rink's (default: the same).
    #[serde(default)]
    pub frame: Option<Frame>,
    pub streams: Vec<StreamMap>,
}

/// One value of a stream: a name, or a name and the column of a 2-D MATLAB array.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum Value {
    Name(String),
    Column { name: String, column: usize },
}

/// Where one stream's values are.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StreamMap {
    /// The stream id as stored: `mocap/body`, `igps/left_skate`, `force/right_skate`, …
    pub stream: String,
    /// A C3D marker label (positions).
    #[serde(default)]
    pub marker: Option<String>,
    #[serde(default)]
    pub x: Option<Value>,
    #[serde(default)]
    pub y: Option<Value>,
    #[serde(default)]
    pub z: Option<Value>,
    #[serde(default)]
    pub f_n: Option<Value>,
    #[serde(default)]
    pub f_lat: Option<Value>,
    #[serde(default)]
    pub roll: Option<Value>,
    /// `deg` (default) or `rad`, for `roll`.
    #[serde(default)]
    pub unit: Option<String>,
    /// Factor on every value (default 1).
    #[serde(default)]
    pub scale: Option<f64>,
    /// What point of the athlete a body stream follows (`centre of mass`, the default;
    /// `pelvis`, `sacrum`, `right thigh centre of gravity`, …).
    #[serde(default)]
    pub point: Option<String>,
    /// Column of 2-D MATLAB arrays, for every value without its own.
    #[serde(default)]
    pub column: Option<usize>,
    /// Left out, with a warning, where the file lacks it (the command line's default marker
    /// labels); else its absence is an error.
    #[serde(skip)]
    pub optional: bool,
}

impl ImportMap {
    /// Reads and checks the map at `path`; source files become relative to its folder.
    pub fn load(path: &Path) -> Result<Self, ImportError> {
        Self::parse(path, &super::read_input(path)?)
    }

    /// Parses and checks a map's contents (`path` names it in messages and is the folder
    /// its sources are relative to).
    pub fn parse(path: &Path, bytes: &[u8]) -> Result<Self, ImportError> {
        let text = std::str::from_utf8(bytes).map_err(|_| error(path, "not UTF-8 text"))?;
        let mut de = serde_json::Deserializer::from_str(text);
        let mut map: ImportMap = serde_path_to_error::deserialize(&mut de).map_err(|e| {
            let at = e.path().to_string();
            error(path, format!("{at}: {}", e.into_inner()))
        })?;
        if map.format != MAP_FORMAT {
            return Err(error(
                path,
                format!("format: expected \"{MAP_FORMAT}\", got \"{}\"", map.format),
            ));
        }
        if !(map.mass.is_finite() && map.mass > 0.0) {
            return Err(error(
                path,
                format!("mass: must be positive, got {}", map.mass),
            ));
        }
        if !(map.leg_length == 0.0 || (0.5..=1.5).contains(&map.leg_length)) {
            return Err(error(
                path,
                format!(
                    "leg_length: must lie in [0.5, 1.5] m (or 0: not known), got {}",
                    map.leg_length
                ),
            ));
        }
        let dir = path.parent().unwrap_or(Path::new("."));
        for (k, source) in map.sources.iter_mut().enumerate() {
            source.file = dir.join(&source.file);
            source
                .check()
                .map_err(|p| error(path, format!("sources[{k}]: {p}")))?;
        }
        if map.sources.is_empty() {
            return Err(error(path, "sources: none given"));
        }
        Ok(map)
    }

    /// The session metadata the map gives.
    pub fn meta(&self) -> SessionMeta {
        SessionMeta {
            skater: self.skater.clone(),
            mass: self.mass,
            date: self.date.clone(),
            rink: self.rink.clone(),
            setup: self.setup.clone(),
            notes: self.notes.clone(),
            leg_length: self.leg_length,
            body_points: (self.sources.iter().flat_map(|s| &s.streams))
                .filter_map(|s| Some((s.stream.trim().to_owned(), s.point.clone()?)))
                .collect(),
            ..SessionMeta::default()
        }
    }

    /// Every stream of every source, as read, and the events the sources carry.
    pub fn read(&self) -> Result<(Vec<RawStream>, Extras), ImportError> {
        let mut streams = Vec::new();
        let mut extras = Extras::default();
        for source in &self.sources {
            source.read(&mut streams, &mut extras)?;
        }
        Ok((streams, extras))
    }
}

/// An opened source file.
enum Opened {
    Csv(Table),
    Mat(MatData),
    C3d(Box<C3dData>),
}

/// What is wrong with a source or stream of an import map, before its file is read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MapError {
    #[error("rate: must be positive, got {0}")]
    Rate(f64),
    #[error("start: must not be negative, got {0}")]
    Start(f64),
    #[error("a .mat source needs `rate` or `time`")]
    MatClock,
    #[error("streams[{index}]: {problem}")]
    Stream {
        index: usize,
        problem: Box<MapError>,
    },
    #[error("unknown stream `{stream}` (known: {known})")]
    UnknownStream { stream: String, known: String },
    #[error("{0}: a marker gives 3D positions only")]
    MarkerNot3d(String),
    #[error("{0}: `point` names what a 3D body stream (igps/body, mocap/body) follows, in words")]
    Point(String),
    #[error("{0}: scale must be a finite, non-zero number")]
    Scale(String),
    #[error("{stream}: `{value}` is missing")]
    Missing { stream: String, value: &'static str },
}

impl Source {
    /// What can be checked without the file: rate, streams and their values.
    fn check(&self) -> Result<(), MapError> {
        if let Some(rate) = self.rate
            && !(rate.is_finite() && rate > 0.0)
        {
            return Err(MapError::Rate(rate));
        }
        if !self.start.is_finite() || self.start < 0.0 {
            return Err(MapError::Start(self.start));
        }
        if self.kind == SourceKind::Mat && self.rate.is_none() && self.time.is_none() {
            return Err(MapError::MatClock);
        }
        for (index, s) in self.streams.iter().enumerate() {
            s.id().map_err(|p| MapError::Stream {
                index,
                problem: Box::new(p),
            })?;
        }
        Ok(())
    }

    fn read(&self, out: &mut Vec<RawStream>, extras: &mut Extras) -> Result<(), ImportError> {
        let opened = match self.kind {
            SourceKind::Csv => Opened::Csv(Table::read(&self.file)?),
            SourceKind::Mat => Opened::Mat(MatData::open(&self.file)?),
            SourceKind::C3d => Opened::C3d(Box::new(C3dData::open(&self.file)?)),
        };
        if let Opened::C3d(c3d) = &opened {
            extras.events.extend(c3d.events());
            if !c3d.defaulted().is_empty() {
                extras.notes.push(format!(
                    "{}: without {}: read with the C3D format's defaults",
                    self.file.display(),
                    c3d.defaulted().join(", ")
                ));
            }
        }
        for s in &self.streams {
            let id = s.id().map_err(|p| error(&self.file, p.to_string()))?;
            let mut rows = match self.rows(&opened, s, id) {
                Err(e) if s.optional => {
                    extras.warnings.push(e.to_string());
                    continue;
                }
                rows => rows?,
            };
            if let Some(frame) = &self.frame
                && id.is_position()
            {
                for (_, v) in &mut rows {
                    if let Some(v) = v {
                        *v = frame.apply(*v);
                    }
                }
            }
            if let StreamId::Lpm(_) = id {
                for v in rows.iter_mut().filter_map(|(_, v)| v.as_mut()) {
                    v[2] = 0.0;
                }
            }
            out.push(RawStream { id, rows });
        }
        Ok(())
    }

    /// The times of a source with `n` samples and no clock of its own: `start + i / rate`.
    fn clock(&self, n: usize) -> Result<Vec<f64>, ImportError> {
        let rate = self
            .rate
            .ok_or_else(|| error(&self.file, "no time: give the source's `rate` or `time`"))?;
        Ok((0..n).map(|i| self.start + i as f64 / rate).collect())
    }

    /// The rows of stream `s` (id `id`) from the opened file.
    fn rows(&self, opened: &Opened, s: &StreamMap, id: StreamId) -> Result<Vec<Row>, ImportError> {
        let scale = s.scale.unwrap_or(1.0);
        let unit = match (id, s.unit.as_deref()) {
            (StreamId::Lean(_), Some("rad")) => 180.0 / std::f64::consts::PI,
            (_, None | Some("deg")) => 1.0,
            (_, Some(other)) => {
                return Err(error(
                    &self.file,
                    format!("{}: unknown unit `{other}`", s.stream),
                ));
            }
        };
        let factor = scale * unit;
        if let (Opened::C3d(c3d), Some(label)) = (opened, &s.marker) {
            let marker = c3d.marker(label)?;
            return Ok((marker.into_iter())
                .map(|(t, p)| (t, p.map(|p| p.map(|x| x * factor))))
                .collect());
        }
        let wanted = s.values(id).map_err(|p| error(&self.file, p.to_string()))?;
        let names: Vec<&Value> = wanted.iter().flatten().collect();
        let (times, given): (Vec<f64>, Vec<Vec<f64>>) = match opened {
            Opened::Csv(table) => {
                let column = |name: &str| {
                    table.column(name).ok_or_else(|| {
                        error(
                            &self.file,
                            format!(
                                "no column `{name}` (the header has: {})",
                                table.header.join(", ")
                            ),
                        )
                    })
                };
                let values = (names.iter())
                    .map(|v| {
                        let k = column(v.name())?;
                        Ok(table.rows().map(|r| r[k].unwrap_or(f64::NAN)).collect())
                    })
                    .collect::<Result<Vec<Vec<f64>>, ImportError>>()?;
                let times = match (&self.time, self.rate) {
                    (None, Some(_)) => self.clock(table.len())?,
                    (time, _) => {
                        let k = column(time.as_deref().unwrap_or("t"))?;
                        table.rows().map(|r| r[k].unwrap_or(f64::NAN)).collect()
                    }
                };
                (times, values)
            }
            Opened::Mat(mat) => {
                let values = (names.iter())
                    .map(|v| mat.vector(v.name(), v.column().or(s.column)))
                    .collect::<Result<Vec<_>, _>>()?;
                let n = values.first().map_or(0, Vec::len);
                let times = match &self.time {
                    Some(name) => mat.vector(name, None)?,
                    None => self.clock(n)?,
                };
                (times, values)
            }
            Opened::C3d(c3d) => {
                let channels = (names.iter())
                    .map(|v| c3d.analog(v.name()))
                    .collect::<Result<Vec<_>, _>>()?;
                let times = channels
                    .first()
                    .map_or(Vec::new(), |c| c.iter().map(|(t, _)| *t).collect());
                let values = channels
                    .into_iter()
                    .map(|c| c.into_iter().map(|(_, v)| v).collect())
                    .collect();
                (times, values)
            }
        };
        // Values not measured (a force's f_lat) are zero.
        let mut given = given.into_iter();
        let columns: Vec<Vec<f64>> = (wanted.iter())
            .map(|w| match w {
                Some(_) => given.next().unwrap_or_default(),
                None => vec![0.0; times.len()],
            })
            .collect();
        for (v, w) in columns.iter().zip(&wanted) {
            if let Some(name) = w
                && v.len() != times.len()
            {
                return Err(error(
                    &self.file,
                    format!(
                        "{}: `{}` has {} values, the time {}",
                        s.stream,
                        name.name(),
                        v.len(),
                        times.len()
                    ),
                ));
            }
        }
        Ok((0..times.len())
            .map(|i| {
                let mut values = [0.0; MAX_WIDTH];
                for (v, column) in values.iter_mut().zip(&columns) {
                    *v = column[i] * factor;
                }
                let complete = values.iter().all(|v| v.is_finite());
                // A time that is not a number makes the row a gap.
                let t = times[i];
                if t.is_finite() {
                    (t, complete.then_some(values))
                } else {
                    (f64::NAN, None)
                }
            })
            .collect())
    }
}

impl Value {
    fn name(&self) -> &str {
        match self {
            Value::Name(name) | Value::Column { name, .. } => name,
        }
    }

    fn column(&self) -> Option<usize> {
        match self {
            Value::Name(_) => None,
            Value::Column { column, .. } => Some(*column),
        }
    }
}

impl StreamMap {
    /// The stream this maps.
    fn id(&self) -> Result<StreamId, MapError> {
        let id = StreamId::from_path(self.stream.trim()).ok_or_else(|| {
            let known: Vec<String> = StreamId::all().map(StreamId::path).collect();
            MapError::UnknownStream {
                stream: self.stream.clone(),
                known: known.join(", "),
            }
        })?;
        if self.marker.is_none() {
            self.values(id)?;
        } else if !matches!(id, StreamId::Igps(_) | StreamId::Mocap(_)) {
            return Err(MapError::MarkerNot3d(self.stream.clone()));
        }
        if let Some(point) = &self.point
            && (!matches!(
                id,
                StreamId::Igps(Location::Body) | StreamId::Mocap(Location::Body)
            ) || point.trim().is_empty())
        {
            return Err(MapError::Point(self.stream.clone()));
        }
        if let Some(scale) = self.scale
            && !(scale.is_finite() && scale != 0.0)
        {
            return Err(MapError::Scale(self.stream.clone()));
        }
        Ok(id)
    }

    /// The values of stream `id` in its columns' order; each is required, but a force
    /// stream's f_lat (`None`: 0 where not measured).
    fn values(&self, id: StreamId) -> Result<Vec<Option<Value>>, MapError> {
        let need = |value: &'static str, v: &Option<Value>| {
            v.clone().map(Some).ok_or_else(|| MapError::Missing {
                stream: self.stream.clone(),
                value,
            })
        };
        Ok(match id {
            StreamId::Igps(_) | StreamId::Mocap(_) => {
                vec![
                    need("x", &self.x)?,
                    need("y", &self.y)?,
                    need("z", &self.z)?,
                ]
            }
            StreamId::Lpm(_) => vec![need("x", &self.x)?, need("y", &self.y)?],
            StreamId::Lean(_) => vec![need("roll", &self.roll)?],
            StreamId::Force(_) => vec![need("f_n", &self.f_n)?, self.f_lat.clone()],
        })
    }
}
