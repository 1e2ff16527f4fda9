//! New meshes from a mesh's triangles (delete, separate, duplicate, flip) and vertices
//! moved in place with a refitted BVH: the geometry behind the editor's triangle work.

use glam::{DVec3, Vec3};

use crate::Mesh;
use crate::SceneError;
use crate::bvh::refit_cwbvh;
use crate::mesh::next_revision;

/// A bit per index, for "is this triangle (vertex) in the set" in one load.
pub(crate) struct BitSet(Vec<u64>);

impl BitSet {
    /// An empty set of `len` indices.
    pub(crate) fn new(len: usize) -> Self {
        Self(vec![0; len.div_ceil(64)])
    }

    /// A set of `len` indices with `members` in it (those out of range are ignored).
    pub(crate) fn from_members(len: usize, members: impl IntoIterator<Item = u32>) -> Self {
        let mut set = Self::new(len);
        for m in members {
            if (m as usize) < len {
                set.insert(m);
            }
        }
        set
    }

    pub(crate) fn insert(&mut self, i: u32) {
        self.0[i as usize / 64] |= 1 << (i % 64);
    }

    pub(crate) fn contains(&self, i: u32) -> bool {
        self.0
            .get(i as usize / 64)
            .is_some_and(|w| w & (1 << (i % 64)) != 0)
    }
}

impl Mesh {
    /// A mesh of `triangles` of this one (indices into [`Mesh::triangles`], kept in the
    /// order given; out of range ones are left out), named `name`: the vertices those
    /// triangles use, renumbered in order of first use, with their normals; the colour is
    /// kept. Its BVH is built.
    pub fn subset(&self, name: impl Into<String>, triangles: &[u32]) -> Mesh {
        let mut remap = vec![u32::MAX; self.positions.len()];
        let mut positions = Vec::new();
        let mut normals = self.normals.as_ref().map(|_| Vec::new());
        let mut kept = Vec::with_capacity(triangles.len());
        for &t in triangles {
            let Some(&corners) = self.triangles.get(t as usize) else {
                continue;
            };
            kept.push(corners.map(|v| {
                let slot = &mut remap[v as usize];
                if *slot == u32::MAX {
                    *slot = positions.len() as u32;
                    positions.push(self.positions[v as usize]);
                    if let (Some(out), Some(from)) = (&mut normals, &self.normals) {
                        out.push(from[v as usize]);
                    }
                }
                *slot
            }));
        }
        Mesh::from_valid(name.into(), positions, kept, normals, self.color)
    }

    /// The triangles of this mesh not in `removed`, in their order (see [`Mesh::subset`]).
    pub fn without(&self, removed: &[u32]) -> Mesh {
        let gone = BitSet::from_members(self.triangles.len(), removed.iter().copied());
        let kept: Vec<u32> = (0..self.triangles.len() as u32)
            .filter(|&t| !gone.contains(t))
            .collect();
        self.subset(self.name.clone(), &kept)
    }

    /// This mesh with the winding of `flipped` triangles reversed and their normals
    /// negated. A vertex that flipped and unflipped triangles share is split in two, so
    /// that each side keeps a normal facing its own way. Triangle indices do not change.
    pub fn flipped(&self, flipped: &[u32]) -> Mesh {
        let count = self.triangles.len();
        let flip = BitSet::from_members(count, flipped.iter().copied());
        let mut positions = self.positions.clone();
        let mut normals = self.normals.clone();
        let mut triangles = self.triangles.clone();
        if let Some(out) = &mut normals {
            let mut in_flipped = BitSet::new(positions.len());
            let mut in_kept = BitSet::new(positions.len());
            for (t, tri) in self.triangles.iter().enumerate() {
                for &v in tri {
                    if flip.contains(t as u32) {
                        in_flipped.insert(v);
                    } else {
                        in_kept.insert(v);
                    }
                }
            }
            // Vertices only flipped triangles use turn round; shared ones get a twin.
            let mut twin = vec![u32::MAX; self.positions.len()];
            for v in 0..self.positions.len() as u32 {
                if !in_flipped.contains(v) {
                    continue;
                }
                if in_kept.contains(v) {
                    twin[v as usize] = positions.len() as u32;
                    positions.push(self.positions[v as usize]);
                    out.push(-self.normals.as_ref().expect("normals")[v as usize]);
                } else {
                    out[v as usize] = -out[v as usize];
                }
            }
            for (t, tri) in triangles.iter_mut().enumerate() {
                if flip.contains(t as u32) {
                    *tri = tri.map(|v| match twin[v as usize] {
                        u32::MAX => v,
                        other => other,
                    });
                }
            }
        }
        for (t, tri) in triangles.iter_mut().enumerate() {
            if flip.contains(t as u32) {
                tri.swap(1, 2);
            }
        }
        Mesh::from_valid(self.name.clone(), positions, triangles, normals, self.color)
    }

