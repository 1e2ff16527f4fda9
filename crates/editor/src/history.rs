//! Undo and redo of every edit, grouped the way a user thinks of them (one drag is one
//! step), after Fyrox's command stack: each [`Edit`] knows how to apply and revert itself.

use riss_scene::selection::TriangleSelection;
use riss_scene::{MeshId, NodeId, RemovedSubtree, Scene, SceneError, Transform};

/// What the editor edits: the scene, which nodes are selected, and which triangles.
#[derive(Debug, Clone, Default)]
pub struct Document {
    /// The scene.
    pub scene: Scene,
    /// Selected nodes, in the order they were selected (the last is the active one).
    pub selected: Vec<NodeId>,
    /// Selected triangles per node (triangle mode).
    pub triangles: TriangleSelection,
}

impl Document {
    /// A document on `scene` with nothing selected.
    pub fn new(scene: Scene) -> Self {
        Self {
            scene,
            selected: Vec::new(),
            triangles: TriangleSelection::new(),
        }
    }
}

/// Where a node sits in the hierarchy: parent, position among siblings, local transform.
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    /// The parent (`None` for a root).
    pub parent: Option<NodeId>,
    /// Position among the siblings.
    pub index: usize,
    /// The local transform.
    pub local: Transform,
}

impl Placement {
    /// The node's current placement.
    pub fn of(scene: &Scene, node: NodeId) -> Result<Self, SceneError> {
        let n = scene
            .node(node)
            .ok_or(SceneError::NoSuchNode(node.index()))?;
        Ok(Self {
            parent: n.parent(),
            index: scene.child_index(node).unwrap_or(0),
            local: *n.local_transform(),
        })
    }
}

/// One reversible change of a [`Document`].
#[derive(Debug, Clone)]
pub enum Edit {
    /// A node's local transform changed.
    Transform {
        /// The node.
        node: NodeId,
        /// Before.
        before: Transform,
        /// After.
        after: Transform,
    },
    /// A node was renamed.
    Rename {
        /// The node.
        node: NodeId,
        /// Before.
        before: String,
        /// After.
        after: String,
    },
    /// A node was shown or hidden.
    Visibility {
        /// The node.
        node: NodeId,
        /// Before.
        before: bool,
        /// After.
        after: bool,
    },
    /// A node moved in the hierarchy (reparent, reorder).
    Move {
        /// The node.
        node: NodeId,
        /// Before.
        before: Placement,
        /// After.
        after: Placement,
    },
    /// A node and its subtree were deleted; holds them while deleted.
    Delete {
        /// The subtree's root.
        node: NodeId,
        /// The removed nodes (filled when applied).
        removed: Option<RemovedSubtree>,
        /// The selection before the delete, which drops the deleted nodes from it
        /// (filled when applied).
        selected_before: Vec<NodeId>,
    },
    /// The node selection changed.
    Selection {
        /// Before.
        before: Vec<NodeId>,
        /// After.
        after: Vec<NodeId>,
    },
    /// A node's geometry changed (triangles deleted or flipped, vertices moved), and
    /// maybe new sibling nodes were made from it (separate, duplicate). Meshes are never
    /// changed in place once an edit names them: the edit swaps mesh ids, so that nodes
    /// sharing the old mesh keep it (copy on write) and undo is exact.
    Geometry {
        /// The edited node.
        node: NodeId,
        /// Its mesh before.
        before: Option<MeshId>,
        /// Its mesh after (`None`: every triangle was deleted or separated).
        after: Option<MeshId>,
        /// Nodes to make right after it: name and mesh.
        pieces: Vec<(String, MeshId)>,
        /// The ids the pieces got (filled when first applied; kept through undo and
        /// redo, so later edits naming them stay valid).
        created: Vec<NodeId>,
        /// The pieces while undone.
        removed: Option<Vec<RemovedSubtree>>,
    },
    /// The triangle selection changed.
    Triangles {
        /// Before.
        before: TriangleSelection,
        /// After.
        after: TriangleSelection,
    },
}

impl Edit {
    /// A delete of `node` (and its subtree), ready to apply.
    pub fn delete(node: NodeId) -> Self {
        Edit::Delete {
            node,
            removed: None,
            selected_before: Vec::new(),
        }
    }

