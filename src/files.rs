//! Files in and out: inputs read within limits, outputs that never leave a partial file
//! behind and never replace an input.

use std::io::{self, BufWriter, Read, Write};
use std::path::{Path, PathBuf};

/// Writes `path` atomically: `write` fills a temporary file in the same directory, which is
/// renamed over `path` only when everything succeeded; on failure nothing is left on disk.
/// A replaced file keeps its permissions, and a symbolic link stays one (its target is
/// replaced).
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> io::Result<()> {
    stage(path, write)?.commit()
}

/// A file written in full beside its destination, not yet in its place: several outputs are
/// staged first and committed together, so that a failure in any leaves none of them.
#[must_use = "a staged file is deleted unless committed"]
pub struct Staged {
    tmp: tempfile::NamedTempFile,
    target: PathBuf,
}

/// Writes `write`'s output into a temporary file beside `path` (or beside the file that
/// `path` links to), synced to disk, with the permissions `path` has (0644 when new).
pub fn stage(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> io::Result<Staged> {
    let target = match std::fs::symlink_metadata(path) {
        Ok(meta) if meta.file_type().is_symlink() => std::fs::canonicalize(path)?,
        _ => path.to_owned(),
    };
    let existing = std::fs::metadata(&target).ok();
    if existing.as_ref().is_some_and(|m| !m.is_file()) {
        return Err(io::Error::other(
            "not a regular file; refusing to replace it",
        ));
    }
    let tmp = tempfile::Builder::new()
        .prefix(".skater-")
        .suffix(".tmp")
        .tempfile_in(folder_of(&target))?;
    let mut out = BufWriter::new(tmp);
    write(&mut out)?;
    let tmp = out.into_inner().map_err(io::IntoInnerError::into_error)?;
    // Temporary files are private (0600): the result gets the replaced file's permissions,
    // or the usual ones.
    match existing {
        Some(meta) => tmp.as_file().set_permissions(meta.permissions())?,
        #[cfg(unix)]
        None => {
            use std::os::unix::fs::PermissionsExt;
            tmp.as_file()
                .set_permissions(std::fs::Permissions::from_mode(0o644))?;
        }
        #[cfg(not(unix))]
        None => {}
    }
    tmp.as_file().sync_all()?;
    Ok(Staged { tmp, target })
}

impl Staged {
    /// Puts the file in its place.
    pub fn commit(self) -> io::Result<()> {
        self.tmp.persist(&self.target).map_err(|e| e.error)?;
        Ok(())
    }
}

/// The folder `path` lies in (`.` for a bare file name).
pub fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Whether `a` and `b` name one existing file (through links, `..` or hard links).
pub fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        #[cfg(unix)]
        (Ok(x), Ok(y)) => {
            use std::os::unix::fs::MetadataExt;
            x.dev() == y.dev() && x.ino() == y.ino()
        }
        #[cfg(not(unix))]
        (Ok(_), Ok(_)) => std::fs::canonicalize(a).ok() == std::fs::canonicalize(b).ok(),
        _ => false,
    }
}

/// Refuses an output that is one of the inputs (writing it would destroy what is read).
pub fn not_an_input(output: &Path, inputs: &[&Path]) -> Result<(), String> {
    match inputs.iter().find(|input| same_file(output, input)) {
        Some(input) => Err(format!(
            "{} is also an input ({}); write the output elsewhere",
            output.display(),
            input.display()
        )),
        None => Ok(()),
    }
}

/// Opens an input file for reading: a regular file (not a FIFO, which would block, or a
/// device, which may never end) of at most `limit` bytes (reading stops there, should it
/// grow); the problem in words otherwise.
pub fn open_input(path: &Path, limit: u64) -> Result<io::Take<std::fs::File>, String> {
    let meta = std::fs::metadata(path).map_err(|e| io_problem(&e))?;
    if !meta.is_file() {
        return Err("not a regular file".into());
    }
    if meta.len() > limit {
        return Err(format!(
            "{} bytes: larger than the limit of {limit}",
            meta.len()
        ));
    }
    let file = std::fs::File::open(path).map_err(|e| io_problem(&e))?;
    Ok(file.take(limit))
}

/// Reads a whole input file (see [`open_input`]).
pub fn read_input(path: &Path, limit: u64) -> Result<Vec<u8>, String> {
    let mut bytes = Vec::new();
    open_input(path, limit)?
        .read_to_end(&mut bytes)
        .map_err(|e| io_problem(&e))?;
    Ok(bytes)
}

/// An I/O error in words, once: `No such file or directory`, without the OS error number
/// that `Display` repeats.
pub fn io_problem(e: &io::Error) -> String {
    match e.kind() {
        io::ErrorKind::NotFound => "no such file or directory".into(),
        io::ErrorKind::PermissionDenied => "permission denied".into(),
        _ => {
            let text = e.to_string();
            match text.find(" (os error") {
                Some(i) => text[..i].to_owned(),
                None => text,
            }
        }
    }
}

