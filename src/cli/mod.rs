//! Subcommands of the `skater` binary.

/// `println!` that ignores a closed stdout (`skater info … | head`) instead of panicking.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

mod audit;
mod batch;
mod body;
mod com;
mod fit;
mod import;
mod optimize;
mod paths;
mod recording;
#[cfg(feature = "render")]
mod render;
mod report;
#[cfg(feature = "rerun")]
mod rerun;
mod simulate;
mod stance;
mod strokes;
mod video;
#[cfg(feature = "app")]
mod view;
mod whatif;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "skater",
    version,
    about = "Speed-skating biomechanics: the van der Kruk 3D skater model, measured sessions, replay"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    #[cfg(feature = "app")]
    View(view::ViewArgs),
    Simulate(simulate::SimulateArgs),
    ExamplePlan(simulate::ExamplePlanArgs),
    Import(Box<import::ImportArgs>),
    Synth(recording::SynthArgs),
    Info(recording::InfoArgs),
    Export(recording::ExportArgs),
    Plan(recording::PlanArgs),
    Fit(fit::FitArgs),
    Whatif(whatif::WhatifArgs),
    Strokes(strokes::StrokesArgs),
    Audit(audit::AuditArgs),
    Com(com::ComArgs),
    Report(report::ReportArgs),
    Batch(batch::BatchArgs),
    Optimize(optimize::OptimizeArgs),
    Video(video::VideoArgs),
    #[cfg(feature = "render")]
    Render(render::RenderArgs),
    #[cfg(feature = "rerun")]
    Rerun(rerun::RerunArgs),
    #[cfg(feature = "rerun")]
    Listen(rerun::ListenArgs),
    /// Log a session to Rerun (this build has no Rerun: see the message).
    #[cfg(not(feature = "rerun"))]
    Rerun(WithoutRerun),
    /// Receive tracks from Rerun SDKs (this build has no Rerun: see the message).
    #[cfg(not(feature = "rerun"))]
    Listen(WithoutRerun),
}

/// The arguments of a Rerun command in a build without Rerun: taken as they come, so that
/// the command says how to get it instead of clap's "unrecognized subcommand".
#[cfg(not(feature = "rerun"))]
#[derive(clap::Args)]
struct WithoutRerun {
    #[arg(trailing_var_arg = true, allow_hyphen_values = true, hide = true)]
    rest: Vec<String>,
}

/// The one line of a command that needs the `rerun` feature in a build without it.
#[cfg(not(feature = "rerun"))]
pub(crate) fn without_rerun(command: &str) -> Failure {
    Failure::input(anyhow::anyhow!(
        "`skater {command}` needs Rerun, which this build leaves out (it takes most of the first build): build with `cargo build --release --features rerun`"
    ))
}

/// The index of the straight that `flag` numbers `number` (counted from 1, as every text
/// counts them) among `count`, or the one message with the valid range.
pub(crate) fn straight_index(flag: &str, number: usize, count: usize) -> Result<usize, Failure> {
    skater::numbering::index_as(flag, "straight", number, count)
        .map_err(|e| Failure::input(anyhow::anyhow!(e)))
}

/// A failed command: its message and exit code (2 for bad input, 1 otherwise).
pub struct Failure {
    code: u8,
    error: anyhow::Error,
}

impl Failure {
    /// The user's input (a file, a value) is wrong.
    pub fn input(error: impl Into<anyhow::Error>) -> Self {
        Self {
            code: 2,
            error: error.into(),
        }
    }

    /// Something else went wrong (writing output, the environment).
    pub fn other(error: impl Into<anyhow::Error>) -> Self {
        Self {
            code: 1,
            error: error.into(),
        }
    }
}

pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        #[cfg(feature = "app")]
        Command::View(args) => checked(args, view::view),
        Command::Simulate(args) => checked(args, simulate::simulate),
        Command::ExamplePlan(args) => checked(args, simulate::example_plan),
        Command::Import(args) => checked(*args, import::import),
        Command::Synth(args) => checked(args, recording::synth),
        Command::Info(args) => recording::info(args),
        Command::Export(args) => checked(args, recording::export),
        Command::Plan(args) => checked(args, recording::plan),
        Command::Fit(args) => checked(args, fit::fit_command),
        Command::Whatif(args) => whatif::whatif(args),
        Command::Strokes(args) => checked(args, strokes::strokes),
        Command::Audit(args) => checked(args, audit::audit),
        Command::Com(args) => checked(args, com::com),
        Command::Report(args) => checked(args, report::report),
        Command::Batch(args) => checked(args, batch::batch),
        Command::Optimize(args) => checked(args, optimize::optimize_command),
        Command::Video(args) => checked(args, video::video),
        #[cfg(feature = "render")]
        Command::Render(args) => checked(args, render::render),
        #[cfg(feature = "rerun")]
        Command::Rerun(args) => checked(args, rerun::rerun),
        #[cfg(feature = "rerun")]
        Command::Listen(args) => checked(args, rerun::listen),
        #[cfg(not(feature = "rerun"))]
        Command::Rerun(_) => Err(without_rerun("rerun")),
        #[cfg(not(feature = "rerun"))]
        Command::Listen(_) => Err(without_rerun("listen")),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {}", one_line(&f.error));
            ExitCode::from(f.code)
        }
    }
}

/// Runs a command that writes once [`paths::check`] finds no output on an input.
fn checked<A: paths::Files>(
    args: A,
    command: impl FnOnce(A) -> Result<(), Failure>,
) -> Result<(), Failure> {
    paths::check(&args)?;
    command(args)
}

/// An error and its causes on one line, each cause said once: a cause whose words the line
/// already holds (a wrapper that prints its source) is left out, and so is the OS error
/// number that I/O errors repeat.
fn one_line(error: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in error.chain() {
        let text = cause.to_string();
        // The OS error number, and the temporary file's path that `tempfile` appends.
        let text = match text.find(" (os error ") {
            Some(i) if text.ends_with(')') || text[i..].contains(") at path ") => {
                text[..i].to_owned()
            }
            _ => text,
        };
        let text = text.trim();
        if text.is_empty() || line.to_lowercase().contains(&text.to_lowercase()) {
            continue;
        }
        if !line.is_empty() {
            line += ": ";
        }
        line += text;
    }
    printable(&line)
}

/// Longest run of characters an error line quotes from its input before eliding the rest.
const QUOTE_LIMIT: usize = 120;

/// `text` safe for a terminal line: control characters escaped (`\u{1b}`), each word longer
/// than [`QUOTE_LIMIT`] characters (a multi-megabyte cell, say) cut to its start with the
/// count of what was left out.
fn printable(text: &str) -> String {
    let mut out = String::with_capacity(text.len().min(4 * QUOTE_LIMIT));
    for (k, word) in text.split(' ').enumerate() {
        if k > 0 {
            out.push(' ');
        }
        let chars = word.chars().count();
        for c in word.chars().take(QUOTE_LIMIT) {
            skater::files::push_printable(&mut out, c);
        }
        if chars > QUOTE_LIMIT {
            out += &format!("… ({} more characters)", chars - QUOTE_LIMIT);
        }
    }
    out
}
