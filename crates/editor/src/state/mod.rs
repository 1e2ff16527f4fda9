//! The editor's whole state and every action a user can take on it, without a window:
//! the window layer (crate `ui`) turns mouse and keyboard input into calls here and draws
//! what this holds, so that everything a user does is tested in plain Rust.

use crate::views::ViewMode;
use std::collections::HashSet;

use glam::{DVec2, DVec3};
use riss_math::{Camera, DAabb, Plane, Projection, Ray, Viewport};
use riss_scene::selection::{RectMode, SelectMode, TriangleSelection};
use riss_scene::{Hit, NodeId, PickOptions, Scene};

use crate::history::{Document, Edit, History};
use crate::inspect::{Measure, MeasurePoint, PickReport};
use crate::selection::{ClickCycler, SelectOp, apply_click, apply_many, nodes_in_rect};
use crate::transform_tool::{AxisLock, Snap, ToolKind, TransformTool};
use crate::views::LAYOUT_2X2;
use crate::views::ViewKind;
use crate::views::{ViewState, sync_linked};

pub use crate::keys::{Key, Modifiers};

mod edits;
mod keys;
mod navigation;
mod picking;
mod snapping;
mod tools;
mod triangles;

pub use snapping::{SnapMarker, SnapSettings};

pub use navigation::{fit_depth, point_on_view_plane};

/// What the user selects with clicks and boxes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SelectionMode {
    /// Whole nodes.
    #[default]
    Objects,
    /// Triangles of the active node.
    Triangles,
}

/// What a left drag in a view does (the toolbar's choice; G/R/S work whatever it is).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DragTool {
    /// Box select (dragging a selected node still moves it).
    #[default]
    Select,
    /// Move the selection.
    Move,
    /// Rotate the selection about its centre.
    Rotate,
    /// Scale the selection about its centre.
    Scale,
}

/// How serious a message to the user is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MessageLevel {
    /// Something happened as asked (saved, loaded).
    Info,
    /// Something could not be done; nothing was lost.
    Error,
}

/// A message for the user, shown as a toast.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Message {
    /// Info or error.
    pub level: MessageLevel,
    /// The complete text (names the file or the thing that failed).
    pub text: String,
}

/// One of the four viewports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pane {
    /// Its camera and view kind.
    pub view: ViewState,
    /// Shaded, wireframe or x-ray.
    pub mode: ViewMode,
    /// How far the section plane has moved into the model along the view direction: 0
    /// shows everything, 1 cuts everything away.
    pub section: f64,
    /// The pane's size at the last layout, in points: the window's logical pixels, the
    /// units of every cursor position the editor is given (the views render at points
    /// times the window's pixels per point).
    pub size: DVec2,
}

impl Pane {
    /// The pane's viewport, in points (origin top-left).
    pub fn viewport(&self) -> Viewport {
        Viewport::new(0.0, 0.0, self.size.x.max(1.0), self.size.y.max(1.0))
    }
}

/// What lies under the mouse cursor.
#[derive(Debug, Clone, PartialEq)]
pub struct HoverInfo {
    /// The pane under the cursor.
    pub pane: usize,
    /// The cursor in the pane's points.
    pub point: DVec2,
    /// The cursor on the view plane through the camera's centre, world coordinates.
    pub world_on_plane: DVec3,
    /// The node under the cursor, its path and the hit point in its local coordinates.
    pub node: Option<(NodeId, String, DVec3)>,
    /// The surface point under the cursor in world coordinates.
    pub hit_world: Option<DVec3>,
    /// The triangle under the cursor (triangle mode, active node only).
    pub triangle: Option<(NodeId, u32)>,
}

/// A transform in progress: the tool, and whether a drag (not a key) started it.
#[derive(Debug, Clone)]
struct ActiveTool {
    tool: TransformTool,
    pane: usize,
    from_drag: bool,
    last_cursor: DVec2,
    snapping: bool,
    /// Set when the tool moves the vertices of selected triangles instead of nodes.
    vertices: Option<tools::VertexDrag>,
}

/// The whole editor, without a window.
#[derive(Debug)]
pub struct EditorState {
    /// The scene and its node selection.
    pub doc: Document,
    /// Undo and redo.
    pub history: History,
    /// The four viewports: top left, top right, bottom left, bottom right.
    pub panes: [Pane; 4],
    /// The maximised pane, if one fills the view area.
    pub maximised: Option<usize>,
    /// Whether the orthographic views keep their shared axes aligned.
    pub linked_views: bool,
    /// Objects or triangles.
    pub mode: SelectionMode,
    /// What a left drag does.
    pub drag_tool: DragTool,
    /// The last pick, as the inspector shows it.
    pub pick: Option<PickReport>,
    /// What lies under the cursor.
    pub hover: Option<HoverInfo>,
    /// The 3D cursor (world), drawn as a crosshair in every view.
    pub cursor_3d: DVec3,
    /// Two picked points and their distance.
    pub measure: Measure,
    /// Whether clicks add measure points instead of selecting.
    pub measuring: bool,
    /// Grid, angle and scale steps used while Ctrl is held.
    pub snap: Snap,
    /// Object snapping: master switch, kinds, tolerance.
    pub snapping: SnapSettings,
    /// Decimals shown in the inspector and status bar.
    pub precision: usize,
    /// What the last triangle operation noted (its node got its own copy of a shared
    /// mesh), for the status bar; cleared by the next one.
    geometry_note: Option<String>,
    /// Select similar: the most degrees a face's normal may differ from the picked one's.
    pub similar_degrees: f64,
    /// Whether Ctrl is held (inverts object snapping, turns step snapping on).
    ctrl_held: bool,
    /// The object snap under the cursor while a point is wanted.
    snap_marker: Option<SnapMarker>,
    cycler: ClickCycler,
    /// The pane of the last click: the cycler's points are that pane's.
    cycler_pane: Option<usize>,
    laid_out: [bool; 4],
    tool: Option<ActiveTool>,
    messages: Vec<Message>,
    revision: u64,
    scene_generation: u64,
    saved_state: Option<u64>,
    content_revision: u64,
}

