//! Deterministic test geometry and rays shared by the pick benchmark and the
//! load-to-first-pick example (included there with `#[path]`).

#![allow(dead_code)]

use std::f64::consts::{PI, TAU};
use std::path::Path;

use glam::{DQuat, DVec3, Vec3};
use riss_scene::import::{ImportedMesh, ImportedNode, ImportedScene};
use riss_scene::{Mesh, Scene, Transform};

/// SplitMix64: a tiny, fixed-seed generator, so that every run sees the same data.
pub struct Rng(u64);

impl Rng {
    /// A generator with this seed.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// A uniformly distributed unit vector.
    pub fn direction(&mut self) -> DVec3 {
        let z = self.range(-1.0, 1.0);
        let phi = self.range(0.0, TAU);
        let r = (1.0 - z * z).max(0.0).sqrt();
        DVec3::new(r * phi.cos(), r * phi.sin(), z)
    }

    /// A uniformly distributed rotation.
    pub fn rotation(&mut self) -> DQuat {
        DQuat::from_axis_angle(self.direction(), self.range(0.0, TAU))
    }
}

/// Positions and three indices per triangle.
pub struct TriMesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Three vertex indices per triangle.
    pub indices: Vec<u32>,
}

impl TriMesh {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// The three corners of every triangle.
    pub fn triangles(&self) -> impl Iterator<Item = [Vec3; 3]> + '_ {
        self.indices.chunks_exact(3).map(|t| {
            [
                self.positions[t[0] as usize],
                self.positions[t[1] as usize],
                self.positions[t[2] as usize],
            ]
        })
    }

    /// Bounding box (min, max) of the vertices.
    pub fn bounds(&self) -> (DVec3, DVec3) {
        let mut min = DVec3::splat(f64::INFINITY);
        let mut max = DVec3::splat(f64::NEG_INFINITY);
        for p in &self.positions {
            min = min.min(p.as_dvec3());
            max = max.max(p.as_dvec3());
        }
        (min, max)
    }

    /// Appends another mesh.
    pub fn append(&mut self, other: &TriMesh) {
        let base = self.positions.len() as u32;
        self.positions.extend_from_slice(&other.positions);
        self.indices.extend(other.indices.iter().map(|i| i + base));
    }
}

/// A closed UV sphere with a pole vertex at each end: `2 * segments * (rings - 1)`
/// triangles, counter-clockwise seen from outside. `radius(theta, phi)` gives the radius
/// at polar angle theta (0 at +Y) and azimuth phi.
pub fn uv_sphere(segments: usize, rings: usize, radius: impl Fn(f64, f64) -> f64) -> TriMesh {
    assert!(segments >= 3 && rings >= 2);
    let point = |theta: f64, phi: f64| {
        let r = radius(theta, phi);
        Vec3::new(
            (r * theta.sin() * phi.cos()) as f32,
            (r * theta.cos()) as f32,
            (-r * theta.sin() * phi.sin()) as f32,
        )
    };
    let mut positions = Vec::with_capacity(2 + segments * (rings - 1));
    positions.push(point(0.0, 0.0));
    for ring in 1..rings {
        let theta = PI * ring as f64 / rings as f64;
        for s in 0..segments {
            positions.push(point(theta, TAU * s as f64 / segments as f64));
        }
    }
    positions.push(point(PI, 0.0));
    let bottom = positions.len() as u32 - 1;
    let at = |ring: usize, s: usize| (1 + (ring - 1) * segments + s % segments) as u32;
    let mut indices = Vec::with_capacity(6 * segments * (rings - 1));
    for s in 0..segments {
        indices.extend([0, at(1, s), at(1, s + 1)]);
    }
    for ring in 1..rings - 1 {
        for s in 0..segments {
            let (a, b, c, d) = (
                at(ring, s),
                at(ring + 1, s),
                at(ring + 1, s + 1),
                at(ring, s + 1),
            );
            indices.extend([a, b, c, a, c, d]);
        }
    }
    for s in 0..segments {
        indices.extend([bottom, at(rings - 1, s + 1), at(rings - 1, s)]);
    }
    TriMesh { positions, indices }
}

