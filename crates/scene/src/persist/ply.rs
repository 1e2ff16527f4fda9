//! PLY export: the whole scene as one mesh (PLY has no hierarchy), in world or local
//! coordinates, binary little endian or ASCII.

use std::io::Write;
use std::path::Path;

use glam::{DAffine3, DMat3, DVec3, Vec3};

use super::{ObjSpace, PersistError, atomic_write};
use crate::{Mesh, Scene};

/// How a PLY file stores its body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PlyEncoding {
    /// Binary, little endian: compact, exact, and what most tools write.
    #[default]
    BinaryLittleEndian,
    /// Text, one vertex or face a line.
    Ascii,
}

/// One node's part of the merged mesh.
struct Part<'a> {
    mesh: &'a Mesh,
    /// None in local coordinates.
    world_from_local: Option<DAffine3>,
    /// Inverse transpose of the linear part (identity in local coordinates).
    normal_matrix: DMat3,
    /// A mirroring transform: triangles are written as (a, c, b) to keep facing outwards.
    mirrored: bool,
}

/// Writes every node that has triangles into one PLY file, crash-safely: positions,
/// normals and triangles (`vertex_indices` lists of 3), nodes in depth-first order.
///
/// In [`ObjSpace::World`] positions are transformed to world space and written as
/// `double` (world coordinates are f64 in riss, and far from the origin `float` would
/// round them), normals by the inverse transpose, and a mirrored node's triangles as
/// (a, c, b) so that they still face outwards. In [`ObjSpace::Local`] every node's mesh
/// is written as stored, positions as `float` (exactly what riss holds). A mesh without
/// normals gets computed ones. Hidden nodes are exported too (PLY has no visibility); a
/// mesh used by several nodes is written once for each.
///
/// Errors: [`PersistError::Unrepresentable`] when the merged mesh has more vertices than
/// a `uint` index can address; [`PersistError::Io`] when writing fails (the target is then
/// unchanged).
pub fn export_ply(
    scene: &Scene,
    path: &Path,
    space: ObjSpace,
    encoding: PlyEncoding,
) -> Result<(), PersistError> {
    let mut parts = Vec::new();
    for (id, _) in scene.depth_first() {
        let Some(node) = scene.node(id) else { continue };
        let Some(mesh) = node.mesh().and_then(|m| scene.mesh(m)) else {
            continue;
        };
        if mesh.triangle_count() == 0 {
            continue;
        }
        parts.push(match space {
            ObjSpace::World => {
                let world = node.world_from_local();
                Part {
                    mesh,
                    world_from_local: Some(world),
                    normal_matrix: node
                        .local_from_world()
                        .map_or(DMat3::IDENTITY, |m| m.matrix3.transpose()),
                    mirrored: world.matrix3.determinant() < 0.0,
                }
            }
            ObjSpace::Local => Part {
                mesh,
                world_from_local: None,
                normal_matrix: DMat3::IDENTITY,
                mirrored: false,
            },
        });
    }
    let vertices: usize = parts.iter().map(|p| p.mesh.positions().len()).sum();
    let triangles: usize = parts.iter().map(|p| p.mesh.triangle_count()).sum();
    if u32::try_from(vertices).is_err() {
        return Err(PersistError::Unrepresentable {
            path: path.to_path_buf(),
            message: format!("{vertices} vertices: more than PLY's uint indices can address"),
        });
    }
    let format = match encoding {
        PlyEncoding::BinaryLittleEndian => "binary_little_endian",
        PlyEncoding::Ascii => "ascii",
    };
    let (space_name, coordinate) = match space {
        ObjSpace::World => ("world", "double"),
        ObjSpace::Local => ("local", "float"),
    };
    let header = format!(
        "ply\nformat {format} 1.0\ncomment riss PLY export, {space_name} coordinates\n\
         element vertex {vertices}\nproperty {coordinate} x\nproperty {coordinate} y\n\
         property {coordinate} z\nproperty float nx\nproperty float ny\nproperty float nz\n\
         element face {triangles}\nproperty list uchar uint vertex_indices\nend_header\n"
    );
    atomic_write(path, |w| {
        w.write_all(header.as_bytes())?;
        for part in &parts {
            write_vertices(w, part, encoding)?;
        }
        let mut base = 0u32;
        for part in &parts {
            write_faces(w, part, base, encoding)?;
            // Fits: the total was checked above.
            base += part.mesh.positions().len() as u32;
        }
        Ok(())
    })
}

fn write_vertices(
    w: &mut dyn Write,
    part: &Part<'_>,
    encoding: PlyEncoding,
) -> std::io::Result<()> {
    let mesh = part.mesh;
    let computed;
    let normals = match mesh.normals() {
        Some(normals) => normals,
        None => {
            computed =
                crate::compute_vertex_normals(mesh.positions(), mesh.triangles().as_flattened());
            &computed[..]
        }
    };
    for (p, n) in mesh.positions().iter().zip(normals) {
        let n = match part.world_from_local {
            Some(_) => (part.normal_matrix * n.as_dvec3())
                .try_normalize()
                .unwrap_or(DVec3::Z)
                .as_vec3(),
            None => *n,
        };
        match (part.world_from_local, encoding) {
            (Some(world), PlyEncoding::BinaryLittleEndian) => {
                let p = world.transform_point3(p.as_dvec3());
                let mut record = [0u8; 36];
                for (k, c) in p.to_array().into_iter().enumerate() {
                    record[8 * k..8 * k + 8].copy_from_slice(&c.to_le_bytes());
                }
                put_normal(&mut record[24..], n);
                w.write_all(&record)?;
            }
            (None, PlyEncoding::BinaryLittleEndian) => {
                let mut record = [0u8; 24];
                for (k, c) in p.to_array().into_iter().enumerate() {
                    record[4 * k..4 * k + 4].copy_from_slice(&c.to_le_bytes());
                }
                put_normal(&mut record[12..], n);
                w.write_all(&record)?;
            }
            // Rust prints the shortest text that reads back to the same value.
            (Some(world), PlyEncoding::Ascii) => {
                let p = world.transform_point3(p.as_dvec3());
                writeln!(w, "{} {} {} {} {} {}", p.x, p.y, p.z, n.x, n.y, n.z)?;
            }
            (None, PlyEncoding::Ascii) => {
                writeln!(w, "{} {} {} {} {} {}", p.x, p.y, p.z, n.x, n.y, n.z)?;
            }
        }
    }
    Ok(())
}

fn put_normal(out: &mut [u8], n: Vec3) {
    for (k, c) in n.to_array().into_iter().enumerate() {
        out[4 * k..4 * k + 4].copy_from_slice(&c.to_le_bytes());
    }
}

fn write_faces(
    w: &mut dyn Write,
    part: &Part<'_>,
    base: u32,
    encoding: PlyEncoding,
) -> std::io::Result<()> {
    for &[a, b, c] in part.mesh.triangles() {
        let corners = if part.mirrored { [a, c, b] } else { [a, b, c] }.map(|i| base + i);
        match encoding {
            PlyEncoding::BinaryLittleEndian => {
                let mut record = [3u8; 13];
                for (k, i) in corners.into_iter().enumerate() {
                    record[1 + 4 * k..5 + 4 * k].copy_from_slice(&i.to_le_bytes());
                }
                w.write_all(&record)?;
            }
            PlyEncoding::Ascii => {
                let [a, b, c] = corners;
                writeln!(w, "3 {a} {b} {c}")?;
            }
        }
    }
    Ok(())
}
