//! Importers: OBJ (through tobj, guarded), glTF 2.0 (.gltf, .glb), STL (binary and
//! ASCII) and PLY (ASCII and binary); STL and PLY with our own readers.
//!
//! Each produces an [`ImportedScene`], a plain description of nodes and meshes that the
//! scene graph is built from. Nothing here panics on bad input: every failure is an
//! [`ImportError`] that names the file and the line (OBJ, ASCII STL), the JSON pointer
//! (glTF), the byte offset (binary STL), or the header line or element entry (PLY).

use std::path::{Path, PathBuf};

use glam::{DQuat, DVec3, Vec3};

pub mod gltf;
pub mod obj;
pub mod ply;
mod sandbox;
pub mod stl;
mod triangulate;

/// A scene as read from a file, before it becomes a [`crate`] scene graph.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportedScene {
    /// Nodes in an order where every parent comes before its children.
    pub nodes: Vec<ImportedNode>,
    /// Meshes, referenced by index from [`ImportedNode::mesh`]; one mesh may be used by
    /// several nodes (instancing).
    pub meshes: Vec<ImportedMesh>,
    /// Problems that did not stop the import (dropped faces, missing material files).
    pub warnings: Vec<ImportWarning>,
}

/// One node of an [`ImportedScene`].
#[derive(Debug, Clone, PartialEq)]
pub struct ImportedNode {
    /// Node name, unique among its siblings is not guaranteed.
    pub name: String,
    /// Index of the parent in [`ImportedScene::nodes`]; it is always smaller than this
    /// node's own index. `None` for a root.
    pub parent: Option<usize>,
    /// Local translation (parent_from_local = T * R * S).
    pub translation: DVec3,
    /// Local rotation, a unit quaternion.
    pub rotation: DQuat,
    /// Local scale; may be non-uniform or negative.
    pub scale: DVec3,
    /// Index into [`ImportedScene::meshes`], if the node carries geometry.
    pub mesh: Option<usize>,
    /// Whether the node is shown.
    pub visible: bool,
}

/// Triangle geometry in the local space of the nodes that use it.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportedMesh {
    /// Mesh name (the OBJ group or glTF mesh name).
    pub name: String,
    /// Vertex positions, all finite.
    pub positions: Vec<Vec3>,
    /// Three indices per triangle, each `< positions.len()`, in file order after
    /// triangulation (triangle index = position in this list / 3).
    pub indices: Vec<u32>,
    /// Per-vertex normals (same length as `positions`), when the file has them or they
    /// were computed.
    pub normals: Option<Vec<Vec3>>,
    /// Linear RGBA base colour (diffuse colour of the material), components in [0, 1].
    pub color: [f32; 4],
}

/// A problem in the input that the importer worked around.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ImportWarning {
    /// The file the problem is in.
    pub path: PathBuf,
    /// 1-based line for text formats, when known.
    pub line: Option<usize>,
    /// What was wrong and what was done about it.
    pub message: String,
}

impl std::fmt::Display for ImportWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{}: {}", self.path.display(), line, self.message),
            None => write!(f, "{}: {}", self.path.display(), self.message),
        }
    }
}

/// Why a file could not be imported.
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    /// The file could not be read.
    #[error("{}: cannot read: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A text file (OBJ, MTL) has an error on a line.
    #[error("{}:{line}: {message}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A glTF file has an error at a JSON pointer (or a byte offset in a .glb).
    #[error("{}: {pointer}: {message}", path.display())]
    Gltf {
        /// The file.
        path: PathBuf,
        /// JSON pointer such as `/nodes/3/mesh`, or `byte 1024` for binary chunks.
        pointer: String,
        /// What is wrong.
        message: String,
    },
    /// A PLY file has an error in its header or in an element entry.
    #[error("{}: {location}: {message}", path.display())]
    Ply {
        /// The file.
        path: PathBuf,
        /// The header line, or the element entry with its line or byte offset.
        location: ply::PlyLocation,
        /// What is wrong.
        message: String,
    },
    /// A binary file (binary STL) has an error at a byte offset; the message names the
    /// triangle where there is one.
    #[error("{}: byte {offset}: {message}", path.display())]
    Binary {
        /// The file.
        path: PathBuf,
        /// Byte offset from the start of the file.
        offset: u64,
        /// What is wrong.
        message: String,
    },
    /// Neither the extension nor the content names a format riss reads.
    #[error("{}: unsupported file type (expected .obj, .gltf, .glb, .stl or .ply)", path.display())]
    UnsupportedFormat {
        /// The file.
        path: PathBuf,
    },
}

