//! Recently opened recordings, kept in `$XDG_CONFIG_HOME/skater/recent.json`
//! (`~/.config/skater/recent.json`).

use crate::files::write_atomic;
use std::path::{Path, PathBuf};

/// How many recent files are kept.
const KEEP: usize = 8;

/// The list and where it is stored (`None`: not stored, e.g. in tests).
#[derive(Clone, Debug, Default)]
pub struct RecentFiles {
    store: Option<PathBuf>,
    paths: Vec<PathBuf>,
}

impl RecentFiles {
    /// The list kept in the user's configuration directory.
    pub fn load_default() -> Self {
        let dir = std::env::var_os("XDG_CONFIG_HOME")
            .map(PathBuf::from)
            .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".config")));
        match dir {
            Some(dir) => Self::load(&dir.join("skater").join("recent.json")),
            None => Self::default(),
        }
    }

    /// The list stored at `store` (empty if it is missing or unreadable).
    pub fn load(store: &Path) -> Self {
        let paths = std::fs::read(store)
            .ok()
            .and_then(|bytes| serde_json::from_slice(&bytes).ok())
            .unwrap_or_default();
        Self {
            store: Some(store.to_owned()),
            paths,
        }
    }

    pub fn paths(&self) -> &[PathBuf] {
        &self.paths
    }

    /// Puts `path` first and stores the list; a list that cannot be stored stays in memory.
    pub fn push(&mut self, path: &Path) {
        let path = path.canonicalize().unwrap_or_else(|_| path.to_owned());
        self.paths.retain(|p| *p != path);
        self.paths.insert(0, path);
        self.paths.truncate(KEEP);
        if let Some(store) = &self.store {
            let json = serde_json::to_vec_pretty(&self.paths).expect("paths serialize");
            let _ = store
                .parent()
                .map(std::fs::create_dir_all)
                .transpose()
                .and_then(|_| write_atomic(store, |w| w.write_all(&json)));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_list_survives_a_restart_newest_first_without_duplicates() {
        let dir = tempfile::tempdir().unwrap();
        let store = dir.path().join("cfg").join("recent.json");
        let mut recent = RecentFiles::load(&store);
        for name in ["a.mcap", "b.mcap", "a.mcap"] {
            recent.push(&dir.path().join(name));
        }
        let again = RecentFiles::load(&store);
        let names: Vec<_> = again
            .paths()
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, ["a.mcap", "b.mcap"]);
    }
}
