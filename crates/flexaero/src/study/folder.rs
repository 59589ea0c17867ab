//! Results folders as a study reads them back: on disk ([`DiskFolder`], `flexaero report`)
//! or still in memory before the atomic write ([`MemoryFolder`]), so that `report.html` is
//! rendered from the same files either way; and `study.json`, the record of which study wrote
//! a folder.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{Outcome, ResultFile};
use crate::FlexaeroError;

/// File name of the record of the study that wrote a results folder.
pub const STUDY_JSON: &str = "study.json";

/// `study.json`: which study wrote a results folder, how it ended and its scalars.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyRecord {
    /// The study's kind (`[study] kind`).
    pub kind: String,
    /// Version of flexaero that wrote the folder.
    pub flexaero_version: String,
    /// The case's name.
    pub case: String,
    /// How the study ended.
    #[serde(flatten)]
    pub outcome: Outcome,
    /// The study's scalars by name (non-finite numbers as null).
    pub scalars: serde_json::Value,
}

impl StudyRecord {
    /// Reads `study.json` of a results folder.
    pub fn read(folder: &dyn ResultsFolder) -> Result<Self, FlexaeroError> {
        let text = folder.read_text(STUDY_JSON)?;
        serde_json::from_str(&text).map_err(|e| FlexaeroError::Parse {
            file: folder.location(STUDY_JSON),
            message: e.to_string(),
        })
    }
}

/// The files of a results folder, read by name.
pub trait ResultsFolder {
    /// Where file `name` is, for messages.
    fn location(&self, name: &str) -> String;
    /// The folder's own name (e.g. `sailplane`), which studies may read the case name from.
    fn folder_name(&self) -> String;
    /// The contents of file `name` (a path relative to the folder).
    fn read(&self, name: &str) -> Result<Vec<u8>, FlexaeroError>;
    /// Whether the folder holds file `name`.
    fn contains(&self, name: &str) -> bool;
    /// The path of file `name` when the folder is on disk.
    fn disk_path(&self, name: &str) -> Option<PathBuf> {
        let _ = name;
        None
    }
    /// The contents of text file `name`.
    fn read_text(&self, name: &str) -> Result<String, FlexaeroError> {
        String::from_utf8(self.read(name)?).map_err(|e| FlexaeroError::Parse {
            file: self.location(name),
            message: format!("not UTF-8 text: {e}"),
        })
    }
}

/// A results folder on disk.
#[derive(Debug, Clone, PartialEq)]
pub struct DiskFolder {
    dir: PathBuf,
}

impl DiskFolder {
    /// The folder `dir`.
    pub fn new(dir: &Path) -> Self {
        Self {
            dir: dir.to_path_buf(),
        }
    }

    /// Its path.
    pub fn path(&self) -> &Path {
        &self.dir
    }
}

impl ResultsFolder for DiskFolder {
    fn location(&self, name: &str) -> String {
        self.dir.join(name).display().to_string()
    }
    fn folder_name(&self) -> String {
        self.dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    }
    fn read(&self, name: &str) -> Result<Vec<u8>, FlexaeroError> {
        let path = self.dir.join(name);
        std::fs::read(&path).map_err(|source| FlexaeroError::io(&path, source))
    }
    fn contains(&self, name: &str) -> bool {
        self.dir.join(name).is_file()
    }
    fn disk_path(&self, name: &str) -> Option<PathBuf> {
        Some(self.dir.join(name))
    }
}

/// The files of a results folder before they are written, under the folder's future path.
#[derive(Debug, Clone, Copy)]
pub struct MemoryFolder<'a> {
    dir: &'a Path,
    files: &'a [ResultFile],
}

impl<'a> MemoryFolder<'a> {
    /// `files`, to be written as the folder `dir`.
    pub fn new(dir: &'a Path, files: &'a [ResultFile]) -> Self {
        Self { dir, files }
    }
}

impl ResultsFolder for MemoryFolder<'_> {
    fn location(&self, name: &str) -> String {
        self.dir.join(name).display().to_string()
    }
    fn folder_name(&self) -> String {
        self.dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    }
    fn read(&self, name: &str) -> Result<Vec<u8>, FlexaeroError> {
        self.files
            .iter()
            .find(|f| f.name == name)
            .map(|f| f.contents.clone())
            .ok_or_else(|| {
                FlexaeroError::io(&self.dir.join(name), std::io::ErrorKind::NotFound.into())
            })
    }
    fn contains(&self, name: &str) -> bool {
        self.files.iter().any(|f| f.name == name)
    }
}

/// Calls `read` with a path of file `name` of `folder`: the file itself when the folder is on
/// disk, else a temporary copy (removed afterwards), for readers that need a file (SQLite).
pub fn with_file_on_disk<T>(
    folder: &dyn ResultsFolder,
    name: &str,
    read: impl FnOnce(&Path) -> Result<T, FlexaeroError>,
) -> Result<T, FlexaeroError> {
    if let Some(path) = folder.disk_path(name) {
        return read(&path);
    }
    use std::sync::atomic::{AtomicUsize, Ordering};
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let tmp = crate::results::ScratchFile::new(std::env::temp_dir().join(format!(
        "flexaero-{}-{}-{}",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed),
        name.replace('/', "_")
    )));
    std::fs::write(tmp.path(), folder.read(name)?).map_err(|e| FlexaeroError::io(tmp.path(), e))?;
    read(tmp.path())
}
