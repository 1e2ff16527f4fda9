//! STL export: every node's triangles, binary (the default) or ASCII, in world or local
//! coordinates, read back by [`crate::import::stl`].
//!
//! - **Binary** holds one solid: the triangles of every node with a mesh, nodes in
//!   depth-first order, each mesh's triangles in order. The 80-byte header is the node's
//!   name when one node has triangles (so that an STL opened and saved again keeps its
//!   name), else `riss STL export`. A name that starts with `solid` is written after a
//!   space, because readers that trust the first word would take the file for ASCII.
//! - **ASCII** writes one `solid` per node with triangles, named by its path, so that the
//!   nodes come back as separate solids.
//! - Facet normals are computed from the written corners (right-hand rule), zero for a
//!   zero-area facet; the attribute bytes are 0. Hidden nodes are exported too (STL has no
//!   visibility).
//! - In [`ObjSpace::World`] corners are transformed to world space in f64 and rounded to
//!   f32, and a mirrored node (negative determinant) has its corners written as (a, c, b)
//!   so that its facets still face outwards. In [`ObjSpace::Local`] meshes are written as
//!   stored.

use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

use glam::{DAffine3, DVec3, Vec3};

use super::{ObjSpace, PersistError, atomic_write};
use crate::Scene;

/// Which STL encoding [`export_stl`] writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum StlEncoding {
    /// Binary STL: compact and exact (f32 as stored); what other programs expect.
    #[default]
    Binary,
    /// ASCII STL: readable text, with the shortest decimals that read back to the same f32.
    Ascii,
}

/// The binary header when several nodes (or none) are written.
const DEFAULT_HEADER: &str = "riss STL export";

/// One node's part of the export: its name and path, corners in the chosen space and
/// whether its winding must be reversed.
struct Part<'a> {
    name: &'a str,
    path: String,
    mesh: &'a crate::Mesh,
    transform: Option<DAffine3>,
    mirrored: bool,
}

impl Part<'_> {
    /// The corners of triangle `k`, in the export's space and winding.
    fn facet(&self, k: usize) -> [Vec3; 3] {
        let [a, b, c] = self.mesh.triangles()[k];
        let positions = self.mesh.positions();
        let corner = |i: u32| {
            let p = positions[i as usize];
            match self.transform {
                Some(world) => world.transform_point3(p.as_dvec3()).as_vec3(),
                None => p,
            }
        };
        if self.mirrored {
            [corner(a), corner(c), corner(b)]
        } else {
            [corner(a), corner(b), corner(c)]
        }
    }
}

/// The unit normal of a written facet, zero when it has no area.
fn facet_normal([a, b, c]: [Vec3; 3]) -> Vec3 {
    let [a, b, c] = [a, b, c].map(Vec3::as_dvec3);
    (b - a)
        .cross(c - a)
        .try_normalize()
        .unwrap_or(DVec3::ZERO)
        .as_vec3()
}

/// Names on one line: control characters (line breaks) become spaces.
fn one_line(name: &str) -> String {
    name.chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect()
}

fn parts(scene: &Scene, space: ObjSpace) -> Vec<Part<'_>> {
    let mut parts = Vec::new();
    for (id, _) in scene.depth_first() {
        let Some(node) = scene.node(id) else { continue };
        let Some(mesh) = node.mesh().and_then(|m| scene.mesh(m)) else {
            continue;
        };
        if mesh.triangle_count() == 0 {
            continue;
        }
        let world = node.world_from_local();
        let (transform, mirrored) = match space {
            ObjSpace::World => (Some(world), world.matrix3.determinant() < 0.0),
            ObjSpace::Local => (None, false),
        };
        parts.push(Part {
            name: node.name(),
            path: scene.path(id).unwrap_or_default(),
            mesh,
            transform,
            mirrored,
        });
    }
    parts
}