/// The smooth bumpy sphere: radius 1 with low-frequency radial bumps (about +-6 %).
/// `segments * (rings - 1) * 2` triangles: (1000, 651) gives 1.3M, (1000, 501) gives 1M.
pub fn bumpy_sphere(segments: usize, rings: usize) -> TriMesh {
    uv_sphere(segments, rings, |theta, phi| {
        1.0 + 0.04 * (5.0 * theta).sin() * (7.0 * phi).sin()
            + 0.02 * (11.0 * theta + 3.0 * phi).cos()
    })
}

/// A closed cylinder around +Z from z = 0 to `length`: `4 * segments - 4` triangles (the
/// caps are fans over the rim, no centre vertex).
pub fn cylinder(segments: usize, radius: f64, length: f64) -> TriMesh {
    let mut positions = Vec::with_capacity(2 * segments);
    for z in [0.0, length] {
        for s in 0..segments {
            let phi = TAU * s as f64 / segments as f64;
            positions.push(Vec3::new(
                (radius * phi.cos()) as f32,
                (radius * phi.sin()) as f32,
                z as f32,
            ));
        }
    }
    let n = segments as u32;
    let mut indices = Vec::with_capacity(3 * (4 * segments - 4));
    for s in 0..n {
        let next = (s + 1) % n;
        indices.extend([s, next, n + next, s, n + next, n + s]);
    }
    for s in 1..n - 1 {
        indices.extend([0, s + 1, s]); // bottom cap, facing -Z
        indices.extend([n, n + s, n + s + 1]); // top cap, facing +Z
    }
    TriMesh { positions, indices }
}

/// The CAD case: `count` long thin cylinders (500 triangles each with 126 segments),
/// placed at random in a 40-unit cube and merged into one mesh. Most lie along the axes
/// like a truss or piping; every `diagonal_every`-th one (none for 0) points in a random
/// direction, which makes its long sliver triangles' boxes large.
pub fn thin_cylinders(count: usize, segments: usize, seed: u64, diagonal_every: usize) -> TriMesh {
    let mut rng = Rng::new(seed);
    let mut merged = TriMesh {
        positions: Vec::new(),
        indices: Vec::new(),
    };
    for i in 0..count {
        let radius = rng.range(0.02, 0.06);
        let length = rng.range(6.0, 14.0);
        let diagonal = diagonal_every > 0 && i % diagonal_every == diagonal_every - 1;
        let axis = if diagonal {
            rng.direction()
        } else {
            [DVec3::X, DVec3::Y, DVec3::Z][(rng.next_u64() % 3) as usize]
        };
        let rotation = DQuat::from_rotation_arc(DVec3::Z, axis);
        let start = DVec3::new(
            rng.range(-20.0, 20.0),
            rng.range(-20.0, 20.0),
            rng.range(-20.0, 20.0),
        );
        let mut c = cylinder(segments, radius, length);
        for p in &mut c.positions {
            *p = (start + rotation * p.as_dvec3()).as_vec3();
        }
        merged.append(&c);
    }
    merged
}

/// A small closed blob of exactly 100 triangles (10 segments x 6 rings), with bumps
/// chosen by `seed`.
pub fn blob(seed: u64) -> TriMesh {
    let mut rng = Rng::new(seed);
    let (a, b, k) = (
        rng.range(0.0, 0.2),
        rng.range(0.0, TAU),
        2.0 + (rng.next_u64() % 3) as f64,
    );
    uv_sphere(10, 6, move |theta, phi| {
        1.0 + a * (k * phi + b).sin() * theta.sin()
    })
}

