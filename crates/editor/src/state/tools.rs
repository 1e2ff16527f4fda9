//! Move, rotate and scale in progress (G, R, S or a drag), of nodes or, in triangle
//! mode, of the vertices of the selected triangles.

use glam::DAffine3;
use riss_scene::{Mesh, MeshId};

/// A confirmed vertex move rebuilds the BVH when the refitted tree's surface-area measure
/// is more than this times the original tree's.
const REBUILD_AREA_RATIO: f64 = 1.25;

use super::*;

/// A vertex move in progress: the node draws a working copy of its mesh whose vertices
/// follow the tool (the BVH refitted each update); the confirm rebuilds its BVH and
/// records the swap from the original mesh as one undo step.
#[derive(Debug, Clone)]
pub(super) struct VertexDrag {
    node: NodeId,
    original: MeshId,
    working: MeshId,
    /// What the move touches, planned once (each update costs what moves).
    plan: riss_scene::VertexMove,
    /// The planned vertices' local positions at the start.
    start: Vec<DVec3>,
    world_from_local: DAffine3,
    local_from_world: DAffine3,
    /// The scene as it was at the start: what snaps find while the vertices move (the
    /// moving vertices must not snap onto themselves).
    pub(super) snap_scene: Scene,
}

impl EditorState {
    /// Whether a move, rotate or scale is in progress.
    pub fn tool_active(&self) -> bool {
        self.tool.is_some()
    }

    /// The tool in progress as text for the status bar ("Move X 1.25").
    pub fn tool_status(&self) -> Option<String> {
        self.tool.as_ref().map(|t| t.tool.status_text())
    }

    /// The pivot of the tool in progress (world).
    pub fn tool_pivot(&self) -> Option<(usize, DVec3)> {
        self.tool.as_ref().map(|t| (t.pane, t.tool.pivot_world()))
    }

    /// Starts moving, rotating or scaling the selected nodes in a pane's view plane (G,
    /// R, S, or a drag). Returns whether a tool started.
    pub fn begin_tool(
        &mut self,
        kind: ToolKind,
        pane: usize,
        cursor: DVec2,
        from_drag: bool,
    ) -> bool {
        if self.tool.is_some() {
            return false;
        }
        if self.doc.selected.is_empty() {
            self.message(MessageLevel::Info, "Select a node to transform first.");
            return false;
        }
        let p = self.panes[pane];
        let viewport = p.viewport();
        let mut vertices = None;
        let tool = if self.mode == SelectionMode::Triangles {
            let Some((tool, drag)) = self.begin_vertex_drag(kind, pane, cursor) else {
                return false;
            };
            vertices = Some(drag);
            Some(tool)
        } else {
            TransformTool::begin(
                kind,
                &self.doc.scene,
                &self.doc.selected,
                &p.view,
                &viewport,
                cursor,
            )
        };
        let Some(tool) = tool else {
            return false;
        };
        let mut tool = tool;
        let mut cursor = cursor;
        if kind != ToolKind::Move
            && let Some(snap) = self.snap_at(pane, cursor)
        {
            // The reference direction or distance starts at a snapped point.
            cursor = snap.pixel;
            tool.set_start_cursor(cursor);
        }
        self.tool = Some(ActiveTool {
            tool,
            pane,
            from_drag,
            last_cursor: cursor,
            snapping: self.ctrl_held,
            vertices,
        });
        self.touch();
        true
    }

