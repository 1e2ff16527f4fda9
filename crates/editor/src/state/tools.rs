//! Move, rotate and scale in progress (G, R, S or a drag).

use super::*;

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
        let Some(tool) = TransformTool::begin(
            kind,
            &self.doc.scene,
            &self.doc.selected,
            &p.view,
            &viewport,
            cursor,
        ) else {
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
        });
        self.touch();
        true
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
        self.touch();
    }

    /// Confirms the tool in progress as one undo step.
    pub fn tool_confirm(&mut self) {
        let Some(active) = self.tool.take() else {
            return;
        };
        self.snap_marker = None;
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
        let Some(active) = self.tool.take() else {
            return;
        };
        self.snap_marker = None;
        for (node, original) in active.tool.cancel() {
            let _ = self.doc.scene.set_local_transform(node, original);
        }
        self.touch();
    }
}
