//! Undoable edits: transforms, names, visibility, isolate, reparent, delete; undo and redo.

use super::*;

impl EditorState {
    /// Applies one edit as an undo step (or into the open group), reporting a refusal as
    /// a message. Returns whether it applied.
    pub fn apply_edit(&mut self, label: &str, edit: Edit) -> bool {
        let changes_scene = !matches!(edit, Edit::Selection { .. } | Edit::Triangles { .. });
        let result = self.history.apply(&mut self.doc, label, edit);
        match result {
            Ok(()) => {
                if changes_scene {
                    self.scene_changed();
                } else {
                    self.touch();
                }
                true
            }
            Err(e) => {
                self.message(MessageLevel::Error, format!("{label}: {e}"));
                false
            }
        }
    }

    /// Opens a group: the following edits undo as one step until [`Self::end_group`]
    /// (a drag in the properties panel).
    pub fn begin_group(&mut self, label: &str) {
        self.history.begin_step(label);
    }

    /// Closes the group opened by [`Self::begin_group`].
    pub fn end_group(&mut self) {
        self.history.end_step();
    }

    /// Undo (Ctrl+Z).
    pub fn undo(&mut self) {
        self.cancel_tool();
        let result = self.history.undo(&mut self.doc);
        match result {
            Ok(Some(_)) => self.scene_changed(),
            Ok(None) => self.message(MessageLevel::Info, "Nothing to undo."),
            Err(e) => self.message(MessageLevel::Error, format!("Undo failed: {e}")),
        }
    }

    /// Redo (Ctrl+Shift+Z).
    pub fn redo(&mut self) {
        self.cancel_tool();
        let result = self.history.redo(&mut self.doc);
        match result {
            Ok(Some(_)) => self.scene_changed(),
            Ok(None) => self.message(MessageLevel::Info, "Nothing to redo."),
            Err(e) => self.message(MessageLevel::Error, format!("Redo failed: {e}")),
        }
    }

    /// Sets a node's local transform (the properties panel), undoable.
    pub fn set_local_transform(&mut self, node: NodeId, after: riss_scene::Transform) {
        let Some(before) = self.doc.scene.node(node).map(|n| *n.local_transform()) else {
            return;
        };
        if before != after {
            self.apply_edit(
                "Edit transform",
                Edit::Transform {
                    node,
                    before,
                    after,
                },
            );
        }
    }

    /// Renames a node, undoable.
    pub fn rename(&mut self, node: NodeId, name: &str) {
        let Some(before) = self.doc.scene.node(node).map(|n| n.name().to_owned()) else {
            return;
        };
        let after = name.trim().to_owned();
        if after.is_empty() {
            self.message(MessageLevel::Error, "A node needs a name.");
            return;
        }
        if before != after {
            self.apply_edit(
                "Rename",
                Edit::Rename {
                    node,
                    before,
                    after,
                },
            );
        }
    }

    /// Shows or hides a node, undoable.
    pub fn set_visible(&mut self, node: NodeId, visible: bool) {
        let Some(before) = self.doc.scene.node(node).map(riss_scene::Node::visible) else {
            return;
        };
        if before != visible {
            self.apply_edit(
                if visible { "Show" } else { "Hide" },
                Edit::Visibility {
                    node,
                    before,
                    after: visible,
                },
            );
        }
    }

    /// Hides the selected nodes (H), one undo step.
    pub fn hide_selected(&mut self) {
        let selected = self.doc.selected.clone();
        self.history.begin_step("Hide");
        for node in selected {
            self.set_visible(node, false);
        }
        self.history.end_step();
    }

    /// Shows every node (Alt+H), one undo step.
    pub fn show_all(&mut self) {
        let all: Vec<NodeId> = self.doc.scene.nodes().map(|(id, _)| id).collect();
        self.history.begin_step("Show all");
        for node in all {
            self.set_visible(node, true);
        }
        self.history.end_step();
    }

    /// Shows only `node`, its ancestors and its subtree; hides every other node (one
    /// undo step). Isolating the only visible branch again shows everything.
    pub fn isolate(&mut self, node: NodeId) {
        let scene = &self.doc.scene;
        let keep =
            |id: NodeId| scene.is_ancestor_or_self(id, node) || scene.is_ancestor_or_self(node, id);
        let changes: Vec<(NodeId, bool)> = scene
            .nodes()
            .map(|(id, n)| (id, n.visible(), keep(id)))
            .filter(|(_, visible, keep)| visible != keep)
            .map(|(id, _, keep)| (id, keep))
            .collect();
        self.history.begin_step("Isolate");
        if changes.is_empty() {
            let all: Vec<NodeId> = scene.nodes().map(|(id, _)| id).collect();
            for id in all {
                self.set_visible(id, true);
            }
        } else {
            for (id, visible) in changes {
                self.set_visible(id, visible);
            }
        }
        self.history.end_step();
    }

    /// Moves `node` under `new_parent` (`None`: to the top level) at the end of its
    /// children, keeping its world placement. Refuses cycles with a message.
    pub fn reparent(&mut self, node: NodeId, new_parent: Option<NodeId>) {
        let scene = &self.doc.scene;
        if let Some(parent) = new_parent
            && scene.is_ancestor_or_self(node, parent)
        {
            self.message(
                MessageLevel::Error,
                "A node cannot move under itself or one of its children.",
            );
            return;
        }
        let Ok(before) = crate::history::Placement::of(scene, node) else {
            return;
        };
        if before.parent == new_parent {
            return;
        }
        let world = scene.node(node).map(riss_scene::Node::world_from_local);
        let parent_world = new_parent
            .and_then(|p| scene.node(p))
            .map_or(glam::DAffine3::IDENTITY, riss_scene::Node::world_from_local);
        let (Some(world), det) = (world, parent_world.matrix3.determinant()) else {
            return;
        };
        if !(det.abs() > 1e-300) {
            self.message(
                MessageLevel::Error,
                "Cannot move a node under a parent scaled to zero.",
            );
            return;
        }
        let local = riss_scene::Transform::from_affine(&(parent_world.inverse() * world));
        let index = match new_parent {
            Some(p) => scene.node(p).map_or(0, |n| n.children().len()),
            None => scene.roots().len(),
        };
        let after = crate::history::Placement {
            parent: new_parent,
            index,
            local,
        };
        self.apply_edit(
            "Reparent",
            Edit::Move {
                node,
                before,
                after,
            },
        );
    }

    /// Deletes the selected nodes and their subtrees (Delete, X), one undo step.
    pub fn delete_selected(&mut self) {
        let selected = self.doc.selected.clone();
        if selected.is_empty() {
            return;
        }
        self.history.begin_step("Delete");
        for node in selected {
            // A node whose ancestor was deleted first is already gone.
            if self.doc.scene.node(node).is_some() {
                self.apply_edit("Delete", Edit::delete(node));
            }
        }
        self.history.end_step();
        if self
            .pick
            .as_ref()
            .is_some_and(|p| self.doc.scene.node(p.node).is_none())
        {
            self.pick = None;
        }
        if self.active_node().is_none() {
            self.mode = SelectionMode::Objects;
        }
    }
}
