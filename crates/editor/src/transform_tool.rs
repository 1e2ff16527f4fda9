//! Blender-style modal transforms (G / R / S): the selected nodes follow the cursor in
//! the plane of the view the tool started in, optionally locked to one world axis, with
//! a typed value replacing the cursor and optional snapping.
//!
//! The tool keeps every node's original local transform and computes each new one from
//! the originals and the current cursor, never from the previous update, so that moving
//! the cursor back returns exactly to the start and cancelling is exact.

use std::cell::Cell;
use std::collections::HashSet;

use glam::{DAffine3, DMat3, DQuat, DVec2, DVec3};
use riss_math::{DAabb, Projection, Viewport};
use riss_scene::{NodeId, Scene, Transform};

use super::inspect::format_scalar;
use crate::views::ViewState;

/// Below this length of a locked axis's image on the screen (a unit vector's, so it is
/// the sine of the angle to the view direction) the axis counts as pointing at the
/// viewer, and vertical cursor motion moves along it instead.
const HIDDEN_AXIS: f64 = 1e-3;

/// Relative difference under which a decomposed scale or rotation is replaced by the
/// original one, so that repeated rotations or moves do not drift by rounding.
const SETTLE: f64 = 1e-12;

/// The longest typed value (characters); more digits than f64 holds mean nothing.
const MAX_TYPED: usize = 24;

/// What the tool does to the nodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ToolKind {
    /// Translate (G).
    Move,
    /// Rotate about the pivot (R).
    Rotate,
    /// Scale about the pivot (S).
    Scale,
}

impl ToolKind {
    /// The name shown in the status bar.
    pub fn name(self) -> &'static str {
        match self {
            ToolKind::Move => "Move",
            ToolKind::Rotate => "Rotate",
            ToolKind::Scale => "Scale",
        }
    }
}

/// A constraint to one world axis (X, Y, Z keys while transforming).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum AxisLock {
    /// No constraint: the view plane (rotation about the view direction).
    #[default]
    Free,
    /// World X only.
    X,
    /// World Y only.
    Y,
    /// World Z only.
    Z,
}

impl AxisLock {
    /// The world axis, `None` for [`AxisLock::Free`].
    pub fn axis(self) -> Option<DVec3> {
        match self {
            AxisLock::Free => None,
            AxisLock::X => Some(DVec3::X),
            AxisLock::Y => Some(DVec3::Y),
            AxisLock::Z => Some(DVec3::Z),
        }
    }

    /// `X`, `Y`, `Z`, or empty for free.
    pub fn name(self) -> &'static str {
        match self {
            AxisLock::Free => "",
            AxisLock::X => "X",
            AxisLock::Y => "Y",
            AxisLock::Z => "Z",
        }
    }
}

/// Snapping steps (used while Ctrl is held). A step that is not a positive finite
/// number turns snapping of that quantity off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Snap {
    /// Each world component of a move is rounded to a multiple of this (world units).
    pub grid_step: f64,
    /// Rotation angles are rounded to a multiple of this (degrees).
    pub angle_step_degrees: f64,
    /// Scale factors are rounded to a multiple of this.
    pub scale_step: f64,
}

/// `x` rounded to a multiple of `step`; unchanged when `step` is not positive and finite.
fn round_to(x: f64, step: f64) -> f64 {
    if step > 0.0 && step.is_finite() {
        (x / step).round() * step
    } else {
        x
    }
}

/// One node the tool moves.
#[derive(Debug, Clone, Copy)]
struct Entry {
    node: NodeId,
    /// parent_from_local at the start.
    original: Transform,
    /// world_from_local at the start.
    world_from_local: DAffine3,
    /// The inverse of the parent's world_from_local (identity for a root).
    parent_from_world: DAffine3,
}

/// How far the tool has gone: the one number (or vector) that the status bar shows and
/// that determines every node's new transform.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Amount {
    /// World translation.
    Move(DVec3),
    /// Degrees about the rotation axis ([`TransformTool::rotation_axis`]).
    Rotate(f64),
    /// Factor (uniform, or along the locked axis).
    Scale(f64),
}

/// A move, rotate or scale in progress.
#[derive(Debug, Clone)]
pub struct TransformTool {
    kind: ToolKind,
    lock: AxisLock,
    entries: Vec<Entry>,
    pivot_in_world: DVec3,
    pivot_on_screen: DVec2,
    start_cursor: DVec2,
    /// World direction of screen right, screen up and the view direction (unit).
    screen_right: DVec3,
    screen_up: DVec3,
    view_direction: DVec3,
    /// World units per pixel at the pivot's depth.
    units_per_pixel: f64,
    typed: String,
    typed_negative: bool,
    /// The base point of a move (B), world: a snapped target carries it onto the target,
    /// and typed absolute coordinates place it.
    base: Option<DVec3>,
    /// Whether typed coordinates are in the first node's parent frame (for points, in
    /// [`TransformTool::points_frame`]) instead of world.
    typed_in_parent: bool,
    /// For a tool on points: world_from_local of the node they belong to, the frame typed
    /// coordinates use after L.
    points_frame: Option<DAffine3>,
    /// The amount of the last [`TransformTool::update`], so that the status bar can
    /// show it without being handed the cursor again.
    last: Cell<Option<Amount>>,
}

impl TransformTool {
    /// Starts a tool on `nodes` in `view` (shown in `viewport`) with the cursor at
    /// `cursor` (pixels, top-left origin). Dead ids, repeated ids, nodes whose parent
    /// cannot be inverted (a zero scale above them) and nodes with an ancestor in the
    /// list (which moves them already) are left out; `None` if no node is left.
    ///
    /// The pivot is the centre of the union of the nodes' world boxes, a node without
    /// geometry counting as its world origin.
    pub fn begin(
        kind: ToolKind,
        scene: &Scene,
        nodes: &[NodeId],
        view: &ViewState,
        viewport: &Viewport,
        cursor: DVec2,
    ) -> Option<Self> {
        let listed: HashSet<NodeId> = nodes
            .iter()
            .copied()
            .filter(|&id| scene.node(id).is_some())
            .collect();
        let mut seen = HashSet::new();
        let mut entries = Vec::new();
        let mut bounds = DAabb::EMPTY;
        for &id in nodes {
            let Some(node) = scene.node(id) else {
                continue;
            };
            if !seen.insert(id) {
                continue;
            }
            let mut above = node.parent();
            let mut covered = false;
            while let Some(p) = above {
                if listed.contains(&p) {
                    covered = true;
                    break;
                }
                above = scene.node(p).and_then(|n| n.parent());
            }
            if covered {
                continue;
            }
            let parent_from_world = match node.parent() {
                None => DAffine3::IDENTITY,
                Some(p) => match scene.node(p).and_then(|n| n.local_from_world()) {
                    Some(m) => m,
                    None => continue,
                },
            };
            let world_from_local = node.world_from_local();
            let world_box = node.world_aabb();
            bounds = if world_box.is_empty() {
                bounds.including(world_from_local.translation)
            } else {
                bounds.union(&world_box)
            };
            entries.push(Entry {
                node: id,
                original: *node.local_transform(),
                world_from_local,
                parent_from_world,
            });
        }
        if entries.is_empty() {
            return None;
        }
        Some(Self::with_entries(
            kind, entries, bounds, view, viewport, cursor,
        ))
    }

