//! STL import, binary and ASCII, with our own reader (docs/decisions/0005-stl-and-ply-readers.md
//! says why not stl_io).
//!
//! - **Binary or ASCII** is decided by size, not by the first word: many binary files
//!   start their 80-byte header with `solid`. A file whose size is exactly
//!   `84 + 50 * n` for the triangle count `n` at byte 80 is binary. Any other file that
//!   starts with `solid` is read as ASCII; when that fails and the file holds a NUL byte
//!   (so it is binary after all), the error is the binary one (a truncated file or a count
//!   that does not match the size), otherwise the ASCII one with its line.
//! - **Nodes**: one root node per solid, each with its own mesh. ASCII solids are named by
//!   their `solid NAME` line; a binary file's one solid by its header text (cut at the
//!   first NUL, control characters made spaces, trimmed, a leading `solid ` keyword
//!   dropped so that a model gets the same name in both encodings, decoded as UTF-8
//!   lossily). An empty name becomes the file stem. A solid without facets gives a node
//!   without a mesh, so that the file's structure stays visible.
//! - **Vertices**: STL repeats every vertex in each facet. They are kept as they are,
//!   three per facet in file order (vertex `3k + i` is corner `i` of facet `k`), so that
//!   triangle index = facet index and a pick reports the facet a user sees in other
//!   tools. Nothing is welded.
//! - **Normals** are recomputed from the corners (right-hand rule, which the STL format
//!   defines to agree with the facet normal) and the stored facet normal is ignored: real
//!   files often carry zero, unnormalized or stale normals, and a normal that disagrees
//!   with the winding would shade and pick inconsistently. Since no vertex is shared, a
//!   vertex normal is its facet's normal (what [`crate::compute_vertex_normals`] gives);
//!   a zero-area facet gets [`super::obj::FALLBACK_NORMAL`].
//! - The binary attribute bytes (2 per facet, used by some programs for colour) are
//!   ignored; every mesh has [`super::obj::DEFAULT_COLOR`].
//!
//! Errors name the file and where: [`ImportError::Binary`] with the byte offset (and the
//! triangle in the message) for binary files, [`ImportError::Parse`] with the line for
//! ASCII. Refused: a truncated binary file, a triangle count that does not match the size,
//! NaN or infinite coordinates (or ones too large for f32), an ASCII facet with fewer or
//! more than three vertices, and text that is not STL. Nothing is allocated from a count
//! the file claims: a binary count is used only once the file size has confirmed it, and
//! ASCII solids grow with what is actually read.

use std::path::Path;

use glam::{DQuat, DVec3, Vec3};

use super::obj::{DEFAULT_COLOR, FALLBACK_NORMAL};
use super::{ImportError, ImportWarning, ImportedMesh, ImportedNode, ImportedScene};

mod ascii;
mod binary;

/// The most facets one STL file may have: a third of 2^28, so that its triangle-list
/// indices stay within the same 2^28 budget as OBJ ([`super::obj::MAX_ELEMENTS`]) and
/// glTF. A binary file of this many facets is 4.5 GB.
pub const MAX_TRIANGLES: usize = (1 << 28) / 3;

/// The size of a binary STL's header: 80 bytes of text and a little-endian u32 count.
pub const BINARY_HEADER_BYTES: usize = 84;

/// The size of one binary facet: normal and three corners (12 f32) and 2 attribute bytes.
pub const BINARY_TRIANGLE_BYTES: usize = 50;

/// How far into a file [`looks_like_stl`] searches for a `facet` or `endsolid` keyword.
const SNIFF_BYTES: usize = 4096;