impl EditorState {
    /// An editor on `scene`, every view framing it; `size` is the first guess of a pane's
    /// size in points (layout corrects it).
    pub fn new(scene: Scene) -> Self {
        let size = DVec2::new(640.0, 400.0);
        let bounds = scene.visible_world_aabb();
        let panes = LAYOUT_2X2.map(|kind| Pane {
            view: ViewState::framed(kind, bounds, size.x as u32, size.y as u32),
            mode: ViewMode::Shaded,
            section: 0.0,
            size,
        });
        Self {
            doc: Document::new(scene),
            history: History::new(),
            panes,
            maximised: None,
            linked_views: true,
            mode: SelectionMode::Objects,
            drag_tool: DragTool::Select,
            pick: None,
            hover: None,
            cursor_3d: DVec3::ZERO,
            measure: Measure::default(),
            measuring: false,
            snap: Snap {
                grid_step: 1.0,
                angle_step_degrees: 15.0,
                scale_step: 0.1,
            },
            snapping: SnapSettings::default(),
            precision: 4,
            similar_degrees: 5.0,
            geometry_note: None,
            ctrl_held: false,
            snap_marker: None,
            cycler: ClickCycler::new(),
            cycler_pane: None,
            laid_out: [false; 4],
            tool: None,
            messages: Vec::new(),
            revision: 1,
            scene_generation: 1,
            saved_state: Some(0),
            content_revision: 0,
        }
    }

    /// Replaces the document with a newly opened scene: history, selections and picks
    /// start over and every view frames the new scene (view kinds and modes stay).
    pub fn replace_scene(&mut self, scene: Scene) {
        self.doc = Document::new(scene);
        self.history = History::new();
        self.pick = None;
        self.hover = None;
        self.measure.clear();
        self.tool = None;
        self.cycler.reset();
        self.scene_generation += 1;
        self.content_revision = 0;
        self.saved_state = Some(0);
        for index in 0..4 {
            self.frame_all(index);
        }
        self.touch();
    }

    /// Increases whenever anything visible changed (views redraw when it moved on).
    pub fn revision(&self) -> u64 {
        self.revision
    }

    /// Increases when the document is replaced (the GPU meshes are uploaded again).
    pub fn scene_generation(&self) -> u64 {
        self.scene_generation
    }

    /// Whether the scene has changes that are not saved.
    pub fn is_dirty(&self) -> bool {
        self.saved_state != Some(self.history.scene_state())
    }

    /// Records that the scene as it is now was saved.
    pub fn mark_saved(&mut self) {
        self.saved_state = Some(self.history.scene_state());
    }

    /// Records that the scene differs from its file (a recovered autosave).
    pub fn mark_unsaved(&mut self) {
        self.saved_state = None;
        self.touch();
    }

    /// Increases with every change of the scene's content (for autosave).
    pub fn content_revision(&self) -> u64 {
        self.content_revision
    }

    fn touch(&mut self) {
        self.revision += 1;
        // Whatever changed (a part moved, a view turned), every camera's depth range keeps
        // the whole visible scene: nothing moved in front of the near plane is clipped.
        let bounds = self.doc.scene.visible_world_aabb();
        if !bounds.is_empty() {
            for pane in &mut self.panes {
                fit_depth(&mut pane.view.camera, &bounds);
            }
        }
    }

    fn scene_changed(&mut self) {
        self.content_revision += 1;
        self.touch();
    }

    /// Queues a message for the user.
    pub fn message(&mut self, level: MessageLevel, text: impl Into<String>) {
        self.messages.push(Message {
            level,
            text: text.into(),
        });
    }

    /// Takes the queued messages (the window shows them as toasts).
    pub fn take_messages(&mut self) -> Vec<Message> {
        std::mem::take(&mut self.messages)
    }

    /// The active node: the last selected one (triangle mode works inside it).
    pub fn active_node(&self) -> Option<NodeId> {
        self.doc.selected.last().copied()
    }

    /// Sets a pane's size in points from the layout, keeping the visible height of
    /// orthographic views (the width follows the aspect).
    pub fn set_pane_size(&mut self, pane: usize, size: DVec2) {
        let size = size.max(DVec2::ONE);
        let Some(p) = self.panes.get_mut(pane) else {
            return;
        };
        if p.size != size {
            p.size = size;
            self.touch();
        }
        // The first real size: frame the scene for it (the start guessed a size).
        if !self.laid_out[pane] {
            self.laid_out[pane] = true;
            self.frame_all(pane);
        }
    }
}
