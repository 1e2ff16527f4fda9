//! The recent-files list.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// The most entries [`RecentFiles`] keeps.
pub const MAX_RECENT_FILES: usize = 10;

/// Recently opened files, most recent first, without duplicates, at most
/// [`MAX_RECENT_FILES`]. Serialized as a plain list of paths.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct RecentFiles {
    entries: Vec<PathBuf>,
}

/// The form two paths are compared in: canonical where the file exists (so `./a.obj`
/// and a symlink to it are one entry), else absolute, else as given.
fn path_identity(path: &Path) -> PathBuf {
    std::fs::canonicalize(path)
        .or_else(|_| std::path::absolute(path))
        .unwrap_or_else(|_| path.to_path_buf())
}

impl RecentFiles {
    /// Puts `path` first (stored canonicalized when possible), removing an earlier entry
    /// for the same file and the oldest entries beyond the limit.
    pub fn add(&mut self, path: &Path) {
        let key = path_identity(path);
        self.entries
            .retain(|entry| *entry != key && path_identity(entry) != key);
        self.entries.insert(0, key);
        self.entries.truncate(MAX_RECENT_FILES);
    }

    /// Removes the entry for `path` (e.g. after it failed to open); whether one was there.
    pub fn remove(&mut self, path: &Path) -> bool {
        let key = path_identity(path);
        let before = self.entries.len();
        self.entries
            .retain(|entry| entry != path && *entry != key && path_identity(entry) != key);
        self.entries.len() != before
    }

    /// The entries, most recent first.
    pub fn entries(&self) -> &[PathBuf] {
        &self.entries
    }

    /// Drops the entries whose file no longer exists; returns how many went. Entries
    /// that cannot be checked (no permission) stay.
    pub fn prune_missing(&mut self) -> usize {
        let before = self.entries.len();
        self.entries
            .retain(|entry| !matches!(entry.try_exists(), Ok(false)));
        before - self.entries.len()
    }

    /// Removes exact duplicates and the entries beyond the limit, for a list read from a
    /// hand-edited file (no file system access).
    pub(crate) fn normalize(&mut self) {
        let mut seen = Vec::with_capacity(self.entries.len());
        self.entries.retain(|entry| {
            if seen.contains(entry) {
                false
            } else {
                seen.push(entry.clone());
                true
            }
        });
        self.entries.truncate(MAX_RECENT_FILES);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::files::test_support::{OBJ, write};

    #[test]
    fn recent_files_are_ordered_deduplicated_and_limited() {
        let dir = tempfile::tempdir().unwrap();
        let a = write(dir.path(), "a.obj", OBJ);
        let b = write(dir.path(), "b.obj", OBJ);
        let mut recent = RecentFiles::default();
        recent.add(&a);
        recent.add(&b);
        // The same file by another spelling is one entry, moved to the front.
        recent.add(&dir.path().join(".").join("a.obj"));
        let canonical = |p: &Path| std::fs::canonicalize(p).unwrap();
        assert_eq!(recent.entries(), &[canonical(&a), canonical(&b)]);

        for i in 0..12 {
            recent.add(&dir.path().join(format!("missing{i}.obj")));
        }
        assert_eq!(recent.entries().len(), MAX_RECENT_FILES);
        assert!(recent.entries()[0].ends_with("missing11.obj"));
        assert!(!recent.entries().contains(&canonical(&b)));

        assert!(recent.remove(&dir.path().join("missing11.obj")));
        assert!(!recent.remove(&dir.path().join("missing11.obj")));
        assert_eq!(recent.entries().len(), MAX_RECENT_FILES - 1);
    }

    #[test]
    fn prune_drops_files_that_are_gone() {
        let dir = tempfile::tempdir().unwrap();
        let a = write(dir.path(), "a.obj", OBJ);
        let b = write(dir.path(), "b.obj", OBJ);
        let mut recent = RecentFiles::default();
        recent.add(&a);
        recent.add(&b);
        std::fs::remove_file(&a).unwrap();
        assert_eq!(recent.prune_missing(), 1);
        assert_eq!(recent.entries(), &[std::fs::canonicalize(&b).unwrap()]);
    }
}
