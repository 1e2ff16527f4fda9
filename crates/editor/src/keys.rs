//! The key bindings: one table ([`CONTROLS`]) that the key dispatch
//! ([`action_for`], used by [`crate::EditorState::key`]) and the Controls window both
//! read, so that what the help says and what the keys do cannot drift apart.
//!
//! Each row is one line of the Controls window: what to press and what it does, and the
//! chords it binds. Rows for the mouse and for the keys that only mean something while a
//! transform runs (axis locks, typed values) bind no chord: the tools handle those.

use crate::selection::SelectOp;

/// Keyboard modifiers of an input event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Modifiers {
    /// Shift: add to the selection; pan instead of orbit.
    pub shift: bool,
    /// Ctrl (Cmd on macOS): toggle in the selection; snap while transforming.
    pub ctrl: bool,
    /// Alt: the "un-" variant of a key (Alt+H shows all, Alt+A deselects all).
    pub alt: bool,
}

impl Modifiers {
    /// No modifier held.
    pub const NONE: Self = Self {
        shift: false,
        ctrl: false,
        alt: false,
    };
    /// Only Shift.
    pub const SHIFT: Self = Self {
        shift: true,
        ctrl: false,
        alt: false,
    };
    /// Only Ctrl.
    pub const CTRL: Self = Self {
        shift: false,
        ctrl: true,
        alt: false,
    };
    /// Only Alt.
    pub const ALT: Self = Self {
        shift: false,
        ctrl: false,
        alt: true,
    };
    /// Ctrl and Shift.
    pub const CTRL_SHIFT: Self = Self {
        shift: true,
        ctrl: true,
        alt: false,
    };

    /// The selection operation these modifiers ask for: Shift adds, Ctrl toggles.
    pub fn select_op(self) -> SelectOp {
        if self.ctrl {
            SelectOp::Toggle
        } else if self.shift {
            SelectOp::Add
        } else {
            SelectOp::Replace
        }
    }
}

/// The keys the editor binds, independent of the window library.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Key {
    /// A letter key, lower case.
    Letter(char),
    /// A digit key (top row or numpad: the views answer both, as Blender does with
    /// "emulate numpad").
    Digit(u8),
    /// `.` (numpad `.`: frame selected).
    Period,
    /// `-` (negates a typed value; Ctrl: shrink the triangle selection).
    Minus,
    /// `+` or `=` (Ctrl: grow the triangle selection).
    Plus,
    /// Tab: object / triangle mode.
    Tab,
    /// Enter: confirm a transform.
    Enter,
    /// Escape: cancel a transform, leave measuring.
    Escape,
    /// Backspace: edit a typed value.
    Backspace,
    /// Delete: delete the selected nodes.
    Delete,
    /// Home: frame all.
    Home,
    /// Space (Ctrl+Space: maximise the view under the cursor).
    Space,
}

/// What a modifier must be for a [`Chord`] to match.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Held {
    /// Either way.
    Any,
    /// Held.
    Yes,
    /// Not held.
    No,
}

impl Held {
    fn matches(self, held: bool) -> bool {
        match self {
            Held::Any => true,
            Held::Yes => held,
            Held::No => !held,
        }
    }
}

/// A key with what its modifiers must be.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Chord {
    /// The key.
    pub key: Key,
    /// Ctrl (Cmd on macOS).
    pub ctrl: Held,
    /// Shift.
    pub shift: Held,
    /// Alt.
    pub alt: Held,
}

impl Chord {
    /// `key` whatever the modifiers.
    pub const fn any(key: Key) -> Self {
        Self {
            key,
            ctrl: Held::Any,
            shift: Held::Any,
            alt: Held::Any,
        }
    }

    /// `key` without Ctrl (Shift and Alt either way).
    pub const fn plain(key: Key) -> Self {
        Self {
            ctrl: Held::No,
            ..Self::any(key)
        }
    }

    /// Ctrl + `key` (Shift and Alt either way).
    pub const fn ctrl(key: Key) -> Self {
        Self {
            ctrl: Held::Yes,
            ..Self::any(key)
        }
    }

