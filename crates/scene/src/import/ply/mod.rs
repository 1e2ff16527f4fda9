//! PLY import (Stanford polygon files): ASCII, binary little endian and binary big
//! endian, read by riss's own reader (docs/decisions/0006-ply-reader.md says why).
//!
//! What is read:
//! - the header: `format`, `element` and `property` declarations (scalars and lists, of
//!   every PLY type under both its names, `uchar` and `uint8` ...), `comment` and
//!   `obj_info` lines, `\n` or `\r\n` line ends;
//! - the `vertex` element: `x`, `y`, `z` (any numeric type; required), the normal `nx`,
//!   `ny`, `nz`, and the colour `red`, `green`, `blue` (and `alpha`; or the `diffuse_`
//!   names of Stanford scans) as `uchar`, `ushort`, `float` or `double`;
//! - the `face` element: its `vertex_indices` (or `vertex_index`) list, polygons
//!   triangulated as OBJ's are (triangles as they are, quads by their valid diagonal,
//!   larger polygons by ear clipping);
//! - every other element and property is skipped by its declared type, lists by their
//!   length, in ASCII and binary alike.
//!
//! The scene is one node named after the file stem, carrying one mesh. riss meshes have
//! one colour, so vertex colours become the mesh colour: their mean, decoded from sRGB
//! (what 8-bit PLY colours are) to linear, with a warning saying so. Normals are the
//! file's when every vertex has a finite one (zero-length ones are computed), else all
//! are computed, area-weighted. A point cloud (no faces) loads as an empty scene with a
//! warning, as an OBJ file without faces does.
//!
//! Errors ([`ImportError::Ply`]) name the file and a [`PlyLocation`]: a header line, or an
//! element entry (`face 12`) with its line (ASCII) or byte offset (binary). Every count
//! the header declares is checked against the bytes after the header before anything is
//! allocated for it, and every list length against the rest of its line or file, so a
//! short file cannot make riss reserve memory or loop for data it does not contain.

use std::path::Path;

use glam::{DQuat, DVec3};

use super::{ImportError, ImportWarning, ImportedMesh, ImportedNode, ImportedScene};
use crate::import::triangulate::{EarClipper, Triangulated, triangulate_face};

mod body;
mod header;

use body::{Body, read_body};
use header::parse_header;

/// Colour of meshes whose file has no vertex colours (the OBJ default).
pub const DEFAULT_COLOR: [f32; 4] = super::obj::DEFAULT_COLOR;

/// The most vertices, and triangle-list indices after triangulation, one PLY file may
/// give (2^28, as for OBJ and glTF); a file over it is refused before it is read.
pub const MAX_ELEMENTS: usize = 1 << 28;

/// Where in a PLY file an error is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PlyLocation {
    /// A 1-based line of the header.
    HeaderLine(usize),
    /// One entry of an element, counted from 0 as PLY tools count faces and vertices.
    Element {
        /// The element's name (`vertex`, `face`, ...).
        element: String,
        /// Index of the entry within its element.
        index: u64,
        /// Where the entry starts.
        at: BodyOffset,
    },
}

/// Where an element entry starts in the body.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyOffset {
    /// 1-based line of the file (ASCII).
    Line(usize),
    /// Byte offset from the start of the file (binary).
    Byte(u64),
}

impl std::fmt::Display for PlyLocation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlyLocation::HeaderLine(line) => write!(f, "header line {line}"),
            PlyLocation::Element { element, index, at } => {
                write!(f, "{element} {index} (")?;
                match at {
                    BodyOffset::Line(line) => write!(f, "line {line})"),
                    BodyOffset::Byte(byte) => write!(f, "byte {byte})"),
                }
            }
        }
    }
}

/// An error before the file's path is attached.
#[derive(Debug)]
struct Fail {
    location: PlyLocation,
    message: String,
}