    /// Starts a tool on points rather than nodes (the vertices of selected triangles):
    /// the pivot is the centre of `bounds` (world), which is also the reference point a
    /// snapped target carries unless a base point is picked. The caller applies
    /// [`TransformTool::world_change`] to its points after every update.
    pub fn begin_on_points(
        kind: ToolKind,
        bounds: DAabb,
        view: &ViewState,
        viewport: &Viewport,
        cursor: DVec2,
    ) -> Self {
        Self::with_entries(kind, Vec::new(), bounds, view, viewport, cursor)
    }

    fn with_entries(
        kind: ToolKind,
        entries: Vec<Entry>,
        bounds: DAabb,
        view: &ViewState,
        viewport: &Viewport,
        cursor: DVec2,
    ) -> Self {
        let pivot_in_world = if bounds.is_empty() {
            DVec3::ZERO
        } else {
            bounds.center()
        };

        let camera = &view.camera;
        let (screen_right, screen_up, view_direction) = view.screen_axes().unwrap_or((
            view.kind.screen_right(),
            view.kind.screen_up(),
            view.kind.direction(),
        ));

        // In perspective the pivot's depth sets the scale, so the nodes keep up with the
        // cursor; behind the eye (or in ortho) the view's own scale is used.
        let depth = (pivot_in_world - camera.eye).dot(view_direction);
        let units_per_pixel = match camera.projection {
            Projection::Perspective { fovy, .. } if depth > 0.0 => {
                2.0 * (fovy * 0.5).tan() * depth / viewport.height
            }
            _ => view.units_per_pixel(viewport),
        };

        let centre = DVec2::new(
            viewport.x + viewport.width * 0.5,
            viewport.y + viewport.height * 0.5,
        );
        let behind = !camera.is_orthographic() && depth <= 0.0;
        let pivot_on_screen = camera
            .project_to_pixel(pivot_in_world, viewport)
            .map(|window| window.truncate())
            .filter(|_| !behind)
            .unwrap_or(centre);

        Self {
            kind,
            lock: AxisLock::Free,
            entries,
            pivot_in_world,
            pivot_on_screen,
            start_cursor: cursor,
            screen_right,
            screen_up,
            view_direction,
            units_per_pixel,
            typed: String::new(),
            typed_negative: false,
            base: None,
            typed_in_parent: false,
            points_frame: None,
            last: Cell::new(None),
        }
    }

    /// For a tool on points: the frame (world_from_local of their node) that typed
    /// coordinates are in after L toggles it.
    pub fn set_points_frame(&mut self, world_from_local: DAffine3) {
        self.points_frame = Some(world_from_local);
    }

    /// The world-space change of the last update (identity before the first): what the
    /// tool does to every point it moves. A move is a translation; a rotation turns about
    /// the pivot; a scale scales about it (along the locked axis only, when locked).
    pub fn world_change(&self) -> DAffine3 {
        let pivot = self.pivot_in_world;
        match self.last.get() {
            None => DAffine3::IDENTITY,
            Some(Amount::Move(delta)) => DAffine3::from_translation(delta),
            Some(Amount::Rotate(degrees)) => about(
                pivot,
                DMat3::from_quat(DQuat::from_axis_angle(
                    self.rotation_axis(),
                    degrees.to_radians(),
                )),
            ),
            Some(Amount::Scale(factor)) => match self.lock.axis() {
                None => about(pivot, DMat3::from_diagonal(DVec3::splat(factor))),
                Some(axis) => about(
                    pivot,
                    DMat3::IDENTITY
                        + DMat3::from_cols(axis * axis.x, axis * axis.y, axis * axis.z)
                            * (factor - 1.0),
                ),
            },
        }
    }

    /// Move, rotate or scale.
    pub fn kind(&self) -> ToolKind {
        self.kind
    }

    /// The axis constraint.
    pub fn lock(&self) -> AxisLock {
        self.lock
    }

    /// The pivot (world): the centre of the nodes' bounds at the start.
    pub fn pivot_world(&self) -> DVec3 {
        self.pivot_in_world
    }

    /// The pivot's position on the screen (pixels), which rotation and scale measure
    /// the cursor from.
    pub fn pivot_on_screen(&self) -> DVec2 {
        self.pivot_on_screen
    }

    /// World units per pixel at the pivot.
    pub fn units_per_pixel(&self) -> f64 {
        self.units_per_pixel
    }

    /// The nodes the tool moves (after leaving out the ones listed in
    /// [`TransformTool::begin`]).
    pub fn nodes(&self) -> Vec<NodeId> {
        self.entries.iter().map(|e| e.node).collect()
    }

    /// The base point of a move, if one was picked.
    pub fn base(&self) -> Option<DVec3> {
        self.base
    }

    /// Sets the base point of a move and measures the cursor's motion from `cursor` on.
    pub fn set_base(&mut self, base: DVec3, cursor: DVec2) {
        self.base = Some(base);
        self.start_cursor = cursor;
    }

    /// Switches typed coordinates between world coordinates and the first node's parent
    /// frame (L while moving).
    pub fn toggle_typed_frame(&mut self) {
        self.typed_in_parent = !self.typed_in_parent;
    }

    /// Whether typed coordinates are in the parent frame.
    pub fn typed_in_parent(&self) -> bool {
        self.typed_in_parent
    }

    /// Moves the pivot of a rotation or scale (B with a snap): `pivot_on_screen` is its
    /// pixel in the tool's pane. The start cursor stays, so the angle or factor is still
    /// measured from where the tool started.
    pub fn set_pivot(&mut self, pivot: DVec3, pivot_on_screen: DVec2) {
        self.pivot_in_world = pivot;
        self.pivot_on_screen = pivot_on_screen;
    }