/// Imports an STL file (binary or ASCII, detected as the module documentation says).
pub fn import_stl(path: &Path) -> Result<ImportedScene, ImportError> {
    let bytes = std::fs::read(path).map_err(|source| ImportError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    import_stl_bytes(path, &bytes)
}

/// Imports STL from memory. `path_for_messages` names the file in errors and warnings,
/// and its stem names solids that have no name of their own. See the module documentation
/// for what is checked.
pub fn import_stl_bytes(
    path_for_messages: &Path,
    bytes: &[u8],
) -> Result<ImportedScene, ImportError> {
    let path = path_for_messages;
    let solids = match binary::confirmed_count(bytes) {
        Some(count) => vec![binary::read(path, bytes, count)?],
        None if starts_with_solid(bytes) => match ascii::read(path, bytes) {
            Ok(solids) => solids,
            // A binary file whose header starts with `solid` and whose count is wrong:
            // the binary error says what is wrong with it, the ASCII one would not.
            Err(_) if bytes.contains(&0) => return Err(binary::size_error(path, bytes, true)),
            Err(error) => return Err(error),
        },
        None => return Err(binary::size_error(path, bytes, false)),
    };
    Ok(build_scene(path, solids))
}

/// Whether `bytes` look like an STL file, for files without a known extension: the size
/// of a binary STL for the count it claims, or text that starts with `solid` and has a
/// `facet` or `endsolid` keyword in its first 4 KiB (so that a note that happens to start
/// with the word is not taken for a model).
pub fn looks_like_stl(bytes: &[u8]) -> bool {
    if binary::confirmed_count(bytes).is_some() {
        return true;
    }
    if !starts_with_solid(bytes) {
        return false;
    }
    let head = &bytes[..bytes.len().min(SNIFF_BYTES)];
    head.split(u8::is_ascii_whitespace)
        .any(|word| word.eq_ignore_ascii_case(b"facet") || word.eq_ignore_ascii_case(b"endsolid"))
}

/// Whether the first word (after a UTF-8 byte order mark and white space) is `solid`, in
/// any case, followed by white space or the end of the file.
fn starts_with_solid(bytes: &[u8]) -> bool {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let start = bytes
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(bytes.len());
    let rest = &bytes[start..];
    rest.len() >= 5
        && rest[..5].eq_ignore_ascii_case(b"solid")
        && rest.get(5).is_none_or(u8::is_ascii_whitespace)
}

/// One solid as read: its name (possibly empty) and three corners per facet.
struct Solid {
    name: String,
    corners: Vec<Vec3>,
    warnings: Vec<ImportWarning>,
}

/// Makes a display name from raw name bytes: decoded lossily, control characters turned
/// into spaces, trimmed.
fn clean_name(raw: &[u8]) -> String {
    let text = String::from_utf8_lossy(raw);
    let spaced: String = text
        .chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect();
    spaced.trim().to_owned()
}

/// One root node per solid; solids with facets get a mesh with per-facet normals.
fn build_scene(path: &Path, solids: Vec<Solid>) -> ImportedScene {
    let stem = path
        .file_stem()
        .map(|stem| stem.to_string_lossy().into_owned())
        .unwrap_or_else(|| "stl".to_owned());
    let mut scene = ImportedScene {
        nodes: Vec::with_capacity(solids.len()),
        meshes: Vec::new(),
        warnings: Vec::new(),
    };
    for solid in solids {
        scene.warnings.extend(solid.warnings);
        let name = if solid.name.is_empty() {
            stem.clone()
        } else {
            solid.name
        };
        let mesh = if solid.corners.is_empty() {
            None
        } else {
            // Corner counts are bounded by MAX_TRIANGLES * 3 < 2^32.
            let indices: Vec<u32> = (0..solid.corners.len() as u32).collect();
            let normals = facet_normals(&solid.corners);
            scene.meshes.push(ImportedMesh {
                name: name.clone(),
                positions: solid.corners,
                indices,
                normals: Some(normals),
                color: DEFAULT_COLOR,
            });
            Some(scene.meshes.len() - 1)
        };
        scene.nodes.push(ImportedNode {
            name,
            parent: None,
            translation: DVec3::ZERO,
            rotation: DQuat::IDENTITY,
            scale: DVec3::ONE,
            mesh,
            visible: true,
        });
    }
    if scene.meshes.is_empty() {
        scene.warnings.push(ImportWarning {
            path: path.to_path_buf(),
            line: None,
            message: "the file has no facets; the scene is empty".to_owned(),
        });
    }
    scene
}

/// Each facet's unit normal (computed in f64 like [`crate::compute_vertex_normals`]),
/// given to its three corners.
fn facet_normals(corners: &[Vec3]) -> Vec<Vec3> {
    let mut normals = Vec::with_capacity(corners.len());
    for facet in corners.chunks_exact(3) {
        let [a, b, c] = [facet[0], facet[1], facet[2]].map(Vec3::as_dvec3);
        let normal = (b - a)
            .cross(c - a)
            .try_normalize()
            .map_or(FALLBACK_NORMAL, |n| n.as_vec3());
        normals.extend([normal; 3]);
    }
    normals
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solid_is_found_after_a_bom_and_white_space_in_any_case() {
        assert!(starts_with_solid(b"solid x"));
        assert!(starts_with_solid(b"\xEF\xBB\xBF  \r\nSOLID\n"));
        assert!(starts_with_solid(b"solid"));
        assert!(!starts_with_solid(b"solidity"));
        assert!(!starts_with_solid(b"soli"));
        assert!(!starts_with_solid(b"# solid"));
    }

    #[test]
    fn sniffing_wants_a_keyword_after_solid() {
        assert!(looks_like_stl(b"solid a\nendsolid a\n"));
        assert!(looks_like_stl(b"solid a\n facet normal 0 0 1\n"));
        assert!(!looks_like_stl(b"solid state drives are fast\n"));
        assert!(!looks_like_stl(b"v 0 0 0\n"));
        let mut binary = vec![0u8; 84 + 50];
        binary[80] = 1;
        assert!(looks_like_stl(&binary));
        binary.push(0);
        assert!(!looks_like_stl(&binary));
    }

    #[test]
    fn names_are_cleaned() {
        assert_eq!(clean_name(b"  part\tone \r"), "part one");
        assert_eq!(clean_name(b"B\xFCro"), "B\u{FFFD}ro");
    }

    #[test]
    fn facet_normals_follow_the_winding_and_match_the_shared_computation() {
        let corners = vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::Y,
            Vec3::ZERO,
            Vec3::Y,
            Vec3::X,
            Vec3::ONE,
            Vec3::ONE,
            Vec3::ONE,
        ];
        let normals = facet_normals(&corners);
        assert_eq!(&normals[..3], &[Vec3::Z; 3]);
        assert_eq!(&normals[3..6], &[Vec3::NEG_Z; 3]);
        assert_eq!(&normals[6..], &[FALLBACK_NORMAL; 3]);
        let indices: Vec<u32> = (0..9).collect();
        assert_eq!(normals, crate::compute_vertex_normals(&corners, &indices));
    }
}
