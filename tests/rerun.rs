//! Rerun in and out in-process: the decoder on hand-built chunks, a stock SDK stream through
//! the gRPC listener, and the session export to `.rrd`.
#![cfg(feature = "rerun")]

mod common;

use re_sdk::log::{Chunk, ChunkId, TimeColumn};
use re_sdk::{RecordingStreamBuilder, SerializedComponentColumn};
use re_sdk_types::archetypes::{Points3D, Scalars};
use skater::model::Side;
use skater::recording::{Location, StreamId};
use skater::replay::Replay;
use skater::rerun::export::{Sink, export};
use skater::rerun::ingest::{Decoder, Listener, Sample, stream_of};
use std::time::{Duration, Instant};

fn chunk(
    path: &str,
    t: &[f64],
    columns: impl IntoIterator<Item = SerializedComponentColumn>,
) -> Chunk {
    let time = TimeColumn::new_duration_secs("time", t.iter().copied());
    let indexes = [(*time.timeline().name(), time)].into_iter().collect();
    let components = columns
        .into_iter()
        .map(|c| (c.descriptor, c.list_array))
        .collect();
    Chunk::from_auto_row_ids(ChunkId::new(), path.into(), indexes, components).unwrap()
}

fn positions(n: usize) -> (Vec<f64>, Vec<[f32; 3]>) {
    let t: Vec<f64> = (0..n).map(|i| i as f64 / 30.0).collect();
    let p = t
        .iter()
        .map(|t| [0.1 * *t as f32, 8.0 * *t as f32, 1.1])
        .collect();
    (t, p)
}

#[test]
fn input_paths_map_to_streams_and_the_rest_is_unknown() {
    assert_eq!(
        stream_of("/skater/igps/upper_body"),
        Some(StreamId::Igps(Location::Body))
    );
    assert_eq!(
        stream_of("skater/lpm/right_skate"),
        Some(StreamId::Lpm(Location::RightSkate))
    );
    assert_eq!(
        stream_of("skater/xsens/left"),
        Some(StreamId::Lean(Side::Left))
    );
    assert_eq!(
        stream_of("skater/skate_force/right"),
        Some(StreamId::Force(Side::Right))
    );
    assert_eq!(stream_of("skater/igps/head"), None);
    assert_eq!(stream_of("plots/speed/model"), None);
}

#[test]
fn the_decoder_reads_positions_and_scalars_with_their_times() {
    let (t, p) = positions(90);
    let mut decoder = Decoder::default();
    let mut out = Vec::new();
    let columns = Points3D::update_fields()
        .with_positions(p.clone())
        .columns_of_unit_batches()
        .unwrap();
    decoder.chunk(&chunk("skater/igps/upper_body", &t, columns), &mut out);
    assert_eq!(out.len(), 90);
    for (s, (t, p)) in out.iter().zip(t.iter().zip(&p)) {
        assert_eq!(s.stream, StreamId::Igps(Location::Body));
        assert!((s.t - t).abs() < 1e-9);
        assert_eq!(s.v, p.map(f64::from));
    }
    out.clear();
    let columns = Scalars::new([810.0, 30.0, 790.0, 31.0])
        .columns([2, 2])
        .unwrap();
    decoder.chunk(
        &chunk("skater/skate_force/left", &[0.0, 0.01], columns),
        &mut out,
    );
    assert_eq!(
        out,
        vec![
            Sample {
                stream: StreamId::Force(Side::Left),
                t: 0.0,
                v: [810.0, 30.0, 0.0]
            },
            Sample {
                stream: StreamId::Force(Side::Left),
                t: 0.01,
                v: [790.0, 31.0, 0.0]
            },
        ]
    );
    let columns = Scalars::new([1.0, 2.0]).columns_of_unit_batches().unwrap();
    decoder.chunk(&chunk("lab/temperature", &[0.0, 1.0], columns), &mut out);
    assert_eq!(out.len(), 2, "unknown entities add nothing");
    assert_eq!(decoder.unknown.get("/lab/temperature"), Some(&2));
}

#[test]
fn samples_with_unrepresentable_times_or_values_are_dropped_and_counted() {
    let mut decoder = Decoder::default();
    let mut out = Vec::new();
    let t = [-1.0, 0.0, 0.1, 0.2, 3e10];
    let p = vec![
        [0.0, 1.0, 1.1],
        [0.0, 1.0, 1.1],
        [f32::NAN, 1.0, 1.1],
        [0.0, f32::INFINITY, 1.1],
        [0.0, 1.0, 1.1],
    ];
    let columns = Points3D::update_fields()
        .with_positions(p)
        .columns_of_unit_batches()
        .unwrap();
    decoder.chunk(&chunk("skater/igps/upper_body", &t, columns), &mut out);
    assert_eq!(out.len(), 1, "{out:?}");
    assert_eq!(out[0].t, 0.0);
    assert_eq!(decoder.invalid, 4);
}

