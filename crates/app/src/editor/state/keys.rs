//! The key bindings (Blender-like).

use super::*;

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
        let m = modifiers;
        match key {
            Key::Letter('z') if m.ctrl && m.shift => self.redo(),
            Key::Letter('y') if m.ctrl => self.redo(),
            Key::Letter('z') if m.ctrl => self.undo(),
            Key::Letter('g') if !m.ctrl => {
                let cursor = self.hover_pixel(pane);
                self.begin_tool(ToolKind::Move, pane, cursor, false);
            }
            Key::Letter('r') if !m.ctrl => {
                let cursor = self.hover_pixel(pane);
                self.begin_tool(ToolKind::Rotate, pane, cursor, false);
            }
            Key::Letter('s') if !m.ctrl => {
                let cursor = self.hover_pixel(pane);
                self.begin_tool(ToolKind::Scale, pane, cursor, false);
            }
            Key::Letter('a') if m.alt => self.deselect_all(),
            Key::Letter('a') if !m.ctrl => self.select_all(),
            Key::Letter('i') if m.ctrl => self.invert_triangles(),
            Key::Letter('h') if m.alt => self.show_all(),
            Key::Letter('h') => self.hide_selected(),
            Key::Letter('x') | Key::Delete => self.delete_selected(),
            Key::Letter('f') | Key::Period => self.frame_selected(pane),
            Key::Letter('m') => {
                self.measuring = !self.measuring;
                self.touch();
            }
            Key::Letter('c') if m.shift => {
                self.cursor_3d = DVec3::ZERO;
                for index in 0..4 {
                    self.frame_all(index);
                }
            }
            Key::Home => self.frame_all(pane),
            Key::Tab => self.toggle_mode(),
            Key::Space if m.ctrl => self.toggle_maximised(pane),
            Key::Escape if self.measuring => {
                self.measuring = false;
                self.touch();
            }
            Key::Digit(7) => self.set_view_kind(
                pane,
                if m.ctrl {
                    ViewKind::Bottom
                } else {
                    ViewKind::Top
                },
            ),
            Key::Digit(1) => self.set_view_kind(
                pane,
                if m.ctrl {
                    ViewKind::Back
                } else {
                    ViewKind::Front
                },
            ),
            Key::Digit(3) => self.set_view_kind(
                pane,
                if m.ctrl {
                    ViewKind::OppositeSide
                } else {
                    ViewKind::Side
                },
            ),
            Key::Digit(9) => {
                let kind = self.panes[pane].view.kind;
                if kind.is_orthographic() {
                    self.set_view_kind(pane, kind.opposite());
                } else {
                    self.orbit(pane, DVec2::new(std::f64::consts::PI / 0.005, 0.0));
                }
            }
            Key::Digit(5) => self.toggle_projection(pane),
            Key::Digit(4) => self.orbit_step(pane, -1.0, 0.0),
            Key::Digit(6) => self.orbit_step(pane, 1.0, 0.0),
            Key::Digit(8) => self.orbit_step(pane, 0.0, 1.0),
            Key::Digit(2) => self.orbit_step(pane, 0.0, -1.0),
            _ => return false,
        }
        true
    }

    fn hover_pixel(&self, pane: usize) -> DVec2 {
        self.hover
            .as_ref()
            .filter(|h| h.pane == pane)
            .map_or(self.panes[pane].size * 0.5, |h| h.pixel)
    }
}
