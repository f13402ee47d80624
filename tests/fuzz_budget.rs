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
