//! A short, fixed-seed budget of every fuzz target (the full runs are `skater-fuzz`, see
//! `fuzz/main.rs`): each parser of user data takes a few hundred mutations of its seed
//! without a panic, and its seed itself is accepted.

#[path = "../fuzz/mutate.rs"]
mod mutate;
#[path = "../fuzz/targets.rs"]
mod targets;

use arbitrary::Unstructured;
use rand::rngs::ChaCha8Rng;
use rand::{Rng, SeedableRng};

#[test]
fn every_target_takes_its_fixed_seed_budget_without_a_panic() {
    let seeds = targets::Seeds::load();
    let mut rng = ChaCha8Rng::seed_from_u64(20261217);
    for target in targets::all() {
        let seed = (target.seed)(&seeds);
        assert!(
            (target.run)(&seed),
            "{}: the seed itself is refused",
            target.name
        );
        let mut accepted = 0;
        let cases = 100 * target.weight;
        for index in 0..cases {
            let mut raw = vec![0u8; 512];
            rng.fill_bytes(&mut raw);
            let Ok(input) = (target.mutate)(&mut Unstructured::new(&raw), &seed) else {
                continue;
            };
            let outcome = std::panic::catch_unwind(|| (target.run)(&input));
            match outcome {
                Ok(ok) => accepted += usize::from(ok),
                Err(_) => {
                    let path =
                        std::env::temp_dir().join(format!("skater-fuzz-{}-{index}", target.name));
                    let _ = std::fs::write(&path, &input);
                    panic!(
                        "{}: case {index} panicked; its input is in {}",
                        target.name,
                        path.display()
                    );
                }
            }
        }
        // The mutations must leave some inputs valid, or the parser behind is never reached.
        assert!(
            accepted > 0,
            "{}: no mutated case was accepted",
            target.name
        );
    }
}

#[test]
fn the_lz4_and_json_seeds_hold_their_data() {
    use skater::recording::store::RecordingFile;
    use std::path::Path;
    let seeds = targets::Seeds::load();
    let read = |bytes: &[u8]| {
        let mut file = RecordingFile::from_bytes(Path::new("seed.mcap"), bytes.to_vec()).unwrap();
        file.read().unwrap()
    };
    let (zstd, lz4) = (read(&seeds.mcap), read(&seeds.mcap_lz4));
    assert!(zstd.streams().count() >= 5, "{}", zstd.streams().count());
    assert_eq!(lz4, zstd, "the LZ4 seed reads as the zstd one");
    let json = read(&seeds.mcap_json);
    let body = &json.igps[&skater::recording::Location::Body];
    assert_eq!(body.t.len(), 12);
    assert_eq!(body.v[11], [0.2, 1.1, 1.0]);
    assert_eq!(json.force[&skater::model::Side::Left].v[3], [703.0, 3.5]);
    assert_eq!(json.strokes().len(), 12);
    assert_eq!(json.meta.mass, 70.0);
}
