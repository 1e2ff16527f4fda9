//! The editor's whole state and every action a user can take on it, without a window:
//! the window layer (crate `ui`) turns mouse and keyboard input into calls here and draws
//! what this holds, so that everything a user does is tested in plain Rust.

use glam::{DVec2, DVec3};
use riss_math::{Camera, DAabb, Plane, Projection, Ray, Viewport};
use riss_render::RenderMode;
use riss_scene::selection::{RectMode, SelectMode, TriangleSelection};
use riss_scene::{Hit, NodeId, PickOptions, Scene};

use super::history::{Document, Edit, History};
use super::inspect::{Measure, MeasurePoint, PickReport};
use super::selection::{ClickCycler, SelectOp, apply_click, apply_many, nodes_in_rect};
use super::transform_tool::{AxisLock, Snap, ToolKind, TransformTool};
use super::view::{ViewState, sync_linked};
use crate::render_cmd::LAYOUT_2X2;
use crate::views::ViewKind;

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
    /// `-` (negates a typed value).
    Minus,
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
    pub mode: RenderMode,
    /// How far the section plane has moved into the model along the view direction: 0
    /// shows everything, 1 cuts everything away.
    pub section: f64,
    /// The viewport's size in pixels at the last layout.
    pub size: DVec2,
}

impl Pane {
    /// The pane's viewport (its own pixel coordinates, origin top-left).
    pub fn viewport(&self) -> Viewport {
        Viewport::new(0.0, 0.0, self.size.x.max(1.0), self.size.y.max(1.0))
    }
}

