//! One rule for every command that writes: no output is one of the inputs (by path, link,
//! `..` or hard link), and no two outputs are one file. It is checked before anything is
//! read or written.

use super::Failure;
use anyhow::anyhow;
use std::path::{Component, Path, PathBuf};

/// The files a command reads and the ones it writes, as its arguments name them.
pub(crate) trait Files {
    /// The files read (a recording, a plan, a map).
    fn inputs(&self) -> Vec<&Path>;
    /// The files or folders written (a recording rewritten in place is not one of them).
    fn outputs(&self) -> Vec<&Path>;
}

/// Refuses, in one line, an output that is an input or another output.
pub(crate) fn check(args: &dyn Files) -> Result<(), Failure> {
    let inputs = args.inputs();
    let outputs = args.outputs();
    for (k, out) in outputs.iter().enumerate() {
        skater::files::not_an_input(out, &inputs).map_err(|e| Failure::input(anyhow!(e)))?;
        if let Some(other) = outputs[..k].iter().find(|o| one_file(o, out)) {
            return Err(Failure::input(anyhow!(
                "{} is named for two outputs ({} and {}); give each its own file",
                out.display(),
                other.display(),
                out.display()
            )));
        }
    }
    Ok(())
}

/// Whether two paths name one file: the same existing file, or the same path once made
/// absolute and rid of `.` and `..` (for files not yet written).
fn one_file(a: &Path, b: &Path) -> bool {
    skater::files::same_file(a, b) || absolute(a) == absolute(b)
}

fn absolute(path: &Path) -> PathBuf {
    let joined = match std::env::current_dir() {
        Ok(dir) if path.is_relative() => dir.join(path),
        _ => path.to_owned(),
    };
    let mut out = PathBuf::new();
    for part in joined.components() {
        match part {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out
}

/// The paths among `options` that are given.
pub(crate) fn given<'a>(options: &[&'a Option<PathBuf>]) -> Vec<&'a Path> {
    options.iter().filter_map(|p| p.as_deref()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Named {
        inputs: Vec<PathBuf>,
        outputs: Vec<PathBuf>,
    }

    impl Files for Named {
        fn inputs(&self) -> Vec<&Path> {
            self.inputs.iter().map(PathBuf::as_path).collect()
        }
        fn outputs(&self) -> Vec<&Path> {
            self.outputs.iter().map(PathBuf::as_path).collect()
        }
    }

    #[test]
    fn two_outputs_on_one_new_path_are_refused() {
        let named = Named {
            inputs: vec![],
            outputs: vec!["a/b.json".into(), "a/./c/../b.json".into()],
        };
        assert!(check(&named).is_err());
        let named = Named {
            inputs: vec![],
            outputs: vec!["a/b.json".into(), "a/c.json".into()],
        };
        assert!(check(&named).is_ok());
    }
}
