//! glTF import (placeholder until the guarded importer lands).
use std::path::Path;

use super::{ImportError, ImportedScene};

/// Imports a glTF file.
pub fn import_gltf(path: &Path) -> Result<ImportedScene, ImportError> {
    Err(ImportError::UnsupportedFormat { path: path.to_path_buf() })
}