    /// Measures the cursor's motion from `cursor` on (a start cursor moved onto a snap).
    pub fn set_start_cursor(&mut self, cursor: DVec2) {
        self.start_cursor = cursor;
    }

    /// What a snapped target or typed absolute coordinates move: the base point, or the
    /// first node's origin without one.
    pub fn reference_point(&self) -> DVec3 {
        self.base.unwrap_or_else(|| {
            self.entries
                .first()
                .map_or(self.pivot_in_world, |e| e.world_from_local.translation)
        })
    }

    /// The new transforms for a move that carries the reference point
    /// ([`TransformTool::reference_point`]) onto `target` (world): the whole 3D difference,
    /// or only its component along the locked axis. Snapped targets go through here, so
    /// that a vertex of the moved part lands exactly on the vertex snapped to.
    pub fn update_to_target(&self, target: DVec3) -> Vec<(NodeId, Transform)> {
        let mut delta = target - self.reference_point();
        if let Some(axis) = self.lock.axis() {
            delta = axis * delta.dot(axis);
        }
        self.apply_amount(Amount::Move(delta))
    }

    /// Locks to an axis; asking for the locked axis again frees it (as in Blender).
    pub fn set_lock(&mut self, lock: AxisLock) {
        self.lock = if lock == self.lock {
            AxisLock::Free
        } else {
            lock
        };
    }

    /// Types a character of a numeric value: digits, one `.`, and `-`, which toggles
    /// the sign wherever it is typed. Returns whether the character was taken.
    pub fn type_char(&mut self, c: char) -> bool {
        // Coordinates (`x,y,z`, `@dx,dy,dz`) for a move: every character is literal.
        let vector = self.kind == ToolKind::Move && self.typed_is_vector();
        if self.kind == ToolKind::Move && matches!(c, ',' | '@') && !vector {
            if c == '@' && (self.typed_negative || !self.typed.is_empty()) {
                return false;
            }
            // The sign typed so far becomes part of the first coordinate.
            if self.typed_negative {
                self.typed.insert(0, '-');
                self.typed_negative = false;
            }
            self.typed.push(c);
            return true;
        }
        if vector {
            let fits = self.typed.len() < 3 * MAX_TYPED + 3;
            let ok = matches!(c, '0'..='9' | '.' | '-' | ',' | 'e' | 'E' | '+');
            if ok && fits && !(c == ',' && self.typed.matches(',').count() >= 2) {
                self.typed.push(c);
                return true;
            }
            return false;
        }
        match c {
            '-' => {
                self.typed_negative = !self.typed_negative;
                true
            }
            '0'..='9' | '.' if self.typed.len() < MAX_TYPED => {
                if c == '.' && self.typed.contains('.') {
                    return false;
                }
                self.typed.push(c);
                true
            }
            _ => false,
        }
    }

    /// Deletes the last typed character; with none left, drops the minus sign.
    pub fn backspace(&mut self) {
        if self.typed.pop().is_none() {
            self.typed_negative = false;
        }
    }

    /// The typed text as shown while typing (`-1.5`).
    pub fn typed_text(&self) -> String {
        let sign = if self.typed_negative { "-" } else { "" };
        format!("{sign}{}", self.typed)
    }

    /// Whether the typed text is coordinates (`x,y,z` or `@dx,dy,dz`).
    fn typed_is_vector(&self) -> bool {
        self.typed.contains(',') || self.typed.starts_with('@')
    }

