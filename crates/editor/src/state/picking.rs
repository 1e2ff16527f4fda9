//! Hover, picking, clicks, the 3D cursor, box and triangle selection.

use super::*;
use riss_scene::selection::RectQuery;

impl EditorState {
    /// Updates what lies under the cursor (status bar; hovered triangle in triangle mode).
    pub fn hover(&mut self, pane: usize, point: DVec2) {
        // The tool first, so that the hover below sees the parts where they are now. Only
        // the tool's own pane moves it: other panes' points are another coordinate system.
        // A snapped move follows the cursor in every pane; the marker's snap moves it.
        let snap = self.update_snap_marker(pane, point);
        if self.tool.is_some() {
            self.tool_update_with(pane, point, snap);
        }
        let Some(ray) = self.ray(pane, point) else {
            self.hover = None;
            return;
        };
        let camera = self.panes[pane].view.camera;
        let world_on_plane = point_on_view_plane(&camera, &ray);
        let options = self.pick_options(pane);
        let hit = self.doc.scene.pick_with(&ray, &options);
        let triangle = if self.mode == SelectionMode::Triangles {
            self.active_node().and_then(|node| {
                self.doc
                    .scene
                    .pick_node(node, &ray, &options)
                    .map(|h| (node, h.triangle))
            })
        } else {
            None
        };
        let old_triangle = self.hover.as_ref().and_then(|h| h.triangle);
        self.hover = Some(HoverInfo {
            pane,
            point,
            world_on_plane,
            hit_world: hit.as_ref().map(|h| h.point_in_world),
            node: hit.map(|h| {
                let path = self.doc.scene.path(h.node).unwrap_or_default();
                (h.node, path, h.point_in_local)
            }),
            triangle,
        });
        if old_triangle != triangle {
            self.touch();
        }
    }

    /// The cursor left the views.
    pub fn hover_none(&mut self) {
        if self.hover.as_ref().is_some_and(|h| h.triangle.is_some()) {
            self.touch();
        }
        self.hover = None;
    }

    /// Every hit along the ray through a point of a pane, nearest first.
    pub fn hits(&self, pane: usize, point: DVec2) -> Vec<Hit> {
        let Some(ray) = self.ray(pane, point) else {
            return Vec::new();
        };
        self.doc.scene.pick_all(&ray, &self.pick_options(pane))
    }

    fn report(&mut self, pane: usize, point: DVec2, hit: &Hit) {
        let origin = self.ray(pane, point).map(|r| r.origin());
        self.pick = Some(PickReport::new(&self.doc.scene, hit, origin));
        self.touch();
    }

    /// A left click in a pane: measures, selects triangles or selects nodes (the
    /// nearest; again at the same spot, the next one behind; Shift adds, Ctrl toggles).
    pub fn click(&mut self, pane: usize, point: DVec2, modifiers: Modifiers) {
        if self.tool.is_some() {
            self.tool_confirm();
            return;
        }
        let hits = self.hits(pane, point);
        if self.measuring {
            if let Some(snap) = self.snap_at(pane, point) {
                let path = snap
                    .node
                    .and_then(|n| self.doc.scene.path(n))
                    .unwrap_or_default();
                self.measure.add(MeasurePoint {
                    world: snap.world,
                    node_path: path,
                });
                self.touch();
                return;
            }
            if let Some(hit) = hits.first() {
                self.measure.add(MeasurePoint {
                    world: hit.point_in_world,
                    node_path: self.doc.scene.path(hit.node).unwrap_or_default(),
                });
                let hit = hit.clone();
                self.report(pane, point, &hit);
            }
            return;
        }
        if self.mode == SelectionMode::Triangles
            && let Some(active) = self.active_node()
        {
            let Some(ray) = self.ray(pane, point) else {
                return;
            };
            let options = self.pick_options(pane);
            let before = self.doc.triangles.clone();
            let mode = select_mode(modifiers);
            match self.doc.scene.pick_node(active, &ray, &options) {
                Some(hit) => {
                    self.doc
                        .triangles
                        .apply(&self.doc.scene, active, &[hit.triangle], mode);
                    self.report(pane, point, &hit);
                }
                None if mode == SelectMode::Replace => self.doc.triangles.clear_node(active),
                None => {}
            }
            self.record_triangle_selection(before);
            return;
        }
        // The same point in another pane is another spot: start at the nearest there.
        if self.cycler_pane != Some(pane) {
            self.cycler.reset();
            self.cycler_pane = Some(pane);
        }
        let clicked = self.cycler.click(point, &hits);
        if let Some(node) = clicked
            && let Some(hit) = hits.iter().find(|h| h.node == node).cloned()
        {
            self.report(pane, point, &hit);
        }
        let after = apply_click(&self.doc.selected, clicked, modifiers.select_op());
        self.set_selection(after);
    }