/// The importer a file needs, told by its extension (`.obj`, `.gltf`, `.glb`, `.stl`,
/// `.ply`, case-insensitive) or, for other files, by its content ([`Format::sniff`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Wavefront OBJ.
    Obj,
    /// glTF 2.0, JSON or binary.
    Gltf,
    /// STL, binary or ASCII.
    Stl,
    /// PLY (Stanford polygon file), ASCII or binary.
    Ply,
}

impl Format {
    /// The format the extension of `path` names, or [`ImportError::UnsupportedFormat`].
    /// For deciding before the file is read; a file that fails here may still be
    /// recognised by its content with [`Format::sniff`].
    pub fn of(path: &Path) -> Result<Self, ImportError> {
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match extension.as_deref() {
            Some("obj") => Ok(Format::Obj),
            Some("gltf") | Some("glb") => Ok(Format::Gltf),
            Some("stl") => Ok(Format::Stl),
            Some("ply") => Ok(Format::Ply),
            _ => Err(ImportError::UnsupportedFormat {
                path: path.to_path_buf(),
            }),
        }
    }

    /// The format of a file already read: its extension's ([`Format::of`]) when it names
    /// one, else what the content looks like: STL (the format most often passed around
    /// without an extension; both its encodings can be told reliably, see
    /// [`stl::looks_like_stl`]) and PLY (its magic first line `ply`); anything else is
    /// [`ImportError::UnsupportedFormat`].
    pub fn sniff(path: &Path, bytes: &[u8]) -> Result<Self, ImportError> {
        match Self::of(path) {
            Ok(format) => Ok(format),
            Err(_) if stl::looks_like_stl(bytes) => Ok(Format::Stl),
            // A PLY file starts with the magic line `ply` (a leading newline occurs).
            Err(_) if looks_like_ply(bytes) => Ok(Format::Ply),
            Err(error) => Err(error),
        }
    }
}

/// Whether `bytes` start as a PLY file does: the line `ply` (after blank lines).
fn looks_like_ply(bytes: &[u8]) -> bool {
    let start = bytes
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(bytes.len());
    let rest = &bytes[start..];
    rest.starts_with(b"ply") && matches!(rest.get(3), Some(b'\n' | b'\r'))
}

/// The folder a file's material libraries and external buffers are read from: its own.
pub(crate) fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    }
}

/// Imports a scene file, choosing the importer by extension (`.obj`, `.gltf`, `.glb`,
/// `.stl`, `.ply`, case-insensitive) or, for other files, by content ([`Format::sniff`]).
pub fn import_file(path: &Path) -> Result<ImportedScene, ImportError> {
    match Format::of(path) {
        Ok(Format::Obj) => obj::import_obj(path),
        Ok(Format::Gltf) => gltf::import_gltf(path),
        Ok(Format::Stl) => stl::import_stl(path),
        Ok(Format::Ply) => ply::import_ply(path),
        Err(_) => {
            let bytes = std::fs::read(path).map_err(|source| ImportError::Io {
                path: path.to_path_buf(),
                source,
            })?;
            let format = Format::sniff(path, &bytes)?;
            import_bytes(path, format, &bytes)
        }
    }
}

/// Imports the content of the file at `path`, already read into memory (a loader that
/// reports read progress): exactly what [`import_file`] gives for that file, material
/// libraries and external buffers read from its folder. `format` comes from
/// [`Format::of`] or, for a file without a known extension, [`Format::sniff`].
pub fn import_bytes(
    path: &Path,
    format: Format,
    bytes: &[u8],
) -> Result<ImportedScene, ImportError> {
    let folder = folder_of(path);
    match format {
        Format::Obj => obj::import_obj_bytes(path, bytes, Some(folder)),
        Format::Gltf => gltf::import_gltf_bytes(path, bytes, Some(folder)),
        Format::Stl => stl::import_stl_bytes(path, bytes),
        Format::Ply => ply::import_ply_bytes(path, bytes),
    }
}
