//! The fuzz targets: every parser of user data, each fed mutations of a valid seed and run
//! in-process exactly as the commands run it. A target returns whether its input was
//! accepted; a panic is a finding (an abort ends the run, and its seed and case index
//! reproduce it).

use crate::mutate;
use arbitrary::Unstructured;
use skater::fit::FitReport;
use skater::model::{StrokePlan, simulate};
use skater::recording::clean::CleanOptions;
use skater::recording::import::{ImportMap, RawStream, add_streams, parse_rows, read_lab_file};
use skater::recording::store::{RecordingFile, encode};
use skater::recording::{Location, Recording, StreamId};
use std::path::{Path, PathBuf};

/// Valid inputs the mutations start from.
pub struct Seeds {
    pub mcap: Vec<u8>,
    /// The same with LZ4 chunks (and no index).
    pub mcap_lz4: Vec<u8>,
    /// A recording whose channels carry JSON messages, as other writers store them.
    pub mcap_json: Vec<u8>,
    /// This project's CSV of each kind of sensor.
    pub csv: Vec<(StreamId, String)>,
    pub c3d: Vec<u8>,
    pub mat: Vec<u8>,
    pub map: serde_json::Value,
    pub plan: serde_json::Value,
    pub fit: serde_json::Value,
}

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn read(path: &str) -> Vec<u8> {
    std::fs::read(repo(path)).unwrap_or_else(|e| panic!("seed {path}: {e}"))
}

fn json(path: &str) -> serde_json::Value {
    serde_json::from_slice(&read(path)).unwrap_or_else(|e| panic!("seed {path}: {e}"))
}

impl Seeds {
    /// The seeds: 0.12 s of the bundled session (every stream) as MCAP and as CSV,
    /// and the files of `tests/fuzz-cases/seeds/`.
    pub fn load() -> Self {
        let (whole, _) = skater::recording::store::load(&repo("recordings/sample.mcap"))
            .expect("the bundled session loads");
        // Small, so that millions of cases fit in minutes; the plans have a target of their own.
        let mut part = whole.window(3.0, 3.12);
        part.plans.clear();
        let mcap = encode(&part).expect("the seed encodes");
        let csv = [
            StreamId::Igps(Location::Body),
            StreamId::Lpm(Location::LeftSkate),
            StreamId::Lean(skater::model::Side::Left),
            StreamId::Force(skater::model::Side::Right),
        ]
        .into_iter()
        .map(|id| {
            let rows = part.rows(id).unwrap_or_default();
            let mut text = id.header().join(",") + "\n";
            for row in rows {
                let cells: Vec<String> = row.iter().map(f64::to_string).collect();
                text += &(cells.join(",") + "\n");
            }
            (id, text)
        })
        .collect();
        let mut plan = json("assets/steady-straight.json");
        if let Some(strokes) = plan["strokes"].as_array_mut() {
            strokes.truncate(2);
        }
        Self {
            mcap_lz4: mutate::recompressed(&mcap, b"lz4"),
            mcap_json: json_mcap(),
            mcap,
            csv,
            c3d: read("tests/fuzz-cases/seeds/lab.c3d"),
            mat: read("tests/fuzz-cases/seeds/lab.mat"),
            map: json("tests/fuzz-cases/seeds/map.json"),
            plan,
            fit: json("tests/fuzz-cases/seeds/fit.json"),
        }
    }
}

