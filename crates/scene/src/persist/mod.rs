//! Saving scenes without ever losing data.
//!
//! - [`gltf`]: the scene as glTF 2.0 (`.glb`, or `.gltf` with the buffer embedded), read
//!   back exactly by [`crate::import::gltf`]: hierarchy, names, transforms bit for bit
//!   (f64 values in `extras`), triangles in order, colours, visibility.
//! - [`obj`]: OBJ + MTL export in world or local coordinates.
//! - [`ply`]: PLY export (the scene as one mesh), binary or ASCII, world or local.
//! - [`stl`]: STL export (binary or ASCII) in world or local coordinates.
//! - [`atomic_write`]: every write goes to a temporary file in the target's folder, is
//!   flushed and synced, then renamed over the target, so a crash at any moment leaves
//!   the old file or the new one, never a torn one.
//! - [`FileStamp`]: notices that a file changed on disk since it was opened, so that it
//!   is not overwritten silently.
//! - [`autosave`]: a background writer of recovery files.

use std::io::{BufWriter, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::SystemTime;

use crate::Scene;

pub mod autosave;
pub mod gltf;
pub mod obj;
pub mod ply;
pub mod stl;

/// Why a save did not happen. In every case the target file is unchanged.
#[derive(Debug, thiserror::Error)]
pub enum PersistError {
    /// Writing, syncing or renaming failed.
    #[error("{}: cannot write: {source}", path.display())]
    Io {
        /// The file being written.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The autosave thread could not be started (the editor goes on without autosave).
    #[error("{}: cannot start autosaving: {source}", path.display())]
    Autosave {
        /// The recovery file it would have written.
        path: PathBuf,
        /// Why the thread did not start.
        source: std::io::Error,
    },
    /// The file on disk is not the one that was opened: someone else changed it.
    #[error("{}: changed on disk since it was opened; not overwritten (save again to replace it, or save under another name)", path.display())]
    ChangedOnDisk {
        /// The file.
        path: PathBuf,
    },
    /// The extension names no format riss writes.
    #[error("{}: unsupported file type for saving (expected .glb, .gltf, .obj, .stl or .ply)", path.display())]
    UnsupportedFormat {
        /// The file.
        path: PathBuf,
    },
    /// The scene cannot be expressed in the format (e.g. a mesh too large for u32 offsets).
    #[error("{}: {message}", path.display())]
    Unrepresentable {
        /// The file.
        path: PathBuf,
        /// What does not fit.
        message: String,
    },
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> PersistError + '_ {
    move |source| PersistError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Distinguishes temporary files of concurrent writes within one process.
static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Writes a file crash-safely: `write` fills a temporary file next to `path`
/// (`.NAME.tmp-PID-N`), which is flushed and synced to disk and then renamed over `path`;
/// finally the folder is synced so the rename itself is durable. If anything fails, the
/// temporary file is removed and `path` keeps its old content.
pub fn atomic_write(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), PersistError> {
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path.file_name().ok_or_else(|| PersistError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidInput, "no file name"),
    })?;
    let temp = folder.join(format!(
        ".{}.tmp-{}-{}",
        name.to_string_lossy(),
        std::process::id(),
        TEMP_COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let result = (|| {
        let file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temp)?;
        let mut writer = BufWriter::with_capacity(1 << 20, file);
        write(&mut writer)?;
        let file = writer.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        drop(file);
        std::fs::rename(&temp, path)?;
        // Make the rename durable; not every platform can open a folder, and the data is
        // already safe, so a failure here is not an error.
        if let Ok(dir) = std::fs::File::open(&folder) {
            let _ = dir.sync_all();
        }
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    result.map_err(io_error(path))
}

/// What a file looked like when it was opened or last saved: length, modification time
/// and a hash of the content (mtime alone is too coarse on some file systems).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FileStamp {
    length: u64,
    modified: Option<SystemTime>,
    content_hash: u64,
}

impl FileStamp {
    /// The stamp of the file as it is now; `None` if it does not exist.
    pub fn of(path: &Path) -> Result<Option<Self>, PersistError> {
        let mut file = match std::fs::File::open(path) {
            Ok(f) => f,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(io_error(path)(e)),
        };
        let metadata = file.metadata().map_err(io_error(path))?;
        // FNV-1a over the content: fast, stable across runs, enough to see a change.
        let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
        let mut buffer = vec![0u8; 1 << 16];
        loop {
            let n = file.read(&mut buffer).map_err(io_error(path))?;
            if n == 0 {
                break;
            }
            for &byte in &buffer[..n] {
                hash = (hash ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3);
            }
        }
        Ok(Some(Self {
            length: metadata.len(),
            modified: metadata.modified().ok(),
            content_hash: hash,
        }))
    }
}

/// Which coordinates the OBJ, STL and PLY exports write.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObjSpace {
    /// Every node's vertices transformed to world space (what other programs show).
    World,
    /// Every node's vertices as stored, in its local frame.
    Local,
}

/// Saves `scene` to `path` in the format its extension names (`.glb`, `.gltf`, `.obj`
/// with an `.mtl` beside it, `.stl` and `.ply` binary; OBJ, STL and PLY in world coordinates),
/// crash-safely.
///
/// `expected` is the stamp of the file when it was opened (or last saved): if the file
/// now differs, nothing is written and the error is [`PersistError::ChangedOnDisk`]. Pass
/// `None` to replace whatever is there (a deliberate "save as"). Returns the new stamp.
pub fn save_scene(
    scene: &Scene,
    path: &Path,
    expected: Option<&FileStamp>,
) -> Result<Option<FileStamp>, PersistError> {
    if let Some(expected) = expected
        && FileStamp::of(path)?.as_ref() != Some(expected)
    {
        return Err(PersistError::ChangedOnDisk {
            path: path.to_path_buf(),
        });
    }
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match extension.as_deref() {
        Some("glb") => {
            let bytes = gltf::to_glb(scene).map_err(|message| PersistError::Unrepresentable {
                path: path.to_path_buf(),
                message,
            })?;
            atomic_write(path, |w| w.write_all(&bytes))?;
        }
        Some("gltf") => {
            let bytes =
                gltf::to_gltf_embedded(scene).map_err(|message| PersistError::Unrepresentable {
                    path: path.to_path_buf(),
                    message,
                })?;
            atomic_write(path, |w| w.write_all(&bytes))?;
        }
        Some("obj") => obj::export_obj(scene, path, ObjSpace::World)?,
        Some("ply") => ply::export_ply(scene, path, ObjSpace::World, Default::default())?,
        Some("stl") => stl::export_stl(scene, path, ObjSpace::World, stl::StlEncoding::Binary)?,
        _ => {
            return Err(PersistError::UnsupportedFormat {
                path: path.to_path_buf(),
            });
        }
    }
    FileStamp::of(path)
}