    /// Ctrl + Shift + `key`.
    pub const fn ctrl_shift(key: Key) -> Self {
        Self {
            ctrl: Held::Yes,
            shift: Held::Yes,
            alt: Held::Any,
            key,
        }
    }

    /// Ctrl + `key` without Shift.
    pub const fn ctrl_only(key: Key) -> Self {
        Self {
            shift: Held::No,
            ..Self::ctrl(key)
        }
    }

    /// Shift + `key`.
    pub const fn shift(key: Key) -> Self {
        Self {
            shift: Held::Yes,
            ..Self::any(key)
        }
    }

    /// Alt + `key`.
    pub const fn alt(key: Key) -> Self {
        Self {
            alt: Held::Yes,
            ..Self::any(key)
        }
    }

    /// Whether a press of `key` with `modifiers` is this chord.
    pub fn matches(&self, key: Key, modifiers: Modifiers) -> bool {
        self.key == key
            && self.ctrl.matches(modifiers.ctrl)
            && self.shift.matches(modifiers.shift)
            && self.alt.matches(modifiers.alt)
    }
}

/// What a bound key does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// Undo the last step.
    Undo,
    /// Redo the last undone step.
    Redo,
    /// Start moving the selection in the view plane (G).
    Move,
    /// Start rotating the selection about the view axis (R).
    Rotate,
    /// Start scaling the selection about its centre (S).
    Scale,
    /// Select everything (nodes, or the active node's triangles).
    SelectAll,
    /// Deselect everything.
    DeselectAll,
    /// Invert the triangle selection.
    InvertTriangles,
    /// Hide the selected nodes.
    HideSelected,
    /// Show every node.
    ShowAll,
    /// Delete the selected nodes.
    DeleteSelected,
    /// Frame the selection in the pane.
    FrameSelected,
    /// Frame the whole scene in the pane.
    FrameAll,
    /// Measure mode on or off.
    ToggleMeasure,
    /// Leave measure mode.
    StopMeasuring,
    /// The 3D cursor to the origin, and frame all in every pane.
    ResetCursor,
    /// Object / triangle mode.
    ToggleSelectionMode,
    /// Object snapping on or off.
    ToggleSnapping,
    /// Triangle mode: add the connected region under the cursor to the selection.
    SelectLinked,
    /// Triangle mode: grow the selection to whole connected regions.
    GrowToLinked,
    /// Triangle mode: add faces facing like the one under the cursor (anywhere in the
    /// node, or only connected ones).
    SelectSimilar {
        /// Only faces connected to the one under the cursor through similar faces.
        connected: bool,
    },
    /// Triangle mode: grow the selection by one ring.
    GrowSelection,
    /// Triangle mode: shrink the selection by one ring.
    ShrinkSelection,
    /// Triangle mode: the selected triangles become a new node.
    Separate,
    /// Every loose part of the active node becomes a node of its own.
    SeparateLooseParts,
    /// Triangle mode: copy the selected triangles into a new node.
    DuplicateTriangles,
    /// Triangle mode: reverse the winding and normals of the selected triangles.
    FlipTriangles,
    /// Maximise the pane under the cursor, or back to four.
    ToggleMaximised,
    /// The pane shows this axis view.
    View(crate::views::ViewKind),
    /// Orthographic views flip to the opposite one; perspective turns half round.
    FlipView,
    /// Orthographic / perspective projection.
    ToggleProjection,
    /// Orbit one step: (right, up) in steps, each -1, 0 or 1.
    OrbitStep(i8, i8),
    /// Open a file (the window asks for it).
    Open,
    /// Save the document.
    Save,
    /// Save under a new name (the window asks for it).
    SaveAs,
    /// Quit.
    Quit,
}

impl Action {
    /// Whether the window carries this action out (it needs a dialog or the window
    /// itself), not [`crate::EditorState::key`].
    pub fn is_window_action(self) -> bool {
        matches!(
            self,
            Action::Open | Action::Save | Action::SaveAs | Action::Quit
        )
    }
}