/// Longest excerpt of input that messages quote [characters].
pub const EXCERPT: usize = 40;

/// The start of `text` for quoting in a message: at most [`EXCERPT`] characters, control
/// characters escaped, `…` where it was cut.
pub fn excerpt(text: &str) -> String {
    let mut out = String::new();
    for c in text.chars().take(EXCERPT) {
        push_printable(&mut out, c);
    }
    if text.chars().nth(EXCERPT).is_some() {
        out.push('…');
    }
    out
}

/// Appends `c` to `out`, a control character escaped (`\u{1b}`) so that a terminal shows
/// it instead of obeying it.
pub fn push_printable(out: &mut String, c: char) {
    if c.is_control() {
        out.extend(c.escape_default());
    } else {
        out.push(c);
    }
}

/// A folder of outputs (frames, say) filled in a hidden folder beside its destination and
/// moved there only when all are written: a failure half way leaves nothing behind.
pub struct StagedDir {
    tmp: tempfile::TempDir,
    target: PathBuf,
}

impl StagedDir {
    /// Stages the contents of folder `target` (which may exist: its files of the same names
    /// are replaced, others kept).
    pub fn new(target: &Path) -> io::Result<Self> {
        if target.exists() && !target.is_dir() {
            return Err(io::Error::other("exists and is not a folder"));
        }
        let tmp = tempfile::Builder::new()
            .prefix(".skater-")
            .suffix(".tmp")
            .tempdir_in(folder_of(target))?;
        Ok(Self {
            tmp,
            target: target.to_owned(),
        })
    }

    /// Where to write the file `name` for now.
    pub fn path(&self, name: &str) -> PathBuf {
        self.tmp.path().join(name)
    }

    /// Moves the files into the destination folder (the whole folder at once when it is
    /// new).
    pub fn commit(self) -> io::Result<()> {
        if !self.target.exists() {
            let tmp = self.tmp.keep();
            #[cfg(unix)]
            {
                use std::os::unix::fs::PermissionsExt;
                std::fs::set_permissions(&tmp, std::fs::Permissions::from_mode(0o755))?;
            }
            return std::fs::rename(&tmp, &self.target).inspect_err(|_| {
                let _ = std::fs::remove_dir_all(&tmp);
            });
        }
        for entry in std::fs::read_dir(self.tmp.path())? {
            let entry = entry?;
            std::fs::rename(entry.path(), self.target.join(entry.file_name()))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(unix)]
    #[test]
    fn a_replaced_file_keeps_its_permissions_and_a_link_stays_a_link() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let private = dir.path().join("private.csv");
        std::fs::write(&private, "old").unwrap();
        std::fs::set_permissions(&private, std::fs::Permissions::from_mode(0o600)).unwrap();
        write_atomic(&private, |w| w.write_all(b"new")).unwrap();
        assert_eq!(std::fs::read_to_string(&private).unwrap(), "new");
        let mode = std::fs::metadata(&private).unwrap().permissions().mode();
        assert_eq!(mode & 0o777, 0o600);

        let link = dir.path().join("link.csv");
        std::os::unix::fs::symlink(&private, &link).unwrap();
        write_atomic(&link, |w| w.write_all(b"through the link")).unwrap();
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(
            std::fs::read_to_string(&private).unwrap(),
            "through the link"
        );

        let fresh = dir.path().join("fresh.csv");
        write_atomic(&fresh, |w| w.write_all(b"x")).unwrap();
        let mode = std::fs::metadata(&fresh).unwrap().permissions().mode();
        assert_eq!(mode & 0o777, 0o644);
        assert!(same_file(&link, &private) && !same_file(&fresh, &private));
        assert!(not_an_input(&link, &[&private]).is_err());
    }

    #[test]
    fn a_failed_write_leaves_nothing_and_staged_outputs_wait_for_commit() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("a.txt");
        let failed = write_atomic(&out, |_| Err(io::Error::other("disk full")));
        assert!(failed.is_err() && !out.exists());
        let staged = stage(&out, |w| w.write_all(b"a")).unwrap();
        assert!(!out.exists());
        staged.commit().unwrap();
        assert_eq!(std::fs::read(&out).unwrap(), b"a");
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            1,
            "no temporary left"
        );
        let frames = StagedDir::new(&dir.path().join("frames")).unwrap();
        std::fs::write(frames.path("f0.png"), b"0").unwrap();
        drop(frames);
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            1,
            "an unfinished folder is removed"
        );
        assert_eq!(excerpt("\u{1b}[31m"), "\\u{1b}[31m");
        assert!(excerpt(&"9".repeat(1000)).ends_with('…'));
    }
}
