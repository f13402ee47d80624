//! `skater view`: the interactive app on a recording (the bundled session by default).

use super::Failure;
use clap::Args;
use skater::app::{Session, run};
use std::path::PathBuf;

/// Open the interactive viewer: scrub the session, change the model, compare with measurement.
#[derive(Args)]
pub struct ViewArgs {
    /// Recording to open [default: the bundled recordings/sample.mcap].
    recording: Option<PathBuf>,
}

/// The bundled session: `recordings/sample.mcap` here, else in the source tree.
fn bundled() -> PathBuf {
    let here = PathBuf::from("recordings/sample.mcap");
    if here.is_file() {
        here
    } else {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(here)
    }
}

pub fn view(args: ViewArgs) -> Result<(), Failure> {
    let path = args.recording.unwrap_or_else(bundled);
    let session = Session::open(&path).map_err(Failure::input)?;
    for w in &session.warnings {
        eprintln!("warning: {}: {w}", path.display());
    }
    run(session).map_err(Failure::other)
}