    /// Starts moving the vertices of the active node's selected triangles (with every
    /// vertex at the same position, so attached triangles stretch): the node gets a
    /// working copy of its mesh for the drag.
    fn begin_vertex_drag(
        &mut self,
        kind: ToolKind,
        pane: usize,
        cursor: DVec2,
    ) -> Option<(TransformTool, VertexDrag)> {
        let node_id = self.active_node()?;
        let node = self.doc.scene.node(node_id)?;
        let original = node.mesh()?;
        let world_from_local = node.world_from_local();
        let Some(local_from_world) = node.local_from_world() else {
            self.message(
                MessageLevel::Error,
                "The node is scaled to zero: its vertices cannot be moved.",
            );
            return None;
        };
        let selected: Vec<u32> = self
            .doc
            .triangles
            .get(node_id)
            .map(|set| set.iter().collect())
            .unwrap_or_default();
        if selected.is_empty() {
            self.message(MessageLevel::Info, "Select triangles to move first.");
            return None;
        }
        let mesh = self.doc.scene.mesh_arc(original)?;
        let vertices = riss_scene::topology::welded_vertices_of(&mesh, &selected);
        let plan = mesh.plan_vertex_move(&vertices);
        let start: Vec<DVec3> = plan
            .vertices()
            .iter()
            .map(|&v| mesh.positions()[v as usize].as_dvec3())
            .collect();
        let bounds = start.iter().fold(DAabb::EMPTY, |b, &p| {
            b.including(world_from_local.transform_point3(p))
        });
        let p = self.panes[pane];
        let mut tool = TransformTool::begin_on_points(kind, bounds, &p.view, &p.viewport(), cursor);
        tool.set_points_frame(world_from_local);
        let snap_scene = self.doc.scene.clone();
        let working = self.doc.scene.add_mesh((*mesh).clone());
        self.doc.scene.set_node_mesh(node_id, Some(working)).ok()?;
        Some((
            tool,
            VertexDrag {
                node: node_id,
                original,
                working,
                plan,
                start,
                world_from_local,
                local_from_world,
                snap_scene,
            },
        ))
    }

    /// Moves the dragged vertices by the tool's current world change, in the node's
    /// local frame.
    fn follow_vertices(&mut self) {
        let Some(active) = &self.tool else {
            return;
        };
        let Some(drag) = &active.vertices else {
            return;
        };
        let change = drag.local_from_world * active.tool.world_change() * drag.world_from_local;
        let positions: Vec<glam::Vec3> = drag
            .start
            .iter()
            .map(|&p| change.transform_point3(p).as_vec3())
            .collect();
        let result = self.doc.scene.edit_mesh(drag.working, |mesh| {
            mesh.apply_vertex_move(&drag.plan, &positions)
        });
        if let Err(e) = result {
            self.message(MessageLevel::Error, format!("Move vertices: {e}"));
        }
    }

    /// Ends a vertex drag: on confirm, one undo step from the original mesh to the moved
    /// one (its BVH rebuilt); on cancel (or no motion), the original mesh back.
    fn finish_vertex_drag(&mut self, drag: VertexDrag, label: &str, confirm: bool) {
        let moved = confirm
            && self.doc.scene.mesh(drag.working).is_some_and(|working| {
                self.doc
                    .scene
                    .mesh(drag.original)
                    .is_some_and(|original| original.positions() != working.positions())
            });
        let _ = self.doc.scene.set_node_mesh(drag.node, Some(drag.original));
        if !moved {
            self.doc.scene.discard_mesh(drag.working);
            return;
        }
        // Keep the refitted tree while it is nearly as good as the one built for the
        // original positions (the benchmark: picks as fast after a refit of a small move);
        // rebuild once it is clearly worse.
        let original_area = self
            .doc
            .scene
            .mesh(drag.original)
            .map_or(0.0, Mesh::bvh_area);
        let _ = self.doc.scene.edit_mesh(drag.working, |mesh| {
            if mesh.bvh_area() > REBUILD_AREA_RATIO * original_area {
                mesh.rebuild_bvh();
            }
            Ok(())
        });
        self.history.begin_step(label);
        self.apply_edit(
            label,
            Edit::Geometry {
                node: drag.node,
                before: Some(drag.original),
                after: Some(drag.working),
                pieces: Vec::new(),
                created: Vec::new(),
                removed: None,
            },
        );
        self.history.end_step();
        let others = self.doc.scene.mesh_users(drag.original).len();
        self.note_copy_on_write(label, others);
        self.pick = None;
    }

    /// Whether the tool in progress was started by a drag (the release confirms it).
    pub fn tool_from_drag(&self) -> bool {
        self.tool.as_ref().is_some_and(|t| t.from_drag)
    }

    /// Sets whether Ctrl (snapping) is held while transforming.
    pub fn set_snapping(&mut self, snapping: bool) {
        let Some(active) = &mut self.tool else {
            return;
        };
        if active.snapping != snapping {
            active.snapping = snapping;
            let cursor = active.last_cursor;
            self.tool_update(cursor);
        }
    }

