//! The key dispatch: keys a running transform takes first, then the bindings of
//! [`crate::keys::CONTROLS`].

use super::*;
use crate::keys::Action;

impl EditorState {
    /// Handles a key press with the cursor over `pane` (or `None`: over no view; view
    /// keys then act on the last hovered pane). Returns whether the key was used.
    pub fn key(&mut self, key: Key, modifiers: Modifiers, pane: Option<usize>) -> bool {
        let pane = pane
            .or_else(|| self.hover.as_ref().map(|h| h.pane))
            .unwrap_or(0);
        if self.tool.is_some() {
            match key {
                Key::Enter => {
                    self.tool_confirm();
                    return true;
                }
                Key::Escape => {
                    self.cancel_tool();
                    return true;
                }
                _ => {}
            }
        }
        if self.tool.is_some() && key == Key::Letter('b') {
            let (at_pane, point) = match (&self.hover, &self.tool) {
                (Some(h), _) => (h.pane, h.point),
                (None, Some(t)) => (t.pane, t.last_cursor),
                (None, None) => return false,
            };
            return self.pick_base_point(at_pane, point);
        }
        if let Some(active) = &mut self.tool {
            let handled = match key {
                Key::Letter(axis @ ('x' | 'y' | 'z')) => {
                    let lock = match axis {
                        'x' => AxisLock::X,
                        'y' => AxisLock::Y,
                        _ => AxisLock::Z,
                    };
                    active.tool.set_lock(lock);
                    true
                }
                Key::Letter('l') if active.tool.kind() == ToolKind::Move => {
                    active.tool.toggle_typed_frame();
                    true
                }
                Key::Digit(d) => active.tool.type_char(char::from(b'0' + d.min(9))),
                Key::Period => active.tool.type_char('.'),
                Key::Minus => active.tool.type_char('-'),
                Key::Backspace => {
                    active.tool.backspace();
                    true
                }
                _ => false,
            };
            if handled {
                let cursor = active.last_cursor;
                self.tool_update(cursor);
            }
            return handled;
        }
        let Some(action) = crate::keys::action_for(key, modifiers) else {
            return false;
        };
        self.perform(action, pane)
    }

    /// Carries out a bound action with the cursor over `pane`. Returns whether it did
    /// anything: the window's own actions (open, save, quit) and leaving a measure that
    /// is not running do nothing here.
    pub fn perform(&mut self, action: Action, pane: usize) -> bool {
        let pane = pane.min(self.panes.len() - 1);
        match action {
            Action::Redo => self.redo(),
            Action::Undo => self.undo(),
            Action::Move | Action::Rotate | Action::Scale => {
                let kind = match action {
                    Action::Move => ToolKind::Move,
                    Action::Rotate => ToolKind::Rotate,
                    _ => ToolKind::Scale,
                };
                let cursor = self.hover_point(pane);
                self.begin_tool(kind, pane, cursor, false);
            }
            Action::DeselectAll => self.deselect_all(),
            Action::SelectAll => self.select_all(),
            Action::InvertTriangles => self.invert_triangles(),
            Action::ShowAll => self.show_all(),
            Action::HideSelected => self.hide_selected(),
            Action::DeleteSelected if self.mode == SelectionMode::Triangles => {
                return self.delete_triangles();
            }
            Action::DeleteSelected => self.delete_selected(),
            Action::SelectSimilar { connected } => {
                let point = self.hover_point(pane);
                return self.select_similar_at(pane, point, connected);
            }
            Action::GrowSelection => return self.grow_or_shrink(true),
            Action::ShrinkSelection => return self.grow_or_shrink(false),
            Action::Separate => return self.separate_triangles(None),
            Action::SeparateLooseParts => return self.separate_loose_parts(),
            Action::DuplicateTriangles => return self.duplicate_triangles(None),
            Action::FlipTriangles => return self.flip_triangles(),
            Action::FrameSelected => self.frame_selected(pane),
            Action::ToggleMeasure => {
                self.measuring = !self.measuring;
                self.touch();
            }
            Action::StopMeasuring if self.measuring => {
                self.measuring = false;
                self.touch();
            }
            Action::StopMeasuring => return false,
            Action::ResetCursor => {
                self.cursor_3d = DVec3::ZERO;
                for index in 0..4 {
                    self.frame_all(index);
                }
            }
            Action::FrameAll => self.frame_all(pane),
            Action::ToggleSelectionMode => self.toggle_mode(),
            Action::ToggleSnapping => self.toggle_object_snapping(),
            Action::SelectLinked => {
                let point = self.hover_point(pane);
                return self.select_linked_at(pane, point);
            }
            Action::GrowToLinked => return self.grow_to_linked(),
            Action::ToggleMaximised => self.toggle_maximised(pane),
            Action::View(kind) => self.set_view_kind(pane, kind),
            Action::FlipView => {
                let kind = self.panes[pane].view.kind;
                if kind.is_orthographic() {
                    self.set_view_kind(pane, kind.opposite());
                } else {
                    self.orbit(pane, DVec2::new(std::f64::consts::PI / 0.005, 0.0));
                }
            }
            Action::ToggleProjection => self.toggle_projection(pane),
            Action::OrbitStep(right, up) => {
                self.orbit_step(pane, f64::from(right), f64::from(up));
            }
            Action::Open | Action::Save | Action::SaveAs | Action::Quit => return false,
        }
        true
    }

    /// Text typed while a transform runs that has no key of its own (`,` and `@` of
    /// typed coordinates). Returns whether it was taken.
    pub fn type_text(&mut self, c: char) -> bool {
        let Some(active) = &mut self.tool else {
            return false;
        };
        if !active.tool.type_char(c) {
            return false;
        }
        let cursor = active.last_cursor;
        self.tool_update(cursor);
        true
    }

    fn hover_point(&self, pane: usize) -> DVec2 {
        self.hover
            .as_ref()
            .filter(|h| h.pane == pane)
            .map_or(self.panes[pane].size * 0.5, |h| h.point)
    }
}
