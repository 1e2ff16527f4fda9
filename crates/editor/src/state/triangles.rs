//! Work on the selected triangles of the active node (triangle mode): select similar,
//! grow and shrink; delete, separate, separate by loose parts, duplicate, flip; each one
//! undo step that swaps meshes, so that nodes sharing the old mesh keep it.

use riss_scene::topology::{
    SelectionMeasures, grown_selection, loose_parts, selection_measures, shrunk_selection,
    similar_triangles,
};
use riss_scene::{Mesh, MeshId};

use super::*;

/// What the active node keeps after an operation.
enum Kept {
    /// Its mesh, unchanged (duplicate).
    Same,
    /// A new mesh.
    New(Box<Mesh>),
    /// No mesh: no triangles left.
    Nothing,
}

impl Kept {
    /// The rest of `mesh` without `removed`, or nothing when every triangle goes.
    fn rest(mesh: &Mesh, removed: &[u32]) -> Self {
        if removed.len() < mesh.triangle_count() {
            Kept::New(Box::new(mesh.without(removed)))
        } else {
            Kept::Nothing
        }
    }
}

/// What a geometry operation makes of the active node's mesh.
struct Outcome {
    /// What the node keeps.
    kept: Kept,
    /// New sibling nodes: name and mesh.
    pieces: Vec<(String, Mesh)>,
}

impl EditorState {
    /// The active node, its mesh id and its selected triangles (increasing), in triangle
    /// mode.
    fn triangle_target(&self) -> Option<(NodeId, MeshId, Vec<u32>)> {
        if self.mode != SelectionMode::Triangles {
            return None;
        }
        let node = self.active_node()?;
        let mesh = self.doc.scene.node(node)?.mesh()?;
        let selected = self
            .doc
            .triangles
            .get(node)
            .map(|set| set.iter().collect())
            .unwrap_or_default();
        Some((node, mesh, selected))
    }

    /// Count, area and boxes (local and world) of the active node's selected triangles,
    /// for the inspector; `None` outside triangle mode or with nothing selected.
    pub fn triangle_measures(&self) -> Option<SelectionMeasures> {
        let (node, mesh, selected) = self.triangle_target()?;
        if selected.is_empty() {
            return None;
        }
        let world = self.doc.scene.node(node)?.world_from_local();
        Some(selection_measures(
            self.doc.scene.mesh(mesh)?,
            &world,
            &selected,
        ))
    }

    /// Replaces the active node's triangle selection by `triangles` (one undo step).
    pub(super) fn select_triangles_of(
        &mut self,
        node: NodeId,
        triangles: &[u32],
        mode: SelectMode,
    ) {
        let before = self.doc.triangles.clone();
        self.doc
            .triangles
            .apply(&self.doc.scene, node, triangles, mode);
        self.record_triangle_selection(before);
    }

    /// Selects exactly `triangles` of the active node (the command line's
    /// `--select-triangles`; out of range ones are ignored), entering triangle mode.
    pub fn select_triangles(&mut self, triangles: &[u32]) -> bool {
        let Some(node) = self.active_node() else {
            return false;
        };
        if self.triangle_count(node) == 0 {
            return false;
        }
        self.mode = SelectionMode::Triangles;
        self.select_triangles_of(node, triangles, SelectMode::Replace);
        true
    }

    /// Selects the active node's connected part containing `triangle` (the command
    /// line's `--select-linked`), added to the selection. Returns whether the triangle
    /// exists.
    pub fn select_linked_triangle(&mut self, triangle: u32) -> bool {
        let Some(node) = self.active_node() else {
            return false;
        };
        if triangle as usize >= self.triangle_count(node) {
            return false;
        }
        self.mode = SelectionMode::Triangles;
        self.select_linked_from(node, &[triangle])
    }

    /// Triangle mode: adds the faces whose normal is within
    /// [`EditorState::similar_degrees`] of the face under a point (Shift+G everywhere in
    /// the node; Ctrl+Shift+G only those connected to it through such faces). Returns
    /// whether a face was under the point.
    pub fn select_similar_at(&mut self, pane: usize, point: DVec2, connected: bool) -> bool {
        let Some((node, mesh_id, _)) = self.triangle_target() else {
            return false;
        };
        let Some(ray) = self.ray(pane, point) else {
            return false;
        };
        let options = self.pick_options(pane);
        let Some(hit) = self.doc.scene.pick_node(node, &ray, &options) else {
            return false;
        };
        let Some(mesh) = self.doc.scene.mesh(mesh_id) else {
            return false;
        };
        let similar = similar_triangles(mesh, hit.triangle, self.similar_degrees, connected);
        self.select_triangles_of(node, &similar, SelectMode::Add);
        true
    }

