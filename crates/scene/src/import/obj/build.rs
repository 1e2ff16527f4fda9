//! Step 4: tobj's models to meshes and the scene. Faces are triangulated in file order
//! ([`crate::import::triangulate`]); normals are the file's when every vertex has a
//! finite one and computed (area-weighted) otherwise.

use std::path::Path;

use glam::{DQuat, DVec3, Vec3};

use super::scan::Scan;
use super::{DEFAULT_COLOR, Materials, Models, Warnings};
use crate::import::triangulate::{EarClipper, Triangulated, triangulate_face};
use crate::import::{ImportedMesh, ImportedNode, ImportedScene};

/// The scene of one OBJ file: a root node named after the file stem, with one child
/// per tobj model that has triangles.
pub(super) fn build_scene(
    path: &Path,
    models: Models,
    materials: &Materials,
    found: &Scan<'_>,
    mut warnings: Warnings,
) -> ImportedScene {
    let root_name = path
        .file_stem()
        .map(|stem| stem.to_string_lossy().into_owned())
        .unwrap_or_else(|| "obj".to_owned());
    let mut nodes = vec![ImportedNode {
        name: root_name,
        parent: None,
        translation: DVec3::ZERO,
        rotation: DQuat::IDENTITY,
        scale: DVec3::ONE,
        mesh: None,
        visible: true,
    }];
    let mut meshes = Vec::new();
    let mut clipper = EarClipper::default();
    for model in models {
        let Some(mesh) = build_mesh(model, materials, found, &mut warnings, &mut clipper) else {
            continue;
        };
        nodes.push(ImportedNode {
            name: mesh.name.clone(),
            parent: Some(0),
            translation: DVec3::ZERO,
            rotation: DQuat::IDENTITY,
            scale: DVec3::ONE,
            mesh: Some(meshes.len()),
            visible: true,
        });
        meshes.push(mesh);
    }
    if meshes.is_empty() {
        warnings.warn(None, || {
            "the file has no faces; the scene is empty".to_owned()
        });
    }
    ImportedScene {
        nodes,
        meshes,
        warnings: warnings.finish(),
    }
}

/// Turns one tobj model into a mesh, or `None` when it has no triangles.
fn build_mesh(
    model: tobj::Model,
    materials: &Materials,
    found: &Scan<'_>,
    warnings: &mut Warnings,
    clipper: &mut EarClipper,
) -> Option<ImportedMesh> {
    let tobj::Model { mesh, name } = model;
    let positions: Vec<Vec3> = mesh
        .positions
        .chunks_exact(3)
        .map(|p| Vec3::new(p[0], p[1], p[2]))
        .collect();
    let vertex_count = positions.len();
    let mut indices = Vec::with_capacity(mesh.indices.len());
    let mut fallbacks = 0usize;
    if mesh.face_arities.is_empty() {
        // tobj leaves the arities empty when every face is a triangle.
        let whole = mesh.indices.len() - mesh.indices.len() % 3;
        indices.extend_from_slice(&mesh.indices[..whole]);
    } else {
        let mut start = 0;
        for &arity in &mesh.face_arities {
            let end = start + arity as usize;
            let Some(face) = mesh.indices.get(start..end) else {
                break;
            };
            start = end;
            if face.iter().any(|&i| i as usize >= vertex_count) {
                continue;
            }
            if triangulate_face(&positions, face, &mut indices, clipper) == Triangulated::Fan {
                fallbacks += 1;
            }
        }
    }
    // tobj only makes in-range indices; this keeps the documented guarantee regardless.
    if indices.iter().any(|&i| i as usize >= vertex_count) {
        let mut kept = Vec::with_capacity(indices.len());
        for tri in indices.chunks_exact(3) {
            if tri.iter().all(|&i| (i as usize) < vertex_count) {
                kept.extend_from_slice(tri);
            }
        }
        indices = kept;
    }
    if indices.is_empty() {
        return None;
    }
    if fallbacks > 0 {
        warnings.warn(None, || {
            format!(
                "{fallbacks} degenerate polygon(s) in `{name}` could not be ear-clipped; \
                 fan-triangulated instead"
            )
        });
    }
    let normals = match file_normals(&mesh.normals, vertex_count) {
        FileNormals::Usable(mut normals, zero) => {
            if zero > 0 {
                // A `vn 0 0 0` (the spider has one) gives no direction; those vertices
                // get computed normals, the others keep the file's.
                warnings.warn(None, || {
                    format!(
                        "{zero} vertex normal(s) of `{name}` have length 0; \
                         computed normals used for them"
                    )
                });
                let computed = crate::compute_vertex_normals(&positions, &indices);
                for (normal, computed) in normals.iter_mut().zip(computed) {
                    if *normal == Vec3::ZERO {
                        *normal = computed;
                    }
                }
            }
            normals
        }
        problem => {
            match problem {
                FileNormals::Partial => warnings.warn(None, || {
                    format!(
                        "some vertices of `{name}` have no normal in the file; \
                         all its normals are computed instead"
                    )
                }),
                FileNormals::NonFinite => warnings.warn(found.first_non_finite_normal, || {
                    format!(
                        "`{name}` uses a normal that is NaN or infinite; \
                         its normals are computed instead"
                    )
                }),
                FileNormals::Usable(..) | FileNormals::Absent => {}
            }
            crate::compute_vertex_normals(&positions, &indices)
        }
    };
    let color = mesh_color(mesh.material_id, materials, warnings);
    Some(ImportedMesh {
        name,
        positions,
        indices,
        normals: Some(normals),
        color,
    })
}

/// What the file's normals are good for.
enum FileNormals {
    /// Every vertex has a finite normal: normalised, with the number of zero-length ones
    /// (left as zero, to be replaced).
    Usable(Vec<Vec3>, usize),
    /// The mesh has no normals from the file.
    Absent,
    /// Only some vertices have one: tobj's single index then gives fewer normals than
    /// positions, so they cannot be matched to vertices.
    Partial,
    /// Some normal is NaN or infinite.
    NonFinite,
}

fn file_normals(flat: &[f32], vertex_count: usize) -> FileNormals {
    if flat.is_empty() {
        return FileNormals::Absent;
    }
    if flat.len() != vertex_count * 3 {
        return FileNormals::Partial;
    }
    let mut normals = Vec::with_capacity(vertex_count);
    let mut zero = 0;
    for n in flat.chunks_exact(3) {
        let n = DVec3::new(f64::from(n[0]), f64::from(n[1]), f64::from(n[2]));
        if !n.is_finite() {
            return FileNormals::NonFinite;
        }
        match n.try_normalize() {
            Some(unit) => normals.push(unit.as_vec3()),
            None => {
                zero += 1;
                normals.push(Vec3::ZERO);
            }
        }
    }
    FileNormals::Usable(normals, zero)
}

/// The material's diffuse colour `Kd`, clamped to [0, 1], or [`DEFAULT_COLOR`].
fn mesh_color(material: Option<usize>, materials: &Materials, warnings: &mut Warnings) -> [f32; 4] {
    let Some(material) = material.and_then(|id| materials.get(id)) else {
        return DEFAULT_COLOR;
    };
    let Some(kd) = material.diffuse else {
        return DEFAULT_COLOR;
    };
    if !kd.iter().all(|c| c.is_finite()) {
        warnings.warn(None, || {
            format!(
                "material `{}` has a non-finite Kd; default colour used",
                material.name
            )
        });
        return DEFAULT_COLOR;
    }
    [
        kd[0].clamp(0.0, 1.0),
        kd[1].clamp(0.0, 1.0),
        kd[2].clamp(0.0, 1.0),
        1.0,
    ]
}
