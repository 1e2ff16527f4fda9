//! OBJ + MTL export: one `o` group per node (named by its path), with the mesh colour as
//! the group's material.

use std::fmt::Write as _;
use std::path::Path;

use glam::{DMat3, DVec3};

use super::{ObjSpace, PersistError, atomic_write};
use crate::Scene;

/// Keeps names on one line and free of the spaces that split OBJ/MTL statements.
fn clean_name(name: &str) -> String {
    let cleaned: String = name
        .chars()
        .map(|c| if c.is_whitespace() { '_' } else { c })
        .collect();
    if cleaned.is_empty() {
        "unnamed".into()
    } else {
        cleaned
    }
}

/// Writes every node that has triangles as an `o` group of `path`, and the colours to an
/// `.mtl` file beside it (same stem), both crash-safely.
///
/// In [`ObjSpace::World`] positions are transformed to world space and normals by the
/// inverse transpose; a mirrored node (negative determinant) has its triangles written
/// as (a, c, b) so that they still face outwards. In [`ObjSpace::Local`] every node's
/// mesh is written as stored. Hidden nodes are exported too (OBJ has no visibility).
pub fn export_obj(scene: &Scene, path: &Path, space: ObjSpace) -> Result<(), PersistError> {
    let mtl_path = path.with_extension("mtl");
    let mtl_name = mtl_path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut obj = String::new();
    let mut mtl = String::from("# riss material library\n");
    let space_name = match space {
        ObjSpace::World => "world",
        ObjSpace::Local => "local",
    };
    let _ = writeln!(obj, "# riss OBJ export, {space_name} coordinates");
    let _ = writeln!(obj, "mtllib {}", clean_name(&mtl_name));
    let mut written_materials = std::collections::HashSet::new();
    let mut vertex_base = 1usize;
    let mut normal_base = 1usize;
    for (id, _) in scene.depth_first() {
        let node = scene.node(id).expect("live node");
        let Some(mesh_id) = node.mesh() else { continue };
        let Some(mesh) = scene.mesh(mesh_id) else {
            continue;
        };
        if mesh.triangle_count() == 0 {
            continue;
        }
        let material = format!("m{}_{}", mesh_id.index(), clean_name(mesh.name()));
        if written_materials.insert(material.clone()) {
            let [r, g, b, a] = mesh.color();
            let _ = writeln!(mtl, "newmtl {material}\nKd {r} {g} {b}\nd {a}\n");
        }
        let world = node.world_from_local();
        let (transform_point, normal_matrix, mirrored): (Box<dyn Fn(DVec3) -> DVec3>, DMat3, bool) =
            match space {
                ObjSpace::World => {
                    let normal_matrix = node
                        .local_from_world()
                        .map_or(DMat3::IDENTITY, |m| m.matrix3.transpose());
                    (
                        Box::new(move |p| world.transform_point3(p)),
                        normal_matrix,
                        world.matrix3.determinant() < 0.0,
                    )
                }
                ObjSpace::Local => (Box::new(|p| p), DMat3::IDENTITY, false),
            };
        let _ = writeln!(obj, "o {}", clean_name(&scene.path(id).unwrap_or_default()));
        let _ = writeln!(obj, "usemtl {material}");
        for p in mesh.positions() {
            match space {
                // f32 values print exactly; world values are f64.
                ObjSpace::Local => {
                    let _ = writeln!(obj, "v {} {} {}", p.x, p.y, p.z);
                }
                ObjSpace::World => {
                    let w = transform_point(p.as_dvec3());
                    let _ = writeln!(obj, "v {} {} {}", w.x, w.y, w.z);
                }
            }
        }
        let has_normals = mesh.normals().is_some();
        if let Some(normals) = mesh.normals() {
            for n in normals {
                let n = (normal_matrix * n.as_dvec3())
                    .try_normalize()
                    .unwrap_or(DVec3::Z);
                let _ = writeln!(obj, "vn {} {} {}", n.x as f32, n.y as f32, n.z as f32);
            }
        }
        for &[a, b, c] in mesh.triangles() {
            let corners = if mirrored { [a, c, b] } else { [a, b, c] };
            obj.push('f');
            for i in corners {
                let v = vertex_base + i as usize;
                if has_normals {
                    let _ = write!(obj, " {v}//{}", normal_base + i as usize);
                } else {
                    let _ = write!(obj, " {v}");
                }
            }
            obj.push('\n');
        }
        vertex_base += mesh.positions().len();
        if has_normals {
            normal_base += mesh.positions().len();
        }
    }
    atomic_write(&mtl_path, |w| w.write_all(mtl.as_bytes()))?;
    atomic_write(path, |w| w.write_all(obj.as_bytes()))
}
