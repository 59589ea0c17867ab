//! Writing results: a results folder is written under a temporary name next to its target
//! and renamed into place when complete, so a failed run never leaves half-written results;
//! single files are written to a temporary name and renamed. [`vtk`] writes ParaView files.
//! What a folder contains is each study's business ([`crate::study::StudyOutput::files`]).

pub mod vtk;

use std::path::{Path, PathBuf};

use crate::FlexaeroError;

/// A file of a results folder: its path relative to the folder (`/` separates subfolders,
/// e.g. `optimum/summary.json`) and its contents.
#[derive(Debug, Clone, PartialEq)]
pub struct ResultFile {
    /// Path relative to the results folder.
    pub name: String,
    /// Contents.
    pub contents: Vec<u8>,
}

impl ResultFile {
    /// A text file.
    pub fn text(name: impl Into<String>, text: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            contents: text.into().into_bytes(),
        }
    }

    /// A binary file.
    pub fn bytes(name: impl Into<String>, contents: Vec<u8>) -> Self {
        Self {
            name: name.into(),
            contents,
        }
    }
}

/// The folder `dir` will be written in (`.` for a bare name).
fn parent_of(dir: &Path) -> &Path {
    match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// A hidden scratch path next to the results folder `dir`, unique in this process:
/// `.<dir name>.<tag>-<pid>-<n>`, for files a study keeps while it runs (e.g. a live
/// optimisation history).
pub fn scratch_path(dir: &Path, tag: &str) -> PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "results".into());
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    parent_of(dir).join(format!(".{name}.{tag}-{}-{n}", std::process::id()))
}

/// Writes `files` as the folder `dir`, replacing it whole: every file goes to a sibling
/// temporary folder (names may contain `/` for subfolders), which then replaces `dir`.
pub fn write_folder_atomically(dir: &Path, files: &[ResultFile]) -> Result<(), FlexaeroError> {
    let parent = parent_of(dir);
    std::fs::create_dir_all(parent).map_err(|e| FlexaeroError::io(parent, e))?;
    let tmp = scratch_path(dir, "partial");
    let old = scratch_path(dir, "old");
    let _ = std::fs::remove_dir_all(&tmp);
    let result = (|| {
        std::fs::create_dir_all(&tmp).map_err(|e| FlexaeroError::io(&tmp, e))?;
        for file in files {
            let path = tmp.join(&file.name);
            if let Some(sub) = path.parent() {
                std::fs::create_dir_all(sub).map_err(|e| FlexaeroError::io(sub, e))?;
            }
            std::fs::write(&path, &file.contents).map_err(|e| FlexaeroError::io(&path, e))?;
        }
        if dir.exists() {
            std::fs::rename(dir, &old).map_err(|e| FlexaeroError::io(dir, e))?;
        }
        std::fs::rename(&tmp, dir).map_err(|e| FlexaeroError::io(dir, e))?;
        let _ = std::fs::remove_dir_all(&old);
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_dir_all(&tmp);
        if !dir.exists() && old.exists() {
            let _ = std::fs::rename(&old, dir);
        }
    }
    result
}

/// Writes one file atomically: to a sibling temporary file, then renamed over `path`.
pub fn write_file_atomically(path: &Path, contents: &[u8]) -> Result<(), FlexaeroError> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "file".into());
    let tmp = path.with_file_name(format!(".{name}.partial-{}", std::process::id()));
    std::fs::write(&tmp, contents).map_err(|e| FlexaeroError::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        FlexaeroError::io(path, e)
    })
}

/// A file removed when dropped, with the journal files SQLite may leave beside it (a
/// study's live scratch file: removed on success, on an error and on a panic).
#[derive(Debug)]
pub struct ScratchFile {
    path: PathBuf,
}

impl ScratchFile {
    /// Claims `path` (removing whatever is there). The parent folder is created.
    pub fn new(path: PathBuf) -> Self {
        if let Some(parent) = path.parent() {
            let _ = std::fs::create_dir_all(parent);
        }
        let file = Self { path };
        file.remove();
        file
    }

    fn remove(&self) {
        for suffix in ["", "-journal", "-wal", "-shm"] {
            let mut p = self.path.as_os_str().to_owned();
            p.push(suffix);
            let _ = std::fs::remove_file(p);
        }
    }

    /// The path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The file's contents (empty when it was never written).
    pub fn read(&self) -> Result<Vec<u8>, FlexaeroError> {
        match std::fs::read(&self.path) {
            Ok(b) => Ok(b),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Vec::new()),
            Err(e) => Err(FlexaeroError::io(&self.path, e)),
        }
    }
}

impl Drop for ScratchFile {
    fn drop(&mut self) {
        self.remove();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Scratch paths are unique within the process, hidden and beside the results folder; a
    /// scratch file is removed with its journals when dropped, also during a panic.
    #[test]
    fn scratch_files_are_unique_and_removed_with_their_journals_on_drop_and_on_panic() {
        let parent = std::env::temp_dir().join(format!("flexaero-scratch-{}", std::process::id()));
        std::fs::create_dir_all(&parent).unwrap();
        let dir = parent.join("wing");
        let (a, b) = (
            ScratchFile::new(scratch_path(&dir, "history.sqlite")),
            ScratchFile::new(scratch_path(&dir, "history.sqlite")),
        );
        assert_ne!(a.path(), b.path());
        assert_eq!(a.path().parent(), Some(parent.as_path()));
        let name = a.path().file_name().unwrap().to_string_lossy().into_owned();
        assert!(name.starts_with(".wing.history.sqlite-"), "{name}");
        for f in [&a, &b] {
            std::fs::write(f.path(), b"db").unwrap();
            let mut journal = f.path().as_os_str().to_owned();
            journal.push("-journal");
            std::fs::write(journal, b"journal").unwrap();
        }
        assert_eq!(a.read().unwrap(), b"db");
        drop(a);
        let path_b = b.path().to_path_buf();
        let unwound = std::panic::catch_unwind(move || {
            let _held = b;
            panic!("a failed study");
        });
        assert!(unwound.is_err());
        assert!(!path_b.exists());
        assert_eq!(std::fs::read_dir(&parent).unwrap().count(), 0);
        std::fs::remove_dir(&parent).unwrap();
    }

    /// A folder with subfolders is written whole and replaces the old one; nothing of the
    /// temporary folders is left.
    #[test]
    fn folders_with_subfolders_are_written_atomically() {
        let parent = std::env::temp_dir().join(format!("flexaero-folder-{}", std::process::id()));
        let dir = parent.join("case");
        write_folder_atomically(&dir, &[ResultFile::text("old.txt", "old")]).unwrap();
        write_folder_atomically(
            &dir,
            &[
                ResultFile::text("a.txt", "a"),
                ResultFile::text("sub/b.txt", "b"),
            ],
        )
        .unwrap();
        assert!(!dir.join("old.txt").exists());
        assert_eq!(std::fs::read_to_string(dir.join("sub/b.txt")).unwrap(), "b");
        let entries: Vec<_> = std::fs::read_dir(&parent).unwrap().collect();
        assert_eq!(entries.len(), 1, "only the results folder remains");
        std::fs::remove_dir_all(&parent).unwrap();
    }
}