    /// Moves vertices in place: `moved` gives (vertex index, new local position). The box
    /// follows, normals are recomputed (area-weighted) at every vertex of a triangle that a
    /// moved vertex belongs to, and the BVH is refitted to the new triangle boxes (its
    /// tree kept; see [`Mesh::rebuild_bvh`]). The revision changes.
    ///
    /// Errors (the mesh unchanged): an index out of range or a position that is not
    /// finite.
    pub fn move_vertices(&mut self, moved: &[(u32, Vec3)]) -> Result<(), SceneError> {
        if let Some(&(v, p)) = moved
            .iter()
            .find(|(v, p)| *v as usize >= self.positions.len() || !p.is_finite())
        {
            return Err(SceneError::InvalidMesh {
                mesh: self.name.clone(),
                message: if v as usize >= self.positions.len() {
                    format!("vertex {v} out of range for {}", self.positions.len())
                } else {
                    format!("vertex {v} cannot move to {p}")
                },
            });
        }
        let mut moving = BitSet::new(self.positions.len());
        for &(v, p) in moved {
            self.positions[v as usize] = p;
            moving.insert(v);
        }
        if self.normals.is_some() {
            self.recompute_normals_around(&moving);
        }
        self.local_aabb = self.used_vertices_box();
        self.refit_bvh();
        self.revision = next_revision();
        Ok(())
    }

    /// Area-weighted normals at every vertex of a triangle that touches `moving`.
    fn recompute_normals_around(&mut self, moving: &BitSet) {
        let mut affected = BitSet::new(self.positions.len());
        for tri in &self.triangles {
            if tri.iter().any(|&v| moving.contains(v)) {
                tri.iter().for_each(|&v| affected.insert(v));
            }
        }
        let mut sums = vec![DVec3::ZERO; self.positions.len()];
        for t in 0..self.triangles.len() {
            let tri = self.triangles[t];
            if !tri.iter().any(|&v| affected.contains(v)) {
                continue;
            }
            let [a, b, c] = self.triangle_vertices(t);
            let weighted = (b - a).cross(c - a);
            for v in tri {
                if affected.contains(v) {
                    sums[v as usize] += weighted;
                }
            }
        }
        let Some(normals) = &mut self.normals else {
            return;
        };
        for (v, sum) in sums.iter().enumerate() {
            if affected.contains(v as u32)
                && let Some(n) = sum.try_normalize()
            {
                normals[v] = n.as_vec3();
            }
        }
    }

    /// Refits the BVH to the current positions, or rebuilds it where a refit cannot be
    /// done safely.
    fn refit_bvh(&mut self) {
        let padding = self.bvh_padding();
        let Some(mut bvh) = self.bvh.take() else {
            self.bvh = self.build_bvh();
            return;
        };
        if refit_cwbvh(&mut bvh, |t| self.triangle_box(t as usize, padding)) {
            self.bvh = Some(bvh);
        } else {
            self.bvh = self.build_bvh();
        }
    }

    /// Builds the BVH anew for the current positions (a refitted tree picks more slowly
    /// the further vertices moved; the editor rebuilds when a vertex move is confirmed).
    pub fn rebuild_bvh(&mut self) {
        self.bvh = self.build_bvh();
    }

    /// Renames the mesh.
    pub fn set_name(&mut self, name: impl Into<String>) {
        self.name = name.into();
    }
}