    /// Triangle mode: grows (Ctrl+plus) or shrinks (Ctrl+minus) the selection by one ring
    /// of triangles around shared vertices. Returns whether anything was selected.
    pub fn grow_or_shrink(&mut self, grow: bool) -> bool {
        let Some((node, mesh_id, selected)) = self.triangle_target() else {
            return false;
        };
        if selected.is_empty() {
            self.message(
                MessageLevel::Info,
                "Select triangles to grow or shrink first.",
            );
            return false;
        }
        let Some(mesh) = self.doc.scene.mesh(mesh_id) else {
            return false;
        };
        let after = if grow {
            grown_selection(mesh, &selected)
        } else {
            shrunk_selection(mesh, &selected)
        };
        self.select_triangles_of(node, &after, SelectMode::Replace);
        true
    }

    /// Deletes the selected triangles of the active node (X / Delete in triangle mode).
    /// Deleting every triangle leaves the node without a mesh.
    pub fn delete_triangles(&mut self) -> bool {
        self.geometry_operation("Delete triangles", |mesh, selected, _| Outcome {
            kept: Kept::rest(mesh, selected),
            pieces: Vec::new(),
        })
    }

    /// Separates the selected triangles into a new node right after the active one, with
    /// its parent and local transform (P): named `name`, or the node's name with a
    /// number (`arm.001`). The active node keeps the rest.
    pub fn separate_triangles(&mut self, name: Option<&str>) -> bool {
        let name = name.map(str::to_owned);
        self.geometry_operation("Separate", move |mesh, selected, default| {
            let name = name.unwrap_or(default);
            Outcome {
                kept: Kept::rest(mesh, selected),
                pieces: vec![(name.clone(), mesh.subset(name, selected))],
            }
        })
    }

    /// Copies the selected triangles into a new node right after the active one (Shift+D
    /// in triangle mode); the active node is unchanged.
    pub fn duplicate_triangles(&mut self, name: Option<&str>) -> bool {
        let name = name.map(str::to_owned);
        self.geometry_operation("Duplicate triangles", move |mesh, selected, default| {
            let name = name.unwrap_or(default);
            Outcome {
                kept: Kept::Same,
                pieces: vec![(name.clone(), mesh.subset(name, selected))],
            }
        })
    }

    /// Reverses the winding (and normals) of the selected triangles (Alt+N).
    pub fn flip_triangles(&mut self) -> bool {
        self.geometry_operation("Flip", |mesh, selected, _| Outcome {
            kept: Kept::New(Box::new(mesh.flipped(selected))),
            pieces: Vec::new(),
        })
    }

    /// Separates every loose part of the active node (all its triangles, whatever is
    /// selected) into a node of its own right after it (Shift+P): one new node per part,
    /// numbered after the node's name; the active node keeps no mesh. The new nodes become
    /// the selection, in object mode.
    pub fn separate_loose_parts(&mut self) -> bool {
        let Some(node) = self.active_node() else {
            return false;
        };
        let Some(mesh_id) = self.doc.scene.node(node).and_then(riss_scene::Node::mesh) else {
            self.message(MessageLevel::Info, "The node has no triangles to separate.");
            return false;
        };
        let Some(mesh) = self.doc.scene.mesh_arc(mesh_id) else {
            return false;
        };
        if mesh.triangle_count() == 0 {
            self.message(MessageLevel::Info, "The node has no triangles to separate.");
            return false;
        }
        let parts = loose_parts(&mesh);
        let base = self
            .doc
            .scene
            .node(node)
            .map_or_else(String::new, |n| n.name().to_owned());
        let names = self.doc.scene.unique_names(&base, parts.len());
        let pieces: Vec<(String, MeshId)> = build_pieces(&mesh, &parts, names)
            .into_iter()
            .map(|(name, m)| (name, self.doc.scene.add_mesh(m)))
            .collect();
        let count = pieces.len();
        let created = self.commit_geometry("Separate loose parts", node, mesh_id, None, pieces);
        let Some(created) = created else {
            return false;
        };
        self.mode = SelectionMode::Objects;
        self.set_selection(created);
        self.history.end_step();
        self.message(
            MessageLevel::Info,
            format!("Separated {count} loose part(s) of {base:?}."),
        );
        true
    }

    /// Moves by `delta` (the command line's `--move`): in triangle mode the vertices of
    /// the selected triangles (and every vertex at their positions), in the active node's
    /// local frame; in object mode every selected node, along its parent's axes (its
    /// translation). One undo step; returns whether anything moved.
    pub fn move_selection_by(&mut self, delta: DVec3) -> bool {
        if !delta.is_finite() {
            self.message(MessageLevel::Error, "Move: the offset is not finite.");
            return false;
        }
        if self.mode == SelectionMode::Objects {
            let selected = self.doc.selected.clone();
            if selected.is_empty() {
                self.message(MessageLevel::Info, "Move: nothing selected, nothing done.");
                return false;
            }
            self.history.begin_step("Move");
            for node in selected {
                if let Some(before) = self.doc.scene.node(node).map(|n| *n.local_transform()) {
                    let mut after = before;
                    after.translation += delta;
                    self.apply_edit(
                        "Move",
                        Edit::Transform {
                            node,
                            before,
                            after,
                        },
                    );
                }
            }
            self.history.end_step();
            return true;
        }
        self.geometry_operation("Move vertices", move |mesh, selected, _| {
            let vertices = riss_scene::topology::welded_vertices_of(mesh, selected);
            let moved: Vec<(u32, glam::Vec3)> = vertices
                .iter()
                .map(|&v| {
                    let p = mesh.positions()[v as usize].as_dvec3() + delta;
                    (v, p.as_vec3())
                })
                .collect();
            let mut out = mesh.clone();
            // The positions are finite (checked above, and mesh positions are).
            let _ = out.move_vertices(&moved);
            out.rebuild_bvh();
            Outcome {
                kept: Kept::New(Box::new(out)),
                pieces: Vec::new(),
            }
        })
    }

