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
    remove_stale_temporaries(folder_of(&target));
    let tmp = tempfile::Builder::new()
        .prefix(TEMPORARY_PREFIX)
        .suffix(TEMPORARY_SUFFIX)
        .tempfile_in(folder_of(&target))?;
    // Held while the file is written: a later run knows a temporary whose lock it can take
    // was left by a run that was killed.
    tmp.as_file().lock()?;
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

/// How this program's temporary files and folders are named: `.skater-XXXXXX.tmp`.
const TEMPORARY_PREFIX: &str = ".skater-";
const TEMPORARY_SUFFIX: &str = ".tmp";

/// Youngest a temporary file must be before it may be taken for a killed run's [s]: its
/// writer locks it just after creating it.
const STALE_AFTER: std::time::Duration = std::time::Duration::from_secs(10);

/// Removes the temporary files that killed runs left in `folder`: those whose lock no
/// writer holds. Best effort: what cannot be removed stays for the next time.
pub fn remove_stale_temporaries(folder: &Path) {
    let Ok(entries) = std::fs::read_dir(folder) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if !(name.starts_with(TEMPORARY_PREFIX) && name.ends_with(TEMPORARY_SUFFIX)) {
            continue;
        }
        let Ok(meta) = entry.metadata() else { continue };
        let old = (meta.modified().ok())
            .and_then(|m| m.elapsed().ok())
            .is_some_and(|age| age >= STALE_AFTER);
        if !(meta.is_file() && old) {
            continue;
        }
        if let Ok(file) = std::fs::File::open(entry.path())
            && file.try_lock().is_ok()
        {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// An exclusive advisory lock on a recording that is read, changed and written back
/// (`fit --save`): a second writer of the same file waits for the first and then reads
/// what the first wrote, so that neither change is lost.
pub struct RewriteLock {
    _file: std::fs::File,
}

impl RewriteLock {
    /// Locks `path`, waiting (and saying so on stderr) while another run holds it. The
    /// lock is on the file that `path` names once it is held: a file replaced while this
    /// run waited is locked afresh.
    pub fn acquire(path: &Path) -> io::Result<Self> {
        let mut said = false;
        loop {
            let file = std::fs::File::open(path)?;
            match file.try_lock() {
                Ok(()) => {}
                Err(std::fs::TryLockError::WouldBlock) => {
                    if !said {
                        eprintln!("waiting: another run is rewriting {}", path.display());
                        said = true;
                    }
                    file.lock()?;
                }
                Err(std::fs::TryLockError::Error(e)) => return Err(e),
            }
            if same_open_file(&file, path) {
                return Ok(Self { _file: file });
            }
        }
    }
}

/// Whether `path` still names the open `file` (not replaced since it was opened).
fn same_open_file(file: &std::fs::File, path: &Path) -> bool {
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(x), Ok(y)) => one_inode(&x, &y),
        _ => false,
    }
}

/// Whether two files' metadata are one file's (device and inode; elsewhere than Unix, where
/// there are none, taken as yes).
fn one_inode(x: &std::fs::Metadata, y: &std::fs::Metadata) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        x.dev() == y.dev() && x.ino() == y.ino()
    }
    #[cfg(not(unix))]
    {
        let _ = (x, y);
        true
    }
}

/// What a file was when it was read (length, modification time, inode): a program that
/// writes it back later can tell whether someone else changed it meanwhile.
#[derive(Clone, Debug, PartialEq)]
pub struct FileStamp {
    len: u64,
    modified: Option<std::time::SystemTime>,
    inode: u64,
}

impl FileStamp {
    /// The stamp of the file at `path` now, if it can be read.
    pub fn of(path: &Path) -> Option<Self> {
        let meta = std::fs::metadata(path).ok()?;
        #[cfg(unix)]
        let inode = std::os::unix::fs::MetadataExt::ino(&meta);
        #[cfg(not(unix))]
        let inode = 0;
        Some(Self {
            len: meta.len(),
            modified: meta.modified().ok(),
            inode,
        })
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
        (Ok(x), Ok(y)) => one_inode(&x, &y),
        #[cfg(not(unix))]
        (Ok(_), Ok(_)) => std::fs::canonicalize(a).ok() == std::fs::canonicalize(b).ok(),
        _ => false,
    }
}

/// An output that is one of the inputs (writing it would destroy what is read).
#[derive(Debug, thiserror::Error)]
#[error("{} is also an input ({}); write the output elsewhere", output.display(), input.display())]
pub struct OutputIsInput {
    pub output: PathBuf,
    pub input: PathBuf,
}

/// Refuses an output that is one of the inputs.
pub fn not_an_input(output: &Path, inputs: &[&Path]) -> Result<(), OutputIsInput> {
    match inputs.iter().find(|input| same_file(output, input)) {
        Some(input) => Err(OutputIsInput {
            output: output.to_owned(),
            input: input.to_path_buf(),
        }),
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
            .prefix(TEMPORARY_PREFIX)
            .suffix(TEMPORARY_SUFFIX)
            .tempdir_in(folder_of(target))?;
        Ok(Self {
            tmp,
            target: target.to_owned(),
        })
    }

    /// The folder the files are written into for now.
    pub fn folder(&self) -> &Path {
        self.tmp.path()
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
        // Into an existing folder: each file it holds under a new file's name is set aside
        // first, so that a failure half way puts the old files back and nothing is mixed.
        let names: Vec<std::ffi::OsString> = std::fs::read_dir(self.tmp.path())?
            .map(|e| e.map(|e| e.file_name()))
            .collect::<io::Result<_>>()?;
        let aside = tempfile::Builder::new()
            .prefix(TEMPORARY_PREFIX)
            .suffix(TEMPORARY_SUFFIX)
            .tempdir_in(&self.target)?;
        let mut done: Vec<(&std::ffi::OsString, bool)> = Vec::new();
        let result = names.iter().try_for_each(|name| {
            let old = self.target.join(name);
            let had_old = std::fs::symlink_metadata(&old).is_ok();
            if had_old {
                std::fs::rename(&old, aside.path().join(name))?;
            }
            done.push((name, had_old));
            std::fs::rename(self.tmp.path().join(name), &old)
        });
        if result.is_err() {
            for (name, had_old) in done.into_iter().rev() {
                let old = self.target.join(name);
                let _ = std::fs::rename(&old, self.tmp.path().join(name));
                if had_old {
                    let _ = std::fs::rename(aside.path().join(name), &old);
                }
            }
        }
        result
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

    #[test]
    fn a_second_rewriter_waits_and_then_locks_the_file_the_first_wrote() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("r.mcap");
        std::fs::write(&path, b"first").unwrap();
        let first = RewriteLock::acquire(&path).unwrap();
        let (tx, rx) = std::sync::mpsc::channel();
        let waiter = {
            let path = path.clone();
            std::thread::spawn(move || {
                let _lock = RewriteLock::acquire(&path).unwrap();
                tx.send(std::fs::read(&path).unwrap()).unwrap();
            })
        };
        std::thread::sleep(std::time::Duration::from_millis(200));
        assert!(
            rx.try_recv().is_err(),
            "the second waits while the first holds"
        );
        write_atomic(&path, |w| w.write_all(b"second")).unwrap();
        drop(first);
        assert_eq!(rx.recv().unwrap(), b"second");
        waiter.join().unwrap();
    }
}
