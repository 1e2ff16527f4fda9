//! riss-math: the camera, projection, picking and bounding-volume math of riss.
//!
//! Everything here is plain [`glam`] data and pure functions; there is no GPU and no
//! window. The conventions (written down in `docs/conventions.md`) are:
//!
//! - World space is right-handed with +Y up. Vectors are column vectors, angles radians.
//! - A transform is named `target_from_source` (`view_from_world`, `clip_from_view`), so
//!   `clip_from_view * view_from_world` reads right and yields `clip_from_world`.
//! - View space looks down -Z with +X right and +Y up (glm/glam `look_at_rh`).
//! - Normalised device coordinates come in two depth conventions, named by suffix:
//!   `_gl` maps near..far to z in [-1, 1] (OpenGL, as the lecture derives it) and `_zo`
//!   to z in [0, 1] (wgpu, Direct3D, Metal). See [`DepthRange`].
//! - Pixels: origin at the top-left of the viewport, x right, y down; pixel (i, j) has its
//!   centre at (i + 0.5, j + 0.5).
//! - Barycentric (u, v, w) weigh a triangle's vertices (a, b, c): P = u A + v B + w C.
//!
//! Camera, ray, plane, frustum and sphere math is in `f64` ([`glam::DVec3`],
//! [`glam::DMat4`]) because picking happens far from the origin, where `f32` jitters;
//! bounding boxes come in both precisions ([`Aabb`] for mesh data, [`DAabb`] for world
//! space).

pub mod aabb;
pub mod camera;
pub mod central;
pub mod error;
pub mod frustum;
pub mod parallel;
pub mod pick_id;
pub mod plane;
pub mod projection;
pub mod ray;
pub mod sphere;
pub mod triangle;
pub mod viewport;

pub use aabb::{Aabb, DAabb, RayInterval};
pub use camera::{Camera, Projection, look_at, look_at_chapter, look_at_or_fallback};
pub use central::CentralProjection;
pub use error::MathError;
pub use frustum::{Containment, Frustum};
pub use glam;
pub use parallel::ParallelProjection;
pub use pick_id::PickId;
pub use plane::Plane;
pub use projection::{
    DepthRange, frustum_gl, frustum_zo, orthographic_gl, orthographic_zo, perspective_gl,
    perspective_zo,
};
pub use ray::{Line, Ray, Segment};
pub use sphere::Sphere;
pub use triangle::{
    FALLBACK_NORMAL, TriangleHit, WatertightRay, area_weighted_normals, barycentric,
    ray_triangle_chapter,
};
pub use viewport::{Viewport, project, unproject};