    fn apply(&mut self, doc: &mut Document) -> Result<(), SceneError> {
        match self {
            Edit::Transform { node, after, .. } => doc.scene.set_local_transform(*node, *after),
            Edit::Rename { node, after, .. } => doc.scene.rename(*node, after.clone()),
            Edit::Visibility { node, after, .. } => doc.scene.set_visible(*node, *after),
            Edit::Move { node, after, .. } => {
                doc.scene
                    .move_node(*node, after.parent, Some(after.index), after.local)
            }
            Edit::Delete {
                node,
                removed,
                selected_before,
            } => {
                let subtree = doc.scene.remove(*node)?;
                let gone = subtree.ids();
                selected_before.clone_from(&doc.selected);
                doc.selected.retain(|id| !gone.contains(id));
                *removed = Some(subtree);
                Ok(())
            }
            Edit::Geometry {
                node,
                before,
                after,
                pieces,
                created,
                removed,
            } => {
                doc.scene.set_node_mesh(*node, *after)?;
                if pieces.is_empty() {
                    return Ok(());
                }
                let made = match removed.take() {
                    // Kept until restored, so a refused redo loses nothing.
                    Some(subtrees) => match doc.scene.restore_many(subtrees.clone()) {
                        Ok(()) => Ok(created.clone()),
                        Err(e) => {
                            *removed = Some(subtrees);
                            Err(e)
                        }
                    },
                    None => doc.scene.insert_siblings_after(
                        *node,
                        pieces.iter().map(|(n, m)| (n.clone(), Some(*m))).collect(),
                    ),
                };
                match made {
                    Ok(ids) => {
                        *created = ids;
                        Ok(())
                    }
                    Err(e) => {
                        let _ = doc.scene.set_node_mesh(*node, *before);
                        Err(e)
                    }
                }
            }
            Edit::Selection { after, .. } => {
                doc.selected = after.clone();
                Ok(())
            }
            Edit::Triangles { after, .. } => {
                doc.triangles = after.clone();
                Ok(())
            }
        }
    }

    fn revert(&mut self, doc: &mut Document) -> Result<(), SceneError> {
        match self {
            Edit::Transform { node, before, .. } => doc.scene.set_local_transform(*node, *before),
            Edit::Rename { node, before, .. } => doc.scene.rename(*node, before.clone()),
            Edit::Visibility { node, before, .. } => doc.scene.set_visible(*node, *before),
            Edit::Move { node, before, .. } => {
                doc.scene
                    .move_node(*node, before.parent, Some(before.index), before.local)
            }
            Edit::Delete {
                removed,
                selected_before,
                ..
            } => {
                if let Some(subtree) = removed {
                    // Cloning shares the meshes; the subtree is kept until the restore
                    // succeeded, so a failed undo loses nothing.
                    doc.scene.restore(subtree.clone())?;
                    *removed = None;
                }
                doc.selected.clone_from(selected_before);
                Ok(())
            }
            Edit::Geometry {
                node,
                before,
                created,
                removed,
                ..
            } => {
                if doc.scene.node(*node).is_none() {
                    return Err(SceneError::NoSuchNode(node.index()));
                }
                if !created.is_empty() && removed.is_none() {
                    *removed = Some(doc.scene.remove_many(created)?);
                }
                doc.scene.set_node_mesh(*node, *before)
            }
            Edit::Selection { before, .. } => {
                doc.selected = before.clone();
                Ok(())
            }
            Edit::Triangles { before, .. } => {
                doc.triangles = before.clone();
                Ok(())
            }
        }
    }

    /// Whether the edit changes the scene (not only what is selected): such edits make
    /// the document differ from its file.
    pub fn changes_scene(&self) -> bool {
        !matches!(self, Edit::Selection { .. } | Edit::Triangles { .. })
    }

    /// Folds `next` into this edit when both change the same thing (a drag's many
    /// transform steps become one): keeps this `before` and takes `next`'s `after`.
    fn absorb(&mut self, next: &Edit) -> bool {
        match (self, next) {
            (
                Edit::Transform { node, after, .. },
                Edit::Transform {
                    node: n, after: a, ..
                },
            ) if node == n => {
                *after = *a;
                true
            }
            (
                Edit::Rename { node, after, .. },
                Edit::Rename {
                    node: n, after: a, ..
                },
            ) if node == n => {
                after.clone_from(a);
                true
            }
            (Edit::Selection { after, .. }, Edit::Selection { after: a, .. }) => {
                after.clone_from(a);
                true
            }
            (Edit::Triangles { after, .. }, Edit::Triangles { after: a, .. }) => {
                after.clone_from(a);
                true
            }
            _ => false,
        }
    }
}

/// A group of edits undone and redone as one step.
#[derive(Debug, Clone)]
struct Step {
    label: String,
    edits: Vec<Edit>,
    id: u64,
}

impl Step {
    fn changes_scene(&self) -> bool {
        self.edits.iter().any(Edit::changes_scene)
    }

    /// Reverts every edit, last first; on a failure re-applies the ones reverted, so
    /// that the document is as before the call.
    fn revert(&mut self, doc: &mut Document) -> Result<(), SceneError> {
        for index in (0..self.edits.len()).rev() {
            if let Err(e) = self.edits[index].revert(doc) {
                for edit in &mut self.edits[index + 1..] {
                    // These edits were just reverted from exactly this state, so applying
                    // them again succeeds; were it to fail, the first error is the one
                    // that tells the user what happened.
                    let _ = edit.apply(doc);
                }
                return Err(e);
            }
        }
        Ok(())
    }