/// A small recording written as another program would: JSON messages on the project's
/// topics (a pose, a force, an event), zstd chunks, an index.
fn json_mcap() -> Vec<u8> {
    let mut writer = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .create(std::io::Cursor::new(Vec::new()))
        .expect("a writer in memory");
    let mut meta = std::collections::BTreeMap::new();
    meta.insert("mass".to_owned(), "70".to_owned());
    writer
        .write_metadata(&mcap::records::Metadata {
            name: "session".into(),
            metadata: meta,
        })
        .expect("metadata writes");
    let none = std::collections::BTreeMap::new();
    let mut channel = |topic: &str| {
        let schema = writer
            .add_schema("json", "jsonschema", b"{}")
            .expect("a schema");
        writer
            .add_channel(schema, topic, "json", &none)
            .expect("a channel")
    };
    let (body, force, events) = (
        channel("/igps/body"),
        channel("/force/left_skate"),
        channel("/events"),
    );
    for k in 0..12u32 {
        let ns = 3_000_000_000 + u64::from(k) * 10_000_000;
        let x = f64::from(k) * 0.1;
        let messages = [
            (
                body,
                format!(r#"{{"translation":{{"x":0.2,"y":{x},"z":1.0}}}}"#),
            ),
            (force, format!(r#"{{"f_n":{},"f_lat":3.5}}"#, 700 + k)),
            (events, r#"{"kind":"stroke","side":"left"}"#.to_owned()),
        ];
        for (channel_id, text) in messages {
            let header = mcap::records::MessageHeader {
                channel_id,
                sequence: k,
                log_time: ns,
                publish_time: ns,
            };
            (writer.write_to_known_channel(&header, text.as_bytes())).expect("a message writes");
        }
    }
    writer.finish().expect("the file finishes");
    writer.into_inner().into_inner()
}

/// One fuzz target: its valid seed input, how to mutate it into a case, and how to run one.
pub struct Target {
    pub name: &'static str,
    /// Cases per unit of the run's budget.
    pub weight: u64,
    pub seed: fn(&Seeds) -> Vec<u8>,
    pub mutate: fn(&mut Unstructured, &[u8]) -> arbitrary::Result<Vec<u8>>,
    /// Runs a case; true when the input was accepted.
    pub run: fn(&[u8]) -> bool,
}

fn raw_bytes(u: &mut Unstructured, seed: &[u8]) -> arbitrary::Result<Vec<u8>> {
    let mut b = seed.to_vec();
    mutate::bytes(u, &mut b)?;
    Ok(b)
}

fn csv_text(u: &mut Unstructured, seed: &[u8]) -> arbitrary::Result<Vec<u8>> {
    mutate::csv(u, std::str::from_utf8(seed).unwrap_or_default())
}

fn json_value(u: &mut Unstructured, seed: &[u8]) -> arbitrary::Result<Vec<u8>> {
    mutate::json(u, &serde_json::from_slice(seed).unwrap_or_default())
}

/// Every target.
pub fn all() -> Vec<Target> {
    #[cfg_attr(not(feature = "rerun"), allow(unused_mut))]
    let mut targets = vec![
        Target {
            name: "mcap",
            weight: 10,
            seed: |s| s.mcap.clone(),
            mutate: mutate::mcap,
            run: run_mcap,
        },
        Target {
            name: "mcap-lz4",
            weight: 5,
            seed: |s| s.mcap_lz4.clone(),
            mutate: mutate::mcap,
            run: run_mcap,
        },
        Target {
            name: "mcap-json",
            weight: 5,
            seed: |s| s.mcap_json.clone(),
            mutate: mutate::mcap,
            run: run_mcap,
        },
        Target {
            name: "csv-igps",
            weight: 10,
            seed: |s| s.csv[0].1.clone().into_bytes(),
            mutate: csv_text,
            run: |b| run_csv(StreamId::Igps(Location::Body), b),
        },
        Target {
            name: "csv-lpm",
            weight: 10,
            seed: |s| s.csv[1].1.clone().into_bytes(),
            mutate: csv_text,
            run: |b| run_csv(StreamId::Lpm(Location::LeftSkate), b),
        },
        Target {
            name: "csv-lean",
            weight: 10,
            seed: |s| s.csv[2].1.clone().into_bytes(),
            mutate: csv_text,
            run: |b| run_csv(StreamId::Lean(skater::model::Side::Left), b),
        },
        Target {
            name: "csv-force",
            weight: 10,
            seed: |s| s.csv[3].1.clone().into_bytes(),
            mutate: csv_text,
            run: |b| run_csv(StreamId::Force(skater::model::Side::Right), b),
        },
        Target {
            name: "c3d",
            weight: 1,
            seed: |s| s.c3d.clone(),
            mutate: raw_bytes,
            run: |b| read_lab_file(Path::new("lab.c3d"), b).is_ok(),
        },
        Target {
            name: "mat",
            weight: 1,
            seed: |s| s.mat.clone(),
            mutate: raw_bytes,
            run: |b| read_lab_file(Path::new("lab.mat"), b).is_ok(),
        },
        Target {
            name: "import-map",
            weight: 1,
            seed: |s| s.map.to_string().into_bytes(),
            mutate: json_value,
            run: |b| ImportMap::parse(Path::new("map.json"), b).is_ok(),
        },
        Target {
            name: "stroke-plan",
            weight: 1,
            seed: |s| s.plan.to_string().into_bytes(),
            mutate: json_value,
            run: run_plan,
        },
        Target {
            name: "saved-fit",
            weight: 1,
            seed: |s| s.fit.to_string().into_bytes(),
            mutate: json_value,
            run: run_saved_fit,
        },
    ];
    #[cfg(feature = "rerun")]
    targets.push(Target {
        name: "rerun-ingest",
        weight: 1,
        seed: |_| ingest::SEED.to_vec(),
        mutate: |u, _| ingest::make(u),
        run: ingest::run,
    });
    targets
}

/// An MCAP file read whole and by a window, as `info` and the viewer read it.
fn run_mcap(bytes: &[u8]) -> bool {
    let Ok(mut file) = RecordingFile::from_bytes(Path::new("fuzz.mcap"), bytes.to_vec()) else {
        return false;
    };
    let whole = file.read();
    let _ = file.read_window(3.1, 3.2);
    if let Ok(rec) = &whole {
        // What was read must be storable again (checked on one case in eight: the writer's
        // compression costs more than the rest of a case).
        if sampled(bytes) {
            let _ = encode(rec);
        }
        for (id, track) in rec.streams() {
            let t = track.times();
            assert!(
                t.iter().all(|t| t.is_finite() && *t >= 0.0) && t.is_sorted(),
                "{id:?}: times out of order or unrepresentable"
            );
            for i in 0..t.len() {
                assert!(
                    track.row(i).iter().all(|x| x.is_finite()),
                    "{id:?}: a value is not finite"
                );
            }
        }
    }
    whole.is_ok()
}

/// A sensor's CSV parsed, cleaned and stored, as `import` does.
fn run_csv(id: StreamId, bytes: &[u8]) -> bool {
    let Ok(rows) = parse_rows(Path::new("fuzz.csv"), bytes, id) else {
        return false;
    };
    let mut rec = Recording::default();
    let options = CleanOptions {
        reset_gap: None,
        remove_outliers: true,
        accuracy: 0.0,
    };
    add_streams(&mut rec, vec![RawStream { id, rows }], &options, None);
    if let Some(track) = rec.stream(id) {
        let t = track.times();
        assert!(
            t.windows(2).all(|w| w[0] < w[1]),
            "{id:?}: times not increasing after cleaning"
        );
    }
    !sampled(bytes) || encode(&rec).is_ok()
}

/// One case in eight, by its contents: those also go through the writer.
fn sampled(bytes: &[u8]) -> bool {
    crc32fast::hash(bytes).is_multiple_of(8)
}

/// A stroke plan parsed and, when small enough to be quick, run.
fn run_plan(bytes: &[u8]) -> bool {
    let Ok(text) = std::str::from_utf8(bytes) else {
        return false;
    };
    let Ok(plan) = StrokePlan::from_json(text) else {
        return false;
    };
    let samples = (plan.t_end() - plan.t_start()) / plan.dt;
    if samples < 5_000.0 {
        let _ = simulate(&plan);
    }
    true
}

/// A saved fit read back from its recording, as the app's Fitted preset reads it.
fn run_saved_fit(bytes: &[u8]) -> bool {
    let mut rec = Recording::default();
    rec.attachments
        .insert(skater::fit::SAVED_FIT.into(), bytes.to_vec());
    match FitReport::saved(&rec) {
        Some(report) => {
            let _ = report.constants_over(0.0, 10.0);
            let _ = skater::fit::saved_constants(&rec, 3.0, 1.0);
            true
        }
        None => false,
    }
}

#[cfg(feature = "rerun")]
mod ingest {
    //! Rerun chunks built from arbitrary parts: entity paths (input paths and others),
    //! timelines of each type with any times, positions and scalars with any values.
    use arbitrary::{Result, Unstructured};
    use re_sdk::log::{Chunk, ChunkId, TimeColumn};
    use re_sdk_types::archetypes::{Points2D, Points3D, Scalars};
    use skater::rerun::ingest::Decoder;

    const PATHS: [&str; 7] = [
        "skater/igps/upper_body",
        "skater/lpm/left_skate",
        "skater/xsens/right",
        "skater/skate_force/left",
        "skater/igps/head",
        "__properties",
        "lab/temperature",
    ];

    /// A valid chunk of three iGPS body samples at 0, 0.1 and 0.2 s.
    pub const SEED: [u8; 63] = {
        let mut s = [0u8; 63];
        s[2] = 3;
        let mut k = 0;
        while k < 3 {
            let t = (k as i64 * 100_000_000).to_le_bytes();
            let mut i = 0;
            while i < 8 {
                s[3 + 20 * k + i] = t[i];
                i += 1;
            }
            k += 1;
        }
        s
    };

    /// The chunk as its parts, encoded by `arbitrary` itself: the run rebuilds it.
    pub fn make(u: &mut Unstructured) -> Result<Vec<u8>> {
        let n = u.int_in_range(0..=64usize)?;
        let mut out = vec![u.int_in_range(0..=6u8)?, u.int_in_range(0..=3u8)?, n as u8];
        for _ in 0..n {
            let t: i64 = match u.int_in_range(0..=3)? {
                0 => u.arbitrary()?,
                1 => i64::MAX,
                2 => i64::MIN,
                _ => u.int_in_range(-1_000_000_000..=100_000_000_000)?,
            };
            out.extend(t.to_le_bytes());
            for _ in 0..3 {
                let x: f32 = match u.int_in_range(0..=4)? {
                    0 => f32::NAN,
                    1 => f32::INFINITY,
                    2 => u.arbitrary()?,
                    _ => u.int_in_range(-1000..=1000)? as f32 / 10.0,
                };
                out.extend(x.to_le_bytes());
            }
        }
        Ok(out)
    }

    pub fn run(bytes: &[u8]) -> bool {
        let [path, kind, n, rest @ ..] = bytes else {
            return false;
        };
        let rows: Vec<(i64, [f32; 3])> = rest
            .chunks_exact(20)
            .take(usize::from(*n))
            .map(|c| {
                let t = i64::from_le_bytes(c[..8].try_into().expect("8 bytes"));
                let x =
                    |k: usize| f32::from_le_bytes(c[8 + 4 * k..12 + 4 * k].try_into().expect("4"));
                (t, [x(0), x(1), x(2)])
            })
            .collect();
        let times = rows.iter().map(|r| r.0);
        let time = match kind % 3 {
            0 => TimeColumn::new_duration_nanos("time", times),
            1 => TimeColumn::new_timestamp_nanos_since_epoch("time", times),
            _ => TimeColumn::new_sequence("time", times),
        };
        let columns: Vec<_> = match kind {
            0 | 2 => Points3D::update_fields()
                .with_positions(rows.iter().map(|r| r.1))
                .columns_of_unit_batches()
                .map(Iterator::collect),
            3 => Points2D::update_fields()
                .with_positions(rows.iter().map(|r| [r.1[0], r.1[1]]))
                .columns_of_unit_batches()
                .map(Iterator::collect),
            _ => Scalars::new(rows.iter().map(|r| f64::from(r.1[0])))
                .columns_of_unit_batches()
                .map(Iterator::collect),
        }
        .unwrap_or_default();
        let indexes = [(*time.timeline().name(), time)].into_iter().collect();
        let components = columns
            .into_iter()
            .map(|c| (c.descriptor, c.list_array))
            .collect();
        let Ok(chunk) = Chunk::from_auto_row_ids(
            ChunkId::new(),
            PATHS[usize::from(*path) % PATHS.len()].into(),
            indexes,
            components,
        ) else {
            return false;
        };
        let mut decoder = Decoder::default();
        let mut out = Vec::new();
        decoder.chunk(&chunk, &mut out);
        assert!(
            (out.iter())
                .all(|s| s.t.is_finite() && s.t >= 0.0 && s.v.iter().all(|x| x.is_finite())),
            "an invalid sample came through: {out:?}"
        );
        !out.is_empty()
    }
}
