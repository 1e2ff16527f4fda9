//! Object snapping in the editor: the settings (master switch, kinds, tolerance), the snap
//! under the cursor while a point is wanted (a move, the base point, the 3D cursor, a
//! measure point), and the base point of a move.

use super::*;
use riss_scene::snap::{Snap as ObjectSnap, SnapGrid, SnapKinds, SnapQuery};

/// What object snapping does (a Snap menu; kept with the other settings).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SnapSettings {
    /// The master switch (Shift+Tab); Ctrl held inverts it.
    pub enabled: bool,
    /// The kinds snapped to.
    pub kinds: SnapKinds,
    /// How far from the cursor a snap may be, in points.
    pub tolerance: f64,
    /// Orthographic panes snap only to visible surfaces (perspective always does).
    pub visible_only: bool,
}

impl Default for SnapSettings {
    fn default() -> Self {
        Self {
            enabled: true,
            kinds: SnapKinds::default_set(),
            tolerance: riss_scene::snap::DEFAULT_SNAP_TOLERANCE,
            visible_only: false,
        }
    }
}

/// The snap shown in the views: in which pane it was found and what it is.
#[derive(Debug, Clone, PartialEq)]
pub struct SnapMarker {
    /// The pane whose cursor found it.
    pub pane: usize,
    /// The snap (kind, node, world and local point, pixel in that pane).
    pub snap: ObjectSnap,
    /// The node's path, when it belongs to one.
    pub path: Option<String>,
}

impl EditorState {
    /// Whether object snapping is on now: the master switch, inverted while Ctrl is held.
    pub fn object_snapping(&self) -> bool {
        self.snapping.enabled != self.ctrl_held
    }

    /// Records whether Ctrl is held (it inverts object snapping and turns step snapping
    /// on while transforming).
    pub fn set_ctrl_held(&mut self, held: bool) {
        if self.ctrl_held != held {
            self.ctrl_held = held;
            self.set_snapping(held);
            self.touch();
        }
    }

    /// Turns object snapping on or off (the master switch).
    pub fn toggle_object_snapping(&mut self) {
        self.snapping.enabled = !self.snapping.enabled;
        self.snap_marker = None;
        let state = if self.snapping.enabled { "on" } else { "off" };
        self.message(MessageLevel::Info, format!("Object snapping {state}"));
        self.touch();
    }

    /// The snap query of a pane at a cursor position, with the editor's settings.
    pub fn snap_query(&self, pane: usize, point: DVec2) -> SnapQuery {
        let p = &self.panes[pane];
        let mut query = SnapQuery::new(p.view.camera, p.viewport(), point);
        query.kinds = self.snapping.kinds;
        query.tolerance = self.snapping.tolerance;
        query.visible_only = self.snapping.visible_only;
        query.options = self.pick_options(pane);
        query.cursor_3d = Some(self.cursor_3d);
        query.base_point = self.tool.as_ref().and_then(|t| t.tool.base());
        query.grid = Some(SnapGrid {
            spacing: self.snap.grid_step,
            origin: DVec3::ZERO,
        });
        query
    }

    /// The object snap at a point of a pane, leaving out the nodes a move in progress
    /// carries (they must not snap onto themselves); `None` when snapping is off.
    pub fn snap_at(&self, pane: usize, point: DVec2) -> Option<ObjectSnap> {
        if !self.object_snapping() || pane >= self.panes.len() {
            return None;
        }
        let query = self.snap_query(pane, point);
        if let Some(drag) = self.tool.as_ref().and_then(|t| t.vertices.as_ref()) {
            // Moving vertices: snap to the scene as it was before they moved.
            return drag.snap_scene.snap(&query);
        }
        let moving = self.moving_subtrees();
        self.doc
            .scene
            .snap_skipping(&query, &|id| moving.contains(&id))
    }

    /// The nodes a move in progress carries, with everything below them.
    fn moving_subtrees(&self) -> HashSet<NodeId> {
        let mut out = HashSet::new();
        let Some(active) = &self.tool else {
            return out;
        };
        let mut stack = active.tool.nodes();
        while let Some(id) = stack.pop() {
            if out.insert(id)
                && let Some(node) = self.doc.scene.node(id)
            {
                stack.extend(node.children().iter().copied());
            }
        }
        out
    }