/// The hierarchy case: root -> 100 groups (rotated, uniformly scaled, on a 10 x 10 grid)
/// -> 100 mesh nodes each (rotated, non-uniformly scaled), 10k mesh nodes of 100
/// triangles. With `shared`, the nodes instance 16 distinct blobs; without, every node
/// has its own mesh (same shapes, stored 10k times). Built through
/// [`Scene::from_imported`], which computes the world data and the top level once.
pub fn hierarchy_scene(shared: bool, seed: u64) -> Scene {
    const DISTINCT: u64 = 16;
    let mut rng = Rng::new(seed);
    let mut imported = ImportedScene {
        nodes: Vec::new(),
        meshes: Vec::new(),
        warnings: Vec::new(),
    };
    let add_mesh = |imported: &mut ImportedScene, name: String, kind: u64| {
        let m = blob(kind);
        imported.meshes.push(ImportedMesh {
            name,
            positions: m.positions,
            indices: m.indices,
            normals: None,
            color: [0.8, 0.8, 0.8, 1.0],
        });
        imported.meshes.len() - 1
    };
    if shared {
        for kind in 0..DISTINCT {
            add_mesh(&mut imported, format!("blob{kind}"), kind);
        }
    }
    let node =
        |name: String, parent: Option<usize>, t: Transform, mesh: Option<usize>| ImportedNode {
            name,
            parent,
            translation: t.translation,
            rotation: t.rotation,
            scale: t.scale,
            mesh,
            visible: true,
        };
    imported
        .nodes
        .push(node("root".into(), None, Transform::IDENTITY, None));
    let mut counter = 0u64;
    for gx in 0..10 {
        for gz in 0..10 {
            let group = Transform {
                translation: DVec3::new(gx as f64 * 12.0, rng.range(-2.0, 2.0), gz as f64 * 12.0),
                rotation: rng.rotation(),
                scale: DVec3::splat(rng.range(0.8, 1.2)),
            };
            imported
                .nodes
                .push(node(format!("g{gx}_{gz}"), Some(0), group, None));
            let g = imported.nodes.len() - 1;
            for i in 0..100 {
                let kind = counter % DISTINCT;
                counter += 1;
                let mesh = if shared {
                    kind as usize
                } else {
                    add_mesh(&mut imported, format!("blob{counter}"), kind)
                };
                let local = Transform {
                    translation: DVec3::new(
                        rng.range(-5.0, 5.0),
                        rng.range(-5.0, 5.0),
                        rng.range(-5.0, 5.0),
                    ),
                    rotation: rng.rotation(),
                    scale: DVec3::new(
                        rng.range(0.3, 1.0),
                        rng.range(0.3, 1.0),
                        rng.range(0.3, 1.0),
                    ),
                };
                imported
                    .nodes
                    .push(node(format!("n{i}"), Some(g), local, Some(mesh)));
            }
        }
    }
    Scene::from_imported(imported).expect("valid hierarchy")
}

/// Every mesh node's triangles moved to world space and merged into one mesh.
pub fn flatten(scene: &Scene) -> TriMesh {
    let mut merged = TriMesh {
        positions: Vec::new(),
        indices: Vec::new(),
    };
    for (_, node) in scene.nodes() {
        let Some(mesh) = node.mesh().and_then(|m| scene.mesh(m)) else {
            continue;
        };
        let world_from_local = node.world_from_local();
        let base = merged.positions.len() as u32;
        merged.positions.extend(
            mesh.positions()
                .iter()
                .map(|p| world_from_local.transform_point3(p.as_dvec3()).as_vec3()),
        );
        merged
            .indices
            .extend(mesh.triangles().iter().flatten().map(|i| i + base));
    }
    merged
}

/// A riss mesh (with its BVH, built now even for a big mesh) from generated data.
pub fn riss_mesh(name: &str, mesh: &TriMesh) -> Mesh {
    let mesh = Mesh::new(
        name,
        mesh.positions.clone(),
        &mesh.indices,
        None,
        [0.8, 0.8, 0.8, 1.0],
    )
    .expect("valid mesh");
    mesh.ensure_bvh();
    mesh
}

/// A scene with the mesh in one root node, identity transform.
pub fn single_node_scene(name: &str, mesh: &TriMesh) -> Scene {
    let mut scene = Scene::new();
    let id = scene.add_mesh(riss_mesh(name, mesh));
    scene
        .add_node(None, name, Transform::IDENTITY, Some(id))
        .expect("node");
    scene
}