/// One row of the Controls window.
#[derive(Debug, Clone, Copy)]
pub struct Control {
    /// What to press, as the user reads it.
    pub input: &'static str,
    /// What it does.
    pub does: &'static str,
    /// The chords the row binds, tried in order (more specific before less).
    pub bindings: &'static [(Chord, Action)],
}

use crate::views::ViewKind as V;

/// Every control of the editor, as the Controls window and the README list them.
pub const CONTROLS: &[Control] = &[
    Control {
        input: "Left click",
        does: "Select the nearest node; again at the same spot: the next one behind",
        bindings: &[],
    },
    Control {
        input: "Shift / Ctrl + click",
        does: "Add to / toggle in the selection",
        bindings: &[],
    },
    Control {
        input: "Left drag",
        does: "Box select (Alt: touching); on a selected node: move it",
        bindings: &[],
    },
    Control {
        input: "Middle or right drag",
        does: "Pan (orthographic), orbit (perspective); Shift: pan",
        bindings: &[],
    },
    Control {
        input: "Wheel",
        does: "Zoom to the cursor",
        bindings: &[],
    },
    Control {
        input: "Shift + right click",
        does: "Place the 3D cursor",
        bindings: &[],
    },
    Control {
        input: "Shift + Tab",
        does: "Object snapping on / off (the Snap menu chooses the kinds)",
        bindings: &[(Chord::shift(Key::Tab), Action::ToggleSnapping)],
    },
    Control {
        input: "Tab",
        does: "Object / triangle mode (triangles of the active node)",
        bindings: &[(Chord::any(Key::Tab), Action::ToggleSelectionMode)],
    },
    Control {
        input: "L / Ctrl+L (triangle mode)",
        does: "Add the connected part under the cursor / grow the selection to whole connected \
               parts (vertices welded by position)",
        bindings: &[
            (Chord::ctrl(Key::Letter('l')), Action::GrowToLinked),
            (Chord::plain(Key::Letter('l')), Action::SelectLinked),
        ],
    },
    Control {
        input: "Shift+G / Ctrl+Shift+G (triangle mode)",
        does: "Add the faces facing like the one under the cursor (within the similarity angle) \
               / only those connected to it",
        bindings: &[
            (
                Chord::ctrl_shift(Key::Letter('g')),
                Action::SelectSimilar { connected: true },
            ),
            (
                Chord::shift(Key::Letter('g')),
                Action::SelectSimilar { connected: false },
            ),
        ],
    },
    Control {
        input: "Ctrl+plus / Ctrl+minus (triangle mode)",
        does: "Grow / shrink the triangle selection by one ring",
        bindings: &[
            (Chord::ctrl(Key::Plus), Action::GrowSelection),
            (Chord::ctrl(Key::Minus), Action::ShrinkSelection),
        ],
    },
    Control {
        input: "P / Shift+P",
        does: "Separate the selected triangles into a new node / every loose part of the active \
               node into a node of its own",
        bindings: &[
            (Chord::shift(Key::Letter('p')), Action::SeparateLooseParts),
            (Chord::any(Key::Letter('p')), Action::Separate),
        ],
    },
    Control {
        input: "Shift+D / Alt+N (triangle mode)",
        does: "Duplicate the selected triangles into a new node / flip their winding and normals",
        bindings: &[
            (Chord::shift(Key::Letter('d')), Action::DuplicateTriangles),
            (Chord::alt(Key::Letter('n')), Action::FlipTriangles),
        ],
    },
    Control {
        input: "G / R / S",
        does: "Move / rotate / scale in the view plane (triangle mode: the selected triangles' \
               vertices); X/Y/Z lock an axis, type a value, Enter or click confirms, Esc or \
               right click cancels",
        bindings: &[
            (Chord::plain(Key::Letter('g')), Action::Move),
            (Chord::plain(Key::Letter('r')), Action::Rotate),
            (Chord::plain(Key::Letter('s')), Action::Scale),
        ],
    },
    Control {
        input: "Ctrl (held)",
        does: "Inverts object snapping; while transforming, snap to the grid / angle / scale \
               steps",
        bindings: &[],
    },
    Control {
        input: "B (while transforming)",
        does: "Pick the base point of a move, or the pivot of a rotation or scale, under the \
               cursor (with snaps); a move then carries it exactly onto the snapped target, in \
               any view",
        bindings: &[],
    },
    Control {
        input: "x,y,z  /  @dx,dy,dz (while moving)",
        does: "Type where the base point (or the node origin) goes, or how far it moves \
               (world coordinates; L: the parent's frame, for vertices the node's); Enter \
               confirms",
        bindings: &[],
    },
    Control {
        input: "A / Alt+A / Ctrl+I",
        does: "Select all / deselect all / invert triangles",
        bindings: &[
            (Chord::alt(Key::Letter('a')), Action::DeselectAll),
            (Chord::plain(Key::Letter('a')), Action::SelectAll),
            (Chord::ctrl(Key::Letter('i')), Action::InvertTriangles),
        ],
    },
    Control {
        input: "H / Alt+H",
        does: "Hide selected / show all",
        bindings: &[
            (Chord::alt(Key::Letter('h')), Action::ShowAll),
            (Chord::any(Key::Letter('h')), Action::HideSelected),
        ],
    },
    Control {
        input: "X / Delete",
        does: "Delete the selected nodes (triangle mode: the selected triangles)",
        bindings: &[
            (Chord::any(Key::Letter('x')), Action::DeleteSelected),
            (Chord::any(Key::Delete), Action::DeleteSelected),
        ],
    },
    Control {
        input: "F / numpad .",
        does: "Frame selected",
        bindings: &[
            (Chord::any(Key::Letter('f')), Action::FrameSelected),
            (Chord::any(Key::Period), Action::FrameSelected),
        ],
    },
    Control {
        input: "Home",
        does: "Frame all",
        bindings: &[(Chord::any(Key::Home), Action::FrameAll)],
    },
    Control {
        input: "7 / 1 / 3 (Ctrl: opposite)",
        does: "Top / front / side view (bottom / back / left)",
        bindings: &[
            (Chord::ctrl(Key::Digit(7)), Action::View(V::Bottom)),
            (Chord::any(Key::Digit(7)), Action::View(V::Top)),
            (Chord::ctrl(Key::Digit(1)), Action::View(V::Back)),
            (Chord::any(Key::Digit(1)), Action::View(V::Front)),
            (Chord::ctrl(Key::Digit(3)), Action::View(V::OppositeSide)),
            (Chord::any(Key::Digit(3)), Action::View(V::Side)),
        ],
    },
    Control {
        input: "5 / 9",
        does: "Orthographic / perspective; flip to the opposite view",
        bindings: &[
            (Chord::any(Key::Digit(5)), Action::ToggleProjection),
            (Chord::any(Key::Digit(9)), Action::FlipView),
        ],
    },
    Control {
        input: "4 6 8 2",
        does: "Orbit in 15 degree steps",
        bindings: &[
            (Chord::any(Key::Digit(4)), Action::OrbitStep(-1, 0)),
            (Chord::any(Key::Digit(6)), Action::OrbitStep(1, 0)),
            (Chord::any(Key::Digit(8)), Action::OrbitStep(0, 1)),
            (Chord::any(Key::Digit(2)), Action::OrbitStep(0, -1)),
        ],
    },
    Control {
        input: "Ctrl+Space",
        does: "Maximise the view under the cursor / back to four views",
        bindings: &[(Chord::ctrl(Key::Space), Action::ToggleMaximised)],
    },
    Control {
        input: "M",
        does: "Measure: click two points",
        bindings: &[
            (Chord::any(Key::Letter('m')), Action::ToggleMeasure),
            (Chord::any(Key::Escape), Action::StopMeasuring),
        ],
    },
    Control {
        input: "Shift+C",
        does: "3D cursor to the origin and frame all",
        bindings: &[(Chord::shift(Key::Letter('c')), Action::ResetCursor)],
    },
    Control {
        input: "Ctrl+Z / Ctrl+Shift+Z",
        does: "Undo / redo",
        bindings: &[
            (Chord::ctrl_shift(Key::Letter('z')), Action::Redo),
            (Chord::ctrl(Key::Letter('z')), Action::Undo),
            (Chord::ctrl(Key::Letter('y')), Action::Redo),
        ],
    },
    Control {
        input: "Ctrl+O / Ctrl+S / Ctrl+Shift+S",
        does: "Open / save / save as (.glb)",
        bindings: &[
            (Chord::ctrl(Key::Letter('o')), Action::Open),
            (Chord::ctrl_shift(Key::Letter('s')), Action::SaveAs),
            (Chord::ctrl_only(Key::Letter('s')), Action::Save),
        ],
    },
    Control {
        input: "Ctrl+Q",
        does: "Quit",
        bindings: &[(Chord::ctrl(Key::Letter('q')), Action::Quit)],
    },
    Control {
        input: "Drop a file",
        does: "Open it",
        bindings: &[],
    },
];

