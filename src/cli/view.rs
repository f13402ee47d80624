//! `skater view`: the interactive app on a recording (the bundled session by default), or on
//! what Rerun SDKs stream in (`--listen`).

use super::Failure;
use clap::Args;
use skater::app::{RecentFiles, Session, Viewer, check_display, run};
use std::path::{Path, PathBuf};

/// Open the interactive viewer: scrub the session, change the model, compare with measurement.
#[derive(Args)]
pub struct ViewArgs {
    /// Recording to open [default: recordings/sample.mcap in the working directory or next
    /// to the binary].
    recording: Option<PathBuf>,
    /// Show measured tracks that Rerun SDKs stream to this address as they arrive.
    #[cfg(feature = "rerun")]
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "127.0.0.1:9876", conflicts_with = "recording")]
    listen: Option<std::net::SocketAddr>,
    /// With --listen: also record what arrives into this MCAP file (must not exist yet).
    #[cfg(feature = "rerun")]
    #[arg(long, requires = "listen")]
    record: Option<PathBuf>,
    /// (A build without Rerun: says how to get `--listen`.)
    #[cfg(not(feature = "rerun"))]
    #[arg(long, hide = true, num_args = 0..=1, default_missing_value = "")]
    listen: Option<String>,
}

impl super::paths::Files for ViewArgs {
    fn inputs(&self) -> Vec<&std::path::Path> {
        self.recording.iter().map(|p| p.as_path()).collect()
    }

    fn outputs(&self) -> Vec<&std::path::Path> {
        #[cfg(feature = "rerun")]
        return self.record.iter().map(|p| p.as_path()).collect();
        #[cfg(not(feature = "rerun"))]
        Vec::new()
    }
}

/// The bundled session, `recordings/sample.mcap`: in the working directory, else next to the
/// binary or up to two folders above it (a checkout's `target/release/skater`).
fn bundled() -> Result<PathBuf, Failure> {
    let name = Path::new("recordings").join("sample.mcap");
    let exe = std::env::current_exe().ok();
    let beside_binary = (exe.iter())
        .flat_map(|exe| exe.ancestors().skip(1).take(3))
        .flat_map(|dir| [dir.join(&name), dir.join("sample.mcap")]);
    std::iter::once(name.clone())
        .chain(beside_binary)
        .find(|p| p.is_file())
        .ok_or_else(|| {
            Failure::input(anyhow::anyhow!(
                "no recording given, and no {} in the working directory or next to the binary: \
                 give one, `skater view FILE.mcap`",
                name.display()
            ))
        })
}

pub fn view(args: ViewArgs) -> Result<(), Failure> {
    #[cfg(not(feature = "rerun"))]
    if args.listen.is_some() {
        return Err(super::without_rerun("view --listen"));
    }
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
    let path = match args.recording {
        Some(path) => path,
        None => bundled()?,
    };
    let session = Session::open(&path).map_err(Failure::input)?;
    for w in &session.warnings {
        eprintln!("warning: {}: {w}", path.display());
    }
    run(Viewer::new(session, RecentFiles::load_default())).map_err(Failure::other)
}
