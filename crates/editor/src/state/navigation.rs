//! Views: navigation, framing, view kinds and projections, sections, linked views.

use super::*;
use crate::views::common_scale;

impl EditorState {
    /// The section plane of a pane, or `None` when its slider is at 0. The plane is
    /// perpendicular to the view direction, `section` of the way through the visible
    /// scene's depth, and faces the viewer: what lies in front of it is cut away.
    pub fn section_plane(&self, pane: usize) -> Option<Plane> {
        let p = self.panes.get(pane)?;
        crate::views::section_plane(
            &p.view.camera,
            &self.doc.scene.visible_world_aabb(),
            p.section,
        )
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
    pub fn set_render_mode(&mut self, pane: usize, mode: ViewMode) {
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

    /// The world ray through a point of a pane.
    pub fn ray(&self, pane: usize, point: DVec2) -> Option<Ray> {
        let p = self.panes.get(pane)?;
        p.view.camera.pick_ray(&p.viewport(), point).ok()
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

    /// Pans a pane by a cursor motion in points.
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
        // Depth is not framed here: `touch` (through `after_navigation`) fits every
        // camera's near and far planes to the whole visible scene, so that what lies in
        // front of or behind the framed part stays drawn and pickable.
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
                camera = user_ortho(&camera, distance, &bounds);
            }
            p.view.camera = camera;
        } else {
            p.view = framed;
        }
        if self.linked_views && kind.is_orthographic() {
            // Linked views share one scale: the one at which `bounds` fits every linked
            // view, so that framing in one view does not crop the others.
            let views: Vec<(ViewKind, DVec2)> = self
                .panes
                .iter()
                .map(|other| (other.view.kind, other.size))
                .collect();
            let scale = common_scale(&views, bounds).unwrap_or(0.0);
            let p = &mut self.panes[pane];
            let height = scale * p.viewport().height;
            if let Projection::Orthographic { height: h, .. } = &mut p.view.camera.projection
                && height > 0.0
                && height.is_finite()
            {
                *h = height;
            }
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
            shear: DVec2::ZERO,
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