/// Writes the scene's triangles to `path` as STL (see the module documentation),
/// crash-safely. Errors: [`PersistError::Unrepresentable`] when a binary file would
/// have more than 2^32 - 1 triangles; [`PersistError::Io`].
pub fn export_stl(
    scene: &Scene,
    path: &Path,
    space: ObjSpace,
    encoding: StlEncoding,
) -> Result<(), PersistError> {
    let parts = parts(scene, space);
    match encoding {
        StlEncoding::Binary => {
            let total: usize = parts.iter().map(|p| p.mesh.triangle_count()).sum();
            let count = u32::try_from(total).map_err(|_| PersistError::Unrepresentable {
                path: path.to_path_buf(),
                message: format!("{total} triangles; a binary STL holds at most {}", u32::MAX),
            })?;
            atomic_write(path, |w| write_binary(w, &parts, count))
        }
        StlEncoding::Ascii => atomic_write(path, |w| write_ascii(w, &parts)),
    }
}

/// The 80-byte header: see the module documentation.
fn binary_header(parts: &[Part<'_>]) -> [u8; 80] {
    let name = match parts {
        [only] if !only.name.trim().is_empty() => one_line(only.name),
        _ => DEFAULT_HEADER.to_owned(),
    };
    let name = match name.get(..5) {
        Some(word) if word.eq_ignore_ascii_case("solid") => format!(" {name}"),
        _ => name,
    };
    let mut header = [0u8; 80];
    // Cut at a character boundary so that the header stays valid UTF-8.
    let mut end = name.len().min(80);
    while !name.is_char_boundary(end) {
        end -= 1;
    }
    header[..end].copy_from_slice(&name.as_bytes()[..end]);
    header
}

fn write_binary(w: &mut dyn Write, parts: &[Part<'_>], count: u32) -> std::io::Result<()> {
    w.write_all(&binary_header(parts))?;
    w.write_all(&count.to_le_bytes())?;
    let mut facet_bytes = Vec::with_capacity(50);
    for part in parts {
        for k in 0..part.mesh.triangle_count() {
            let corners = part.facet(k);
            facet_bytes.clear();
            for v in std::iter::once(facet_normal(corners)).chain(corners) {
                for value in v.to_array() {
                    facet_bytes.extend_from_slice(&value.to_le_bytes());
                }
            }
            facet_bytes.extend_from_slice(&[0, 0]);
            w.write_all(&facet_bytes)?;
        }
    }
    Ok(())
}

fn write_ascii(w: &mut dyn Write, parts: &[Part<'_>]) -> std::io::Result<()> {
    if parts.is_empty() {
        return w.write_all(b"solid riss\nendsolid riss\n");
    }
    let mut text = String::new();
    for part in parts {
        let name = one_line(&part.path);
        text.clear();
        let _ = writeln!(text, "solid {name}");
        w.write_all(text.as_bytes())?;
        for k in 0..part.mesh.triangle_count() {
            let corners = part.facet(k);
            let n = facet_normal(corners);
            text.clear();
            // `{:e}` is the shortest form that reads back to the same f32, in the
            // mantissa-exponent notation STL readers expect.
            let _ = writeln!(
                text,
                "  facet normal {:e} {:e} {:e}\n    outer loop",
                n.x, n.y, n.z
            );
            for p in corners {
                let _ = writeln!(text, "      vertex {:e} {:e} {:e}", p.x, p.y, p.z);
            }
            text.push_str("    endloop\n  endfacet\n");
            w.write_all(text.as_bytes())?;
        }
        text.clear();
        let _ = writeln!(text, "endsolid {name}");
        w.write_all(text.as_bytes())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normals_of_written_facets() {
        assert_eq!(facet_normal([Vec3::ZERO, Vec3::X, Vec3::Y]), Vec3::Z);
        assert_eq!(facet_normal([Vec3::ONE; 3]), Vec3::ZERO);
    }

    #[test]
    fn float_notation_reads_back_exactly() {
        for value in [0.1f32, -1.0, 1e-30, 3.4e38, 123_456.79, 0.0] {
            let text = format!("{value:e}");
            assert_eq!(text.parse::<f32>().unwrap(), value, "{text}");
        }
    }
}
