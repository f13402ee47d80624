//! Subcommands of the `skater` binary.

/// `println!` that ignores a closed stdout (`skater info … | head`) instead of panicking.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

mod fit;
mod import;
mod recording;
#[cfg(feature = "render")]
mod render;
#[cfg(feature = "rerun")]
mod rerun;
mod simulate;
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
    #[cfg(feature = "render")]
    Render(render::RenderArgs),
    #[cfg(feature = "rerun")]
    Rerun(rerun::RerunArgs),
    #[cfg(feature = "rerun")]
    Listen(rerun::ListenArgs),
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
        Command::View(args) => view::view(args),
        Command::Simulate(args) => simulate::simulate(args),
        Command::ExamplePlan(args) => simulate::example_plan(args),
        Command::Import(args) => import::import(*args),
        Command::Synth(args) => recording::synth(args),
        Command::Info(args) => recording::info(args),
        Command::Export(args) => recording::export(args),
        Command::Plan(args) => recording::plan(args),
        Command::Fit(args) => fit::fit_command(args),
        Command::Whatif(args) => whatif::whatif(args),
        #[cfg(feature = "render")]
        Command::Render(args) => render::render(args),
        #[cfg(feature = "rerun")]
        Command::Rerun(args) => rerun::rerun(args),
        #[cfg(feature = "rerun")]
        Command::Listen(args) => rerun::listen(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {:#}", f.error);
            ExitCode::from(f.code)
        }
    }
}
