//! `skater-fuzz`: runs the fuzz targets in-process on all cores, each case made by
//! `arbitrary` from a seeded ChaCha stream, so any case is reproducible from `--seed`,
//! the target and its index (`--only`). Panics are caught, counted and their inputs written
//! to `--crashes`; an abort (an allocation that fails) ends the run, and the case being run
//! by each thread is then in `--crashes/<target>.current`.
//!
//! ```text
//! cargo run --release --no-default-features --features fuzz --bin skater-fuzz -- --cases 1000000
//! ```

mod mutate;
mod targets;

use arbitrary::Unstructured;
use clap::Parser;
use rand::rngs::ChaCha8Rng;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

#[derive(Parser)]
struct Args {
    /// Cases per unit of weight (the MCAP and CSV targets weigh 10, the others 1).
    #[arg(long, default_value_t = 100_000)]
    cases: u64,
    /// Seed of the case streams.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Only these targets (all by default).
    #[arg(long, value_delimiter = ',')]
    target: Vec<String>,
    /// Run only case INDEX (of each selected target), printing its input's size and outcome.
    #[arg(long)]
    only: Option<u64>,
    /// Where the inputs of panicking cases go.
    #[arg(long, default_value = "fuzz-crashes")]
    crashes: PathBuf,
}

/// The bytes case `index` of target `name` is made from.
fn case_bytes(seed: u64, name: &str, index: u64) -> Vec<u8> {
    let salt = name
        .bytes()
        .fold(0u64, |h, b| h.rotate_left(5) ^ u64::from(b));
    let mut rng =
        ChaCha8Rng::seed_from_u64(seed ^ salt.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ index);
    let mut bytes = vec![0u8; 512];
    rng.fill_bytes(&mut bytes);
    bytes
}

fn main() {
    let args = Args::parse();
    let seeds = targets::Seeds::load();
    std::panic::set_hook(Box::new(|_| {}));
    let selected: Vec<targets::Target> = targets::all()
        .into_iter()
        .filter(|t| args.target.is_empty() || args.target.iter().any(|n| n == t.name))
        .collect();
    let mut found = 0;
    println!(
        "{:<14} {:>12} {:>10} {:>9} {:>8} {:>8}",
        "target", "executions", "accepted", "seconds", "cpu µs", "panics"
    );
    for target in &selected {
        let seed = (target.seed)(&seeds);
        let seed_ok = (target.run)(&seed);
        let range = match args.only {
            Some(k) => k..k + 1,
            None => 0..args.cases * target.weight,
        };
        let accepted = AtomicU64::new(0);
        let panics = AtomicU64::new(0);
        let start = Instant::now();
        range.clone().into_par_iter().for_each(|index| {
            let raw = case_bytes(args.seed, target.name, index);
            let Ok(input) = (target.mutate)(&mut Unstructured::new(&raw), &seed) else {
                return;
            };
            if args.only.is_some() {
                let _ = std::fs::create_dir_all(&args.crashes);
                let _ = std::fs::write(
                    args.crashes.join(format!("{}.current", target.name)),
                    &input,
                );
            }
            match std::panic::catch_unwind(|| (target.run)(&input)) {
                Ok(true) => {
                    accepted.fetch_add(1, Ordering::Relaxed);
                }
                Ok(false) => {}
                Err(_) => {
                    panics.fetch_add(1, Ordering::Relaxed);
                    let _ = std::fs::create_dir_all(&args.crashes);
                    let path = args
                        .crashes
                        .join(format!("{}-{}-{index}", target.name, args.seed));
                    let _ = std::fs::write(path, &input);
                }
            }
        });
        let seconds = start.elapsed().as_secs_f64();
        let n = range.end - range.start;
        let panics = panics.into_inner();
        found += panics;
        println!(
            "{:<14} {:>12} {:>10} {:>9.1} {:>8.1} {:>8}{}",
            target.name,
            n,
            accepted.into_inner(),
            seconds,
            seconds * 1e6 / n.max(1) as f64 * rayon::current_num_threads() as f64,
            panics,
            if seed_ok {
                ""
            } else {
                "   (the seed itself was refused!)"
            }
        );
    }
    if found > 0 {
        eprintln!(
            "{found} panicking cases; inputs in {}",
            args.crashes.display()
        );
        std::process::exit(1);
    }
}
