//! `skater view`: the interactive app on a recording (the bundled session by default), or on
//! what Rerun SDKs stream in (`--listen`).

use super::Failure;
use clap::Args;
use skater::app::{RecentFiles, Session, Viewer, check_display, run};
use std::path::PathBuf;

/// Open the interactive viewer: scrub the session, change the model, compare with measurement.
#[derive(Args)]
pub struct ViewArgs {
    /// Recording to open [default: the bundled recordings/sample.mcap].
    recording: Option<PathBuf>,
    /// Show measured tracks that Rerun SDKs stream to this address as they arrive.
    #[cfg(feature = "rerun")]
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "127.0.0.1:9876", conflicts_with = "recording")]
    listen: Option<std::net::SocketAddr>,
    /// With --listen: also record what arrives into this MCAP file (must not exist yet).
    #[cfg(feature = "rerun")]
    #[arg(long, requires = "listen")]
    record: Option<PathBuf>,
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
    check_display().map_err(Failure::other)?;
    #[cfg(feature = "rerun")]
    if let Some(addr) = args.listen {
        let feed = skater::app::live::LiveFeed::start(addr, args.record)
            .map_err(|e| Failure::input(anyhow::anyhow!(e)))?;
        println!("listening on {}", feed.url);
        let session = Session::new(Default::default(), None);
        let viewer = Viewer::new(session, RecentFiles::load_default()).with_live(feed);
        return run(viewer).map_err(Failure::other);
    }
    let path = args.recording.unwrap_or_else(bundled);
    let session = Session::open(&path).map_err(Failure::input)?;
    for w in &session.warnings {
        eprintln!("warning: {}: {w}", path.display());
    }
    run(Viewer::new(session, RecentFiles::load_default())).map_err(Failure::other)
}