    /// Typed coordinates, once complete: `x,y,z` (absolute, world) or `@dx,dy,dz`
    /// (relative, world; Rhino's syntax), as (relative, vector).
    pub fn typed_vector(&self) -> Option<(bool, DVec3)> {
        if !self.typed_is_vector() {
            return None;
        }
        let (relative, rest) = match self.typed.strip_prefix('@') {
            Some(rest) => (true, rest),
            None => (false, self.typed.as_str()),
        };
        let parts: Vec<f64> = rest
            .split(',')
            .map(|p| p.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .ok()?;
        let [x, y, z] = parts[..] else {
            return None;
        };
        let v = DVec3::new(x, y, z);
        v.is_finite().then_some((relative, v))
    }

    /// The typed value, once it is a number (`-` alone or `.` alone is not yet).
    /// Units for a move, degrees for a rotation, the factor for a scale.
    pub fn typed_value(&self) -> Option<f64> {
        if self.typed_is_vector() {
            return None;
        }
        let value: f64 = self.typed.parse().ok()?;
        Some(if self.typed_negative { -value } else { value })
    }

    /// The axis a rotation turns about: the locked world axis, or the view direction
    /// pointing at the viewer, so that a positive angle turns counter-clockwise as seen.
    fn rotation_axis(&self) -> DVec3 {
        self.lock.axis().unwrap_or(-self.view_direction)
    }

    /// The amount for a cursor position: the typed value if there is one (not
    /// snapped: it is what the user asked for), else from the cursor, snapped.
    fn amount(&self, cursor: DVec2, snap: Option<Snap>) -> Amount {
        let axis = self.lock.axis();
        if self.kind == ToolKind::Move
            && let Some((relative, v)) = self.typed_vector()
        {
            // In the parent frame: a position of the parent's space, or a displacement
            // along its axes (scaled by it), taken to world.
            let world_from_parent = match (self.typed_in_parent, self.points_frame) {
                (false, _) => DAffine3::IDENTITY,
                (true, Some(frame)) => frame,
                (true, None) => self
                    .entries
                    .first()
                    .map_or(DAffine3::IDENTITY, |e| e.parent_from_world.inverse()),
            };
            let delta = if relative {
                world_from_parent.transform_vector3(v)
            } else {
                world_from_parent.transform_point3(v) - self.reference_point()
            };
            return Amount::Move(delta);
        }
        if let Some(v) = self.typed_value() {
            return match self.kind {
                ToolKind::Move => Amount::Move(axis.unwrap_or(self.screen_right) * v),
                ToolKind::Rotate => Amount::Rotate(v),
                ToolKind::Scale => Amount::Scale(v),
            };
        }
        match self.kind {
            ToolKind::Move => {
                let d = cursor - self.start_cursor;
                let free = (d.x * self.screen_right - d.y * self.screen_up) * self.units_per_pixel;
                let mut delta = match axis {
                    None => free,
                    Some(a) => {
                        let on_screen = DVec2::new(a.dot(self.screen_right), a.dot(self.screen_up));
                        if on_screen.length() < HIDDEN_AXIS {
                            // The axis points at the viewer: cursor up moves along it.
                            a * (-d.y * self.units_per_pixel)
                        } else {
                            a * free.dot(a)
                        }
                    }
                };
                if let Some(s) = snap {
                    delta = DVec3::new(
                        round_to(delta.x, s.grid_step),
                        round_to(delta.y, s.grid_step),
                        round_to(delta.z, s.grid_step),
                    );
                }
                Amount::Move(delta)
            }
            ToolKind::Rotate => {
                // Pixels are y down; flip y so that counter-clockwise on screen is positive.
                let flip = |v: DVec2| DVec2::new(v.x, -v.y);
                let from = flip(self.start_cursor - self.pivot_on_screen);
                let to = flip(cursor - self.pivot_on_screen);
                let screen_angle = if from.length_squared() > 0.0 && to.length_squared() > 0.0 {
                    from.perp_dot(to).atan2(from.dot(to))
                } else {
                    0.0
                };
                // About a locked axis pointing away from the viewer, a counter-clockwise
                // drag is a negative angle about that axis.
                let sign = if self.rotation_axis().dot(-self.view_direction) < -1e-9 {
                    -1.0
                } else {
                    1.0
                };
                let mut degrees = sign * screen_angle.to_degrees();
                if let Some(s) = snap {
                    degrees = round_to(degrees, s.angle_step_degrees);
                }
                Amount::Rotate(degrees)
            }
            ToolKind::Scale => {
                let start = (self.start_cursor - self.pivot_on_screen).length();
                let now = (cursor - self.pivot_on_screen).length();
                let mut factor = if start > 0.0 { now / start } else { 1.0 };
                if let Some(s) = snap {
                    factor = round_to(factor, s.scale_step);
                }
                Amount::Scale(factor)
            }
        }
    }

    /// The new local transforms of every node for a cursor position (pixels of the
    /// view the tool started in), with snapping if `snap` is given.
    ///
    /// - Move: the cursor's motion in the view plane; locked, only its component along
    ///   the axis (vertical cursor motion if the axis points at the viewer). A typed
    ///   value moves that many units along the locked axis or, free, along screen right.
    /// - Rotate: the angle the cursor turned about the pivot on the screen, about the
    ///   view direction or the locked axis; a typed value is degrees.
    /// - Scale: the cursor's distance from the pivot over its distance at the start;
    ///   free scales uniformly, locked only along the world axis. A node whose local
    ///   axes are not aligned with the world then gets a sheared matrix, of which it
    ///   keeps the nearest translation-rotation-scale. A locked scale by zero leaves the
    ///   nodes as they were: a collapsed matrix has no rotation to recover.
    ///
    /// A node whose result would not be finite keeps its original transform, so the
    /// scene never refuses an update.
    pub fn update(&self, cursor: DVec2, snap: Option<Snap>) -> Vec<(NodeId, Transform)> {
        self.apply_amount(self.amount(cursor, snap))
    }

    /// Whether typed input decides the amount (the cursor and snaps then do not).
    pub fn is_typed(&self) -> bool {
        self.typed_value().is_some() || self.typed_vector().is_some()
    }

    fn apply_amount(&self, amount: Amount) -> Vec<(NodeId, Transform)> {
        self.last.set(Some(amount));
        self.entries
            .iter()
            .map(|e| {
                let t = self
                    .apply(e, amount)
                    .filter(Transform::is_finite)
                    .unwrap_or(e.original);
                (e.node, t)
            })
            .collect()
    }

    /// The original local transforms (to put back on cancel, or as the undo "before").
    pub fn cancel(&self) -> Vec<(NodeId, Transform)> {
        self.entries.iter().map(|e| (e.node, e.original)).collect()
    }

    /// One node's new local transform; `None` when it is not defined (a singular
    /// matrix).
    fn apply(&self, e: &Entry, amount: Amount) -> Option<Transform> {
        let pivot = self.pivot_in_world;
        match amount {
            Amount::Move(delta) => {
                if delta == DVec3::ZERO {
                    return Some(e.original);
                }
                let mut t = e.original;
                t.translation += e.parent_from_world.transform_vector3(delta);
                Some(t)
            }
            Amount::Rotate(degrees) => {
                if degrees == 0.0 {
                    return Some(e.original);
                }
                let turn = DQuat::from_axis_angle(self.rotation_axis(), degrees.to_radians());
                let world = about(pivot, DMat3::from_quat(turn)) * e.world_from_local;
                Some(self.local_from(e, &world))
            }
            Amount::Scale(factor) => {
                if factor == 1.0 {
                    return Some(e.original);
                }
                match self.lock.axis() {
                    None => {
                        let origin = e.world_from_local.translation;
                        let moved = pivot + (origin - pivot) * factor;
                        Some(Transform {
                            translation: e.parent_from_world.transform_point3(moved),
                            rotation: e.original.rotation,
                            scale: e.original.scale * factor,
                        })
                    }
                    Some(axis) => {
                        // Scale 1 across the axis and `factor` along it.
                        let along = DMat3::IDENTITY
                            + DMat3::from_cols(axis * axis.x, axis * axis.y, axis * axis.z)
                                * (factor - 1.0);
                        let world = about(pivot, along) * e.world_from_local;
                        if world.matrix3.determinant() == 0.0 {
                            // Collapsed: no rotation can be recovered from the matrix.
                            return None;
                        }
                        Some(self.local_from(e, &world))
                    }
                }
            }
        }
    }

    /// The local transform that puts a node at `world` (world_from_local), with scale
    /// and rotation components that differ from the original only by rounding kept as
    /// they were.
    fn local_from(&self, e: &Entry, world: &DAffine3) -> Transform {
        let mut t = Transform::from_affine(&(e.parent_from_world * *world));
        let close = |a: f64, b: f64| (a - b).abs() <= SETTLE * a.abs().max(b.abs());
        for i in 0..3 {
            if close(t.scale[i], e.original.scale[i]) {
                t.scale[i] = e.original.scale[i];
            }
        }
        let q = e.original.rotation;
        if t.rotation.abs_diff_eq(q, SETTLE) || t.rotation.abs_diff_eq(-q, SETTLE) {
            t.rotation = q;
        }
        t
    }

    /// The status bar text: "Move X 1.250", "Move 1.000, 0.000, 0.000", "Rotate 45.0°",
    /// "Rotate Z -90.0°", "Scale 2.000". It shows the typed value if there is one, else
    /// the last update's amount.
    pub fn status_text(&self) -> String {
        let amount = if self.is_typed() {
            self.amount(self.start_cursor, None)
        } else {
            self.last.get().unwrap_or(match self.kind {
                ToolKind::Move => Amount::Move(DVec3::ZERO),
                ToolKind::Rotate => Amount::Rotate(0.0),
                ToolKind::Scale => Amount::Scale(1.0),
            })
        };
        let name = if self.typed_in_parent && self.kind == ToolKind::Move {
            "Move (parent frame)"
        } else {
            self.kind.name()
        };
        let axis = self.lock.name();
        let prefix = if axis.is_empty() {
            name.to_owned()
        } else {
            format!("{name} {axis}")
        };
        match amount {
            Amount::Move(delta) => match self.lock.axis() {
                Some(a) => format!("{prefix} {}", format_scalar(delta.dot(a), 3)),
                None => format!(
                    "{prefix} {}, {}, {}",
                    format_scalar(delta.x, 3),
                    format_scalar(delta.y, 3),
                    format_scalar(delta.z, 3)
                ),
            },
            Amount::Rotate(degrees) => format!("{prefix} {}°", format_scalar(degrees, 1)),
            Amount::Scale(factor) => format!("{prefix} {}", format_scalar(factor, 3)),
        }
    }
}

/// T(pivot) * M * T(-pivot): the linear map `m` applied about `pivot`.
fn about(pivot: DVec3, m: DMat3) -> DAffine3 {
    DAffine3 {
        matrix3: m,
        translation: pivot - m * pivot,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::views::ViewKind;
    use riss_math::Camera;

    const EPS: f64 = 1e-9;

    /// An axis view with 0.01 world units per pixel in a 800 x 600 viewport, centred on
    /// the origin.
    fn axis_view(kind: ViewKind) -> (ViewState, Viewport) {
        let view = ViewState {
            kind,
            camera: Camera {
                eye: -10.0 * kind.direction(),
                center: DVec3::ZERO,
                up: kind.up(),
                projection: Projection::Orthographic {
                    shear: DVec2::ZERO,
                    height: 6.0,
                    near: 0.1,
                    far: 100.0,
                },
            },
        };
        (view, Viewport::full(800.0, 600.0))
    }

    fn root(scene: &mut Scene, name: &str, translation: DVec3) -> NodeId {
        scene
            .add_node(None, name, Transform::from_translation(translation), None)
            .unwrap()
    }

    fn begin(kind: ToolKind, scene: &Scene, nodes: &[NodeId], view: ViewKind) -> TransformTool {
        let (view, viewport) = axis_view(view);
        TransformTool::begin(
            kind,
            scene,
            nodes,
            &view,
            &viewport,
            DVec2::new(400.0, 300.0),
        )
        .unwrap()
    }

    fn only(updates: &[(NodeId, Transform)], id: NodeId) -> Transform {
        updates.iter().find(|(n, _)| *n == id).unwrap().1
    }

    fn cursor(dx: f64, dy: f64) -> DVec2 {
        DVec2::new(400.0 + dx, 300.0 + dy)
    }

    #[test]
    fn move_in_the_top_view_follows_the_screen_axes() {
        let mut scene = Scene::new();
        let a = root(&mut scene, "a", DVec3::new(1.0, 2.0, 3.0));
        let (view, viewport) = axis_view(ViewKind::Top);
        let tool = begin(ToolKind::Move, &scene, &[a], ViewKind::Top);
        let upp = view.units_per_pixel(&viewport);
        assert!((tool.units_per_pixel() - upp).abs() < 1e-15);
        let t = only(&tool.update(cursor(10.0, 0.0), None), a);
        assert!(
            t.translation
                .abs_diff_eq(DVec3::new(1.0 + 10.0 * upp, 2.0, 3.0), EPS)
        );
        // Top: screen up is -Z, so the cursor going down moves towards +Z.
        let t = only(&tool.update(cursor(0.0, 20.0), None), a);
        assert!(
            t.translation
                .abs_diff_eq(DVec3::new(1.0, 2.0, 3.0 + 20.0 * upp), EPS)
        );
        assert_eq!(t.rotation, DQuat::IDENTITY);
        assert_eq!(t.scale, DVec3::ONE);
        assert_eq!(tool.status_text(), "Move 0.000, 0.000, 0.200");
        // Back at the start is exactly the start.
        assert_eq!(tool.update(cursor(0.0, 0.0), None), tool.cancel());
    }

    #[test]
    fn a_child_of_a_rotated_scaled_parent_moves_by_the_world_delta() {
        let mut scene = Scene::new();
        let parent = scene
            .add_node(
                None,
                "parent",
                Transform {
                    translation: DVec3::new(5.0, -1.0, 2.0),
                    rotation: DQuat::from_rotation_z(std::f64::consts::FRAC_PI_2),
                    scale: DVec3::splat(2.0),
                },
                None,
            )
            .unwrap();
        let child = scene
            .add_node(
                Some(parent),
                "child",
                Transform::from_translation(DVec3::new(1.0, 0.5, 0.0)),
                None,
            )
            .unwrap();
        let before = scene.node(child).unwrap().world_from_local().translation;
        let tool = begin(ToolKind::Move, &scene, &[child], ViewKind::Front);
        // Front: right +X, up +Y; 30 px right, 40 px up at 0.01 units per pixel.
        let t = only(&tool.update(cursor(30.0, -40.0), None), child);
        scene.set_local_transform(child, t).unwrap();
        let after = scene.node(child).unwrap().world_from_local().translation;
        assert!((after - before).abs_diff_eq(DVec3::new(0.3, 0.4, 0.0), EPS));
        // The local delta is the world delta in the parent's frame: /2, turned -90°.
        let local_delta = t.translation - DVec3::new(1.0, 0.5, 0.0);
        assert!(local_delta.abs_diff_eq(DVec3::new(0.2, -0.15, 0.0), EPS));
    }

    #[test]
    fn a_locked_move_keeps_one_world_axis() {
        let mut scene = Scene::new();
        let a = root(&mut scene, "a", DVec3::ZERO);
        let mut tool = begin(ToolKind::Move, &scene, &[a], ViewKind::Front);
        tool.set_lock(AxisLock::X);
        assert_eq!(tool.lock(), AxisLock::X);
        let t = only(&tool.update(cursor(10.0, -20.0), None), a);
        assert!(t.translation.abs_diff_eq(DVec3::new(0.1, 0.0, 0.0), EPS));
        assert_eq!(tool.status_text(), "Move X 0.100");
        tool.set_lock(AxisLock::Y);
        let t = only(&tool.update(cursor(10.0, -20.0), None), a);
        assert!(t.translation.abs_diff_eq(DVec3::new(0.0, 0.2, 0.0), EPS));
        // Z points at the viewer of the front view: the cursor's upward motion moves it.
        tool.set_lock(AxisLock::Z);
        let t = only(&tool.update(cursor(10.0, -20.0), None), a);
        assert!(t.translation.abs_diff_eq(DVec3::new(0.0, 0.0, 0.2), EPS));
        // The same axis again frees it.
        tool.set_lock(AxisLock::Z);
        assert_eq!(tool.lock(), AxisLock::Free);
        let t = only(&tool.update(cursor(10.0, -20.0), None), a);
        assert!(t.translation.abs_diff_eq(DVec3::new(0.1, 0.2, 0.0), EPS));
    }

    #[test]
    fn a_typed_value_replaces_the_cursor() {
        let mut scene = Scene::new();
        let a = root(&mut scene, "a", DVec3::new(1.0, 1.0, 1.0));
        let mut tool = begin(ToolKind::Move, &scene, &[a], ViewKind::Side);
        assert_eq!(tool.typed_value(), None);
        assert!(tool.type_char('-'));
        assert_eq!(tool.typed_value(), None, "a sign alone is no number yet");
        for c in "1.5".chars() {
            assert!(tool.type_char(c));
        }
        assert!(!tool.type_char('.'), "only one decimal point");
        assert!(!tool.type_char('x'));
        assert_eq!(tool.typed_text(), "-1.5");
        assert_eq!(tool.typed_value(), Some(-1.5));
        // Free: along screen right, which is -Z in the side view.
        let t = only(&tool.update(cursor(123.0, 45.0), None), a);
        assert!(t.translation.abs_diff_eq(DVec3::new(1.0, 1.0, 2.5), EPS));
        tool.set_lock(AxisLock::Y);
        let t = only(&tool.update(cursor(123.0, 45.0), None), a);
        assert!(t.translation.abs_diff_eq(DVec3::new(1.0, -0.5, 1.0), EPS));
        assert_eq!(tool.status_text(), "Move Y -1.500");
        // '-' toggles the sign back; backspace removes digits, then the sign.
        tool.type_char('-');
        assert_eq!(tool.typed_value(), Some(1.5));
        tool.backspace();
        assert_eq!(tool.typed_value(), Some(1.0));
        tool.backspace();
        tool.backspace();
        assert_eq!(tool.typed_value(), None);
        // With nothing typed the cursor counts again (Side: up is +Y).
        let t = only(&tool.update(cursor(0.0, -50.0), None), a);
        assert!(t.translation.abs_diff_eq(DVec3::new(1.0, 1.5, 1.0), EPS));
    }

    #[test]
    fn snapping_rounds_the_world_delta() {
        let mut scene = Scene::new();
        let a = root(&mut scene, "a", DVec3::new(0.1, 0.0, 0.0));
        let tool = begin(ToolKind::Move, &scene, &[a], ViewKind::Front);
        let snap = Snap {
            grid_step: 0.25,
            angle_step_degrees: 15.0,
            scale_step: 0.5,
        };
        // (0.37, 0.13) rounds to (0.25, 0.25); the node's offset from the grid stays.
        let t = only(&tool.update(cursor(37.0, -13.0), Some(snap)), a);
        assert!(t.translation.abs_diff_eq(DVec3::new(0.35, 0.25, 0.0), EPS));
        let t = only(&tool.update(cursor(37.0, -13.0), None), a);
        assert!(t.translation.abs_diff_eq(DVec3::new(0.47, 0.13, 0.0), EPS));
        // A step of zero turns snapping off.
        let off = Snap {
            grid_step: 0.0,
            ..snap
        };
        let t = only(&tool.update(cursor(37.0, -13.0), Some(off)), a);
        assert!(t.translation.abs_diff_eq(DVec3::new(0.47, 0.13, 0.0), EPS));
    }

    /// Two meshless roots at pivot -/+ (1, 0, 0), so the pivot is `centre`.
    fn pair(scene: &mut Scene, centre: DVec3) -> (NodeId, NodeId) {
        let a = root(scene, "a", centre - DVec3::X);
        let b = root(scene, "b", centre + DVec3::X);
        (a, b)
    }

    #[test]
    fn a_typed_rotation_turns_about_the_view_axis_counter_clockwise() {
        let centre = DVec3::new(0.5, -0.25, 0.75);
        for (view, b_after) in [
            // Front: +Z points at the viewer, so +X turns to +Y.
            (ViewKind::Front, DVec3::Y),
            // Top: +Y points at the viewer, so +X (screen right) turns to -Z (screen up).
            (ViewKind::Top, DVec3::NEG_Z),
        ] {
            let mut scene = Scene::new();
            let (a, b) = pair(&mut scene, centre);
            let mut tool = begin(ToolKind::Rotate, &scene, &[a, b], view);
            assert!(tool.pivot_world().abs_diff_eq(centre, EPS));
            for c in "90".chars() {
                tool.type_char(c);
            }
            let updates = tool.update(cursor(5.0, 5.0), None);
            assert_eq!(tool.status_text(), "Rotate 90.0°");
            let tb = only(&updates, b);
            let ta = only(&updates, a);
            assert!(tb.translation.abs_diff_eq(centre + b_after, EPS), "{view}");
            assert!(ta.translation.abs_diff_eq(centre - b_after, EPS), "{view}");
            // The node turns with its position: its local +X now points along b_after.
            assert!((tb.rotation * DVec3::X).abs_diff_eq(b_after, EPS), "{view}");
            assert_eq!(tb.scale, DVec3::ONE);
        }
        // In every axis view a quarter turn takes screen right to screen up.
        for view in ViewKind::ALL.into_iter().filter(|v| v.is_orthographic()) {
            let mut scene = Scene::new();
            let right = view.screen_right();
            let a = root(&mut scene, "a", centre - right);
            let b = root(&mut scene, "b", centre + right);
            let mut tool = begin(ToolKind::Rotate, &scene, &[a, b], view);
            tool.type_char('9');
            tool.type_char('0');
            let tb = only(&tool.update(cursor(0.0, 0.0), None), b);
            assert!(
                tb.translation.abs_diff_eq(centre + view.screen_up(), EPS),
                "{view}: {}",
                tb.translation
            );
        }
    }

    #[test]
    fn dragging_a_quarter_circle_rotates_ninety_degrees() {
        let mut scene = Scene::new();
        let (a, b) = pair(&mut scene, DVec3::ZERO);
        let (view, viewport) = axis_view(ViewKind::Front);
        // The pivot (the origin) is at the viewport's centre; start to its right.
        let start = DVec2::new(500.0, 300.0);
        let tool = TransformTool::begin(ToolKind::Rotate, &scene, &[a, b], &view, &viewport, start)
            .unwrap();
        assert!(
            tool.pivot_on_screen()
                .abs_diff_eq(DVec2::new(400.0, 300.0), 1e-9)
        );
        // Counter-clockwise on screen: from the right of the pivot to above it.
        let updates = tool.update(DVec2::new(400.0, 220.0), None);
        assert_eq!(tool.status_text(), "Rotate 90.0°");
        assert!(only(&updates, b).translation.abs_diff_eq(DVec3::Y, EPS));
        // Clockwise is negative.
        let updates = tool.update(DVec2::new(400.0, 390.0), None);
        assert_eq!(tool.status_text(), "Rotate -90.0°");
        assert!(only(&updates, b).translation.abs_diff_eq(DVec3::NEG_Y, EPS));
        // Snapping to 15° rounds 40° to 45°.
        let snap = Snap {
            grid_step: 1.0,
            angle_step_degrees: 15.0,
            scale_step: 0.1,
        };
        let angle = 40f64.to_radians();
        let c = DVec2::new(400.0 + 100.0 * angle.cos(), 300.0 - 100.0 * angle.sin());
        tool.update(c, Some(snap));
        assert_eq!(tool.status_text(), "Rotate 45.0°");
        tool.update(c, None);
        assert_eq!(tool.status_text(), "Rotate 40.0°");
    }

    #[test]
    fn a_locked_rotation_turns_about_the_world_axis() {
        // Back view: -Z points at the viewer. A counter-clockwise drag is a turn about
        // -Z, i.e. a negative angle about the locked +Z.
        let mut scene = Scene::new();
        let (a, b) = pair(&mut scene, DVec3::ZERO);
        let (view, viewport) = axis_view(ViewKind::Back);
        let start = DVec2::new(500.0, 300.0);
        let mut tool =
            TransformTool::begin(ToolKind::Rotate, &scene, &[a, b], &view, &viewport, start)
                .unwrap();
        tool.set_lock(AxisLock::Z);
        let updates = tool.update(DVec2::new(400.0, 200.0), None);
        assert_eq!(tool.status_text(), "Rotate Z -90.0°");
        assert!(only(&updates, b).translation.abs_diff_eq(DVec3::NEG_Y, EPS));
        // A typed angle is about the axis itself: +90 about +Y takes +X to -Z.
        tool.set_lock(AxisLock::Y);
        tool.type_char('9');
        tool.type_char('0');
        let updates = tool.update(DVec2::new(400.0, 200.0), None);
        assert!(only(&updates, b).translation.abs_diff_eq(DVec3::NEG_Z, EPS));
        assert_eq!(tool.status_text(), "Rotate Y 90.0°");
    }

    #[test]
    fn rotating_a_child_keeps_its_scale_and_turns_its_world_matrix() {
        let mut scene = Scene::new();
        let parent = scene
            .add_node(
                None,
                "parent",
                Transform {
                    translation: DVec3::new(3.0, 1.0, -2.0),
                    rotation: DQuat::from_euler(glam::EulerRot::XYZ, 0.3, -0.7, 1.1),
                    scale: DVec3::splat(1.5),
                },
                None,
            )
            .unwrap();
        let original = Transform {
            translation: DVec3::new(0.4, -0.2, 1.0),
            rotation: DQuat::from_rotation_x(0.2),
            scale: DVec3::new(1.5, 2.0, 0.7),
        };
        let child = scene
            .add_node(Some(parent), "child", original, None)
            .unwrap();
        let world_before = scene.node(child).unwrap().world_from_local();
        let mut tool = begin(ToolKind::Rotate, &scene, &[child], ViewKind::Perspective);
        tool.type_char('3');
        tool.type_char('7');
        let t = only(&tool.update(cursor(0.0, 0.0), None), child);
        // The scale comes back bit for bit, not merely close.
        assert_eq!(t.scale, original.scale);
        scene.set_local_transform(child, t).unwrap();
        let world_after = scene.node(child).unwrap().world_from_local();
        let (view, _) = axis_view(ViewKind::Perspective);
        let axis = -view.camera.forward().unwrap();
        let turn = about(
            tool.pivot_world(),
            DMat3::from_quat(DQuat::from_axis_angle(axis, 37f64.to_radians())),
        );
        let expected = turn * world_before;
        assert!(world_after.matrix3.abs_diff_eq(expected.matrix3, 1e-12));
        assert!(
            world_after
                .translation
                .abs_diff_eq(expected.translation, 1e-12)
        );
        // A single node rotates about its own centre: it stays where it is.
        assert!(
            world_after
                .translation
                .abs_diff_eq(world_before.translation, 1e-12)
        );
    }

    #[test]
    fn scaling_by_a_typed_factor_doubles_scale_and_distance() {
        let centre = DVec3::new(2.0, 1.0, -1.0);
        let mut scene = Scene::new();
        let (a, b) = pair(&mut scene, centre);
        let scaled = Transform {
            scale: DVec3::new(1.0, 2.0, 3.0),
            ..*scene.node(b).unwrap().local_transform()
        };
        scene.set_local_transform(b, scaled).unwrap();
        let mut tool = begin(ToolKind::Scale, &scene, &[a, b], ViewKind::Front);
        tool.type_char('2');
        let updates = tool.update(cursor(3.0, 4.0), None);
        assert_eq!(tool.status_text(), "Scale 2.000");
        let tb = only(&updates, b);
        assert!(tb.translation.abs_diff_eq(centre + 2.0 * DVec3::X, EPS));
        assert_eq!(tb.scale, DVec3::new(2.0, 4.0, 6.0));
        assert_eq!(tb.rotation, DQuat::IDENTITY);
        let ta = only(&updates, a);
        assert!(ta.translation.abs_diff_eq(centre - 2.0 * DVec3::X, EPS));
        assert_eq!(ta.scale, DVec3::splat(2.0));
    }

    #[test]
    fn dragging_scales_by_the_distance_ratio() {
        let mut scene = Scene::new();
        let (a, b) = pair(&mut scene, DVec3::ZERO);
        let (view, viewport) = axis_view(ViewKind::Front);
        let start = DVec2::new(450.0, 300.0);
        let mut tool =
            TransformTool::begin(ToolKind::Scale, &scene, &[a, b], &view, &viewport, start)
                .unwrap();
        // 150 px from the pivot after 50: three times.
        let tb = only(&tool.update(DVec2::new(400.0, 450.0), None), b);
        assert!((tb.scale - DVec3::splat(3.0)).abs().max_element() < EPS);
        assert!(tb.translation.abs_diff_eq(DVec3::new(3.0, 0.0, 0.0), EPS));
        // 65 px: 1.3, snapped to 0.5 steps gives 1.5.
        let snap = Snap {
            grid_step: 1.0,
            angle_step_degrees: 15.0,
            scale_step: 0.5,
        };
        let tb = only(&tool.update(DVec2::new(465.0, 300.0), Some(snap)), b);
        assert!((tb.scale - DVec3::splat(1.5)).abs().max_element() < EPS);
        // Locked to X: only the X scale and X position change.
        tool.set_lock(AxisLock::X);
        tool.type_char('2');
        let tb = only(&tool.update(DVec2::new(465.0, 300.0), None), b);
        assert!(tb.translation.abs_diff_eq(DVec3::new(2.0, 0.0, 0.0), EPS));
        assert_eq!(tb.scale, DVec3::new(2.0, 1.0, 1.0));
        assert_eq!(tb.rotation, DQuat::IDENTITY);
        assert_eq!(tool.status_text(), "Scale X 2.000");
    }

    #[test]
    fn cancel_returns_the_originals_exactly() {
        let mut scene = Scene::new();
        let original = Transform {
            translation: DVec3::new(0.1, 0.2, 0.3),
            rotation: DQuat::from_rotation_y(0.123),
            scale: DVec3::new(0.9, 1.1, 1.3),
        };
        let a = scene.add_node(None, "a", original, None).unwrap();
        let b = root(&mut scene, "b", DVec3::new(7.0, 0.0, 0.0));
        for kind in [ToolKind::Move, ToolKind::Rotate, ToolKind::Scale] {
            let tool = begin(kind, &scene, &[a, b], ViewKind::Top);
            let moved = tool.update(cursor(33.0, -17.0), None);
            assert_ne!(only(&moved, a), original, "{kind:?}");
            let back = tool.cancel();
            assert_eq!(
                back,
                vec![
                    (a, original),
                    (b, Transform::from_translation(DVec3::new(7.0, 0.0, 0.0)))
                ]
            );
        }
    }

    #[test]
    fn set_lock_twice_frees_the_axis() {
        let mut scene = Scene::new();
        let a = root(&mut scene, "a", DVec3::ZERO);
        let mut tool = begin(ToolKind::Move, &scene, &[a], ViewKind::Front);
        assert_eq!(tool.lock(), AxisLock::Free);
        tool.set_lock(AxisLock::Y);
        tool.set_lock(AxisLock::X);
        assert_eq!(tool.lock(), AxisLock::X);
        tool.set_lock(AxisLock::X);
        assert_eq!(tool.lock(), AxisLock::Free);
        assert_eq!(tool.kind(), ToolKind::Move);
    }

    #[test]
    fn nodes_below_a_selected_ancestor_are_skipped() {
        let mut scene = Scene::new();
        let parent = root(&mut scene, "parent", DVec3::ZERO);
        let middle = scene
            .add_node(Some(parent), "middle", Transform::IDENTITY, None)
            .unwrap();
        let grandchild = scene
            .add_node(Some(middle), "grandchild", Transform::IDENTITY, None)
            .unwrap();
        let other = root(&mut scene, "other", DVec3::X);
        let tool = begin(
            ToolKind::Move,
            &scene,
            &[grandchild, parent, other, other],
            ViewKind::Front,
        );
        assert_eq!(tool.nodes(), vec![parent, other]);
        let ids: Vec<NodeId> = tool
            .update(cursor(1.0, 1.0), None)
            .iter()
            .map(|u| u.0)
            .collect();
        assert_eq!(ids, vec![parent, other]);
        // No live node: no tool.
        let (view, viewport) = axis_view(ViewKind::Front);
        let dead = NodeId::from_index(999);
        assert!(
            TransformTool::begin(
                ToolKind::Move,
                &scene,
                &[dead],
                &view,
                &viewport,
                DVec2::ZERO
            )
            .is_none()
        );
        assert!(
            TransformTool::begin(ToolKind::Move, &scene, &[], &view, &viewport, DVec2::ZERO)
                .is_none()
        );
    }

    #[test]
    fn the_pivot_is_the_centre_of_the_world_boxes() {
        let mut scene = Scene::new();
        let mesh = riss_scene::Mesh::new(
            "tri",
            vec![
                glam::Vec3::new(0.0, 0.0, 0.0),
                glam::Vec3::new(1.0, 0.0, 0.0),
                glam::Vec3::new(0.0, 2.0, 0.0),
            ],
            &[0, 1, 2],
            None,
            [1.0; 4],
        )
        .unwrap();
        let mesh = scene.add_mesh(mesh);
        let with_mesh = scene
            .add_node(
                None,
                "with_mesh",
                Transform::from_translation(DVec3::new(10.0, 0.0, 0.0)),
                Some(mesh),
            )
            .unwrap();
        let empty = root(&mut scene, "empty", DVec3::new(0.0, 0.0, 4.0));
        let tool = begin(ToolKind::Scale, &scene, &[with_mesh, empty], ViewKind::Top);
        // Boxes: [10, 11] x [0, 2] x [0, 0] and the point (0, 0, 4).
        assert!(
            tool.pivot_world()
                .abs_diff_eq(DVec3::new(5.5, 1.0, 2.0), EPS)
        );
        // Top view at 0.01 units per pixel around the origin: x right, -z up.
        assert!(
            tool.pivot_on_screen()
                .abs_diff_eq(DVec2::new(400.0 + 550.0, 300.0 + 200.0), 1e-6)
        );
    }
}
