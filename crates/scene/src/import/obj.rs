//! OBJ import (placeholder until the guarded importer lands).
use std::path::Path;

use super::{ImportError, ImportedScene};

/// Imports an OBJ file.
pub fn import_obj(path: &Path) -> Result<ImportedScene, ImportError> {
    Err(ImportError::UnsupportedFormat { path: path.to_path_buf() })
}
