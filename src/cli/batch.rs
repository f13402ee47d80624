//! `skater batch`: a season of straights as one table (CSV or Parquet), every recording read
//! in parallel.

use super::Failure;
use anyhow::{Context, anyhow};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use skater::batch::{BatchOptions, Row, columns, csv, parquet_bytes, rows_of};
use skater::files::write_atomic;
use skater::fit::Constant;
use std::path::{Path, PathBuf};

/// One row per straight of every recording: figures, fitted constants, residuals, audit.
#[derive(Args)]
pub struct BatchArgs {
    /// Recordings, and folders whose files are all taken (hidden ones and the output aside).
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// The table: `.csv` (units in the header) or `.parquet` (units in its metadata).
    #[arg(long)]
    out: PathBuf,
    /// Fit these constants on each straight alone (e.g. `k1,mu`); default: the fit saved in
    /// each recording, where there is one.
    #[arg(long, value_name = "CONSTANTS")]
    fit: Option<String>,
    #[command(flatten)]
    body: super::body::BodyArgs,
}

impl super::paths::Files for BatchArgs {
    fn inputs(&self) -> Vec<&Path> {
        self.inputs.iter().map(PathBuf::as_path).collect()
    }

    fn outputs(&self) -> Vec<&Path> {
        vec![self.out.as_path()]
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Format {
    Csv,
    Parquet,
}

pub fn batch(args: BatchArgs) -> Result<(), Failure> {
    let format = match args
        .out
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_lowercase)
    {
        Some(e) if e == "csv" => Format::Csv,
        Some(e) if e == "parquet" => Format::Parquet,
        _ => {
            return Err(Failure::input(anyhow!(
                "--out: a .csv or .parquet file, got `{}`",
                args.out.display()
            )));
        }
    };
    let fit = (args.fit.as_deref())
        .map(|list| {
            (list.split(','))
                .map(|name| {
                    Constant::named(name).ok_or_else(|| {
                        Failure::input(anyhow!("--fit: unknown constant `{name}` (alpha, k1, mu)"))
                    })
                })
                .collect::<Result<Vec<_>, _>>()
        })
        .transpose()?;
    let files = files(&args.inputs, &args.out)?;
    if files.is_empty() {
        return Err(Failure::input(anyhow!(
            "no files to read in the inputs given"
        )));
    }
    let options = BatchOptions {
        fit,
        body: args.body.body,
    };
    let progress = ProgressBar::new(files.len() as u64);
    progress.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} recordings, {eta} left")
            .expect("valid template"),
    );
    let rows: Vec<Row> = (files.par_iter())
        .map(|f| {
            let rows = rows_of(f, &options);
            progress.inc(1);
            rows
        })
        .collect::<Vec<_>>()
        .into_iter()
        .flatten()
        .collect();
    progress.finish_and_clear();
    let table = columns(&rows);
    let bytes = match format {
        Format::Csv => csv(&table).map_err(Failure::other)?.into_bytes(),
        Format::Parquet => parquet_bytes(&table).map_err(Failure::other)?,
    };
    write_atomic(&args.out, |w| w.write_all(&bytes))
        .with_context(|| format!("cannot write {}", args.out.display()))
        .map_err(Failure::other)?;
    let failed: Vec<&Row> = rows.iter().filter(|r| r.straight.is_none()).collect();
    let straights = rows.len() - failed.len();
    say!(
        "wrote {}: {straights} straights from {} recordings; {} could not be read",
        args.out.display(),
        files.len() - failed.len(),
        match failed.len() {
            1 => "1 file".to_owned(),
            n => format!("{n} files"),
        }
    );
    for r in &failed {
        say!("  {}: {}", r.file, r.error);
    }
    if failed.is_empty() {
        Ok(())
    } else {
        // Every file was tried and the table written; the exit says that some failed.
        Err(Failure::other(anyhow!(
            "{} of {} files could not be read (rows with their errors in {})",
            failed.len(),
            files.len(),
            args.out.display()
        )))
    }
}

/// The files named, and every regular file in the folders named (sorted, hidden files and
/// the output left out).
fn files(inputs: &[PathBuf], out: &Path) -> Result<Vec<PathBuf>, Failure> {
    let mut files = Vec::new();
    for input in inputs {
        if !input.is_dir() {
            files.push(input.clone());
            continue;
        }
        let entries = std::fs::read_dir(input)
            .with_context(|| format!("cannot read the folder {}", input.display()))
            .map_err(Failure::input)?;
        let mut found: Vec<PathBuf> = entries
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| p.is_file())
            .filter(|p| {
                !p.file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with('.'))
            })
            .filter(|p| !skater::files::same_file(p, out))
            .collect();
        found.sort();
        files.extend(found);
    }
    Ok(files)
}
