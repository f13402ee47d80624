//! `--body com|marker`: which point the model takes as its B, for every command that runs
//! the model on a recording.

use super::Failure;
use anyhow::anyhow;
use clap::Args;
use skater::centre_of_mass::{BodyChoice, BodyUsed, into_body};
use skater::recording::Recording;

#[derive(Args, Clone, Debug)]
pub struct BodyArgs {
    /// The model's body point B: `com` (the centre-of-mass estimate: the one `skater com
    /// --save` stored, else made now from the force skates, lean and skate tracks) or
    /// `marker` (the body stream as measured). Default: `com` where the recording says its
    /// body stream is another point and holds an estimate, else `marker`.
    #[arg(long, value_name = "com|marker", value_parser = body_choice)]
    pub body: Option<BodyChoice>,
}

fn body_choice(text: &str) -> Result<BodyChoice, String> {
    BodyChoice::parse(text).ok_or_else(|| format!("expected com or marker, got `{text}`"))
}

impl BodyArgs {
    /// `rec` with its body stream as asked, and what was used (said on stdout).
    pub fn apply(&self, rec: Recording) -> Result<(Recording, BodyUsed), Failure> {
        let (rec, used) =
            into_body(rec, self.body).map_err(|e| Failure::input(anyhow!("--body com: {e}")))?;
        say!("{}", used.words());
        Ok((rec, used))
    }
}