/// The action a key press is bound to in [`CONTROLS`]: the first matching chord, rows
/// in order.
pub fn action_for(key: Key, modifiers: Modifiers) -> Option<Action> {
    CONTROLS
        .iter()
        .flat_map(|control| control.bindings)
        .find(|(chord, _)| chord.matches(key, modifiers))
        .map(|&(_, action)| action)
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALT: Modifiers = Modifiers::ALT;
    const CTRL_SHIFT: Modifiers = Modifiers::CTRL_SHIFT;

    #[test]
    fn specific_chords_win_over_general_ones() {
        let z = Key::Letter('z');
        assert_eq!(action_for(z, Modifiers::CTRL), Some(Action::Undo));
        assert_eq!(action_for(z, CTRL_SHIFT), Some(Action::Redo));
        let s = Key::Letter('s');
        assert_eq!(action_for(s, Modifiers::NONE), Some(Action::Scale));
        assert_eq!(action_for(s, Modifiers::CTRL), Some(Action::Save));
        assert_eq!(action_for(s, CTRL_SHIFT), Some(Action::SaveAs));
        let a = Key::Letter('a');
        assert_eq!(action_for(a, Modifiers::NONE), Some(Action::SelectAll));
        assert_eq!(action_for(a, ALT), Some(Action::DeselectAll));
        assert_eq!(action_for(a, Modifiers::CTRL), None);
        assert_eq!(
            action_for(Key::Digit(7), Modifiers::CTRL),
            Some(Action::View(V::Bottom))
        );
        assert_eq!(
            action_for(Key::Digit(7), Modifiers::NONE),
            Some(Action::View(V::Top))
        );
        assert_eq!(action_for(Key::Letter('q'), Modifiers::NONE), None);
    }

    #[test]
    fn no_chord_is_bound_twice_to_different_actions_unreachably() {
        // A chord that a row before it already covers entirely would never fire.
        let all: Vec<(Chord, Action)> = CONTROLS
            .iter()
            .flat_map(|c| c.bindings.iter().copied())
            .collect();
        let modifier_sets = (0..8).map(|bits| Modifiers {
            shift: bits & 1 != 0,
            ctrl: bits & 2 != 0,
            alt: bits & 4 != 0,
        });
        let modifier_sets: Vec<Modifiers> = modifier_sets.collect();
        for (index, (chord, action)) in all.iter().enumerate() {
            let reachable = modifier_sets
                .iter()
                .any(|&m| chord.matches(chord.key, m) && action_for(chord.key, m) == Some(*action));
            assert!(
                reachable,
                "binding {index} ({chord:?} -> {action:?}) never fires"
            );
        }
    }

    #[test]
    fn every_row_has_a_label() {
        for control in CONTROLS {
            assert!(!control.input.is_empty() && !control.does.is_empty());
        }
    }
}
