//! `skater com`: the athlete's centre of mass estimated from the force skates and the body
//! marker, reported per straight and, with `--save`, stored in the recording (`/com/body`).

use super::Failure;
use super::recording::open;
use anyhow::anyhow;
use clap::Args;
use skater::centre_of_mass::{Estimate, Settings, estimate};
use skater::recording::store::save;
use skater::recording::{Location, Recording};
use std::path::PathBuf;

/// Estimate the centre of mass where the body stream is another point (a thigh, the pelvis).
#[derive(Args)]
pub struct ComArgs {
    recording: PathBuf,
    /// Store the estimate in the recording as `/com/body` (with how it was made), where
    /// `--body com` finds it; the rest of the file is kept as it is.
    #[arg(long)]
    save: bool,
    /// Harmonics of the stroke cycle that the marker's swing is made of.
    #[arg(long, default_value_t = Settings::default().harmonics)]
    harmonics: usize,
}

impl super::paths::Files for ComArgs {
    fn inputs(&self) -> Vec<&std::path::Path> {
        vec![self.recording.as_path()]
    }

    fn outputs(&self) -> Vec<&std::path::Path> {
        Vec::new()
    }
}

pub fn com(args: ComArgs) -> Result<(), Failure> {
    if !(1..=12).contains(&args.harmonics) {
        return Err(Failure::input(anyhow!(
            "--harmonics: must lie in 1–12, got {}",
            args.harmonics
        )));
    }
    let _lock = super::recording::rewrite_lock(&args.recording, args.save)?;
    let mut rec = open(&args.recording)?;
    let settings = Settings {
        harmonics: args.harmonics,
        ..Settings::default()
    };
    let found = estimate(&rec, &settings)
        .map_err(|e| Failure::input(anyhow!("{}: {e}", args.recording.display())))?;
    describe(&rec, &found);
    if args.save {
        rec.com = Some(found.track);
        save(&rec, &args.recording).map_err(Failure::other)?;
        say!(
            "saved the estimate into {} as /com/body",
            args.recording.display()
        );
    }
    Ok(())
}

fn describe(rec: &Recording, found: &Estimate) {
    let method = &found.track.method;
    let get = |k: &str| method.get(k).map_or("", String::as_str);
    say!(
        "Centre of mass from {} (which follows the {}) and the force skates:",
        get("body_stream"),
        get("body_point")
    );
    say!(
        "  the marker's swing, locked to the stroke cycle ({} harmonics), taken out; its slow motion kept",
        get("harmonics")
    );
    let cm = |v: [f64; 3]| {
        format!(
            "{:.1} / {:.1} / {:.1} cm",
            100.0 * v[0],
            100.0 * v[1],
            100.0 * v[2]
        )
    };
    for s in &found.straights {
        say!(
            "  {:.2}–{:.2} s: {} strokes, {} samples; swing taken out (RMS, across / along / up) {}; unexplained {}",
            s.t0,
            s.t1,
            s.strokes,
            s.samples,
            cm(s.swing_rms),
            cm(s.residual_rms)
        );
    }
    for (t0, t1, reason) in &found.skipped {
        say!("  {t0:.2}–{t1:.2} s: no estimate ({reason})");
    }
    let s = found.lean_sensitivity;
    say!(
        "  a lean 1° off moves it by {:.1} / {:.1} / {:.1} cm (RMS, across / along / up): an Xsens lean (3–6° bias) moves it {:.0}–{:.0} cm across, no better than the marker's swing where that is smaller; trust it across the straight only with the lean from the skates' markers",
        100.0 * s[0],
        100.0 * s[1],
        100.0 * s[2],
        300.0 * s[0],
        600.0 * s[0]
    );
    let body = rec.positions(Location::Body).map_or(0, |b| b.len());
    say!(
        "  {} of {body} body samples estimated; {} within the straights without (no force, lean or heading there); force bridged over {:.2} s",
        found.track.positions.len(),
        found.without_estimate,
        found.force_bridged
    );
}