    /// Applies every edit, first first; on a failure reverts the ones applied.
    fn apply(&mut self, doc: &mut Document) -> Result<(), SceneError> {
        for index in 0..self.edits.len() {
            if let Err(e) = self.edits[index].apply(doc) {
                for edit in self.edits[..index].iter_mut().rev() {
                    let _ = edit.revert(doc);
                }
                return Err(e);
            }
        }
        Ok(())
    }
}

/// The undo and redo stacks.
#[derive(Debug, Default)]
pub struct History {
    undo: Vec<Step>,
    redo: Vec<Step>,
    open: Option<Step>,
    next_id: u64,
}

impl History {
    /// An empty history.
    pub fn new() -> Self {
        Self::default()
    }

    /// Starts a step that collects every edit until [`History::end_step`] (a drag, a
    /// typed transform, a multi-node delete). Nested calls join the open step.
    pub fn begin_step(&mut self, label: impl Into<String>) {
        if self.open.is_none() {
            self.next_id += 1;
            self.open = Some(Step {
                label: label.into(),
                edits: Vec::new(),
                id: self.next_id,
            });
        }
    }

    /// Closes the open step; an empty step is dropped.
    pub fn end_step(&mut self) {
        if let Some(step) = self.open.take()
            && !step.edits.is_empty()
        {
            self.undo.push(step);
            self.redo.clear();
        }
    }

    /// Applies an edit to the document and records it: in the open step (merged with
    /// the previous edit of the same thing), or as a step of its own. An edit that
    /// fails changes nothing and is not recorded.
    pub fn apply(
        &mut self,
        doc: &mut Document,
        label: &str,
        mut edit: Edit,
    ) -> Result<(), SceneError> {
        edit.apply(doc)?;
        match &mut self.open {
            Some(step) => {
                if !step.edits.last_mut().is_some_and(|last| last.absorb(&edit)) {
                    step.edits.push(edit);
                }
            }
            None => {
                self.next_id += 1;
                self.undo.push(Step {
                    label: label.to_owned(),
                    edits: vec![edit],
                    id: self.next_id,
                });
                self.redo.clear();
            }
        }
        Ok(())
    }

    /// Undoes the last step (closing an open one first); returns its label, or `None`
    /// when there is nothing to undo.
    ///
    /// A step is undone whole or not at all: when one of its edits cannot be reverted
    /// (the scene no longer has what it names), the edits already reverted are applied
    /// again, the step stays on the undo stack and the error is returned.
    pub fn undo(&mut self, doc: &mut Document) -> Result<Option<String>, SceneError> {
        self.end_step();
        let Some(step) = self.undo.last_mut() else {
            return Ok(None);
        };
        step.revert(doc)?;
        let label = step.label.clone();
        if let Some(step) = self.undo.pop() {
            self.redo.push(step);
        }
        Ok(Some(label))
    }

    /// Redoes the last undone step; returns its label, or `None`. Like
    /// [`History::undo`], all of the step or none of it.
    pub fn redo(&mut self, doc: &mut Document) -> Result<Option<String>, SceneError> {
        self.end_step();
        let Some(step) = self.redo.last_mut() else {
            return Ok(None);
        };
        step.apply(doc)?;
        let label = step.label.clone();
        if let Some(step) = self.redo.pop() {
            self.undo.push(step);
        }
        Ok(Some(label))
    }

    /// Names the scene's content as the undo stack has it: the id of the newest step that
    /// changed the scene (0 with none). Undoing back to a saved state gives that state's
    /// id again, so "modified" can clear; selection steps do not change it.
    pub fn scene_state(&self) -> u64 {
        self.undo
            .iter()
            .rev()
            .find(|s| s.changes_scene())
            .map_or(0, |s| s.id)
    }

    /// The nodes the newest geometry edit made (in the open step, else the last step).
    pub fn last_created(&self) -> Option<Vec<NodeId>> {
        let step = self.open.as_ref().or(self.undo.last())?;
        step.edits.iter().rev().find_map(|e| match e {
            Edit::Geometry { created, .. } => Some(created.clone()),
            _ => None,
        })
    }

    /// Label of the step [`History::undo`] would undo.
    pub fn undo_label(&self) -> Option<&str> {
        self.undo.last().map(|s| s.label.as_str())
    }

    /// Label of the step [`History::redo`] would redo.
    pub fn redo_label(&self) -> Option<&str> {
        self.redo.last().map(|s| s.label.as_str())
    }
}