/// What lies under the mouse cursor.
#[derive(Debug, Clone, PartialEq)]
pub struct HoverInfo {
    /// The pane under the cursor.
    pub pane: usize,
    /// The cursor in the pane's pixels.
    pub pixel: DVec2,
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
    /// Decimals shown in the inspector and status bar.
    pub precision: usize,
    cycler: ClickCycler,
    /// The pane of the last click: the cycler's pixels are that pane's.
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
    /// pixel size (layout corrects it).
    pub fn new(scene: Scene) -> Self {
        let size = DVec2::new(640.0, 400.0);
        let bounds = scene.visible_world_aabb();
        let panes = LAYOUT_2X2.map(|kind| Pane {
            view: ViewState::framed(kind, bounds, size.x as u32, size.y as u32),
            mode: RenderMode::Shaded,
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
            precision: 4,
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

    /// Sets a pane's pixel size from the layout, keeping the visible height of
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

    // ----- views -----------------------------------------------------------------

    /// The section plane of a pane, or `None` when its slider is at 0. The plane is
    /// perpendicular to the view direction, `section` of the way through the visible
    /// scene's depth, and faces the viewer: what lies in front of it is cut away.
    pub fn section_plane(&self, pane: usize) -> Option<Plane> {
        let p = self.panes.get(pane)?;
        if !(p.section > 0.0) {
            return None;
        }
        let forward = p.view.camera.forward().ok()?;
        let bounds = self.doc.scene.visible_world_aabb();
        if bounds.is_empty() {
            return None;
        }
        let (mut near, mut far) = (f64::INFINITY, f64::NEG_INFINITY);
        for corner in bounds.corners() {
            let d = corner.dot(forward);
            near = near.min(d);
            far = far.max(d);
        }
        let depth = near + p.section.clamp(0.0, 1.0) * (far - near);
        Plane::from_normal_point(-forward, forward * depth).ok()
    }

    /// Sets a pane's section (clamped to 0..=1).
    pub fn set_section(&mut self, pane: usize, section: f64) {
        if let Some(p) = self.panes.get_mut(pane) {
            let section = if section.is_finite() {
                section.clamp(0.0, 1.0)
            } else {
                0.0
            };
            if p.section != section {
                p.section = section;
                self.touch();
            }
        }
    }

    /// Sets a pane's render mode (shaded, wireframe, x-ray).
    pub fn set_render_mode(&mut self, pane: usize, mode: RenderMode) {
        if let Some(p) = self.panes.get_mut(pane)
            && p.mode != mode
        {
            p.mode = mode;
            self.touch();
        }
    }

    /// Pick options of a pane: its section plane.
    pub fn pick_options(&self, pane: usize) -> PickOptions {
        PickOptions {
            clip_plane: self.section_plane(pane),
            ..PickOptions::default()
        }
    }

    /// The world ray through a pixel of a pane.
    pub fn ray(&self, pane: usize, pixel: DVec2) -> Option<Ray> {
        let p = self.panes.get(pane)?;
        p.view.camera.pick_ray(&p.viewport(), pixel).ok()
    }

    fn after_navigation(&mut self, pane: usize) {
        if self.linked_views {
            let source = self.panes[pane];
            let viewport = source.viewport();
            let mut others: Vec<(&mut ViewState, Viewport)> = Vec::new();
            for (index, p) in self.panes.iter_mut().enumerate() {
                if index != pane {
                    let vp = p.viewport();
                    others.push((&mut p.view, vp));
                }
            }
            sync_linked(&source.view, &viewport, &mut others);
        }
        self.touch();
    }

    /// Pans a pane by a cursor motion in pixels.
    pub fn pan(&mut self, pane: usize, delta: DVec2) {
        let Some(p) = self.panes.get_mut(pane) else {
            return;
        };
        let viewport = p.viewport();
        p.view.pan(delta, &viewport);
        self.after_navigation(pane);
    }

    /// Zooms a pane about the cursor (`factor` > 1 zooms in).
    pub fn zoom(&mut self, pane: usize, cursor: DVec2, factor: f64) {
        let Some(p) = self.panes.get_mut(pane) else {
            return;
        };
        let viewport = p.viewport();
        p.view.zoom_at(cursor, factor, &viewport);
        self.after_navigation(pane);
    }

    /// Orbits a perspective pane (axis views do not orbit).
    pub fn orbit(&mut self, pane: usize, delta: DVec2) {
        let Some(p) = self.panes.get_mut(pane) else {
            return;
        };
        p.view.orbit(delta);
        self.touch();
    }

    /// Frames `bounds` in a pane, keeping its view direction (and projection).
    fn frame_bounds(&mut self, pane: usize, bounds: DAabb) {
        // The near and far planes must hold the whole visible scene, not only the framed
        // part: what lies in front of or behind it stays drawn and pickable.
        let depth_bounds = bounds.union(&self.doc.scene.visible_world_aabb());
        let Some(p) = self.panes.get_mut(pane) else {
            return;
        };
        let (w, h) = (p.size.x as u32, p.size.y as u32);
        let kind = p.view.kind;
        let framed = ViewState::framed(kind, bounds, w, h);
        if kind == ViewKind::Perspective {
            // Keep the user's orbit: move along the current direction to the framing
            // distance.
            let direction = p.view.camera.forward().unwrap_or(DVec3::NEG_Z);
            let distance = framed.camera.eye.distance(framed.camera.center);
            let mut camera = framed.camera;
            camera.eye = camera.center - direction * distance;
            camera.up = p.view.camera.up;
            if let Projection::Orthographic { .. } = p.view.camera.projection {
                camera = user_ortho(&camera, distance, &depth_bounds);
            } else if let Projection::Perspective { near, far, .. } = &mut camera.projection {
                // Only what lies in front of the eye can be kept; the near plane stays a
                // little in front of it.
                let (mut closest, mut farthest) = (f64::INFINITY, f64::NEG_INFINITY);
                for corner in depth_bounds.corners() {
                    let d = (corner - camera.eye).dot(direction);
                    closest = closest.min(d);
                    farthest = farthest.max(d);
                }
                *far = far.max(farthest * crate::views::FRAME_MARGIN);
                *near = near.min(closest.max(distance * 0.01));
            }
            p.view.camera = camera;
        } else {
            // Framed on the part, with the depth range of the part and the scene: the eye
            // moves back along the view direction to where framing both would put it.
            let mut view = framed;
            let all = ViewState::framed(kind, depth_bounds, w, h);
            let forward = kind.direction();
            view.camera.eye += forward * (all.camera.eye - view.camera.eye).dot(forward);
            if let (
                Projection::Orthographic { near, far, .. },
                Projection::Orthographic {
                    near: all_near,
                    far: all_far,
                    ..
                },
            ) = (&mut view.camera.projection, all.camera.projection)
            {
                *near = all_near;
                *far = all_far;
            }
            p.view = view;
        }
        self.after_navigation(pane);
    }

    /// Frames the visible scene in a pane (Home).
    pub fn frame_all(&mut self, pane: usize) {
        let bounds = self.doc.scene.visible_world_aabb();
        self.frame_bounds(pane, bounds);
    }

    /// Frames the selection in a pane (F, numpad `.`): the selected triangles in
    /// triangle mode, else the selected nodes' subtrees; frames all without a selection.
    pub fn frame_selected(&mut self, pane: usize) {
        let bounds = self.selection_bounds();
        if bounds.is_empty() {
            self.frame_all(pane);
        } else {
            self.frame_bounds(pane, bounds);
        }
    }

    /// World box of what is selected (triangles in triangle mode, else nodes).
    pub fn selection_bounds(&self) -> DAabb {
        let scene = &self.doc.scene;
        let mut bounds = DAabb::EMPTY;
        if self.mode == SelectionMode::Triangles {
            for node_id in self.doc.triangles.nodes() {
                let (Some(node), Some(set)) =
                    (scene.node(node_id), self.doc.triangles.get(node_id))
                else {
                    continue;
                };
                let Some(mesh) = node.mesh().and_then(|m| scene.mesh(m)) else {
                    continue;
                };
                let world = node.world_from_local();
                for t in set.iter() {
                    if (t as usize) < mesh.triangle_count() {
                        for c in mesh.triangle_vertices(t as usize) {
                            bounds = bounds.including(world.transform_point3(c));
                        }
                    }
                }
            }
            if !bounds.is_empty() {
                return bounds;
            }
        }
        for &id in &self.doc.selected {
            if let Some(node) = scene.node(id) {
                let b = node.subtree_aabb();
                if b.is_empty() {
                    bounds = bounds.including(node.world_from_local().translation);
                } else {
                    bounds = bounds.union(&b);
                }
            }
        }
        bounds
    }

    /// Switches a pane to another view kind (flip to bottom/back/left, or perspective),
    /// framing the scene in it.
    pub fn set_view_kind(&mut self, pane: usize, kind: ViewKind) {
        let Some(p) = self.panes.get_mut(pane) else {
            return;
        };
        if p.view.kind == kind {
            return;
        }
        let centre = p.view.camera.center;
        let (w, h) = (p.size.x as u32, p.size.y as u32);
        let bounds = self.doc.scene.visible_world_aabb();
        let mut view = ViewState::framed(kind, bounds, w, h);
        // Keep what the user looked at and how large it appeared.
        // Along the screen axes only: the depth keeps the framed near and far planes.
        let forward = view.camera.forward().unwrap_or(DVec3::NEG_Z);
        let shift = centre - view.camera.center;
        let shift = shift - forward * shift.dot(forward);
        if kind.is_orthographic() && p.view.kind.is_orthographic() {
            view.camera.eye += shift;
            view.camera.center += shift;
            if let (
                Projection::Orthographic { height, .. },
                Projection::Orthographic { height: old, .. },
            ) = (&mut view.camera.projection, p.view.camera.projection)
            {
                *height = old;
            }
        }
        p.view = view;
        self.after_navigation(pane);
    }

    /// Numpad 5: switches a pane between orthographic and perspective projection, looking
    /// the same way. An axis view becomes a free (orbiting) view, as in Blender.
    pub fn toggle_projection(&mut self, pane: usize) {
        let Some(p) = self.panes.get_mut(pane) else {
            return;
        };
        let camera = p.view.camera;
        let bounds = self.doc.scene.visible_world_aabb();
        let fovy = crate::views::PERSPECTIVE_FOVY;
        p.view.camera = match camera.projection {
            Projection::Orthographic { height, .. } => {
                // The distance at which the perspective view shows the same height.
                let distance = (height * 0.5 / (fovy * 0.5).tan()).max(1e-9);
                let forward = camera.forward().unwrap_or(DVec3::NEG_Z);
                Camera {
                    eye: camera.center - forward * distance,
                    projection: Projection::Perspective {
                        fovy,
                        near: distance * 0.01,
                        far: distance * 100.0,
                    },
                    ..camera
                }
            }
            Projection::Perspective { .. } => {
                user_ortho(&camera, camera.eye.distance(camera.center), &bounds)
            }
        };
        p.view.kind = ViewKind::Perspective;
        self.touch();
    }

    /// Turns a perspective pane in 15 degree steps (numpad 4/6/8/2).
    pub fn orbit_step(&mut self, pane: usize, right: f64, up: f64) {
        // `orbit` turns 0.005 radians per pixel; 15 degrees is about 52.36 pixels.
        let pixels = 15f64.to_radians() / 0.005;
        self.orbit(pane, DVec2::new(right * pixels, -up * pixels));
    }

    /// Maximises a pane or returns to the 2x2 layout (Ctrl+Space); cameras stay.
    pub fn toggle_maximised(&mut self, pane: usize) {
        self.maximised = match self.maximised {
            Some(_) => None,
            None => Some(pane.min(3)),
        };
        self.touch();
    }

    /// Turns linked orthographic views on or off (on aligns them to the first axis view).
    pub fn set_linked_views(&mut self, linked: bool) {
        self.linked_views = linked;
        if linked {
            // Aligning to the first axis view fixes only the axes it shares; two other
            // views may share one it does not (top and side share Z, which front does not
            // show), so each axis view in turn passes its axes on. A view aligned once
            // keeps its coordinates: the later passes copy equal values.
            for index in 0..self.panes.len() {
                if self.panes[index].view.kind.is_orthographic() {
                    self.after_navigation(index);
                }
            }
        }
        self.touch();
    }

    // ----- hover and picking --------------------------------------------------------

    /// Updates what lies under the cursor (status bar; hovered triangle in triangle mode).
    pub fn hover(&mut self, pane: usize, pixel: DVec2) {
        let Some(ray) = self.ray(pane, pixel) else {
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
            pixel,
            world_on_plane,
            hit_world: hit.as_ref().map(|h| h.point_world),
            node: hit.map(|h| (h.node, h.path, h.point_local)),
            triangle,
        });
        if old_triangle != triangle {
            self.touch();
        }
        if self.tool.is_some() {
            self.tool_update(pixel);
        }
    }

    /// The cursor left the views.
    pub fn hover_none(&mut self) {
        if self.hover.as_ref().is_some_and(|h| h.triangle.is_some()) {
            self.touch();
        }
        self.hover = None;
    }

    /// Every hit along the ray through a pixel, nearest first.
    pub fn hits(&self, pane: usize, pixel: DVec2) -> Vec<Hit> {
        let Some(ray) = self.ray(pane, pixel) else {
            return Vec::new();
        };
        self.doc.scene.pick_all(&ray, &self.pick_options(pane))
    }

    fn report(&mut self, pane: usize, pixel: DVec2, hit: &Hit) {
        let origin = self.ray(pane, pixel).map(|r| r.origin());
        self.pick = Some(PickReport::new(&self.doc.scene, hit, origin));
        self.touch();
    }

    /// A left click in a pane: measures, selects triangles or selects nodes (the
    /// nearest; again at the same spot, the next one behind; Shift adds, Ctrl toggles).
    pub fn click(&mut self, pane: usize, pixel: DVec2, modifiers: Modifiers) {
        if self.tool.is_some() {
            self.tool_confirm();
            return;
        }
        let hits = self.hits(pane, pixel);
        if self.measuring {
            if let Some(hit) = hits.first() {
                self.measure.add(MeasurePoint {
                    world: hit.point_world,
                    node_path: hit.path.clone(),
                });
                let hit = hit.clone();
                self.report(pane, pixel, &hit);
            }
            return;
        }
        if self.mode == SelectionMode::Triangles
            && let Some(active) = self.active_node()
        {
            let Some(ray) = self.ray(pane, pixel) else {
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
                    self.report(pane, pixel, &hit);
                }
                None if mode == SelectMode::Replace => self.doc.triangles.clear_node(active),
                None => {}
            }
            self.record_triangle_selection(before);
            return;
        }
        // The same pixel in another pane is another spot: start at the nearest there.
        if self.cycler_pane != Some(pane) {
            self.cycler.reset();
            self.cycler_pane = Some(pane);
        }
        let clicked = self.cycler.click(pixel, &hits);
        if let Some(node) = clicked
            && let Some(hit) = hits.iter().find(|h| h.node == node).cloned()
        {
            self.report(pane, pixel, &hit);
        }
        let after = apply_click(&self.doc.selected, clicked, modifiers.select_op());
        self.set_selection(after);
    }

    /// Places the 3D cursor (Shift+right click): on the surface under the pixel, or on
    /// the view plane keeping the cursor's depth along the view direction.
    pub fn place_cursor(&mut self, pane: usize, pixel: DVec2) {
        let Some(ray) = self.ray(pane, pixel) else {
            return;
        };
        if let Some(hit) = self.doc.scene.pick_with(&ray, &self.pick_options(pane)) {
            self.cursor_3d = hit.point_world;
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
            let visible_only = p.mode != RenderMode::XRay;
            self.doc.triangles.select_in_rect(
                &self.doc.scene,
                active,
                &p.view.camera,
                &viewport,
                a,
                b,
                RectMode::Touching,
                visible_only,
                &options,
                select_mode(modifiers),
            );
            self.record_triangle_selection(before);
            return;
        }
        let chosen = nodes_in_rect(&self.doc.scene, &p.view.camera, &viewport, a, b, rect_mode);
        let after = apply_many(&self.doc.selected, &chosen, modifiers.select_op());
        self.set_selection(after);
    }

    fn record_triangle_selection(&mut self, before: TriangleSelection) {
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

    fn triangle_count(&self, node: NodeId) -> usize {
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

    // ----- edits --------------------------------------------------------------------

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
        let Ok(before) = super::history::Placement::of(scene, node) else {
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
        let after = super::history::Placement {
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

    // ----- transform tools ------------------------------------------------------------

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
        self.tool = Some(ActiveTool {
            tool,
            pane,
            from_drag,
            last_cursor: cursor,
            snapping: false,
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

    /// Moves the tool in progress to a cursor position (pixels of its pane).
    pub fn tool_update(&mut self, cursor: DVec2) {
        let Some(active) = &mut self.tool else {
            return;
        };
        active.last_cursor = cursor;
        let snap = active.snapping.then_some(self.snap);
        let updates = active.tool.update(cursor, snap);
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
        for (node, original) in active.tool.cancel() {
            let _ = self.doc.scene.set_local_transform(node, original);
        }
        self.touch();
    }

    // ----- keys -----------------------------------------------------------------------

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

fn select_mode(modifiers: Modifiers) -> SelectMode {
    match modifiers.select_op() {
        SelectOp::Replace => SelectMode::Replace,
        SelectOp::Add => SelectMode::Add,
        SelectOp::Toggle => SelectMode::Toggle,
    }
}

/// The orthographic camera that shows, at the centre, what a perspective camera at
/// `distance` from its centre showed (Blender's "user orthographic"). The eye moves back
/// so that near and far bracket `bounds` as [`crate::views::frame_all`]'s axis views do.
fn user_ortho(camera: &Camera, distance: f64, bounds: &DAabb) -> Camera {
    let fovy = match camera.projection {
        Projection::Perspective { fovy, .. } => fovy,
        Projection::Orthographic { .. } => crate::views::PERSPECTIVE_FOVY,
    };
    let height = 2.0 * distance * (fovy * 0.5).tan();
    let forward = camera.forward().unwrap_or(DVec3::NEG_Z);
    let radius = if bounds.is_empty() {
        1.0
    } else {
        (bounds.size().length() * 0.5 + bounds.center().distance(camera.center)).max(1e-9)
    };
    Camera {
        eye: camera.center - forward * 2.0 * radius,
        center: camera.center,
        up: camera.up,
        projection: Projection::Orthographic {
            height,
            near: 0.9 * radius,
            far: 3.1 * radius,
        },
    }
}

/// Sets a camera's depth range around `bounds` without changing what it shows: an
/// orthographic eye moves along the view direction to two bounding radii before the box
/// (near and far at 0.9 and 3.1 radii, as [`crate::views::frame_all`] has them); a
/// perspective eye stays and near and far bracket the box (near stays positive).
pub fn fit_depth(camera: &mut Camera, bounds: &DAabb) {
    let Ok(forward) = camera.forward() else {
        return;
    };
    let radius = (bounds.size().length() * 0.5).max(1e-9);
    let centre = bounds.center();
    match &mut camera.projection {
        Projection::Orthographic { near, far, .. } => {
            // The box centre's depth in front of the camera centre; the eye stays behind
            // the camera centre (orbiting turns the eye about it).
            let ahead = (centre - camera.center).dot(forward);
            let back = (2.0 * radius - ahead).max(0.1 * radius);
            let distance = ahead + back;
            camera.eye = camera.center - forward * back;
            *near = distance - 1.1 * radius;
            *far = distance + 1.1 * radius;
        }
        Projection::Perspective { near, far, .. } => {
            let depth = (centre - camera.eye).dot(forward);
            let new_far = (depth + 1.1 * radius).max(1e-6);
            *far = new_far;
            *near = (depth - 1.1 * radius).max(new_far * 1e-5);
        }
    }
}

/// Where a pick ray crosses the plane through the camera's centre perpendicular to its
/// view direction.
pub fn point_on_view_plane(camera: &Camera, ray: &Ray) -> DVec3 {
    let forward = camera.forward().unwrap_or(DVec3::NEG_Z);
    let denominator = ray.direction().dot(forward);
    if denominator.abs() < 1e-12 {
        return ray.origin();
    }
    let t = (camera.center - ray.origin()).dot(forward) / denominator;
    ray.origin() + ray.direction() * t
}