#[test]
fn rows_of_several_points_or_another_archetype_are_counted_by_entity_not_taken() {
    let mut decoder = Decoder::default();
    let mut out = Vec::new();
    // Two rows: one point, then three points at one time.
    let columns = Points3D::update_fields()
        .with_positions([
            [0.0, 1.0, 1.1],
            [0.0, 2.0, 1.1],
            [0.5, 2.0, 1.1],
            [1.0, 2.0, 1.1],
        ])
        .columns([1, 3])
        .unwrap();
    decoder.chunk(
        &chunk("skater/mocap/left_skate", &[0.0, 0.01], columns),
        &mut out,
    );
    assert_eq!(out.len(), 1, "the single point only: {out:?}");
    let crowded = (
        "/skater/mocap/left_skate".to_owned(),
        "with several points".to_owned(),
    );
    assert_eq!(decoder.ignored.get(&crowded), Some(&1));
    // Scalars on a position path: another archetype.
    let columns = Scalars::new([1.0, 2.0, 3.0])
        .columns_of_unit_batches()
        .unwrap();
    decoder.chunk(
        &chunk("skater/igps/upper_body", &[0.0, 1.0, 2.0], columns),
        &mut out,
    );
    assert_eq!(out.len(), 1);
    let (key, rows) = (decoder.ignored.iter())
        .find(|((entity, _), _)| entity == "/skater/igps/upper_body")
        .expect("counted under its entity");
    assert_eq!(*rows, 3);
    assert!(
        key.1.contains("Points3D") && key.1.contains("Scalars"),
        "{key:?}"
    );
}

#[test]
fn a_stock_sdk_stream_arrives_through_the_listener() {
    let listener = Listener::start("127.0.0.1:0".parse().unwrap()).unwrap();
    let stream = RecordingStreamBuilder::new("skater_test")
        .connect_grpc_opts(listener.url())
        .unwrap();
    let (t, p) = positions(1000);
    stream
        .send_columns(
            "skater/igps/left_skate",
            [TimeColumn::new_duration_secs("time", t.iter().copied())],
            Points3D::update_fields()
                .with_positions(p.clone())
                .columns_of_unit_batches()
                .unwrap(),
        )
        .unwrap();
    stream.flush_blocking().unwrap();
    let mut decoder = Decoder::default();
    let mut got = Vec::new();
    let deadline = Instant::now() + Duration::from_secs(20);
    while got.len() < 1000 && Instant::now() < deadline {
        if let Some(msg) = listener.next(Duration::from_millis(100)).unwrap() {
            decoder.message(&msg, &mut got).unwrap();
        }
    }
    assert_eq!(got.len(), 1000);
    assert!(
        got.iter()
            .all(|s| s.stream == StreamId::Igps(Location::LeftSkate))
    );
    assert!((got[999].t - t[999]).abs() < 1e-9);
    assert_eq!(got[999].v, p[999].map(f64::from));
}

#[test]
fn the_session_exports_to_rrd_atomically_with_the_documented_entities() {
    let path = common::sample();
    let replay = Replay::new(skater::recording::store::load(&path).unwrap().0);
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sample.rrd");
    let logged = export(&replay, &Sink::Save(out.clone())).unwrap();
    assert!(std::fs::metadata(&out).unwrap().len() > 100_000);
    for entity in [
        "rink/lanes",
        "skater/igps/upper_body",
        "skater/igps/upper_body/track",
        "skater/model/upper_body",
        "skater/forces/left",
        "skater/forces/right",
        "plots/speed/model",
        "plots/f_n/left",
        "plots/lean/model",
        "plots/power/p_w",
        "plots/residuals/f_n",
        "plots/J",
        "strokes/measured/left/duration",
        "strokes/measured/right/theta_takeoff",
        "strokes/model/left/work",
    ] {
        assert!(
            logged.entities.iter().any(|e| e == entity),
            "{entity} missing"
        );
    }
    let leftovers: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(leftovers.len(), 1, "no temporary file left behind");

    let unwritable = dir.path().join("no-such-dir").join("x.rrd");
    assert!(export(&replay, &Sink::Save(unwritable.clone())).is_err());
    assert!(!unwritable.exists());
}

#[test]
fn a_dated_session_gets_the_wall_clock_timeline() {
    let path = common::sample();
    let mut rec = skater::recording::store::load(&path).unwrap().0;
    rec.meta.date = "2013-03-14T10:30:00Z".into();
    assert_eq!(
        skater::rerun::export::session_start(&rec),
        Some(1_363_257_000.0)
    );
    rec.meta.date = "2013-03-14".into();
    assert_eq!(
        skater::rerun::export::session_start(&rec),
        Some(1_363_219_200.0)
    );
    let dir = tempfile::tempdir().unwrap();
    let logged = export(&Replay::new(rec), &Sink::Save(dir.path().join("dated.rrd"))).unwrap();
    assert!(logged.wall_clock);
}