/// `count` rays (origin, unit direction) from random points on a sphere of twice the
/// box's half diagonal around its centre (so from outside the box) towards uniformly
/// random points inside the box.
pub fn random_rays(min: DVec3, max: DVec3, count: usize, seed: u64) -> Vec<(DVec3, DVec3)> {
    let mut rng = Rng::new(seed);
    let center = (min + max) * 0.5;
    let radius = (max - min).length().max(1e-9);
    (0..count)
        .map(|_| {
            let origin = center + rng.direction() * radius;
            let target = DVec3::new(
                rng.range(min.x, max.x),
                rng.range(min.y, max.y),
                rng.range(min.z, max.z),
            );
            (origin, (target - origin).normalize())
        })
        .collect()
}

/// A pane full of pick rays: a `width` x `height` grid of rays through the pixel centres
/// of a perspective camera (vertical field of view 40 degrees, square pixels) that looks
/// at the box's centre from `from` (a direction, scaled to 1.5 box diagonals away), row
/// by row, as a pane's hover picks or a render of it would shoot them (coherent rays).
pub fn pane_rays(
    min: DVec3,
    max: DVec3,
    from: DVec3,
    width: usize,
    height: usize,
) -> Vec<(DVec3, DVec3)> {
    let center = (min + max) * 0.5;
    let eye = center + from.normalize() * 1.5 * (max - min).length().max(1e-9);
    let forward = (center - eye).normalize();
    let up_hint = if forward.cross(DVec3::Z).length() > 1e-6 {
        DVec3::Z
    } else {
        DVec3::Y
    };
    let right = forward.cross(up_hint).normalize();
    let up = right.cross(forward);
    let half_height = (20.0f64).to_radians().tan();
    let half_width = half_height * width as f64 / height as f64;
    let mut rays = Vec::with_capacity(width * height);
    for row in 0..height {
        let y = (1.0 - 2.0 * (row as f64 + 0.5) / height as f64) * half_height;
        for column in 0..width {
            let x = (2.0 * (column as f64 + 0.5) / width as f64 - 1.0) * half_width;
            rays.push((eye, (forward + x * right + y * up).normalize()));
        }
    }
    rays
}

/// Writes `mesh` as OBJ text: one object `sphere`, then `v` and `f` lines only (riss
/// computes the normals); returns the file's size.
pub fn write_obj(path: &Path, mesh: &TriMesh) -> std::io::Result<u64> {
    use std::io::Write;
    let mut out = std::io::BufWriter::with_capacity(1 << 20, std::fs::File::create(path)?);
    writeln!(out, "o sphere")?;
    for p in &mesh.positions {
        writeln!(out, "v {} {} {}", p.x, p.y, p.z)?;
    }
    for t in mesh.indices.chunks_exact(3) {
        writeln!(out, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1)?;
    }
    out.flush()?;
    Ok(std::fs::metadata(path)?.len())
}

/// A minimal OBJ reader: `v x y z` and `f a b c ...` lines (fan-triangulated, `a/b/c`
/// forms and negative indices accepted), everything else ignored.
pub fn read_obj_minimal(path: &Path) -> std::io::Result<TriMesh> {
    let bytes = std::fs::read(path)?;
    let text = String::from_utf8_lossy(&bytes);
    let mut mesh = TriMesh {
        positions: Vec::new(),
        indices: Vec::new(),
    };
    for line in text.lines() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let c: Vec<f32> = words.take(3).filter_map(|w| w.parse().ok()).collect();
                if c.len() == 3 {
                    mesh.positions.push(Vec3::new(c[0], c[1], c[2]));
                }
            }
            Some("f") => {
                let n = mesh.positions.len() as i64;
                let face: Vec<u32> = words
                    .filter_map(|w| w.split('/').next()?.parse::<i64>().ok())
                    .filter_map(|i| {
                        let i = if i < 0 { n + i } else { i - 1 };
                        (0..n).contains(&i).then_some(i as u32)
                    })
                    .collect();
                for k in 1..face.len().saturating_sub(1) {
                    mesh.indices.extend([face[0], face[k], face[k + 1]]);
                }
            }
            _ => {}
        }
    }
    Ok(mesh)
}