    /// Runs one operation on the active node's selected triangles: refused with a message
    /// (and no undo step) when nothing is selected.
    fn geometry_operation(
        &mut self,
        label: &str,
        operation: impl FnOnce(&Mesh, &[u32], String) -> Outcome,
    ) -> bool {
        let Some((node, mesh_id, selected)) = self.triangle_target() else {
            self.message(
                MessageLevel::Info,
                format!("{label}: needs triangle mode on a node with a mesh."),
            );
            return false;
        };
        if selected.is_empty() {
            self.message(
                MessageLevel::Info,
                format!("{label}: no triangles selected, nothing done."),
            );
            return false;
        }
        let Some(mesh) = self.doc.scene.mesh_arc(mesh_id) else {
            return false;
        };
        let base = self
            .doc
            .scene
            .node(node)
            .map_or_else(String::new, |n| n.name().to_owned());
        let default_name = self.doc.scene.unique_names(&base, 1).pop().unwrap_or(base);
        let outcome = operation(&mesh, &selected, default_name);
        let kept = match outcome.kept {
            Kept::Same => Some(mesh_id),
            Kept::New(m) => Some(self.doc.scene.add_mesh(*m)),
            Kept::Nothing => None,
        };
        let pieces: Vec<(String, MeshId)> = outcome
            .pieces
            .into_iter()
            .map(|(name, m)| (name, self.doc.scene.add_mesh(m)))
            .collect();
        // Flip, move and duplicate keep the node's triangle indices; the others renumber
        // them.
        let keeps_triangles = kept == Some(mesh_id) || matches!(label, "Flip" | "Move vertices");
        let created = self.commit_geometry(label, node, mesh_id, kept, pieces);
        if created.is_none() {
            return false;
        }
        if !keeps_triangles {
            // The triangle indices changed (or the selection moved to new nodes).
            let before = self.doc.triangles.clone();
            self.doc.triangles.clear_node(node);
            self.record_triangle_selection(before);
        }
        self.history.end_step();
        if self
            .doc
            .scene
            .node(node)
            .and_then(riss_scene::Node::mesh)
            .is_none()
        {
            self.mode = SelectionMode::Objects;
        }
        true
    }

    /// Records the mesh swap (and the new nodes) as the start of an undo step left open
    /// for the selection edits that go with it; the caller ends the step. Says so when the
    /// node had to get its own copy of a shared mesh. Returns the new nodes' ids.
    fn commit_geometry(
        &mut self,
        label: &str,
        node: NodeId,
        before: MeshId,
        after: Option<MeshId>,
        pieces: Vec<(String, MeshId)>,
    ) -> Option<Vec<NodeId>> {
        let sharing = if after == Some(before) {
            0
        } else {
            self.doc.scene.mesh_users(before).len().saturating_sub(1)
        };
        self.history.begin_step(label);
        let edit = Edit::Geometry {
            node,
            before: Some(before),
            after,
            pieces,
            created: Vec::new(),
            removed: None,
        };
        if !self.apply_edit(label, edit) {
            self.history.end_step();
            return None;
        }
        self.note_copy_on_write(label, sharing);
        self.pick = None;
        Some(self.history.last_created().unwrap_or_default())
    }
}

impl EditorState {
    /// The status bar's note of the last triangle operation, if it had one.
    pub fn geometry_note(&self) -> Option<&str> {
        self.geometry_note.as_deref()
    }

    /// Notes (status bar and message) that an operation gave its node its own copy of a
    /// mesh `others` other nodes still draw; with none, clears the note.
    pub(super) fn note_copy_on_write(&mut self, label: &str, others: usize) {
        self.geometry_note = (others > 0).then(|| {
            format!(
                "{label}: own copy of a mesh shared with {others} other node(s), which are \
                 unchanged"
            )
        });
        if let Some(note) = self.geometry_note.clone() {
            self.message(MessageLevel::Info, note);
        }
    }
}

/// The meshes of `parts` of `mesh`, named by `names`, built in parallel (each builds
/// its BVH).
fn build_pieces(mesh: &Mesh, parts: &[Vec<u32>], names: Vec<String>) -> Vec<(String, Mesh)> {
    use rayon::prelude::*;
    parts
        .par_iter()
        .zip(names)
        .map(|(part, name)| (name.clone(), mesh.subset(name, part)))
        .collect()
}