    /// Places the 3D cursor (Shift+right click): on the object snap at the point (when
    /// snapping is on), else on the surface under the point, or on
    /// the view plane keeping the cursor's depth along the view direction.
    pub fn place_cursor(&mut self, pane: usize, point: DVec2) {
        if let Some(snap) = self.snap_at(pane, point) {
            self.cursor_3d = snap.world;
            self.touch();
            return;
        }
        let Some(ray) = self.ray(pane, point) else {
            return;
        };
        if let Some(hit) = self.doc.scene.pick_with(&ray, &self.pick_options(pane)) {
            self.cursor_3d = hit.point_in_world;
        } else {
            let camera = self.panes[pane].view.camera;
            let forward = camera.forward().unwrap_or(DVec3::NEG_Z);
            let on_plane = point_on_view_plane(&camera, &ray);
            let depth = (self.cursor_3d - on_plane).dot(forward);
            self.cursor_3d = on_plane + forward * depth;
        }
        self.touch();
    }

    /// Puts the 3D cursor at the centre of the selection (or the origin without one).
    pub fn cursor_to_selection(&mut self) {
        let b = self.selection_bounds();
        self.cursor_3d = if b.is_empty() {
            DVec3::ZERO
        } else {
            b.center()
        };
        self.touch();
    }

    /// A box drag from `a` to `b` in a pane: selects nodes (wholly inside, or touching
    /// with Alt) or, in triangle mode, the active node's triangles (visible ones only
    /// unless the pane is in x-ray mode).
    pub fn box_select(&mut self, pane: usize, a: DVec2, b: DVec2, modifiers: Modifiers) {
        let p = self.panes[pane];
        let viewport = p.viewport();
        let rect_mode = if modifiers.alt {
            RectMode::Touching
        } else {
            RectMode::Inside
        };
        let options = self.pick_options(pane);
        if self.mode == SelectionMode::Triangles
            && let Some(active) = self.active_node()
        {
            let before = self.doc.triangles.clone();
            let visible_only = p.mode != ViewMode::XRay;
            let query = RectQuery {
                mode: RectMode::Touching,
                visible_only,
                options,
                ..RectQuery::new(p.view.camera, viewport, a, b)
            };
            self.doc.triangles.select_in_rect(
                &self.doc.scene,
                active,
                &query,
                select_mode(modifiers),
            );
            self.record_triangle_selection(before);
            return;
        }
        let query = RectQuery {
            mode: rect_mode,
            options,
            ..RectQuery::new(p.view.camera, viewport, a, b)
        };
        let chosen = nodes_in_rect(&self.doc.scene, &query);
        let after = apply_many(&self.doc.selected, &chosen, modifiers.select_op());
        self.set_selection(after);
    }

    /// Records the change of the triangle selection since `before` as an undo edit (in
    /// the open step, if any), nothing when it did not change.
    pub(super) fn record_triangle_selection(&mut self, before: TriangleSelection) {
        if before != self.doc.triangles {
            let after = std::mem::replace(&mut self.doc.triangles, before.clone());
            self.apply_edit("Select triangles", Edit::Triangles { before, after });
        }
    }

    /// Replaces the node selection (one undo step).
    pub fn set_selection(&mut self, after: Vec<NodeId>) {
        if after != self.doc.selected {
            let before = self.doc.selected.clone();
            self.apply_edit("Select", Edit::Selection { before, after });
        }
    }