    /// Moves the tool in progress to a cursor position (points of its pane).
    pub fn tool_update(&mut self, cursor: DVec2) {
        let Some(pane) = self.tool.as_ref().map(|t| t.pane) else {
            return;
        };
        self.tool_update_in(pane, cursor);
    }

    /// Moves the tool in progress for the cursor at a point of any pane. A move whose
    /// cursor finds an object snap carries the base point (or the first node's origin)
    /// exactly onto the snapped point, in every pane; without a snap only the tool's own
    /// pane moves it (its cursor motion in that view plane), unless typed input decides.
    pub fn tool_update_in(&mut self, pane: usize, cursor: DVec2) {
        let typed = self.tool.as_ref().is_some_and(|t| t.tool.is_typed());
        let snap = if typed {
            None
        } else {
            self.snap_at(pane, cursor)
        };
        self.tool_update_with(pane, cursor, snap);
    }

    /// [`EditorState::tool_update_in`] with the object snap at the cursor already found
    /// (hovering found it for the marker).
    pub(super) fn tool_update_with(
        &mut self,
        pane: usize,
        cursor: DVec2,
        snap: Option<riss_scene::snap::Snap>,
    ) {
        let Some(active) = &self.tool else {
            return;
        };
        let tool_pane = active.pane;
        let typed = active.tool.is_typed();
        let is_move = active.tool.kind() == ToolKind::Move && !typed;
        let snap = snap.filter(|_| !typed);
        let target = snap.as_ref().filter(|_| is_move).map(|s| s.world);
        if target.is_none() && pane != tool_pane {
            return;
        }
        // A rotation or scale measures the cursor on the screen: a snap in the tool's
        // pane replaces the cursor by the snapped point's pixel (a snapped reference).
        let cursor = match &snap {
            Some(s) if !is_move && pane == tool_pane => s.pixel,
            _ => cursor,
        };
        let Some(active) = &mut self.tool else {
            return;
        };
        if pane == tool_pane {
            active.last_cursor = cursor;
        }
        let step = active.snapping.then_some(self.snap);
        let updates = match target {
            Some(target) => active.tool.update_to_target(target),
            None => active.tool.update(active.last_cursor, step),
        };
        for (node, transform) in updates {
            // Live: straight into the scene; the undo step is recorded on confirm.
            let _ = self.doc.scene.set_local_transform(node, transform);
        }
        self.follow_vertices();
        self.touch();
    }

    /// Confirms the tool in progress as one undo step.
    pub fn tool_confirm(&mut self) {
        let Some(mut active) = self.tool.take() else {
            return;
        };
        self.snap_marker = None;
        if let Some(drag) = active.vertices.take() {
            let label = match active.tool.kind() {
                ToolKind::Move => "Move vertices",
                ToolKind::Rotate => "Rotate vertices",
                ToolKind::Scale => "Scale vertices",
            };
            self.finish_vertex_drag(drag, label, true);
            self.touch();
            return;
        }
        let label = match active.tool.kind() {
            ToolKind::Move => "Move",
            ToolKind::Rotate => "Rotate",
            ToolKind::Scale => "Scale",
        };
        let originals = active.tool.cancel();
        let mut finals = Vec::with_capacity(originals.len());
        for (node, original) in originals {
            if let Some(now) = self.doc.scene.node(node).map(|n| *n.local_transform()) {
                let _ = self.doc.scene.set_local_transform(node, original);
                finals.push((node, original, now));
            }
        }
        self.history.begin_step(label);
        for (node, before, after) in finals {
            if before != after {
                self.apply_edit(
                    label,
                    Edit::Transform {
                        node,
                        before,
                        after,
                    },
                );
            }
        }
        self.history.end_step();
        self.touch();
    }

    /// Cancels the tool in progress: every node returns to where it was.
    pub fn cancel_tool(&mut self) {
        let Some(mut active) = self.tool.take() else {
            return;
        };
        self.snap_marker = None;
        if let Some(drag) = active.vertices.take() {
            self.finish_vertex_drag(drag, "", false);
        }
        for (node, original) in active.tool.cancel() {
            let _ = self.doc.scene.set_local_transform(node, original);
        }
        self.touch();
    }
}