/// Imports a PLY file. See [`import_ply_bytes`].
pub fn import_ply(path: &Path) -> Result<ImportedScene, ImportError> {
    let bytes = std::fs::read(path).map_err(|source| ImportError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    import_ply_bytes(path, &bytes)
}

/// Imports PLY data from memory; `path_for_messages` names the file in errors and
/// warnings and gives the node and mesh their name (the file stem).
///
/// Errors ([`ImportError::Ply`]): a malformed header (no `ply` line, an unknown keyword,
/// type or format, a second element of one name, no `end_header`); a vertex element
/// without `x`, `y`, `z`; faces without a vertex element or without an integer index
/// list; a count the rest of the file cannot hold; a body that ends early, a malformed
/// ASCII value or an ASCII line with too few or too many values; a list longer than the
/// rest of its line or file; a face index that is negative or not below the vertex
/// count; a position that is NaN or infinite (or too large for `f32`); more than
/// [`MAX_ELEMENTS`] vertices or triangle indices.
///
/// Warnings (`line` is the header line where there is one): header lines that start with
/// no PLY keyword (read as comments); faces with fewer than 3 vertices (dropped); polygons that ear clipping
/// cannot reduce (fanned); normals that are not finite or of length 0 (computed); vertex
/// colours (averaged into the mesh colour) or colours of a type riss does not read; a
/// `tristrips` element (not read); data after the last element; no faces at all.
pub fn import_ply_bytes(
    path_for_messages: &Path,
    bytes: &[u8],
) -> Result<ImportedScene, ImportError> {
    let path = path_for_messages;
    let error = |fail: Fail| ImportError::Ply {
        path: path.to_path_buf(),
        location: fail.location,
        message: fail.message,
    };
    let header = parse_header(bytes).map_err(error)?;
    let body = read_body(&header, bytes).map_err(error)?;
    let mut scene = build_scene(path, body);
    let unknown = header
        .unknown_lines
        .into_iter()
        .map(|(line, text)| ImportWarning {
            path: path.to_path_buf(),
            line: Some(line),
            message: format!("header line `{text}` is not a PLY keyword; read as a comment"),
        });
    scene.warnings.splice(0..0, unknown);
    Ok(scene)
}

/// The scene of one PLY file: one node, with the mesh when there are triangles.
fn build_scene(path: &Path, body: Body) -> ImportedScene {
    let name = path
        .file_stem()
        .map(|stem| stem.to_string_lossy().into_owned())
        .unwrap_or_else(|| "ply".to_owned());
    let mut warnings = Vec::new();
    let mut warn = |message: String| {
        warnings.push(ImportWarning {
            path: path.to_path_buf(),
            line: None,
            message,
        });
    };
    if body.dropped_faces > 0 {
        warn(format!(
            "{} face(s) with fewer than 3 vertices dropped",
            body.dropped_faces
        ));
    }
    for element in &body.skipped_geometry {
        warn(format!(
            "element `{element}` is not read (riss reads `face` lists)"
        ));
    }
    if let Some(note) = &body.color_note {
        warn(note.clone());
    }
    if let Some(trailing) = &body.trailing {
        warn(format!("{trailing} ignored"));
    }
    let Body {
        positions,
        normals: file_normals,
        color_sum,
        corners,
        arities,
        all_triangles,
        ..
    } = body;
    let indices = if all_triangles {
        corners
    } else {
        let mut indices = Vec::with_capacity(corners.len());
        let mut clipper = EarClipper::default();
        let mut fans = 0usize;
        let mut start = 0usize;
        for &arity in &arities {
            let face = &corners[start..start + arity as usize];
            start += arity as usize;
            if triangulate_face(&positions, face, &mut indices, &mut clipper) == Triangulated::Fan {
                fans += 1;
            }
        }
        if fans > 0 {
            warn(format!(
                "{fans} degenerate polygon(s) could not be ear-clipped; fan-triangulated instead"
            ));
        }
        indices
    };
    let node = |mesh: Option<usize>| ImportedNode {
        name: name.clone(),
        parent: None,
        translation: DVec3::ZERO,
        rotation: DQuat::IDENTITY,
        scale: DVec3::ONE,
        mesh,
        visible: true,
    };
    if indices.is_empty() {
        warn(if positions.is_empty() {
            "the file has no vertices and no faces; the scene is empty".to_owned()
        } else {
            format!(
                "a point cloud ({} vertices, no faces): riss shows triangles only, so the \
                 scene is empty",
                positions.len()
            )
        });
        return ImportedScene {
            nodes: vec![node(None)],
            meshes: Vec::new(),
            warnings,
        };
    }
    let normals = mesh_normals(&positions, &indices, file_normals, &mut warn);
    let color = match color_sum {
        Some((sum, counted)) if counted > 0 => {
            warn(format!(
                "vertex colours averaged into one mesh colour ({counted} vertices; riss has \
                 one colour per mesh)"
            ));
            sum.map(|s| (s / counted as f64).clamp(0.0, 1.0) as f32)
        }
        _ => DEFAULT_COLOR,
    };
    let mesh = ImportedMesh {
        name: name.clone(),
        positions,
        indices,
        normals: Some(normals),
        color,
    };
    ImportedScene {
        nodes: vec![node(Some(0))],
        meshes: vec![mesh],
        warnings,
    }
}

/// The file's normals when every vertex has a finite one (normalised; zero-length ones
/// computed), else computed ones.
fn mesh_normals(
    positions: &[glam::Vec3],
    indices: &[u32],
    file_normals: Option<Vec<glam::Vec3>>,
    warn: &mut impl FnMut(String),
) -> Vec<glam::Vec3> {
    let Some(mut normals) = file_normals else {
        return crate::compute_vertex_normals(positions, indices);
    };
    if let Some(vertex) = normals.iter().position(|n| !n.is_finite()) {
        warn(format!(
            "the normal of vertex {vertex} is NaN or infinite; all normals are computed instead"
        ));
        return crate::compute_vertex_normals(positions, indices);
    }
    let mut zero = 0usize;
    for normal in &mut normals {
        match normal.as_dvec3().try_normalize() {
            Some(unit) => *normal = unit.as_vec3(),
            None => {
                zero += 1;
                *normal = glam::Vec3::ZERO;
            }
        }
    }
    if zero > 0 {
        warn(format!(
            "{zero} vertex normal(s) have length 0; computed normals used for them"
        ));
        let computed = crate::compute_vertex_normals(positions, indices);
        for (normal, computed) in normals.iter_mut().zip(computed) {
            if *normal == glam::Vec3::ZERO {
                *normal = computed;
            }
        }
    }
    normals
}