    /// Selects every visible node (A), or in triangle mode every triangle of the active
    /// node.
    pub fn select_all(&mut self) {
        if self.mode == SelectionMode::Triangles
            && let Some(active) = self.active_node()
        {
            let count = self.triangle_count(active);
            let before = self.doc.triangles.clone();
            let all: Vec<u32> = (0..count as u32).collect();
            self.doc
                .triangles
                .apply(&self.doc.scene, active, &all, SelectMode::Replace);
            self.record_triangle_selection(before);
            return;
        }
        let all: Vec<NodeId> = self
            .doc
            .scene
            .depth_first()
            .into_iter()
            .map(|(id, _)| id)
            .filter(|&id| {
                self.doc
                    .scene
                    .node(id)
                    .is_some_and(riss_scene::Node::effectively_visible)
            })
            .collect();
        self.set_selection(all);
    }

    /// Deselects everything (Alt+A): the active node's triangles in triangle mode.
    pub fn deselect_all(&mut self) {
        if self.mode == SelectionMode::Triangles
            && let Some(active) = self.active_node()
        {
            let before = self.doc.triangles.clone();
            self.doc.triangles.clear_node(active);
            self.record_triangle_selection(before);
            return;
        }
        self.set_selection(Vec::new());
    }

    /// Inverts the active node's triangle selection (Ctrl+I, triangle mode).
    pub fn invert_triangles(&mut self) {
        if let Some(active) = self.active_node() {
            let before = self.doc.triangles.clone();
            self.doc.triangles.invert(&self.doc.scene, active);
            self.record_triangle_selection(before);
        }
    }

    /// Triangle mode: adds the connected part of the active node under a point (L) to the
    /// triangle selection, one undo step. Returns whether a part was found.
    pub fn select_linked_at(&mut self, pane: usize, point: DVec2) -> bool {
        if self.mode != SelectionMode::Triangles {
            return false;
        }
        let Some(active) = self.active_node() else {
            return false;
        };
        let Some(ray) = self.ray(pane, point) else {
            return false;
        };
        let options = self.pick_options(pane);
        let Some(hit) = self.doc.scene.pick_node(active, &ray, &options) else {
            return false;
        };
        self.select_linked_from(active, &[hit.triangle])
    }

    /// Triangle mode: grows the active node's triangle selection to whole connected parts
    /// (Ctrl+L), one undo step. Returns whether anything was selected to grow from.
    pub fn grow_to_linked(&mut self) -> bool {
        if self.mode != SelectionMode::Triangles {
            return false;
        }
        let Some(active) = self.active_node() else {
            return false;
        };
        let seeds: Vec<u32> = self
            .doc
            .triangles
            .get(active)
            .map(|set| set.iter().collect())
            .unwrap_or_default();
        if seeds.is_empty() {
            return false;
        }
        self.select_linked_from(active, &seeds)
    }

    pub(super) fn select_linked_from(&mut self, node: NodeId, seeds: &[u32]) -> bool {
        let Some(mesh) = self
            .doc
            .scene
            .node(node)
            .and_then(riss_scene::Node::mesh)
            .and_then(|m| self.doc.scene.mesh(m))
        else {
            return false;
        };
        let linked = riss_scene::selection::linked_triangles(
            mesh,
            seeds,
            riss_scene::selection::Linking::Vertices,
        );
        self.select_triangles_of(node, &linked, SelectMode::Add);
        true
    }

    pub(super) fn triangle_count(&self, node: NodeId) -> usize {
        self.doc
            .scene
            .node(node)
            .and_then(riss_scene::Node::mesh)
            .and_then(|m| self.doc.scene.mesh(m))
            .map_or(0, riss_scene::Mesh::triangle_count)
    }

    /// Object mode / triangle mode (Tab). Triangle mode needs an active node with a
    /// mesh.
    pub fn toggle_mode(&mut self) {
        self.mode = match self.mode {
            SelectionMode::Objects => {
                if self
                    .active_node()
                    .is_none_or(|n| self.triangle_count(n) == 0)
                {
                    self.message(
                        MessageLevel::Error,
                        "Triangle mode needs a selected node with a mesh: click one first.",
                    );
                    return;
                }
                SelectionMode::Triangles
            }
            SelectionMode::Triangles => SelectionMode::Objects,
        };
        self.touch();
    }
}

fn select_mode(modifiers: Modifiers) -> SelectMode {
    match modifiers.select_op() {
        SelectOp::Replace => SelectMode::Replace,
        SelectOp::Add => SelectMode::Add,
        SelectOp::Toggle => SelectMode::Toggle,
    }
}