    /// Updates the snap marker for the cursor at a point of a pane and returns the snap:
    /// the one snap query of a pointer move, made only while a point is wanted (a tool,
    /// measuring).
    pub(super) fn update_snap_marker(&mut self, pane: usize, point: DVec2) -> Option<ObjectSnap> {
        let wanted = self.tool.is_some() || self.measuring;
        let snap = if wanted {
            self.snap_at(pane, point)
        } else {
            None
        };
        let marker = snap.clone().map(|snap| SnapMarker {
            pane,
            path: snap.node.and_then(|n| self.doc.scene.path(n)),
            snap,
        });
        if marker != self.snap_marker {
            self.snap_marker = marker;
            self.touch();
        }
        snap
    }

    /// The snap shown now, if any.
    pub fn snap_marker(&self) -> Option<&SnapMarker> {
        self.snap_marker.as_ref()
    }

    /// The status bar text of the snap shown: kind, node, world and local point.
    pub fn snap_status(&self) -> Option<String> {
        let m = self.snap_marker.as_ref()?;
        let digits = self.precision.min(6);
        let point = |p: DVec3| {
            format!(
                "{}, {}, {}",
                crate::inspect::format_scalar(p.x, digits),
                crate::inspect::format_scalar(p.y, digits),
                crate::inspect::format_scalar(p.z, digits)
            )
        };
        let mut text = format!("Snap {}", m.snap.kind.name());
        if let Some(path) = &m.path {
            text.push_str(&format!(" on {path}"));
        }
        text.push_str(&format!(" | world {}", point(m.snap.world)));
        if let Some(local) = m.snap.local {
            text.push_str(&format!(" | local {}", point(local)));
        }
        Some(text)
    }

    /// Picks the base point of the move in progress, or the pivot of a rotation or scale
    /// (B): the snap at the cursor (the moved parts included, since the base usually lies
    /// on them), else the point under the cursor on the view plane through the pivot.
    /// A move's parts go back to where they started, and from then on a snapped target
    /// carries the base point exactly onto it; a rotation or scale turns or grows about the
    /// new pivot.
    pub fn pick_base_point(&mut self, pane: usize, point: DVec2) -> bool {
        let Some(active) = &self.tool else {
            return false;
        };
        let kind = active.tool.kind();
        let tool_pane = active.pane;
        // The parts as they were, so the base or pivot is picked on them, not on where the
        // tool has put them so far (a rotation or scale is applied again afterwards).
        for (node, original) in active.tool.cancel() {
            let _ = self.doc.scene.set_local_transform(node, original);
        }
        let pivot = active.tool.pivot_world();
        let query = self.snap_query(pane, point);
        let snapped = self
            .object_snapping()
            .then(|| self.doc.scene.snap(&query))
            .flatten();
        let base = match snapped {
            Some(snap) => snap.world,
            None => {
                let Some(ray) = self.ray(pane, point) else {
                    return false;
                };
                let camera = self.panes[pane].view.camera;
                let forward = camera.forward().unwrap_or(DVec3::NEG_Z);
                let on_plane = point_on_view_plane(&camera, &ray);
                on_plane + forward * (pivot - on_plane).dot(forward)
            }
        };
        let tool_view = self.panes[tool_pane];
        let on_screen = tool_view
            .view
            .camera
            .project_to_pixel(base, &tool_view.viewport())
            .map(|w| w.truncate());
        let Some(active) = &mut self.tool else {
            return false;
        };
        if kind == ToolKind::Move {
            active.tool.set_base(base, point);
            if pane == tool_pane {
                active.last_cursor = point;
            }
            self.message(
                MessageLevel::Info,
                "Base point set: move the cursor onto the target.",
            );
        } else {
            let Some(on_screen) = on_screen else {
                return false;
            };
            active.tool.set_pivot(base, on_screen);
            let cursor = active.last_cursor;
            self.message(MessageLevel::Info, "Pivot set.");
            self.tool_update(cursor);
        }
        self.touch();
        true
    }

    /// The base point of the move in progress, if one was picked.
    pub fn base_point(&self) -> Option<DVec3> {
        self.tool.as_ref().and_then(|t| t.tool.base())
    }
}
